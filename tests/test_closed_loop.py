"""The balance's closed loop with the joints in it (closed_loop) and the damping design on it
(hip_design)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from wheeljump import balance, closed_loop, hip_design, robot
from wheeljump.jump_plan import ControllerConfig

STANCE = 0.30  # m


def heavy_flat_body() -> robot.RobotSpec:
    """A 12.5 kg biped with an 8.8 kg flat body (pitch inertia 0.23 kg m^2), 0.15 + 0.25 m
    legs and 1.2 kg wheels: on the paper robot's joint gains its body pitches against its
    legs (MuJoCo: it falls standing at 0.3 m; with the knees' or the hips' damping doubled,
    it stands)."""
    d = robot.DEFAULT_ROBOT
    return replace(
        d,
        body=replace(d.body, mass=8.8, size=(0.55, 0.3, 0.1), com_offset=(0.0, 0.03)),
        leg=replace(
            d.leg,
            thigh_length=0.15,
            calf_length=0.25,
            thigh_mass=0.3,
            calf_mass=0.15,
            knee_motor_mass=0.2,
            min_length=0.14,
        ),
        wheel=replace(d.wheel, mass=1.2, radius=0.065, axle_mass=0.0),
        actuators=replace(
            d.actuators, knee_torque_limit=30.0, hip_torque_limit=30.0, wheel_torque_limit=10.0
        ),
    )


def test_rigid_joints_give_the_rigid_pendulums_balance() -> None:
    """Joints far stiffer than the balance: the slow closed-loop poles are the rigid LQR's
    (within 0.1 %: the joints are stiff, not rigid), the joints' own modes fast."""
    spec = robot.DEFAULT_ROBOT
    a, b = balance.linearise(balance.pendulum_params(spec, STANCE))
    rigid = np.sort_complex(np.linalg.eigvals(a - b @ balance.gains(spec, STANCE)))
    stiff = replace(ControllerConfig(), hip_kp=1e6, hip_kd=1e4, knee_kp=1e6, knee_kd=1e4)
    poles = np.sort_complex(np.linalg.eigvals(closed_loop.closed_loop(spec, stiff, STANCE)))
    np.testing.assert_allclose(poles[-4:], rigid, rtol=1e-3)
    assert np.all(poles[:-4].real < -50.0)


def test_the_mass_matrix_is_symmetric_positive_definite() -> None:
    for spec in (robot.DEFAULT_ROBOT, heavy_flat_body()):
        mass, _, _ = closed_loop.open_loop(spec, STANCE)
        np.testing.assert_allclose(mass, mass.T, atol=1e-9)
        assert np.all(np.linalg.eigvalsh(mass) > 0.0)


def test_the_default_robot_is_inside_the_margin_as_it_is() -> None:
    cfg = ControllerConfig()
    assert hip_design.stabilised(robot.DEFAULT_ROBOT, cfg) == cfg
    for p in hip_design.posture_modes(robot.DEFAULT_ROBOT, cfg):
        assert closed_loop.within_margin(p.modes), p


def test_a_heavy_flat_body_on_the_paper_gains_is_unstable_and_more_damping_fixes_it() -> None:
    spec, cfg = heavy_flat_body(), ControllerConfig()
    worst = closed_loop.modes(spec, cfg, STANCE)[0]
    assert not worst.stable and 5.0 < worst.frequency < 15.0  # MuJoCo: a growing ~8-10 Hz pitching
    fixed = hip_design.stabilised(spec, cfg)
    assert fixed.hip_kd > cfg.hip_kd and fixed.knee_kd > cfg.knee_kd
    assert all(closed_loop.within_margin(p.modes) for p in hip_design.posture_modes(spec, fixed))
    top_hip, top_knee = hip_design.max_damping(spec, cfg)
    assert fixed.hip_kd <= top_hip and fixed.knee_kd <= top_knee


def test_a_robot_no_damping_can_stabilise_is_refused_in_one_line() -> None:
    spec = heavy_flat_body()
    weak = replace(spec, actuators=replace(spec.actuators, hip_torque_limit=1.0, knee_torque_limit=1.0))
    with pytest.raises(hip_design.UnstableRobot) as err:
        hip_design.stabilised(weak, ControllerConfig())
    msg = str(err.value)
    assert "\n" not in msg and "mode" in msg and "hip_torque_limit" in msg


def test_the_cli_refuses_a_robot_it_cannot_stabilise_in_one_line(tmp_path) -> None:
    """Upkie on 0.5 N·m hips: `stand` and `robot check` say which mode fails and which spec
    fields would help, exit 2, no traceback; on 1 N·m knees they say the knees cannot carry it."""
    import subprocess
    import sys
    from pathlib import Path

    upkie = (Path(__file__).parent / "data" / "upkie.toml").read_text()
    assert "knee_torque_limit = 16.0\n" in upkie and "hip_torque_limit = 16.0\n" in upkie
    cases = {
        "weak_hips": (
            upkie.replace("hip_torque_limit = 16.0\n", "hip_torque_limit = 0.5\n"),
            "cannot be stabilised",
        ),
        "weak_knees": (
            upkie.replace("knee_torque_limit = 16.0\n", "knee_torque_limit = 1.0\n"),
            "cannot carry it",
        ),
    }
    for name, (text, why) in cases.items():
        (tmp_path / f"{name}.toml").write_text(text)
        for command in (["stand"], ["robot", "check"]):
            done = subprocess.run(
                [sys.executable, "-m", "wheeljump.cli", *command, "--robot", str(tmp_path / f"{name}.toml")],
                capture_output=True,
                text=True,
                timeout=120,
            )
            assert done.returncode == 2, (command, done.stdout, done.stderr)
            lines = done.stderr.strip().splitlines()
            assert len(lines) == 1 and "Traceback" not in done.stderr
            assert why in lines[0], lines[0]
        field = "hip_torque_limit" if name == "weak_hips" else "knee_torque_limit"
        assert field in lines[0]


def test_robot_check_reports_every_posture_of_the_default_robot_inside_the_margin() -> None:
    import json
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "wheeljump.cli", "robot", "check", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert [p["posture"] for p in doc["postures"]] == ["deepest squat", "take-off", "stance"]
    assert all(p["margin"] > 0.0 for p in doc["postures"]) and not doc["damping_raised"]
    assert doc["gains"]["hip"]["kp"] == 150.0 and doc["gains"]["knee"]["kd"] == 5.0
