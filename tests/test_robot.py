"""RobotSpec: defaults, validation, TOML round trip."""

import dataclasses

import pytest

from wheeljump import robot
from wheeljump.errors import InputError


def test_default_masses_match_the_paper():
    s = robot.RobotSpec()
    assert s.total_mass == pytest.approx(7.8, abs=1e-12)
    assert s.lifted_mass == pytest.approx(5.6, abs=1e-12)


def test_toml_round_trip(tmp_path):
    s = dataclasses.replace(robot.RobotSpec(), body=robot.Body(mass=6.0))
    p = tmp_path / "r.toml"
    p.write_text(robot.dumps(s))
    assert robot.load(p) == s
    assert robot.load(p).hash() == s.hash() != robot.RobotSpec().hash()


def test_missing_keys_take_defaults(tmp_path):
    p = tmp_path / "r.toml"
    p.write_text("[body]\nmass = 6.0\n")
    s = robot.load(p)
    assert s.body.mass == 6.0 and s.leg == robot.Leg()


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("[body]\nmass = -1\n", "[body] mass must be > 0"),
        ("[body]\nmass = 'heavy'\n", "[body] mass must be a number"),
        ("[leg]\nthigh = 0.2\n", "unknown key [leg] thigh"),
        ("[legs]\n", "unknown section [legs]"),
        ("[leg]\nmin_length = 0.5\n", "[leg] min_length must be in"),
        ("[leg]\nthigh_length = 0.05\ncalf_length = 0.05\n", "[leg] min_length"),
        ("[body\n", "not valid TOML"),
        ("[actuators]\nmotor_delay = -0.001\n", "[actuators] motor_delay must be in [0, 0.1) s"),
        ("[actuators]\nmotor_delay = 0.1\n", "[actuators] motor_delay must be in [0, 0.1) s"),
        ("[actuators]\nmotor_delay = 'slow'\n", "[actuators] motor_delay must be a number"),
        (
            "[actuators]\ntorque_time_constant = -1\n",
            "[actuators] torque_time_constant must be in [0, 0.1) s",
        ),
        ("[actuators]\ntorque_time_constant = inf\n", "[actuators] torque_time_constant must be finite"),
        ("[body]\nimu_position = [0.0, 0.2]\n", "[body] imu_position must lie within the body's box"),
        ("[body]\nimu_position = [0.1]\n", "[body] imu_position must be [a, b]"),
    ],
)
def test_invalid_specs_name_the_key(tmp_path, text, fragment):
    p = tmp_path / "r.toml"
    p.write_text(text)
    with pytest.raises(InputError) as e:
        robot.load(p)
    assert fragment in str(e.value)
    assert "\n" not in str(e.value)


def test_drive_delay_and_lag_default_to_zero_and_load_from_toml(tmp_path):
    a = robot.RobotSpec().actuators
    assert a.motor_delay == 0.0 and a.torque_time_constant == 0.0 and robot.RobotSpec().delay_steps == 0
    p = tmp_path / "r.toml"
    p.write_text("[actuators]\nmotor_delay = 0.0052\ntorque_time_constant = 0.004\n")
    s = robot.load(p)
    assert s.actuators.motor_delay == 0.0052 and s.actuators.torque_time_constant == 0.004
    assert s.delay_steps == 5  # whole physics steps of 1 ms
    assert robot.load(p) == s and s.hash() != robot.RobotSpec().hash()
    p.write_text(robot.dumps(s))
    assert robot.load(p) == s


def test_the_hash_of_a_robot_without_delay_is_unchanged():
    """Plans, studies and libraries carry the hash: the new drive fields at 0 leave it alone."""
    assert robot.RobotSpec().hash() == "9b98cb845f4f"
    exported = robot.to_dict(robot.RobotSpec())["actuators"]
    assert exported["motor_delay"] == 0.0 and exported["torque_time_constant"] == 0.0


def test_the_imu_position_round_trips_and_leaves_the_hash_of_a_robot_without_it(tmp_path):
    spec = robot.RobotSpec()
    with_imu = dataclasses.replace(spec, body=dataclasses.replace(spec.body, imu_position=(0.05, -0.02)))
    p = tmp_path / "imu.toml"
    p.write_text(robot.dumps(with_imu))
    assert robot.load(p) == with_imu and with_imu.hash() != spec.hash() == "9b98cb845f4f"
    assert "imu_position" not in robot.dumps(spec)
