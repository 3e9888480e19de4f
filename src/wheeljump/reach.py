"""The robot's reachable clearance range, as the simulated robot reaches it.

The W-JBD model's top (:func:`wjbd.model_reach_max`: full knee torque from the deepest
squat until lift-off) leaves out what the highest pushes lose: the body pitches in a push
that long and that hard, and the flight loses height to it and to the wheels' swing. On
the paper's robot the model says 1.064 m and the simulated robot reaches 0.707 m with
that push; on Upkie 0.250 m against 0.187 m. So the range every command and the Python
API check a height against (:func:`check_height`) is capped by one simulation of that very
push (the same controller, the robot's own drives), cached per robot.

A jump the robot cannot land is no jump either. Where that push does not land (a landing
that hard runs the wheels into the ground or throws the body over), the top is the highest
clearance whose W-JBD plan (:func:`plans.wjbd_plan`, the baseline every jump starts from)
lands, halved down to :data:`LANDED_TOLERANCE` between one that lands and the push's
clearance. On the paper's robot the push clears 1.035 m and runs its wheels into the
ground after touchdown; W-JBD lands up to about 0.65 m.

A robot whose wheels leave the ground before that push (a hop in the stance or the squat,
:func:`metrics.squat_hop`, e.g. a heavy body oscillating against its legs as it squats)
does not jump at all, whatever its hop's height: its simulated top is 0 and
:func:`check_height` says why.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from wheeljump import (
    disk_cache,
    hip_design,
    joint_gains,
    leg_range,
    metrics,
    plans,
    profiles,
    robot_limits,
    sim,
    trajectory,
    wjbd,
)
from wheeljump.controller import ControllerConfig, JumpPlan
from wheeljump.errors import InputError
from wheeljump.robot import RobotSpec

LEAST_CLEARANCE = 0.05  # m, the lowest jump asked for (below it the wheels barely leave the ground)
DEFAULT_SHARE = 0.5  # of the reachable range: the jump asked when no height is given
LANDED_TOLERANCE = 0.01  # m, the landed top's bisection ends within it


class SimulatedTop(NamedTuple):
    """The top push flown in simulation (:func:`simulated_top`)."""

    clearance: float  # m, its wheel clearance rounded down to mm (see :func:`simulated_max`)
    hop: str | None  # the hop before the push that makes it no jump (metrics.Hop.failure), or None
    ended: str | None = None  # how it ended when it fell or faulted ("fell in push at 0.81 s"), or None
    push_landed: bool = True  # the push landed (else the clearance is the highest landed W-JBD jump's)


_SIMULATED: dict[str, SimulatedTop] = {}


def top_push_plan(spec: RobotSpec, cfg: ControllerConfig = ControllerConfig()) -> JumpPlan:
    """The model's highest jump, the one :func:`wjbd.max_clearance` predicts: full knee
    torque from the deepest squat (the stroke's shortest leg) until lift-off, tucked back to
    it in flight."""
    deepest = leg_range.shortest_leg(spec)
    return JumpPlan(
        deepest, deepest, deepest, profiles.Velocity(math.inf, spec.actuators.knee_torque_limit), config=cfg
    )


def _ended(tr: trajectory.Trajectory) -> str | None:
    """How an episode ended when it fell or faulted ("fell in landing at 1.57 s"), or None."""
    if not (tr.fell or tr.diverged is not None):
        return None
    phase = trajectory.PHASE_NAMES[int(tr.phase[-1])]
    return f"{'fell' if tr.fell else tr.diverged} in {phase} at {tr.time[-1]:.2f} s"


def _clearance(tr: trajectory.Trajectory) -> float:
    """m, an episode's wheel clearance rounded down to mm (0 for none)."""
    return math.floor(max(metrics.jump_metrics(tr, LEAST_CLEARANCE).wheel_clearance, 0.0) * 1000) / 1000


def _landed_top(spec: RobotSpec, push_clearance: float, ended: str | None) -> SimulatedTop:
    """The highest clearance (m, to mm) up to ``push_clearance`` whose W-JBD jump lands (the
    module's text), 0 when none from :data:`LEAST_CLEARANCE` up does."""
    lands, falls = 0.0, push_clearance  # m
    height = LEAST_CLEARANCE
    while falls - lands > LANDED_TOLERANCE:
        if metrics.has_landed(sim.jump(spec, plans.wjbd_plan(spec, height))):
            lands = height
        elif lands == 0.0:  # not even the least jump lands
            break
        else:
            falls = height
        height = math.floor(500 * (lands + falls)) / 1000  # m, the midpoint to mm: the top is one flown
    return SimulatedTop(lands, None, ended, push_landed=False)


def simulated_top(spec: RobotSpec) -> SimulatedTop:
    """:func:`top_push_plan` flown in simulation: its clearance (:func:`simulated_max`) and the
    hop before its push, if the wheels left the ground then; where it does not land, the
    highest W-JBD jump that does (the module's text). Cached per robot, in the process and on
    disk (:mod:`wheeljump.disk_cache`: the same code gives the same episodes)."""
    key = spec.hash()
    if key not in _SIMULATED:
        stored = disk_cache.load("reach", key)
        try:
            top = SimulatedTop(**stored) if stored is not None else None
        except TypeError:  # a result of other fields: flown again
            top = None
        if top is None:
            top = _fly_top(spec)
            disk_cache.store("reach", key, top._asdict())
        # JSON keeps an unbounded clearance (a push that faults before its apex) as null
        _SIMULATED[key] = top._replace(clearance=math.inf if top.clearance is None else top.clearance)
    return _SIMULATED[key]


def _fly_top(spec: RobotSpec) -> SimulatedTop:
    tr = sim.jump(spec, top_push_plan(spec))
    hop, ended = metrics.squat_hop(tr), _ended(tr)
    if hop is not None:  # no jump: the wheels left the ground before the push
        return SimulatedTop(0.0, hop.failure(), ended)
    if tr.diverged is not None and "apex" not in tr.events:
        return SimulatedTop(math.inf, None, ended)
    if metrics.has_landed(tr) or _clearance(tr) < LEAST_CLEARANCE:
        return SimulatedTop(_clearance(tr), None, ended)
    return _landed_top(spec, _clearance(tr), ended)


def simulated_max(spec: RobotSpec) -> float:
    """Wheel clearance (m) of :func:`top_push_plan` flown in simulation, rounded down to mm
    (0 when it does not lift off, or when the wheels leave the ground before the push: a hop,
    no jump; ``inf`` when the simulation fails before the apex, so the model's range stands
    and the jump asked for reports that fault; where the full push does not land, the
    highest push that does). Cached per robot."""
    return simulated_top(spec).clearance


def reachable_max(spec: RobotSpec) -> float:
    """Highest wheel clearance (m) a jump may ask of ``spec``: the W-JBD model's top, or the
    simulated robot's where that is lower. A robot the model already gives less than the
    least jump is not simulated (its model top is returned)."""
    model_top = wjbd.model_reach_max(spec, ControllerConfig.tuck_time)
    if model_top < LEAST_CLEARANCE:
        return model_top
    return min(model_top, simulated_max(spec))


def refusal(spec: RobotSpec) -> str | None:
    """Why ``spec`` is refused up front (``wheeljump robot check``'s one line), or None: its
    drives cannot carry it standing (:func:`wheeljump.robot_limits.check`), its balance
    cannot be stabilised (:func:`wheeljump.hip_design.stabilised`), or it cannot jump (no
    clearance of at least :data:`LEAST_CLEARANCE` is reachable)."""
    try:
        robot_limits.check(spec)
        hip_design.stabilised(spec, joint_gains.designed(spec, ControllerConfig()))
        default_height(spec)
    except InputError as e:
        return str(e)
    return None


def default_height(spec: RobotSpec) -> float:
    """The wheel clearance (m) a jump asks of ``spec`` when none is given: the middle of its
    reachable range (:data:`DEFAULT_SHARE` of it), rounded down to mm (a one-line
    :class:`InputError` where it has none)."""
    top = reachable_max(spec)
    check_height(spec, top)
    middle = LEAST_CLEARANCE + DEFAULT_SHARE * (top - LEAST_CLEARANCE)
    return check_height(spec, math.floor(1000 * middle) / 1000)


def check_height(spec: RobotSpec, height: float) -> float:
    """A desired wheel clearance (m) within ``[LEAST_CLEARANCE, reachable_max(spec)]``, as a
    float, or a one-line :class:`InputError` that says the valid range."""
    lo, top = LEAST_CLEARANCE, reachable_max(spec)
    model = wjbd.model_reach_max(spec, ControllerConfig.tuck_time)
    simulated = top < lo <= model  # the model lifts it, its simulated top push does not
    hop = simulated_top(spec).hop if simulated else None  # cached by reachable_max
    if hop is not None:
        raise InputError(
            f"this robot cannot jump: {hop} in the squat of its highest push, so no push starts "
            "from the ground (its balance does not keep the wheels on it as it squats)"
        )
    if simulated and not simulated_top(spec).push_landed:
        raise InputError(
            f"this robot cannot jump: no W-JBD jump of the least clearance ({lo:.2f} m) or more "
            f"lands in simulation, where the model gives {model:.3f} m (its highest push "
            f"{simulated_top(spec).ended}): the landing does not yet hold this robot (docs/known-limits.md)"
        )
    if simulated:
        how = simulated_top(spec).ended or "it did not lift off"
        raise InputError(
            f"this robot cannot jump: its highest push (full knee torque from the deepest squat) "
            f"clears {top:.3f} m in simulation, below the least jump of {lo:.2f} m, where the model "
            f"gives {model:.3f} m ({how}): the push does not yet keep this robot's body upright "
            "(docs/known-limits.md)"
        )
    if top < lo and leg_range.cuts(spec):
        shortest = leg_range.shortest_leg(spec)
        cfg = ControllerConfig()
        push_end = cfg.extension_ratio * spec.max_length  # m, where the push ends at the latest
        raise InputError(
            f"this robot cannot jump: its highest wheel clearance at full knee torque from its "
            f"deepest squat ({shortest:.3f} m) is {top:.3f} m, below the least jump of {lo:.2f} m, "
            f"with the push ending at {push_end:.3f} m ({cfg.extension_ratio:g} of the straight "
            f"leg); {leg_range.stroke_note(spec)}"
        )
    if top < lo:
        raise InputError(
            f"this robot cannot jump: its highest wheel clearance at full knee "
            f"torque is {top:.3f} m, below the least jump of {lo:.2f} m; raise [actuators] "
            f"knee_torque_limit ({spec.actuators.knee_torque_limit:g} N·m) or lighten the robot"
        )
    if (
        isinstance(height, bool)
        or not isinstance(height, int | float)
        or not math.isfinite(height)
        or not (lo <= height <= top)
    ):
        raise InputError(
            f"height must be a clearance in [{lo:.2f}, {top:.3f}] m for this robot "
            f"(its reachable range), got {height!r}"
        )
    return float(height)
