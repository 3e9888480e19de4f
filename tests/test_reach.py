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
        # the model leaves out what the hardest push loses (pitch, the wheels' swing): 20-40 %
        model_top = wjbd.model_reach_max(spec, ControllerConfig.tuck_time)
        assert 0.6 * model_top < top < 0.8 * model_top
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
