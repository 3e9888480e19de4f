"""The speed reference: a minimum-jerk change, its derivatives and its distance."""

import math

import pytest

from wheeljump import motion, robot
from wheeljump.errors import InputError


def test_a_speed_change_is_smooth_and_its_derivatives_and_distance_agree():
    tr = motion.SpeedTrajectory(0.2, 1.2, t0=0.5, duration=0.8)
    h = 1e-5
    for t in (0.6, 0.8, 0.9, 1.1, 1.25):
        v, a, j, snap = tr.at(t)
        assert a == pytest.approx((tr.at(t + h)[0] - tr.at(t - h)[0]) / (2 * h), rel=1e-5)
        assert j == pytest.approx((tr.at(t + h)[1] - tr.at(t - h)[1]) / (2 * h), rel=1e-4, abs=1e-6)
        assert snap == pytest.approx((tr.at(t + h)[2] - tr.at(t - h)[2]) / (2 * h), rel=1e-3, abs=1e-4)
        assert v == pytest.approx((tr.distance(t + h) - tr.distance(t - h)) / (2 * h), rel=1e-6)
    assert tr.at(0.4) == (0.2, 0.0, 0.0, 0.0) and tr.at(1.4) == (1.2, 0.0, 0.0, 0.0)
    assert tr.distance(1.3) == pytest.approx(0.8 * (0.2 + 1.2) / 2)  # symmetric: the mean speed
    assert tr.distance(2.3) == pytest.approx(0.8 * 0.7 + 1.2)
    peak = max(tr.at(0.5 + 0.8 * i / 1000)[1] for i in range(1001))
    assert peak == pytest.approx(motion.PEAK_ACCELERATION_FACTOR * 1.0 / 0.8, rel=1e-4)


def test_the_quickest_speed_change_stays_within_the_robots_acceleration():
    spec = robot.DEFAULT_ROBOT
    a_max = motion.max_acceleration(spec)
    assert 0 < a_max <= motion.MAX_LEAN_ACCELERATION * spec.gravity
    tr = motion.speed_change(spec, 0.0, 1.5, 0.1)
    assert tr.duration == pytest.approx(motion.PEAK_ACCELERATION_FACTOR * 1.5 / a_max)
    assert motion.speed_change(spec, 1.0, 1.01, 0.0).duration == motion.MIN_SPEED_CHANGE_TIME


@pytest.mark.parametrize("bad", [math.nan, math.inf, 3.5, -4.0])
def test_a_speed_out_of_range_is_one_line(bad):
    with pytest.raises(InputError, match=r"--speed must be a forward speed in \[-3, 3\] m/s"):
        motion.check_speed(bad)
