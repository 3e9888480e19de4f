"""The scenario chooser: each branch flies what its episode function flies, and a wrong
combination of fields is refused in one line before any simulation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheeljump import crossing, moving, plans, reach, robot, rolling, scenario, scene, sim
from wheeljump.errors import InputError

SPEC = robot.DEFAULT_ROBOT
MARGIN = 0.03  # m, the command line's default


def make_plan(height: float):
    return plans.wjbd_plan(SPEC, height)


def _same(a, b, name: str = "") -> None:
    """``a`` and ``b`` equal to the last digit: arrays element by element, dataclasses
    (a Trajectory, a JumpRun, a RunUp) field by field."""
    if isinstance(a, np.ndarray):
        assert np.array_equal(a, b), name
    elif dataclasses.is_dataclass(a) and not isinstance(a, type):
        assert type(a) is type(b), name
        for f in dataclasses.fields(a):
            _same(getattr(a, f.name), getattr(b, f.name), f"{name}.{f.name}")
    else:
        assert a == b, name


def test_in_place_is_sim_jump():
    flown = scenario.run(scenario.Scenario(SPEC, make_plan, 0.3))
    _same(flown.trajectory, sim.jump(SPEC, make_plan(0.3)))
    assert flown.height == 0.3 and flown.speed == 0.0 and flown.run is None
    assert flown.as_dict() == {}


def test_rolling_on_flat_ground_is_rolling_jump():
    flown = scenario.run(scenario.Scenario(SPEC, make_plan, 0.3, speed=1.0))
    tr, run, run_up = rolling.rolling_jump(SPEC, make_plan(0.3), 1.0)
    _same(flown.trajectory, tr)
    _same(flown.run, run)
    _same(flown.run_up, run_up)
    assert flown.crossing is None
    assert flown.as_dict() == {"speed": 1.0, "apex_distance": run.apex_distance}


@pytest.mark.slow  # the plan over the step, twice (calibration runs and the jump): ~6 s
def test_over_a_step_is_jump_over():
    sc = scene.parse(("0.15@1.0",))
    c = moving.first_crossing(sc, 1.0, MARGIN, SPEC.gravity, SPEC.wheel.radius)
    assert c is not None
    flown = scenario.run(scenario.Scenario(SPEC, make_plan, c.clearance, 1.0, sc, c))
    tr, run, run_up, over = crossing.jump_over(SPEC, make_plan, 1.0, sc, c, reach.reachable_max(SPEC))
    _same(flown.trajectory, tr)
    _same(flown.crossing, over)
    _same(flown.run, run)
    _same(flown.run_up, run_up)
    assert flown.height == over.clearance
    assert run_up.push_at is not None and flown.takeoff_x == run.x_at(run_up.push_at)
    keys = ["speed", "approach_speed", "takeoff_x", "apex_distance", "robust_takeoff"]
    assert list(flown.as_dict()) == keys  # jump's, in its order
    assert flown.approach_speed == 1.0 and flown.robust_takeoff == 0


def _one_line(e: pytest.ExceptionInfo) -> str:
    message = str(e.value)
    assert "\n" not in message
    return message


def test_a_robust_take_off_without_a_feature_is_refused_in_one_line():
    with pytest.raises(InputError) as e:
        scenario.Scenario(SPEC, make_plan, 0.3, speed=1.0, robust_takeoff=3)
    assert "robust_takeoff" in _one_line(e) and "step or an obstacle" in str(e.value)
    assert isinstance(e.value, scenario.ScenarioError)
    cli = {"robust_takeoff": "--robust-takeoff", "feature": "a --step or an --obstacle"}
    spelled = "--robust-takeoff plans a jump over a feature: give a --step or an --obstacle"
    assert e.value.spelled(cli) == spelled  # as `jump` says it


@pytest.mark.parametrize(
    ("fields", "words"),
    [
        ({"robust_takeoff": -1}, "[0, 100]"),
        ({"robust_takeoff": scenario.MAX_ROBUST_TAKEOFF + 1}, "[0, 100]"),
        ({"perturb": 0.3}, "add robust_takeoff=K"),
        ({"robust_takeoff": 2, "perturb": 2.0}, "[0, 1]"),
    ],
)
def test_bad_take_off_robots_are_refused_in_one_line(fields, words):
    sc = scene.parse(("0.15@1.0",))
    c = moving.first_crossing(sc, 1.0, MARGIN, SPEC.gravity, SPEC.wheel.radius)
    with pytest.raises(InputError) as e:
        scenario.Scenario(SPEC, make_plan, 0.3, 1.0, sc, c, **fields)
    assert words in _one_line(e)


def test_a_scene_needs_its_crossing():
    with pytest.raises(InputError) as e:
        scenario.Scenario(SPEC, make_plan, 0.3, 1.0, scene.parse(("0.15@1.0",)))
    assert "moving.first_crossing" in _one_line(e)
