"""The Upkie plant: Upkie's own env (upkie 13.1.0, PyBullet headless) driven by our controller.

Its joint signs and zeros are measured on Upkie's URDF and checked against our convention by
their physical effect (a positive torque of ours turns the joint's child about +y, as in our
MuJoCo model); its IMU reads our pitch, pitch rate and accelerometer; our controller stands
Upkie on it; and without the extra it says how to install it. Skipped without ``upkie``
(but the missing-extra message). One PyBullet client per process at a time: each test closes
its plant.
"""

from __future__ import annotations

import builtins
import math
import sys
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from wheeljump import robot, sim
from wheeljump.commands import ACTUATORS
from wheeljump.controller import ControllerConfig
from wheeljump.drive import DriveCommand, torque_command
from wheeljump.errors import InputError
from wheeljump.plant import Plant
from wheeljump.robot import Sim

UPKIE = robot.load(Path(__file__).parent / "data" / "upkie.toml")
LIFT = 0.2  # m the base is raised off the floor for the tests in the air
PROBE_TORQUE = 0.2  # N·m: a torque that turns a free joint's child visibly in a few ms
PROBE_STEPS = 10  # control periods (ms) the probe torque acts
RESET_STEP_ANGLE = 1e-4  # rad a free joint moves in the env reset's one physics step
ZERO_ALIGNMENT = 1e-3  # m: at zero angles hip, knee and axle are this close to one vertical
PITCH_TOLERANCE = 1e-3  # rad, of the IMU's pitch against the set pitch
RATE_TOLERANCE = 1e-2  # rad/s, of the gyro's pitch rate against the set one
FREE_FALL_ACCEL = 0.5  # m/s^2: the accelerometer's specific force in free fall is this near 0
HELD_ACCEL = 0.05  # m/s^2: held still it is this near gravity's reaction, R^T (0, 0, g)
HELD_STEPS = 50  # control periods the base is held still before the accelerometer is read
# The stand: at a leg of 0.30 m the ankles' collision boxes clear the floor by 4 mm (at the
# robot's own stance, 0.252 m, they reach 0.1 mm below the tyres and the robot stands on them)
STAND_LENGTH = 0.30  # m
STAND_TIME = 3.0  # s
STAND_PITCH = 0.1  # rad: the body stays within this of upright


@pytest.fixture
def plant() -> Iterator:
    pytest.importorskip("upkie")
    pytest.importorskip("pybullet")
    from wheeljump.upkie_plant import UpkiePlant

    p = UpkiePlant(UPKIE)
    yield p
    p.close()


def _lift(plant, pitch: float = 0.0, pitch_rate: float = 0.0) -> None:
    """Raise the base LIFT m, pitched ``pitch`` (rad about +y) and turning at ``pitch_rate``."""
    pb, m = plant._pybullet, plant.model
    pos, _ = pb.getBasePositionAndOrientation(m.robot)
    quat = (0.0, math.sin(pitch / 2), 0.0, math.cos(pitch / 2))
    pb.resetBasePositionAndOrientation(m.robot, (pos[0], pos[1], pos[2] + LIFT), quat)
    pb.resetBaseVelocity(m.robot, (0.0, 0.0, 0.0), (0.0, pitch_rate, 0.0))


def test_the_upkie_plant_is_a_plant(plant):
    assert isinstance(plant, Plant)
    assert plant.timestep == pytest.approx(0.001)


def test_the_measured_joint_signs_are_the_plants(plant):
    from wheeljump.upkie_plant import JOINT_SIGNS, measured_joint_signs

    assert measured_joint_signs(plant.model) == JOINT_SIGNS
    # left hip, left knee and right wheel turn about -y in Upkie's URDF
    assert [name for name, s in JOINT_SIGNS.items() if s < 0] == ["left_hip", "left_knee", "right_wheel"]


def test_a_positive_torque_of_ours_turns_each_joints_child_about_plus_y(plant):
    """Our convention (the MuJoCo model's): every joint turns about +y, so a positive torque
    speeds its child up about +y relative to its parent, and our encoder reads it positive."""
    pb, m = plant._pybullet, plant.model
    for i, name in enumerate(ACTUATORS):
        plant.reset(UPKIE.max_length)  # straight legs: no gravity torque on any joint
        _lift(plant)
        base, _ = pb.getBasePositionAndOrientation(m.robot)
        held = pb.createConstraint(m.robot, -1, -1, -1, pb.JOINT_FIXED, (0, 0, 0), (0, 0, 0), base)
        commands = [torque_command(PROBE_TORQUE if k == i else 0.0) for k in range(len(ACTUATORS))]
        for _ in range(PROBE_STEPS):
            plant.read()
            plant.drive(commands)
            plant.step()
        st = plant.read()
        dq = {"hip": st.dq_hip, "knee": st.dq_knee, "wheel": st.dq_wheel}[name.split("_")[1]]
        side = 0 if name.startswith("left") else 1
        assert dq[side] > 0, name
        j = m.joint[name]
        parent = pb.getJointInfo(m.robot, j)[16]
        child_w = pb.getLinkState(m.robot, j, computeLinkVelocity=True)[7]
        parent_w = (
            (0, 0, 0) if parent == -1 else pb.getLinkState(m.robot, parent, computeLinkVelocity=True)[7]
        )
        assert child_w[1] - parent_w[1] == pytest.approx(dq[side], rel=1e-6), name
        pb.removeConstraint(held)


def test_at_zero_angles_the_legs_are_straight_and_vertical(plant):
    """Upkie's zero is ours: straight legs, the hip->axle line along the body's z (zero offsets)."""
    plant.reset(UPKIE.max_length)
    st = plant.read()
    assert max(map(abs, st.q_hip + st.q_knee)) < RESET_STEP_ANGLE
    m = plant.model
    for side in ("left", "right"):
        xs = [m.link_frame(m.joint[f"{side}_{j}"])[0][0] for j in ("hip", "knee", "wheel")]
        assert max(xs) - min(xs) < ZERO_ALIGNMENT, side


def test_the_imu_reads_our_pitch_rate_and_specific_force(plant):
    pb, m = plant._pybullet, plant.model
    pitch, rate = 0.1, 0.5  # rad, rad/s: the top tilted forward (and tilting on)
    plant.reset(0.28)
    _lift(plant, pitch)
    base, quat = pb.getBasePositionAndOrientation(m.robot)
    held = pb.createConstraint(
        m.robot, -1, -1, -1, pb.JOINT_FIXED, (0, 0, 0), (0, 0, 0), base, (0, 0, 0, 1), quat
    )
    for _ in range(HELD_STEPS):  # the base held still, pitched: the accelerometer reads gravity's reaction
        plant.drive([torque_command(0.0)] * len(ACTUATORS))
        plant.step()
    st = plant.read()
    assert st.pitch == pytest.approx(pitch, abs=PITCH_TOLERANCE)
    g = UPKIE.gravity
    assert st.imu_acceleration == pytest.approx(
        (-g * math.sin(pitch), 0.0, g * math.cos(pitch)), abs=HELD_ACCEL
    )
    pb.removeConstraint(held)
    _lift(plant, pitch, rate)  # let go, turning about +y: free fall
    for _ in range(2):  # the accelerometer differentiates speeds: two periods after the reset
        plant.drive([torque_command(0.0)] * len(ACTUATORS))
        plant.step()
    st = plant.read()
    assert st.pitch == pytest.approx(pitch + 2 * plant.timestep * rate, abs=PITCH_TOLERANCE)
    assert st.pitch_rate == pytest.approx(rate, abs=RATE_TOLERANCE)
    assert abs(st.yaw) < PITCH_TOLERANCE
    assert max(map(abs, st.imu_acceleration)) < FREE_FALL_ACCEL


def test_a_command_becomes_the_servos_action_with_upkies_signs_and_gain_scales(plant):
    plant.reset(0.28)
    plant.read()
    hip = DriveCommand(position=-0.9, velocity=0.2, torque=0.5, kp=40.0, kd=2.0, torque_offset=0.1)
    wheel = torque_command(0.3)
    plant.drive([hip, torque_command(0.0), wheel, hip, torque_command(0.0), wheel])
    left, right = plant.servos.action["left_hip"], plant.servos.action["right_hip"]
    servo_kp, servo_kd = plant.backend.torque_control_kp, plant.backend.torque_control_kd
    for action, sign in ((left, -1.0), (right, 1.0)):  # Upkie's left hip is mirrored
        assert action["position"] == sign * -0.9 and action["velocity"] == sign * 0.2
        assert action["feedforward_torque"] == pytest.approx(sign * 0.6)
        assert action["kp_scale"] == 40.0 / servo_kp and action["kd_scale"] == 2.0 / servo_kd
        assert action["maximum_torque"] == UPKIE.actuators.hip_torque_limit
    # a pure torque: the servo's position loop off (NaN), no feedback
    assert math.isnan(plant.servos.action["left_wheel"]["position"])
    wheel = plant.servos.action["left_wheel"]
    assert wheel["kp_scale"] == wheel["kd_scale"] == 0.0
    assert plant.servos.action["left_wheel"]["feedforward_torque"] == 0.3
    assert plant.servos.action["right_wheel"]["feedforward_torque"] == -0.3  # Upkie's right wheel is mirrored
    assert plant.clamped_commands == 0


def test_a_slew_limited_command_is_slewed_by_the_plant_as_a_feed_forward(plant):
    """The servo has no slew limit: the plant slews the demand itself, period by period."""
    plant.reset(0.28)
    rate = 1000.0  # N·m/s: 1 N·m per 1 ms period
    knee = DriveCommand(torque=-5.0, torque_rate_limit=rate)
    sent = []
    for _ in range(3):
        plant.read()
        plant.drive(
            [torque_command(0.0), knee, torque_command(0.0), torque_command(0.0), knee, torque_command(0.0)]
        )
        sent.append(
            (
                plant.servos.action["left_knee"]["feedforward_torque"],
                plant.servos.action["right_knee"]["feedforward_torque"],
            )
        )
        plant.step()
    # our -1, -2, -3 N·m; Upkie's left knee mirrored
    assert sent == [pytest.approx((k, -k)) for k in (1.0, 2.0, 3.0)]
    assert plant.servos.action["left_knee"]["kp_scale"] == 0.0


def test_a_reset_forgets_the_last_episodes_torques(plant):
    """The backend's reset keeps reporting its last step's servo torques: the plant reads none."""
    plant.reset(0.28)
    plant.read()
    plant.drive([torque_command(1.0)] * len(ACTUATORS))
    plant.step()
    assert plant.read().knee_torque == (1.0, 1.0)
    plant.reset(0.28)
    st = plant.read()
    assert st.hip_torque == st.knee_torque == (0.0, 0.0)


def test_a_hip_sent_past_its_stop_is_clamped_and_counted(plant):
    plant.reset(0.28)
    plant.read()
    hip = DriveCommand(position=-1.4, kp=40.0, kd=1.0)  # beyond Upkie's 1.26 rad stop
    plant.drive(
        [hip, torque_command(0.0), torque_command(0.0), hip, torque_command(0.0), torque_command(0.0)]
    )
    action = plant.servos.action
    assert action["left_hip"]["position"] == 1.26 and action["right_hip"]["position"] == -1.26
    assert plant.clamped_commands == 1


def test_a_gain_the_servo_cannot_express_names_the_joint_and_gain(plant):
    plant.reset(0.28)
    plant.read()
    cmds = [torque_command(0.0)] * len(ACTUATORS)
    cmds[1] = cmds[1]._replace(kp=1000.0)
    with pytest.raises(InputError, match=r"^left_knee: kp 1000 .*$"):
        plant.drive(cmds)


def test_the_plant_runs_at_200_hz_with_a_spec_of_that_period():
    pytest.importorskip("upkie")
    from wheeljump.upkie_plant import UpkiePlant

    with pytest.raises(InputError, match="timestep"):
        UpkiePlant(UPKIE, frequency=200)
    p = UpkiePlant(replace(UPKIE, sim=Sim(timestep=0.005)))
    try:
        assert p.timestep == pytest.approx(0.005)
        p.reset(STAND_LENGTH)
        p.read()
        p.drive([torque_command(0.0)] * len(ACTUATORS))
        p.step()
        assert p.time == pytest.approx(0.005)
    finally:
        p.close()


def test_our_controller_stands_upkie_in_its_own_simulator(plant):
    tr = sim.stand_on(
        plant, UPKIE, STAND_LENGTH, STAND_TIME, cfg=ControllerConfig(stance_length=STAND_LENGTH)
    )
    assert not tr.fell and tr.diverged is None
    assert tr.time[-1] == pytest.approx(STAND_TIME + plant.timestep)  # the last period's end
    assert np.max(np.abs(tr.pitch)) < STAND_PITCH
    assert plant.non_wheel_contacts == 0 and plant.joint_stop_steps == 0
    # the wheels carry the robot's weight (N, PyBullet's contact forces) at the end
    assert tr.ground_force[-1].sum() == pytest.approx(UPKIE.total_mass * UPKIE.gravity, rel=0.05)


def test_without_the_extra_the_plant_says_how_to_install_it(monkeypatch):
    real_import = builtins.__import__

    def no_upkie(name, *args, **kwargs):
        if name.split(".")[0] in ("upkie", "pybullet"):
            raise ModuleNotFoundError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_upkie)
    for mod in [m for m in sys.modules if m.split(".")[0] in ("upkie", "pybullet")]:
        monkeypatch.delitem(sys.modules, mod)
    from wheeljump.upkie_plant import MISSING_EXTRA, UpkiePlant

    with pytest.raises(InputError) as e:
        UpkiePlant(UPKIE)
    assert (
        str(e.value)
        == MISSING_EXTRA
        == "the Upkie plant needs upkie and pybullet: pip install 'wheeljump[upkie]'"
    )
