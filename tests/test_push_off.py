"""wheeljump.push_off: the share of the body's pitch the push's hips turn the legs back by."""

import dataclasses
from pathlib import Path

import pytest

from wheeljump import joint_gains, push_off, robot

DEFAULT = robot.RobotSpec()
UPKIE = robot.load(Path(__file__).parent / "data" / "upkie.toml")


def test_the_reference_robot_turns_its_legs_back_by_the_whole_pitch():
    assert push_off.leg_angle_share(DEFAULT) == 1.0  # exactly: its push is the paper's


def test_a_light_body_on_heavy_legs_keeps_its_legs_nearer_its_posture():
    share = push_off.leg_angle_share(UPKIE)
    assert 0.0 < share < 0.5  # Upkie's body is light against its legs
    lighter = dataclasses.replace(
        DEFAULT, body=dataclasses.replace(DEFAULT.body, mass=0.25 * DEFAULT.body.mass)
    )
    # the share is the ratio of the body's to the legs' pitch inertia about the hips, over the
    # reference robot's: a body a quarter as heavy has a quarter of its inertia (legs unchanged)
    ratio = joint_gains.body_inertia_about_hip(lighter) / joint_gains.body_inertia_about_hip(DEFAULT)
    assert push_off.leg_angle_share(lighter) == pytest.approx(ratio, rel=1e-12)
    heavier = dataclasses.replace(
        DEFAULT, body=dataclasses.replace(DEFAULT.body, mass=2.0 * DEFAULT.body.mass)
    )
    assert push_off.leg_angle_share(heavier) == 1.0  # at most the whole pitch


def test_the_legs_inertia_about_the_hip_is_their_parts_at_their_places():
    spec = DEFAULT
    lg, wh = spec.leg, spec.wheel
    for length in (lg.min_length, 0.3, 0.43):
        # lumped legs: the thigh at the hip, the knee motor at the knee, the rest at the axle
        expect = 2 * (
            lg.knee_motor_mass * lg.thigh_length**2 + (lg.calf_mass + wh.mass + wh.axle_mass) * length**2
        )
        assert joint_gains.legs_inertia_about_hip(spec, length) == pytest.approx(expect, rel=1e-12)


def test_the_push_hips_velocity_reference_is_their_posture_rate(monkeypatch):
    """The push's hip posture moves as the knees extend: its rate is the hips' velocity
    reference (a zero reference would damp the legs back against the posture)."""
    import numpy as np

    from wheeljump import planning, sim

    seen: list[tuple[float, float, float]] = []  # (s, hip position ref rad, velocity ref rad/s)
    step = push_off.PushOff.step

    def recording(self, c, s, az):
        out = step(self, c, s, az)
        seen.append((s.t, out.commands[0].position, out.commands[0].velocity))
        return out

    monkeypatch.setattr(push_off.PushOff, "step", recording)
    sim.jump(UPKIE, planning.resolve(UPKIE, 0.12, "wjbd"))
    t, position, velocity = np.array(seen).T
    rate = np.gradient(position, t)
    moving = np.abs(rate) > 1.0  # rad/s: the posture's fast part
    assert moving.sum() > 20
    # within 10 % of the posture's own rate, the pitch term included
    assert np.median(np.abs(velocity[moving] - rate[moving]) / np.abs(rate[moving])) < 0.1
