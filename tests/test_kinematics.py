"""Leg kinematics: IK then FK round trips and the squat constraints."""

import math

import pytest

from wheeljump import kinematics as k
from wheeljump.robot import RobotSpec

SPEC = RobotSpec()


@pytest.mark.parametrize("length", [0.12, 0.2, 0.3, 0.4, 0.43])
def test_ik_then_fk_gives_the_length_and_com_over_axle(length):
    post = k.inverse(SPEC, length)
    pts = k.forward(SPEC, post.q_hip, post.q_knee)
    assert math.hypot(*pts.axle) == pytest.approx(length, abs=1e-9)
    assert k.com_lever(SPEC, post.q_knee, post.leg_angle) == pytest.approx(0.0, abs=1e-9)
    assert post.q_knee > 0 and pts.knee[0] > 0  # knees point forward


def test_paper_knee_angles():
    # alpha = pi - q_knee; the reference lists L = 0.2, 0.3, 0.4 m -> 0.9439, 1.5006, 2.2822 rad
    for length, alpha in [(0.2, 0.9439), (0.3, 1.5006), (0.4, 2.2822)]:
        assert math.pi - k.knee_angle(SPEC, length) == pytest.approx(alpha, abs=3e-4)


def test_jacobian_matches_finite_difference():
    q, h = 1.2, 1e-6
    fd = (k.leg_length(SPEC, q + h) - k.leg_length(SPEC, q - h)) / (2 * h)
    assert k.dlength_dknee(SPEC, q) == pytest.approx(fd, rel=1e-6)


def test_quintic_boundary_conditions():
    x, v = k.quintic(0.3, 2.0, 0.2, 0.1, 0.0)
    assert (x, v) == (0.3, 2.0)
    x, v = k.quintic(0.3, 2.0, 0.2, 0.1, 0.1 - 1e-12)
    assert x == pytest.approx(0.2, abs=1e-9) and v == pytest.approx(0.0, abs=1e-6)


def test_the_least_jerk_move_meets_its_ends_with_the_bang_bang_jerk():
    import numpy as np

    t = np.linspace(0.0, 0.1, 20001)  # s
    for delta, v1 in ((0.15, 0.0), (0.12, -1.5), (0.0, -1.0)):  # m, m/s
        x, v, a = k.least_jerk_profile(0.18, delta, v1, 0.1, t)
        assert (x[0], v[0], a[0]) == pytest.approx((0.18, 0.0, 0.0), abs=1e-12)
        assert (x[-1], v[-1], a[-1]) == pytest.approx((0.18 + delta, v1, 0.0), abs=1e-9)
        assert np.allclose(np.gradient(x, t), v, atol=1e-3)  # consistent (m/s)
        jerk = np.abs(np.diff(a) / np.diff(t))
        if v1 == 0.0:  # rest to rest: the bang-bang jerk, 32 delta / T^3 (a quintic: 60)
            assert jerk.max() == pytest.approx(32 * delta / 0.1**3, rel=1e-3)
