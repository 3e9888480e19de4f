"""The analytic W-JBD models against hand-computed values."""

import math

import pytest

from wheeljump import profiles, wjbd
from wheeljump.robot import RobotSpec

SPEC = RobotSpec()
M, MB, G = 7.8, 5.6, 9.81


def test_paper_takeoff_speed_by_hand():
    # h = 0.3 m, lift-off at 0.4 m, crouch back to 0.2 m: crouch gain (5.6/7.8) * 0.2
    gain = MB / M * 0.2
    v = M / MB * math.sqrt(2 * G * (0.3 - gain))
    assert wjbd.paper_takeoff_speed(SPEC, 0.3, 0.4, 0.2) == pytest.approx(v, rel=1e-12)
    assert wjbd.paper_clearance(SPEC, v, 0.4, 0.2) == pytest.approx(0.3, rel=1e-12)


def test_paper_spring_depth_solves_its_equation():
    k, l0, tuck = 1036.34, 0.4, 0.2
    dl = wjbd.paper_squat_depth(SPEC, 0.3, k, l0, tuck)
    lhs = k * dl**2 - 2 * MB * G * dl
    rhs = 2 * G * 0.3 * M**2 / MB - 2 * G * (l0 - tuck) * M
    assert lhs == pytest.approx(rhs, rel=1e-9)


def test_slip_depth_energy_balance():
    k = 2000.0
    dl = wjbd.slip_squat_depth(SPEC, 0.3, k)
    assert 0.5 * k * dl**2 == pytest.approx(MB * G * (0.3 + dl), rel=1e-9)


def test_refined_model_monotone_and_invertible():
    lim = SPEC.actuators.knee_torque_limit

    def clearance(v):
        return wjbd.predict(SPEC, profiles.Velocity(v, lim), 0.2, 0.2, 0.08).clearance

    hs = [clearance(v) for v in (2.5, 3.0, 3.5)]
    assert hs[0] < hs[1] < hs[2]
    v = wjbd.solve_takeoff_speed(SPEC, lambda th: profiles.Velocity(th, lim), 0.3, 0.2, 0.2, 0.08)
    assert clearance(v) == pytest.approx(0.3, abs=1e-3)


def test_max_clearance_is_finite_and_above_half_a_metre():
    assert 0.5 < wjbd.max_clearance(SPEC) < 1.5


def test_a_compliant_floor_releases_a_spring_push_early():
    """With the floor's release time the wheels leave before the spring's tail: shorter
    lift-off length, less clearance; a torque step (the velocity cut) hardly changes."""
    lim = SPEC.actuators.knee_torque_limit
    spring = profiles.Spring(1036.34, 0.4, lim)
    rigid = wjbd.predict(SPEC, spring, 0.25, 0.25, 0.08)
    soft = wjbd.predict(SPEC, spring, 0.25, 0.25, 0.08, release_time=wjbd.SPRING_RELEASE_TIME)
    assert soft.lifted_off and soft.liftoff_length < rigid.liftoff_length - 0.01
    assert soft.clearance < rigid.clearance
    step = wjbd.predict(SPEC, profiles.Velocity(2.5, lim), 0.2, 0.2, 0.08)
    step_soft = wjbd.predict(SPEC, profiles.Velocity(2.5, lim), 0.2, 0.2, 0.08, release_time=0.021)
    assert step_soft.clearance == pytest.approx(step.clearance, rel=0.03)
