"""wheeljump.robot_limits: a robot whose drives cannot carry it standing is refused in one line."""

import dataclasses
import math
from pathlib import Path

import pytest

from wheeljump import family, kinematics, leg_range, robot, robot_limits
from wheeljump.controller import Controller
from wheeljump.errors import InputError

DEFAULT = robot.RobotSpec()
DATA = Path(__file__).parent / "data"


def with_actuators(spec: robot.RobotSpec, **changes) -> robot.RobotSpec:
    return dataclasses.replace(spec, actuators=dataclasses.replace(spec.actuators, **changes))


def test_the_knees_hold_torque_is_the_weight_on_the_legs_lever():
    # per leg, the weight above the axle (all but wheel, axle and calf) times dL/dq_knee
    lg, wh = DEFAULT.leg, DEFAULT.wheel
    weight = (DEFAULT.total_mass - 2 * (wh.mass + wh.axle_mass + lg.calf_mass)) * DEFAULT.gravity / 2
    q = kinematics.knee_angle(DEFAULT, leg_range.stance_length(DEFAULT))
    h = 1e-6
    lever = (kinematics.leg_length(DEFAULT, q + h) - kinematics.leg_length(DEFAULT, q - h)) / (2 * h)
    assert robot_limits.knee_hold_torque(DEFAULT) == pytest.approx(weight * abs(lever), rel=1e-6)


def test_the_lean_the_wheels_hold_is_their_torque_over_the_weights_moment():
    h = kinematics.com_height(DEFAULT, leg_range.stance_length(DEFAULT))
    tau = DEFAULT.actuators.wheel_torque_limit
    expect = math.asin(2 * tau / (DEFAULT.total_mass * DEFAULT.gravity * h))
    assert robot_limits.wheel_lean_limit(DEFAULT) == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize("name", ["default", "upkie", "tita"])
def test_the_known_robots_pass_with_room(name):
    spec = DEFAULT if name == "default" else robot.load(DATA / f"{name}.toml")
    assert robot_limits.check(spec) is spec
    knee = spec.actuators.knee_torque_limit
    assert robot_limits.knee_hold_torque(spec) < 0.5 * robot_limits.KNEE_HOLD_SHARE * knee
    assert robot_limits.wheel_lean_limit(spec) > 1.8 * robot_limits.LEAST_LEAN


def test_weak_knees_are_refused_naming_the_field_and_the_torque_that_would_do():
    hold = robot_limits.knee_hold_torque(DEFAULT)
    weak = with_actuators(DEFAULT, knee_torque_limit=1.2 * hold)
    with pytest.raises(InputError, match="knee_torque_limit") as e:
        robot_limits.check(weak)
    assert "\n" not in str(e.value)
    need = float(str(e.value).split(">= ")[1].split(" N·m")[0])
    assert need == pytest.approx(hold / robot_limits.KNEE_HOLD_SHARE, rel=1e-2)
    robot_limits.check(with_actuators(DEFAULT, knee_torque_limit=1.01 * need))  # that one does
    with pytest.raises(InputError, match="knee_torque_limit"):
        Controller(weak)  # the controller refuses it too


def test_weak_wheels_are_refused_naming_the_field():
    h = kinematics.com_height(DEFAULT, leg_range.stance_length(DEFAULT))
    need = 0.5 * DEFAULT.total_mass * DEFAULT.gravity * h * math.sin(robot_limits.LEAST_LEAN)
    with pytest.raises(InputError, match="wheel_torque_limit"):
        robot_limits.check(with_actuators(DEFAULT, wheel_torque_limit=0.9 * need))
    robot_limits.check(with_actuators(DEFAULT, wheel_torque_limit=1.1 * need))


def test_the_family_draws_only_robots_that_pass_and_counts_the_others():
    fam = family.draw_family(40, 0)
    for spec in fam.robots:
        robot_limits.check(spec)
    assert any(reason.startswith("this robot's knees cannot carry it") for reason in fam.reasons)
