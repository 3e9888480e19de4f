"""The reachable range: the W-JBD model's top, capped by the highest jump the simulated robot lands."""

import subprocess
import sys
from pathlib import Path

import pytest

from wheeljump import metrics, plans, reach, robot, sim, wjbd
from wheeljump.controller import ControllerConfig
from wheeljump.errors import InputError

SPEC = robot.RobotSpec()
UPKIE = robot.load(Path(__file__).parent / "data" / "upkie.toml")
CLI = [sys.executable, "-m", "wheeljump.cli"]


def test_the_simulated_top_is_the_highest_landed_w_jbd_jump_where_the_top_push_does_not_land():
    for spec in (SPEC, UPKIE):
        top = reach.simulated_top(spec)
        tr = sim.jump(spec, reach.top_push_plan(spec))
        push = metrics.jump_metrics(tr, top.clearance).wheel_clearance  # m
        # on both, the hardest push clears more than any jump lands: its landing fails
        assert not metrics.has_landed(tr) and not top.push_landed and top.ended is not None
        assert reach.LEAST_CLEARANCE < top.clearance < push
        landed = sim.jump(spec, plans.wjbd_plan(spec, top.clearance))
        assert metrics.has_landed(landed)
        # W-JBD's own error near the top: +6 % on the paper's robot
        assert metrics.jump_metrics(landed, top.clearance).wheel_clearance == pytest.approx(
            top.clearance, rel=0.1
        )
        model_top = wjbd.model_reach_max(spec, ControllerConfig.tuck_time)
        assert reach.reachable_max(spec) == min(model_top, top.clearance) == reach.simulated_max(spec)


def test_a_jump_well_above_the_landed_top_does_not_land():
    top = reach.simulated_max(SPEC)
    above = sim.jump(SPEC, plans.wjbd_plan(SPEC, top + 0.1))  # m
    assert not metrics.has_landed(above)


def test_a_lower_push_from_a_shallower_squat_reaches_less():
    from dataclasses import replace

    deeper = reach.top_push_plan(SPEC)
    shallower = replace(deeper, squat_length=deeper.squat_length + 0.05)
    clear = [metrics.jump_metrics(sim.jump(SPEC, p), 0.3).wheel_clearance for p in (deeper, shallower)]
    assert clear[1] < clear[0] - 0.02  # m: the deepest squat is the top of the range


def test_heights_between_the_simulated_and_the_model_top_are_refused_in_one_line():
    top, model_top = reach.reachable_max(SPEC), wjbd.model_reach_max(SPEC, ControllerConfig.tuck_time)
    assert reach.check_height(SPEC, top) == top
    between = round(0.5 * (top + model_top), 3)
    assert between < model_top  # the model alone would take it
    with pytest.raises(InputError, match=rf"\[0.05, {top:.3f}\] m") as e:
        reach.check_height(SPEC, between)
    assert "\n" not in str(e.value)
    r = subprocess.run([*CLI, "jump", "--height", f"{between}"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines() == [f"error: {e.value}"]


def test_a_robot_whose_top_push_falls_where_the_model_lifts_it_is_refused_saying_so():
    """The refusal says it is the simulated push that fails, how it ended and the model's
    figure, not that the knees are too weak."""
    from wheeljump import family

    for spec in family.generate(10, 1):
        msg = reach.refusal(spec)
        if msg is None or "in simulation" not in msg:
            continue
        top = reach.simulated_top(spec)
        model_top = wjbd.model_reach_max(spec, ControllerConfig.tuck_time)
        assert top.clearance < reach.LEAST_CLEARANCE <= model_top and top.hop is None
        assert "\n" not in msg and f"{model_top:.3f} m" in msg and "knee_torque_limit" not in msg
        assert (top.ended or "it did not lift off") in msg
        with pytest.raises(InputError) as e:
            reach.check_height(spec, 0.1)
        assert str(e.value) == msg
        return
    pytest.fail("no robot of the first 10 of seed 1 has a top push that falls where the model lifts it")
