"""wheeljump.leg_range: the stroke from the leg range and the stops, and the stance in it."""

import dataclasses

import pytest

from wheeljump import kinematics, leg_range, robot

DEFAULT = robot.RobotSpec()


def test_the_default_robot_stands_at_0_30_and_squats_to_0_20():
    assert leg_range.stroke(DEFAULT) == (0.10, DEFAULT.max_length)
    assert leg_range.stance_length(DEFAULT) == pytest.approx(0.30, abs=1e-12)
    assert leg_range.squat_length(DEFAULT) == pytest.approx(0.20, abs=1e-12)


def with_leg(**changes) -> robot.RobotSpec:
    return dataclasses.replace(DEFAULT, leg=dataclasses.replace(DEFAULT.leg, **changes))


def test_the_stance_scales_with_the_legs():
    longer = with_leg(thigh_length=0.33, calf_length=0.33, min_length=0.15)  # 1.5x the default
    assert leg_range.stance_length(longer) == pytest.approx(1.5 * 0.30, rel=1e-9)


def test_a_knee_stop_short_of_straight_ends_the_stroke_there():
    bend = 0.8  # rad: the straightest leg the knee allows
    spec = with_leg(knee_range=(bend, 2.5))
    lo, hi = leg_range.stroke(spec)
    assert hi == pytest.approx(kinematics.leg_length(spec, bend), abs=1e-12) and hi < DEFAULT.max_length
    assert lo < leg_range.stance_length(spec) < hi


def test_a_hip_stop_ends_the_stroke_below_the_first_posture_it_comes_within_its_margin_of():
    q = {x: kinematics.inverse(DEFAULT, x).q_hip for x in (0.25, 0.35)}
    assert q[0.25] != q[0.35]
    lo_q, hi_q = sorted(q.values())
    # a stop between the hip angles of the 0.25 and the 0.35 m postures, on the side they move to
    stop = (-3.0, 0.5 * (lo_q + hi_q)) if q[0.35] > q[0.25] else (0.5 * (lo_q + hi_q), 3.0)
    spec = with_leg(hip_range=stop)
    _, hi = leg_range.stroke(spec)
    assert 0.25 < hi < 0.35
    step = (DEFAULT.max_length - 0.1) / (leg_range.POSTURE_SAMPLES - 1)
    margin = leg_range.HIP_STOP_MARGIN
    assert stop[0] + margin <= kinematics.inverse(spec, hi).q_hip <= stop[1] - margin  # held at its end
    beyond = kinematics.inverse(spec, hi + step).q_hip
    assert not stop[0] + margin <= beyond <= stop[1] - margin  # and blocked one sample on


def test_a_backward_knee_robot_has_its_hip_stops_mirrored():
    spec = with_leg(hip_range=(-0.2, 1.0), knee_direction="backward")
    assert leg_range.model_hip_range(spec) == (-1.0, 0.2)
    assert leg_range.model_hip_range(with_leg(hip_range=(-0.2, 1.0))) == (-0.2, 1.0)
