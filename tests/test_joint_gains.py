"""The joints' PD gains designed from the inertia they move (joint_gains)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

from wheeljump import joint_gains, robot
from wheeljump.jump_plan import ControllerConfig

CFG = ControllerConfig()
DATA = Path(__file__).parent / "data"


def robots() -> dict[str, robot.RobotSpec]:
    d = robot.DEFAULT_ROBOT
    heavy = replace(
        d,
        body=replace(d.body, mass=8.8, size=(0.55, 0.3, 0.1), com_offset=(0.0, 0.03)),
        actuators=replace(d.actuators, hip_torque_limit=30.0, knee_torque_limit=30.0),
    )
    coarse = replace(d, sim=replace(d.sim, timestep=0.005))
    return {
        "upkie": robot.load(DATA / "upkie.toml"),
        "tita": robot.load(DATA / "tita.toml"),
        "heavy flat body": heavy,
        "5 ms drive period": coarse,
    }


def test_the_reference_robot_keeps_its_gains() -> None:
    assert joint_gains.designed(joint_gains.REFERENCE, CFG) is CFG


@pytest.mark.parametrize("name", list(robots()))
def test_every_pair_keeps_its_damping_ratio_and_reaches_its_frequency_or_a_bound(name: str) -> None:
    """Each pair at its target frequency (the hips: or their holding stiffness's) and
    damping ratio, or lowered by a bound, never beyond the drive's torque or period."""
    spec = robots()[name]
    targets = joint_gains.targets(CFG)
    for pair, d in joint_gains.design(spec, CFG).items():
        got = joint_gains.Target.of(d.kp, d.kd, d.inertia)
        assert got.damping == pytest.approx(targets[pair].damping, rel=1e-9), pair
        wanted = targets[pair].frequency
        if pair == "hip":  # at least stiff enough to hold the legs against the knees' push
            wanted = max(wanted, math.sqrt(joint_gains.hip_holding_stiffness(spec, CFG) / d.inertia))
        if d.bound is None:
            assert got.frequency == pytest.approx(wanted, rel=1e-9), pair
        else:
            assert got.frequency < wanted, pair
        group = joint_gains.PAIRS[pair][2]
        peak = spec.actuators.torque_speed(group).peak_torque
        assert d.kp * joint_gains.FULL_TORQUE_ERROR <= peak * (1 + 1e-9)
        assert got.frequency * spec.sim.timestep <= joint_gains.MAX_FREQUENCY_STEP * (1 + 1e-9)


def test_gains_scale_with_the_load_at_the_same_dynamics() -> None:
    """A body twice as heavy (same shape) on strong drives: the hips' gains double."""
    d = robot.DEFAULT_ROBOT
    heavy = replace(d, body=replace(d.body, mass=2 * d.body.mass))
    a, b = joint_gains.design(d, CFG)["hip"], joint_gains.design(heavy, CFG)["hip"]
    assert b.bound is None and b.inertia == pytest.approx(2 * a.inertia)
    assert b.kp == pytest.approx(2 * a.kp) and b.kd == pytest.approx(2 * a.kd)


def test_a_coarse_drive_period_lowers_the_frequency() -> None:
    d = joint_gains.design(robots()["5 ms drive period"], CFG)["knee"]
    assert d.bound == "period" and d.frequency == pytest.approx(joint_gains.MAX_FREQUENCY_STEP / 0.005)
    assert math.isclose(d.kp, d.inertia * d.frequency**2)


def test_a_light_body_on_strong_knees_gets_hips_that_hold_it() -> None:
    """Upkie: its body's inertia alone would give 29 N·m/rad hips, too soft to hold the legs
    against its 16 N·m knees (its W-JBD jump at 0.105 m fell 7 % short); the holding
    stiffness gives 69."""
    upkie = robots()["upkie"]
    d = joint_gains.design(upkie, CFG)["hip"]
    assert d.kp == pytest.approx(joint_gains.hip_holding_stiffness(upkie, CFG))
    assert d.kp > 2 * joint_gains.targets(CFG)["hip"].frequency ** 2 * d.inertia
