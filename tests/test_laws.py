"""The laws' contract: every push profile, flight law and landing law, through the same checks.

Each law is wrapped so that every call the controller makes to it is checked as it happens:

- it leaves the controller as it found it (its phase, events, height target, apex
  predictions, apex track, momentum share): what a law observes comes back as a value;
- it returns a :class:`~wheeljump.commands.LawOutput` whose six drive commands are finite,
  with non-negative gains, the wheels' a pure torque;
- the output's observations are well formed (events named and timed no later than the
  step's control period, a predicted apex finite and positive).

The controller then applies what the law returned; the jump must take off, fly and land,
and every law must have been called in its phase.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import pytest

from wheeljump import metrics, plans, robot, sim
from wheeljump.commands import LawOutput
from wheeljump.flight import SmoothTuckFlight, StiffTuckFlight
from wheeljump.landing import CompliantLanding, SoftLanding
from wheeljump.sequencer import JumpTiming

SPEC = robot.DEFAULT_ROBOT
HEIGHT = 0.3  # m
TIMING = JumpTiming()
# A BOTP take-off of the default robot at 0.3 m (sigmoid, the continuity test's)
SIGMOID = plans.BotpParams(
    profile="sigmoid",
    takeoff_speed=1.3629283690045388,
    squat_length=0.29074592699000545,
    tuck_length=0.21345483846143043,
    landing_length=0.29074592699000545,
    shape={"steepness": 17.142857142857142},
    tuck_time=0.19642415326085097,
)
SPLINE = replace(
    SIGMOID,
    profile="spline",
    takeoff_speed=1.36,
    shape={"knot1": 0.6, "knot2": 0.9, "knot3": 1.0, "knot4": 1.0, "duration": 0.12},
)
PROFILES = {
    "spring": lambda: plans.wjbd_plan(SPEC, HEIGHT),
    "velocity": lambda: plans.velocity_plan(SPEC, HEIGHT),
    "sigmoid": lambda: plans.botp_plan(SPEC, SIGMOID),
    "spline": lambda: plans.botp_plan(SPEC, SPLINE),
}
FLIGHTS = {"stiff tuck": StiffTuckFlight, "smooth tuck": SmoothTuckFlight}
LANDINGS = {"compliant": CompliantLanding, "soft": SoftLanding}
WATCHED = ("phase", "height", "predicted_apex", "cut_share", "push_start")  # the controller's state


def _snapshot(c: Any) -> tuple:
    return (
        tuple(getattr(c, name) for name in WATCHED),
        dict(c.events),
        list(c.apex_track),
    )


def _check_output(out: Any, t: float, law: str) -> None:
    assert isinstance(out, LawOutput), f"{law} returned {type(out).__name__}, not a LawOutput"
    assert len(out.commands) == 6, law
    for i, cmd in enumerate(out.commands):
        for name in ("position", "velocity", "torque", "kp", "kd", "torque_offset"):
            assert math.isfinite(getattr(cmd, name)), f"{law}: command {i} {name} = {getattr(cmd, name)}"
        assert cmd.kp >= 0.0 and cmd.kd >= 0.0, f"{law}: command {i} has negative gains"
        assert cmd.torque_rate_limit > 0.0, law
    for wheel in (out.commands[2], out.commands[5]):
        assert wheel.kp == 0.0 and wheel.kd == 0.0, f"{law}: a wheel command with PD gains"
    for name, when in out.events:
        assert isinstance(name, str) and name, law
        # an event may fall inside the step's control period (a cut interpolated in it)
        assert when <= t + SPEC.sim.timestep + 1e-12, (
            f"{law}: event {name} at {when} s, after the step's {t} s"
        )
    if out.predicted_apex is not None:
        assert math.isfinite(out.predicted_apex) and out.predicted_apex > 0.0, law


class Checked:
    """A law wrapped: each of its calls with a controller is checked; calls counted."""

    def __init__(self, inner: Any, name: str) -> None:
        self._inner, self._name = inner, name
        self.calls: dict[str, int] = {}

    def __getattr__(self, attr: str) -> Any:
        value = getattr(self._inner, attr)
        if not callable(value) or attr.startswith("_"):
            return value

        def call(*args: Any, **kwargs: Any) -> Any:
            c = args[0] if args else None
            before = _snapshot(c) if hasattr(c, "events") else None
            out = value(*args, **kwargs)
            self.calls[attr] = self.calls.get(attr, 0) + 1
            if before is not None:
                assert _snapshot(c) == before, f"{self._name}.{attr} changed the controller"
            if isinstance(out, LawOutput) or attr in ("step", "touchdown"):
                state = args[1] if len(args) > 1 else None
                _check_output(out, getattr(state, "t", math.inf), f"{self._name}.{attr}")
            return out

        return call


@pytest.mark.parametrize("landing", list(LANDINGS))
@pytest.mark.parametrize("flight", list(FLIGHTS))
@pytest.mark.parametrize("profile", list(PROFILES))
def test_every_law_keeps_the_contract(profile: str, flight: str, landing: str, monkeypatch) -> None:
    from wheeljump import controller as controller_mod

    plan = PROFILES[profile]()
    flight_law = Checked(FLIGHTS[flight](), flight)
    landing_law = Checked(LANDINGS[landing](), landing)
    plan = replace(plan, flight=flight_law, landing=landing_law)
    pushes: list[Checked] = []
    real_push = controller_mod.PushOff

    def checked_push() -> Checked:
        pushes.append(Checked(real_push(), f"push ({profile})"))
        return pushes[-1]

    monkeypatch.setattr(controller_mod, "PushOff", checked_push)
    tr = sim.jump(SPEC, plan, timing=TIMING)
    m = metrics.jump_metrics(tr, HEIGHT)
    assert tr.diverged is None and not tr.fell, (tr.diverged, m.failure)
    assert {"liftoff", "touchdown"} <= set(tr.events), tr.events
    assert m.landed, m.failure
    assert m.wheel_clearance > 0.5 * HEIGHT, m.wheel_clearance  # a real jump (the spline's is no optimum)
    assert sum(p.calls.get("step", 0) for p in pushes) > 0
    assert flight_law.calls.get("start") == 1 and flight_law.calls.get("step", 0) > 0
    assert landing_law.calls.get("touchdown") == 1 and landing_law.calls.get("step", 0) > 0


class _MutatingFlight(StiffTuckFlight):
    """A flight law that writes into the controller instead of returning what it saw."""

    def step(self, c: Any, s: Any) -> LawOutput:
        c.predicted_apex = 1.0
        return super().step(c, s)


def test_the_check_catches_a_law_that_changes_the_controller() -> None:
    plan = replace(PROFILES["spring"](), flight=Checked(_MutatingFlight(), "mutating"))
    with pytest.raises(AssertionError, match="changed the controller"):
        sim.jump(SPEC, plan, timing=TIMING)
