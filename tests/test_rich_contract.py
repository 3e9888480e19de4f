"""The richer robot contract: optional fields, each left out -> today's model unchanged (same
dict, same MJCF text), each given -> the model's masses, inertias, ranges follow it."""

from __future__ import annotations

import hashlib
import math
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest

from wheeljump import model, robot
from wheeljump.errors import InputError
from wheeljump.robot import KNEE_RANGE, POINT_RADIUS

DATA = Path(__file__).parent / "data"
# sha256 of the MJCF text (model name aside: it carries the spec's hash) of the lumped contract
# (its sensors since the IMU's accelerometer and the drives' torques), for the default robot and
# the two real ones.
GOLDEN = {
    "default": "b4ef0ac5648609085bcdd0f165c667aacb9e2b29c0a526a28f9d7cb8f7dd96f8",
    "upkie": "4a9b1863b0a35067193b3f80409fd6e5dbc49e59ef47d20389953d7effebbe22",
    "tita": "e0f525b9deefc581b48978e1bcfdbeb984bcba4348865334d351463d0e6a0b54",
}
RICH_KEYS = {
    "body": {"com_offset"},
    "leg": {
        "thigh_com",
        "thigh_inertia",
        "calf_com",
        "calf_inertia",
        "hip_range",
        "knee_range",
        "knee_direction",
    },
    "wheel": {"inertia"},
    "actuators": {"hip_armature", "knee_armature", "wheel_armature"}
    | {f"{g}_{c}" for g in robot.GROUPS for c in ("peak_torque", "derate_speed", "no_load_speed")},
}


def _spec(name: str) -> robot.RobotSpec:
    return robot.RobotSpec() if name == "default" else robot.load(DATA / f"{name}.toml")


def _text_hash(spec: robot.RobotSpec) -> str:
    text = re.sub(r'model="wheeljump_[0-9a-f]+"', 'model="wheeljump"', model.mjcf(spec))
    return hashlib.sha256(text.encode()).hexdigest()


@pytest.mark.parametrize("name", sorted(GOLDEN))
def test_without_the_new_fields_the_mjcf_is_unchanged(name: str) -> None:
    spec = _spec(name)
    assert _text_hash(spec) == GOLDEN[name]
    d = robot.to_dict(spec)
    for section, keys in RICH_KEYS.items():
        assert not keys & set(d[section])  # left out: the spec hash does not change either


def _rich(**parts: dict) -> robot.RobotSpec:
    base = robot.RobotSpec()
    kw = {section: replace(getattr(base, section), **fields) for section, fields in parts.items()}
    return replace(base, **kw)


def _model(spec: robot.RobotSpec) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(model.mjcf(spec))


def _bid(m: mujoco.MjModel, name: str) -> int:
    return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)


def _jid(m: mujoco.MjModel, name: str) -> int:
    return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)


def _pitch_inertia_about_origin(m: mujoco.MjModel, b: int) -> float:
    """Iyy of body ``b`` about its frame's y axis (through the joint), kg m^2."""
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    r = d.xipos[b] - d.xpos[b]
    rot = d.ximat[b].reshape(3, 3)
    inertia = rot @ np.diag(m.body_inertia[b]) @ rot.T
    return float(inertia[1, 1] + m.body_mass[b] * (r[0] ** 2 + r[2] ** 2))


def test_body_com_offset_moves_the_hips() -> None:
    spec = _rich(body={"com_offset": (0.03, 0.05)})
    m, m0 = _model(spec), _model(robot.RobotSpec())
    for side, sign in (("left", 1), ("right", -1)):
        pos = m.body_pos[_bid(m, f"{side}_thigh")]
        assert pos == pytest.approx([-0.03, sign * spec.leg.hip_spacing / 2, -0.05])
    assert m.body_mass.sum() == pytest.approx(m0.body_mass.sum())
    assert spec.hip_height_above_body_com == -0.05
    # straight legs, wheels on the floor: the base starts at the hips' height plus the offset
    assert m.body_pos[_bid(m, "base")][2] == pytest.approx(spec.max_length + spec.wheel.radius + 0.05)


@pytest.mark.parametrize("inertia", [None, 2e-4, 1e-6])
def test_thigh_com_and_inertia(inertia: float | None) -> None:
    c = 0.08
    spec = _rich(leg={"thigh_com": c, "thigh_inertia": inertia})
    m = _model(spec)
    lg = spec.leg
    b = _bid(m, "left_thigh")
    assert m.body_mass[b] == pytest.approx(lg.thigh_mass + lg.knee_motor_mass)
    z = (lg.thigh_mass * -c + lg.knee_motor_mass * -lg.thigh_length) / (lg.thigh_mass + lg.knee_motor_mass)
    assert m.body_ipos[b][2] == pytest.approx(z)
    sphere = 0.4 * POINT_RADIUS**2
    own = sphere * lg.thigh_mass if inertia is None else inertia
    want = lg.thigh_mass * c**2 + own + lg.knee_motor_mass * (lg.thigh_length**2 + sphere)
    assert _pitch_inertia_about_origin(m, b) == pytest.approx(want, rel=1e-6)


def test_calf_com_and_inertia() -> None:
    c, inertia = 0.1, 3e-4
    spec = _rich(leg={"calf_com": c, "calf_inertia": inertia})
    m = _model(spec)
    lg, wh = spec.leg, spec.wheel
    b = _bid(m, "left_calf")
    assert m.body_mass[b] == pytest.approx(lg.calf_mass + wh.axle_mass)
    sphere = 0.4 * POINT_RADIUS**2
    want = lg.calf_mass * c**2 + inertia + wh.axle_mass * (lg.calf_length**2 + sphere)
    assert _pitch_inertia_about_origin(m, b) == pytest.approx(want, rel=1e-6)


def test_wheel_inertia() -> None:
    spec = _rich(wheel={"inertia": 0.002})
    m = _model(spec)
    b = _bid(m, "left_wheel")
    assert m.body_mass[b] == pytest.approx(spec.wheel.mass)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    rot = d.ximat[b].reshape(3, 3)
    assert (rot @ np.diag(m.body_inertia[b]) @ rot.T)[1, 1] == pytest.approx(0.002)
    m0 = _model(robot.RobotSpec())
    disc = 0.5 * spec.wheel.mass * spec.wheel.radius**2
    assert sorted(m0.body_inertia[_bid(m0, "left_wheel")])[-1] == pytest.approx(disc)


def test_hip_and_knee_ranges_and_armature() -> None:
    spec = _rich(
        leg={"hip_range": (-1.2, 0.9), "knee_range": (0.7, 2.6)},
        actuators={"hip_armature": 0.005, "knee_armature": 0.006, "wheel_armature": 0.001},
    )
    m, m0 = _model(spec), _model(robot.RobotSpec())
    for side in ("left", "right"):
        hip, knee, wheel = (_jid(m, f"{side}_{j}") for j in ("hip", "knee", "wheel"))
        assert m.jnt_limited[hip] and tuple(m.jnt_range[hip]) == pytest.approx((-1.2, 0.9))
        assert tuple(m.jnt_range[knee]) == pytest.approx((0.7, 2.6))
        assert [m.dof_armature[m.jnt_dofadr[j]] for j in (hip, knee, wheel)] == pytest.approx(
            [0.005, 0.006, 0.001]
        )
        assert not m0.jnt_limited[_jid(m0, f"{side}_hip")]
        assert tuple(m0.jnt_range[_jid(m0, f"{side}_knee")]) == pytest.approx(KNEE_RANGE)
    assert not m0.dof_armature.any()


def test_backward_knees_are_the_mirror_image() -> None:
    back = _rich(
        body={"com_offset": (0.02, 0.06)}, leg={"knee_direction": "backward", "hip_range": (-0.5, 1.5)}
    )
    mirror = _rich(body={"com_offset": (-0.02, 0.06)}, leg={"hip_range": (-1.5, 0.5)})
    strip = re.compile(r'model="wheeljump_[0-9a-f]+"')
    assert strip.sub("", model.mjcf(back)) == strip.sub("", model.mjcf(mirror))


def test_rich_fields_round_trip_through_toml(tmp_path: Path) -> None:
    spec = _rich(
        body={"com_offset": (-0.01, 0.04)},
        leg={"thigh_com": 0.05, "calf_inertia": 1e-4, "knee_range": (0.1, 2.5), "knee_direction": "backward"},
        wheel={"inertia": 0.0012},
        actuators={"knee_armature": 0.01},
    )
    p = tmp_path / "rich.toml"
    p.write_text(robot.dumps(spec))
    again = robot.load(p)
    assert again == spec and again.hash() == spec.hash() != robot.RobotSpec().hash()
    assert "com_offset = [" in p.read_text() and "thigh_inertia" not in p.read_text()


@pytest.mark.parametrize(
    ("section", "key", "value", "message"),
    [
        ("leg", "knee_direction", "sideways", "forward, backward"),
        ("leg", "knee_range", [2.0, 1.0], "low < high"),
        ("leg", "knee_range", [-0.1, 1.0], "[0, pi]"),
        ("leg", "hip_range", [0.0], "[a, b]"),
        ("leg", "thigh_com", 0.5, "thigh_length"),
        ("leg", "calf_inertia", -1.0, ">= 0"),
        ("body", "com_offset", [0.0, -0.1], "> 0 m"),
        ("wheel", "inertia", math.nan, "number"),
        ("actuators", "knee_peak_torque", 20.0, "knee_peak_torque must be >= knee_torque_limit"),
        ("actuators", "hip_peak_torque", -1.0, "> 0"),
        ("actuators", "knee_derate_speed", 5.0, "needs a finite knee_no_load_speed or joint_speed_limit"),
        ("actuators", "wheel_derate_speed", 5.0, "needs a finite wheel_no_load_speed"),
        ("actuators", "knee_no_load_speed", 0.0, "> 0 rad/s"),
    ],
)
def test_bad_rich_fields_are_one_line_errors(section: str, key: str, value: object, message: str) -> None:
    with pytest.raises(InputError, match=re.escape(message)):
        robot.from_dict({section: {key: value}})


def test_the_controller_models_follow_the_rich_fields() -> None:
    """Pure layers (kinematics, balance) and the simulator's reset see the CoM offset, the link
    CoMs and the wheel inertia: the posture puts the model's CoM over the axles, wheels on the floor."""
    from wheeljump import balance, kinematics
    from wheeljump.mujoco_plant import MujocoPlant

    spec = _rich(
        body={"com_offset": (0.01, 0.08)},
        leg={"thigh_com": 0.06, "thigh_inertia": 3e-4, "calf_com": 0.1, "calf_mass": 0.3},
        wheel={"inertia": 0.0015},
        actuators={"wheel_armature": 0.0005},
    )
    s = MujocoPlant(spec)
    s.reset(0.3)
    m, d = s.model, s.data
    wheel = d.xpos[m.body("left_wheel").id]
    assert wheel[2] == pytest.approx(spec.wheel.radius, abs=1e-9)  # on the floor
    assert wheel[0] == pytest.approx(0.0, abs=1e-12)  # axles at x = 0
    assert d.subtree_com[0][0] - wheel[0] == pytest.approx(0.0, abs=1e-9)  # CoM over the axles
    assert kinematics.com_height(spec, 0.3) == pytest.approx(d.subtree_com[0][2] - wheel[2], abs=1e-9)
    p = balance.pendulum_params(spec, 0.3)
    assert p.wheel_inertia == pytest.approx(2 * (0.0015 + 0.0005))
    base = balance.pendulum_params(robot.RobotSpec(), 0.3)
    assert base.wheel_inertia == pytest.approx(2 * 0.5 * 1.0 * 0.05**2)


def test_the_torque_speed_curves_default_to_the_torque_limits_and_the_speed_limit() -> None:
    act = _spec("tita").actuators  # joint_speed_limit 30 rad/s
    assert act.torque_speed("knee") == robot.TorqueSpeed(act.knee_torque_limit, 0.0, 30.0)
    assert act.torque_speed("hip") == robot.TorqueSpeed(act.hip_torque_limit, 0.0, 30.0)
    assert act.torque_speed("wheel") == robot.TorqueSpeed(act.wheel_torque_limit, 0.0, math.inf)
    with pytest.raises(ValueError, match="hip, knee, wheel"):
        act.torque_speed("ankle")


def test_a_torque_speed_curve_is_the_peak_then_a_line_to_zero() -> None:
    # A DC motor model (Isaac Lab's DCMotor, as DDT_Lab gives TITA's legs): 80 N·m stall
    # falling to 0 at 30 rad/s, clipped at 60 N·m: flat to 30 (1 - 60 / 80) = 7.5 rad/s.
    spec = robot.from_dict(
        {
            "actuators": {
                "knee_torque_limit": 50.0,
                "knee_peak_torque": 60.0,
                "knee_derate_speed": 7.5,
                "knee_no_load_speed": 30.0,
            }
        }
    )
    curve = spec.actuators.torque_speed("knee")
    stall, w0 = 80.0, 30.0
    for w in (0.0, 3.0, 7.5, 10.0, 20.0, 29.0, 30.0, 45.0):
        dc_motor = min(60.0, max(0.0, stall * (1 - w / w0)))
        assert curve.available(w) == pytest.approx(dc_motor, abs=1e-9)
        assert curve.available(-w) == curve.available(w)
    hip = spec.actuators.torque_speed("hip")  # the other groups as before
    assert (hip.peak_torque, hip.no_load_speed) == (spec.actuators.hip_torque_limit, math.inf)
    assert hip.available(100.0) == hip.peak_torque
    # the model clamps at the peak (the drives do the rest); the file round-trips
    m = model.build(spec)
    assert m.actuator("left_knee").ctrlrange[1] == 60.0 and m.actuator("left_hip").ctrlrange[1] == 35.0
    assert robot.from_dict(robot.to_dict(spec)) == spec and spec.hash() != robot.RobotSpec().hash()


def test_a_bad_torque_speed_curve_is_one_line_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad_curve.toml"
    bad.write_text("[actuators]\njoint_speed_limit = 20.0\nknee_derate_speed = 25.0\n")
    r = subprocess.run(
        [sys.executable, "-m", "wheeljump.cli", "robot", "show", "--robot", str(bad)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr == "error: [actuators] knee_derate_speed must be < the no-load speed (20 rad/s), got 25\n"
