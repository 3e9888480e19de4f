"""The jump sequencer alone (no MuJoCo, no controller): when it squats, pushes, calls the
jump landed and ends the episode, with its named thresholds."""

from dataclasses import dataclass, field

import pytest

from tests.sensed import ScriptedEstimator, Sensed
from wheeljump import plans, robot
from wheeljump.contact import ContactThresholds
from wheeljump.controller import ControllerConfig, State
from wheeljump.sequencer import JumpSequencer, JumpTiming
from wheeljump.state_estimation import Estimate
from wheeljump.trajectory import FLIGHT, LANDING, PUSH, STANCE

SPEC = robot.RobotSpec()
CFG = ControllerConfig()
PLAN = plans.velocity_plan(SPEC, 0.3)
THRESHOLDS = ContactThresholds.of(SPEC, CFG)  # N
LOADED = 2 * THRESHOLDS.touchdown  # N, a wheel well on the ground
DT = 0.001
T_PUSH = CFG.settle_time + CFG.squat_time + CFG.hold_time  # s


@dataclass
class FakeController:
    """Records what the sequencer asks; its phase and events are set by the test."""

    cfg: ControllerConfig = CFG
    thresholds: ContactThresholds = THRESHOLDS
    estimator: ScriptedEstimator = field(default_factory=ScriptedEstimator)
    phase: int = STANCE
    events: dict = field(default_factory=dict)
    calls: list = field(default_factory=list)

    def set_height(self, length, t, duration=None):
        self.calls.append(("set_height", length, t))

    def start_push(self, plan, st):
        self.calls.append(("start_push", plan, st.t))
        self.phase = PUSH
        self.events["push_start"] = st.t

    @property
    def estimate(self) -> Estimate:
        return self.estimator.estimate


def calm(t: float, pitch: float = 0.0, force: float = LOADED) -> State:
    return Sensed(t=t, pitch=pitch, wheel_force=(force, force))


def sensed(c: FakeController, st: State) -> State:
    """``st`` with ``c``'s estimate taken from it (the controller's last step)."""
    c.estimator.update(st)
    return st


def run_until(seq, c, t0, t1, state=calm):
    """Call the sequencer each step in [t0, t1); the time it ended the episode, or None."""
    for k in range(int(round((t1 - t0) / DT))):
        t = t0 + k * DT
        if seq(c, sensed(c, state(t))):
            return t
    return None


def test_squat_at_settle_time_then_push_after_the_squat_and_hold():
    seq, c = JumpSequencer(PLAN, CFG), FakeController()
    assert run_until(seq, c, 0.0, 1.0) is None
    (name, length, t_squat), (push, plan, t_push) = c.calls
    assert name == "set_height" and length == PLAN.squat_length
    assert t_squat == pytest.approx(CFG.settle_time, abs=1e-12)
    assert push == "start_push" and plan is PLAN
    assert t_push == pytest.approx(T_PUSH, abs=1e-12) and seq.t_push == T_PUSH


def test_the_push_starts_within_the_time_tolerance_once_and_only_in_stance():
    seq, c = JumpSequencer(PLAN, CFG), FakeController()
    tol = JumpTiming().time_tolerance
    seq(c, sensed(c, calm(T_PUSH - 10 * tol)))
    assert [k for k, *_ in c.calls] == ["set_height"]
    seq(c, sensed(c, calm(T_PUSH - 0.5 * tol)))  # a clock a hair short of the push time still pushes
    seq(c, sensed(c, calm(T_PUSH + DT)))
    assert [k for k, *_ in c.calls] == ["set_height", "start_push"]
    c2 = FakeController(phase=FLIGHT)
    JumpSequencer(PLAN, CFG)(c2, sensed(c2, calm(T_PUSH)))
    assert "push_start" not in c2.events


def landing_controller(t_td: float) -> FakeController:
    return FakeController(
        phase=LANDING, events={"push_start": T_PUSH, "liftoff": T_PUSH + 0.1, "touchdown": t_td}
    )


def test_landed_after_calm_for_balanced_for_and_the_episode_ends_then():
    timing = JumpTiming(settle_after_landed=0.05)
    seq, c = JumpSequencer(PLAN, CFG, timing), landing_controller(1.0)
    seq.squat_started = True

    def state(t):  # a wobble until 1.3 s, then calm
        return calm(t, pitch=0.1 if t < 1.3 - 1e-9 else 0.0)

    end = run_until(seq, c, 1.0, 3.0, state)
    # balanced_for after the calm began (the next step, where rounding delays it)
    assert 1.3 + timing.balanced_for - 1e-9 <= c.events["landed"] <= 1.3 + timing.balanced_for + DT
    assert end == pytest.approx(c.events["landed"] + timing.settle_after_landed, abs=1e-9)


def is_calm(seq: JumpSequencer, st: State) -> bool:
    c = FakeController()
    return seq.calm(c, sensed(c, st))


def test_calm_needs_an_upright_still_body_on_both_loaded_wheels():
    seq = JumpSequencer(PLAN, CFG)
    tm = JumpTiming()
    assert is_calm(seq, calm(0.0))
    assert not is_calm(seq, calm(0.0, pitch=tm.calm_pitch))
    assert not is_calm(seq, Sensed(pitch_rate=-tm.calm_pitch_rate, wheel_force=(LOADED, LOADED)))
    assert not is_calm(seq, Sensed(wheel_force=(LOADED, THRESHOLDS.touchdown)))
    loose = JumpSequencer(PLAN, CFG, JumpTiming(calm_pitch=0.2))
    assert is_calm(loose, calm(0.0, pitch=0.1))


def test_a_wobble_restarts_the_calm_spell():
    seq, c = JumpSequencer(PLAN, CFG), landing_controller(1.0)
    seq.squat_started = True
    wobbles = {1.15, 1.3}

    def state(t):
        return calm(t, pitch=0.1 if round(t, 6) in wobbles else 0.0)

    run_until(seq, c, 1.0, 2.0, state)
    calm_from = 1.3 + DT  # s, the step after the last wobble
    landed = c.events["landed"]
    assert calm_from + JumpTiming().balanced_for - 1e-9 <= landed <= calm_from + 0.2 + DT + 1e-9


def test_no_landing_within_after_touchdown_ends_the_episode():
    seq, c = JumpSequencer(PLAN, CFG), landing_controller(1.0)
    seq.squat_started = True
    end = run_until(seq, c, 1.0, 5.0, lambda t: calm(t, pitch=0.3))
    assert "landed" not in c.events
    assert end == pytest.approx(1.0 + JumpTiming().after_touchdown + DT, abs=1e-9)


def test_a_flight_without_touchdown_ends_after_max_flight():
    seq = JumpSequencer(PLAN, CFG)
    seq.squat_started = True
    c = FakeController(phase=FLIGHT, events={"push_start": T_PUSH, "liftoff": 0.8})
    end = run_until(seq, c, 0.8, 3.0, lambda t: State(t=t))
    assert end == pytest.approx(0.8 + JumpTiming().max_flight + DT, abs=1e-9)


def test_horizon_holds_push_flight_and_landing():
    timing = JumpTiming(max_flight=1.0, after_touchdown=1.5, max_push=0.4)
    assert JumpSequencer(PLAN, CFG, timing).horizon == pytest.approx(T_PUSH + 0.4 + 1.0 + 1.5)
    assert JumpSequencer(PLAN, CFG).horizon == pytest.approx(T_PUSH + 0.5 + 1.5 + 2.0)
