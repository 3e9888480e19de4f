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
