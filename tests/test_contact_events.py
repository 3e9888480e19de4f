"""Lift-off, touchdown and a hop read from the wheels' contact over time and the leg's state.

On scripted sensor snapshots (no MuJoCo): a lift-off is the first instant of the wheels'
spell off the ground with the body rising and the leg longer than at the push start,
confirmed over ``contact_dwell_time`` (a wheel back on the ground withdraws it); wheels
already off the ground at the push start are a hop, never a lift-off; a touchdown with the
body not coming down waits for the dwell. In MuJoCo: a clean jump's events are the first
instants of its contact changes, and a robot lifted off its wheels in the squat reports the
hop as the jump's failure, pushes no more and reaches nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest

from tests.sensed import ScriptedEstimator, Sensed
from wheeljump import kinematics, metrics, plans, reach, robot, sim
from wheeljump.contact import ContactThresholds
from wheeljump.controller import Controller, ControllerConfig, JumpPlan, State
from wheeljump.errors import InputError
from wheeljump.flight import StiffTuckFlight
from wheeljump.mujoco_plant import MujocoPlant
from wheeljump.sequencer import JumpSequencer
from wheeljump.trajectory import COLUMNS, FLIGHT, LANDING, PUSH, STANCE, Trajectory

SPEC = robot.DEFAULT_ROBOT
DT = SPEC.sim.timestep
CFG = ControllerConfig()
DWELL = CFG.contact_dwell_time  # s
THRESHOLDS = ContactThresholds.of(SPEC, CFG)  # N, a wheel's estimated force off / on the ground
# s: an event is this late at most against the truth's contact change, from the estimated
# forces (one period late; the touchdown's witness, the knee torque, a period more)
EVENT_LAG = 3 * DT
SQUAT = 0.2  # m, the mock robot's leg at the push start
PUSH_AT = 0.3  # s


@dataclass
class Hold:
    """A push profile of a constant knee torque, never cut nor released."""

    level: float = 20.0  # N·m
    name: str = "hold"

    def reset(self, holding_torque: float) -> None:
        pass

    def torque(self, t, vz, az, length, jac, dt) -> float:
        return self.level

    def cut_time(self) -> float | None:
        return None

    def release_end(self) -> float | None:
        return None


def snapshot(
    t: float, length: float = SQUAT, rate: float = 0.0, vz: float = 0.0, force: float = 80.0
) -> State:
    """The sensors of a robot on the squat posture at leg length ``length`` (m) extending at
    ``rate`` (m/s), its body moving up at ``vz`` (m/s), each wheel pressed with ``force`` (N)."""
    post = kinematics.inverse(SPEC, length)
    dq = rate / kinematics.dlength_dknee(SPEC, post.q_knee)
    return Sensed(
        t=t,
        body_vz=vz,
        q_hip=(post.q_hip,) * 2,
        q_knee=(post.q_knee,) * 2,
        dq_knee=(dq,) * 2,
        wheel_force=(force, force),
    )


def steps(t0: float, t1: float) -> list[float]:
    """The control instants in [t0, t1) (s)."""
    return [t0 + k * DT for k in range(int(round((t1 - t0) / DT)))]


def pushing(script, standing=snapshot) -> tuple[Controller, list[tuple[float, int]]]:
    """A controller standing on the mock squat on the snapshots ``standing(t)`` until PUSH_AT,
    then pushing (a constant torque, the baseline's flight law) on the snapshots ``script(t)``
    until PUSH_AT + 0.1 s; the controller and its (t, phase) after each step."""
    plan = JumpPlan(SQUAT, SQUAT, SQUAT, Hold(), flight=StiffTuckFlight(), config=CFG)
    ctrl = Controller(SPEC, replace(CFG, stance_length=SQUAT), ScriptedEstimator())
    for t in steps(0.0, PUSH_AT):
        ctrl.step(standing(t))
    ctrl.start_push(plan, script(PUSH_AT))
    seen = []
    for t in steps(PUSH_AT, PUSH_AT + 0.1):
        ctrl.step(script(t))
        seen.append((t, ctrl.phase))
    return ctrl, seen


def first(seen, phase: int) -> float | None:
    return next((t for t, p in seen if p == phase), None)


def rising(t: float, force: float) -> State:
    """The push extending the leg at 1 m/s from PUSH_AT with the body rising alike."""
    u = max(t - PUSH_AT, 0.0)
    return snapshot(t, SQUAT + 1.0 * u, 1.0 if t >= PUSH_AT else 0.0, 1.0 if t >= PUSH_AT else 0.0, force)


# ---------------------------------------------------------------- lift-off
def test_the_default_dwell_is_the_metrics_hop_time_and_a_few_control_periods():
    assert DWELL == metrics.HOP_TIME
    assert 2 * DT <= DWELL <= 10 * DT


def test_a_clean_take_off_flies_in_its_step_and_is_confirmed_after_the_dwell():
    t_off = PUSH_AT + 0.05
    ctrl, seen = pushing(lambda t: rising(t, 0.0 if t >= t_off - 1e-9 else 80.0))
    assert first(seen, FLIGHT) == pytest.approx(t_off)  # the push ends in the step they leave
    assert ctrl.events["liftoff"] == pytest.approx(t_off)
    assert ctrl.phase == FLIGHT and "hop" not in ctrl.events


def test_a_bounce_in_the_push_is_withdrawn_and_the_push_goes_on():
    """The wheels off for two steps, then one of them pressed again within the dwell: the
    flight's two steps are withdrawn, the push goes on, and the lift-off is the later one."""
    t_bounce, t_off = PUSH_AT + 0.02, PUSH_AT + 0.05

    def script(t):
        off = t_bounce - 1e-9 <= t < t_bounce + 2 * DT - 1e-9 or t >= t_off - 1e-9
        return rising(t, 0.0 if off else 80.0)

    ctrl, seen = pushing(script)
    phases = dict(seen)
    assert [phases[t] for t in steps(t_bounce - DT, t_bounce + 3 * DT)] == [PUSH, FLIGHT, FLIGHT, PUSH]
    assert ctrl.events["liftoff"] == pytest.approx(t_off)
    assert first([(t, p) for t, p in seen if t > t_bounce + DT], FLIGHT) == pytest.approx(t_off)


def test_a_light_touch_within_the_dwell_does_not_withdraw_the_lift_off():
    """A wheel brushing the ground (between the lift-off and the touchdown forces) leaves the
    lift-off as it was."""
    t_off = PUSH_AT + 0.05
    brush = (THRESHOLDS.liftoff + THRESHOLDS.touchdown) / 2

    def script(t):
        force = 80.0 if t < t_off - 1e-9 else brush if abs(t - t_off - 2 * DT) < 1e-9 else 0.0
        return rising(t, force)

    ctrl, seen = pushing(script)
    assert ctrl.events["liftoff"] == pytest.approx(t_off) and ctrl.phase == FLIGHT
    assert all(p == FLIGHT for t, p in seen if t >= t_off - 1e-9)


def test_wheels_off_the_ground_at_the_push_start_are_a_hop_never_a_lift_off():
    """The brief's failure: the wheels happened to be off the ground (a hop in the squat) at
    the first push step, with the leg extending and the body rising from then on as in a
    take-off. The spell began before the push: it is the hop, at its first instant; a
    lift-off is only one after the wheels were back on the ground."""
    t_hop, t_back, t_off = PUSH_AT - 0.002, PUSH_AT + 0.03, PUSH_AT + 0.05

    def script(t):
        down = t < t_hop - 1e-9 or t_back - 1e-9 <= t < t_off - 1e-9
        return rising(t, 80.0 if down else 0.0)

    ctrl, seen = pushing(script, standing=script)
    assert ctrl.events["hop"] == pytest.approx(t_hop)
    assert all(p == PUSH for t, p in seen if t < t_off - 1e-9)  # never flying on the hop
    assert ctrl.events["liftoff"] == pytest.approx(t_off)


@pytest.mark.parametrize("shortfall", ["body not rising", "leg not extended"])
def test_wheels_off_the_ground_without_the_leg_throwing_the_body_are_no_lift_off(shortfall):
    t_off = PUSH_AT + 0.02

    def script(t):
        force = 0.0 if t >= t_off - 1e-9 else 80.0
        if shortfall == "body not rising":
            return snapshot(t, SQUAT + max(t - PUSH_AT, 0.0), 1.0, -0.1, force)
        return snapshot(t, SQUAT, 0.0, 1.0, force)  # the push has not moved the leg

    ctrl, seen = pushing(script)
    assert "liftoff" not in ctrl.events and all(p == PUSH for _, p in seen)


# ---------------------------------------------------------------- touchdown
def flying(vz: float, t_touch: float) -> tuple[Controller, list[tuple[float, int]]]:
    """A controller in the baseline's flight from t = 0 (tucked at SQUAT, the body moving up at
    ``vz`` m/s), a wheel pressed from ``t_touch`` on; (t, phase) after each step."""
    plan = JumpPlan(SQUAT, SQUAT, SQUAT, Hold(), flight=StiffTuckFlight(), config=CFG)
    ctrl = Controller(SPEC, replace(CFG, stance_length=SQUAT), ScriptedEstimator())
    ctrl.start_push(plan, snapshot(0.0, force=0.0))
    ctrl.events["liftoff"], ctrl.phase = 0.0, FLIGHT
    plan.flight.start(ctrl, snapshot(0.0, force=0.0), SQUAT, 0.0, 0.0)
    seen = []
    for t in steps(DT, 0.3):
        ctrl.step(snapshot(t, vz=vz, force=80.0 if t >= t_touch - 1e-9 else 0.0))
        seen.append((t, ctrl.phase))
    return ctrl, seen


def test_a_wheel_on_the_ground_while_the_body_comes_down_is_the_touchdown_at_the_next_estimate():
    """The touchdown is the wheel's first instant on the ground, the landing starts as soon as the
    next estimate still has it there."""
    ctrl, seen = flying(-1.0, 0.2)
    assert ctrl.events["touchdown"] == pytest.approx(0.2)
    assert first(seen, LANDING) == pytest.approx(0.2 + CFG.touchdown_confirm_time)


def test_one_estimate_of_a_wheel_on_the_ground_is_no_touchdown():
    plan = JumpPlan(SQUAT, SQUAT, SQUAT, Hold(), flight=StiffTuckFlight(), config=CFG)
    ctrl = Controller(SPEC, replace(CFG, stance_length=SQUAT), ScriptedEstimator())
    ctrl.start_push(plan, snapshot(0.0, force=0.0))
    ctrl.events["liftoff"], ctrl.phase = 0.0, FLIGHT
    plan.flight.start(ctrl, snapshot(0.0, force=0.0), SQUAT, 0.0, 0.0)
    for t in steps(DT, 0.3):
        spike = abs(t - 0.2) < 1e-9
        ctrl.step(snapshot(t, vz=-1.0, force=80.0 if spike else 0.0))
    assert ctrl.phase == FLIGHT and "touchdown" not in ctrl.events


def test_a_touchdown_with_the_body_not_coming_down_waits_for_the_dwell_and_keeps_its_instant():
    """After the apex (the body's measured speed no longer up, the tuck over) with the body
    not coming down: the wheel must stay on the ground for the dwell; the touchdown is its
    first instant."""
    ctrl, seen = flying(0.0, 0.2)
    assert ctrl.events["apex"] < 0.2
    assert first(seen, LANDING) == pytest.approx(0.2 + DWELL)
    assert ctrl.events["touchdown"] == pytest.approx(0.2)


# ---------------------------------------------------------------- the hop in MuJoCo
class Lifted(MujocoPlant):
    """The plant with the body pulled up by ``force`` (N) from ``start`` to ``end`` (s)."""

    def __init__(self, spec: robot.RobotSpec, start: float, end: float, force: float) -> None:
        super().__init__(spec)
        base, step, pull = self.model.body("base").id, self.step, self.data.xfrc_applied

        def lifted() -> None:
            pull[base, 2] = force if start <= self.time < end else 0.0
            step()

        self.step = lifted


WJBD = plans.wjbd_plan(SPEC, 0.3)
T_PUSH = CFG.settle_time + CFG.squat_time + CFG.hold_time  # s


def lifted_jump(start: float, end: float, share: float) -> Trajectory:
    """W-JBD's 0.3 m jump with the body pulled up by ``share`` of the robot's weight."""
    plant = Lifted(SPEC, start, end, share * SPEC.total_mass * SPEC.gravity)
    return sim.episode_on(plant, SPEC, JumpSequencer(WJBD, WJBD.config))


def test_a_clean_jumps_events_are_the_first_instants_of_its_contact_changes():
    """No event moves by the dwell: the lift-off and the touchdown are within EVENT_LAG of the
    first read with both wheels off the ground and with a wheel on it in the truth (a row's
    forces are read at its period's start, one timestep before its time), from the
    estimated forces alone."""
    tr = sim.jump(SPEC, WJBD)
    read = tr.time - tr.timestep
    after_push = read >= tr.events["push_start"] - 1e-9
    off = np.max(tr.ground_force, axis=1) <= 0.0
    lag = tr.events["liftoff"] - read[np.flatnonzero(off & after_push)[0]]
    assert -1e-9 <= lag <= EVENT_LAG
    after_apex = read >= tr.events["apex"] - 1e-9
    lag = tr.events["touchdown"] - read[np.flatnonzero(~off & after_apex)[0]]
    assert -1e-9 <= lag <= EVENT_LAG
    assert "hop" not in tr.events and metrics.squat_hop(tr) is None


@pytest.mark.parametrize(
    "start, end, share",
    [(0.60, 0.62, 1.8), (0.69, 0.72, 1.5)],
    ids=["in the squat", "over the push time"],
)
def test_a_hop_before_the_push_is_the_jumps_failure_and_no_push_follows(start, end, share):
    """The body pulled up in the squat lifts the wheels: the controller's hop event is the
    first step its estimate reads off the ground, no push starts (not even with the wheels off
    the ground at the push time, the brief's failure), the episode ends at the first step from
    the push time with a wheel back on the ground, and the metrics give the hop as the failure.

    The pull takes the load off the knees at once, while the wheels still rest on the ground
    with less than the lift-off threshold for a few tens of ms: the estimate, whose witness is
    the knees' load, calls the hop before the truth's last touch ends."""
    tr = lifted_jump(start, end, share)
    if end > T_PUSH - 0.01:  # off the ground at the push time, the hop not yet confirmed
        assert tr.events["hop"] > T_PUSH - DWELL
    hop = metrics.squat_hop(tr)
    assert hop is not None and start < tr.events["hop"] <= hop.time + EVENT_LAG
    assert start < hop.time < end + 0.02 and hop.height > 1e-3 and hop.duration >= DWELL
    assert "push_start" not in tr.events and "liftoff" not in tr.events
    assert set(np.unique(tr.phase)) == {STANCE}
    assert tr.time[-1] >= T_PUSH - 1e-9 and not tr.fell  # the last row: the step before the end
    m = metrics.jump_metrics(tr, 0.3)
    assert m.failure == hop.failure() and not m.landed and m.wheel_clearance == 0.0
    assert m.failure.startswith("the wheels left the ground before the push (a hop of ")


def test_a_robot_that_hops_in_the_squat_reaches_nothing(monkeypatch):
    """The top push of a robot lifted off its wheels in the squat is no jump: its simulated
    top is 0 and asking it for a height names the hop."""
    monkeypatch.setattr(reach, "_SIMULATED", {})
    hopping = replace(SPEC, gravity=9.80)  # a robot of its own (the reach is cached by spec)

    def jump(spec, plan):
        plant = Lifted(spec, 0.60, 0.62, 1.8 * spec.total_mass * spec.gravity)
        return sim.episode_on(plant, spec, JumpSequencer(plan, plan.config))

    monkeypatch.setattr(reach.sim, "jump", jump)
    top = reach.simulated_top(hopping)
    assert top.clearance == 0.0 == reach.simulated_max(hopping) == reach.reachable_max(hopping)
    assert top.hop is not None and top.hop.startswith("the wheels left the ground before the push")
    named = r"cannot jump: the wheels left the ground before the push \(a hop of .* in the squat"
    with pytest.raises(InputError, match=named) as e:
        reach.check_height(hopping, 0.1)
    assert "\n" not in str(e.value)


# ---------------------------------------------------------------- the hop in a record
def record(force: np.ndarray, phase: np.ndarray, bottom: np.ndarray) -> Trajectory:
    """A trajectory of ``len(force)`` 1 ms rows with these both-wheel forces (N), phases and
    both-wheel bottoms (m); every other column zero."""
    n = len(force)
    cols = {k: np.zeros((n, c)) if c > 1 else np.zeros(n) for k, (_, c) in COLUMNS.items()}
    cols["time"] = DT * np.arange(1, n + 1)
    cols["phase"] = phase
    cols["ground_force"] = np.column_stack([force, force])
    cols["wheel_bottom"] = np.column_stack([bottom, bottom])
    return Trajectory(**cols, timestep=DT)


def test_the_hop_is_the_first_long_enough_spell_off_the_ground_before_the_push():
    n = 100
    force, bottom = np.full(n, 40.0), np.zeros(n)
    phase = np.where(np.arange(n) < 80, STANCE, PUSH)
    force[:2] = 0.0  # set down on the floor: no contact yet, nothing left
    force[10:13] = 0.0  # 2 ms: shorter than HOP_TIME
    force[30:45] = 0.0  # the hop: 14 ms, 3 mm up at its top
    bottom[30:45] = 0.003 * np.sin(np.linspace(0.0, math.pi, 15))
    force[85:] = 0.0  # the push's own lift-off is no hop
    hop = metrics.squat_hop(record(force, phase, bottom))
    assert hop is not None
    assert hop.time == pytest.approx(30 * DT) and hop.duration == pytest.approx(14 * DT)
    assert hop.height == pytest.approx(0.003, rel=1e-2)
    clean = force.copy()
    clean[30:45] = 40.0
    assert metrics.squat_hop(record(clean, phase, bottom)) is None
