"""The reachable range: the W-JBD model's top, capped by the simulated robot's highest push."""

import subprocess
import sys
from pathlib import Path

import pytest

from wheeljump import metrics, reach, robot, sim, wjbd
from wheeljump.controller import ControllerConfig
from wheeljump.errors import InputError

SPEC = robot.RobotSpec()
UPKIE = robot.load(Path(__file__).parent / "data" / "upkie.toml")
CLI = [sys.executable, "-m", "wheeljump.cli"]


def test_the_simulated_top_is_the_highest_push_flown_and_below_the_model_on_real_robots():
    for spec in (SPEC, UPKIE):
        top = reach.simulated_max(spec)
        tr = sim.jump(spec, reach.top_push_plan(spec))
        m = metrics.jump_metrics(tr, top)
        assert top == pytest.approx(m.wheel_clearance, abs=1e-3)  # rounded down to mm
        assert top <= m.wheel_clearance
        # the model leaves out what the hardest push loses (pitch, the wheels' swing): 15-40 %
        model_top = wjbd.model_reach_max(spec, ControllerConfig.tuck_time)
        assert 0.6 * model_top < top < 0.85 * model_top
        assert reach.reachable_max(spec) == min(model_top, top)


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
        assert top.ended is not None and top.ended in msg
        with pytest.raises(InputError) as e:
            reach.check_height(spec, 0.1)
        assert str(e.value) == msg
        return
    pytest.fail("no robot of the first 10 of seed 1 has a top push that falls where the model lifts it")
