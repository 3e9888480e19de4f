"""Metrics of one jump, defined once, read from a recorded Trajectory (sim or real log).

Sign convention for energy: a knee motor's mechanical power is ``tau * q_knee'``
(applied torque times joint speed); it is positive when the motor does work on
the robot. ``energy`` integrates only the positive part (no regeneration is
credited), for both knees, from push-off start to touchdown.

Ground contacts are read from the ``ground_force`` columns: a wheel touches the
ground while its normal force exceeds :data:`CONTACT_FORCE`. The *lift-off* is
the first sample after push start with neither wheel touching, the *apex* the
highest body sample from there until the controller's touchdown (or the end),
and the *landing contact* the first sample after the apex with a wheel touching.
A *re-contact* is a spell of samples with a wheel touching between the lift-off
and the landing contact: the wheels struck the ground again after leaving it.
A *hop* is a spell of at least :data:`HOP_TIME` with neither wheel touching before
the push (after a wheel first touched: a robot set down on the floor touches
nothing for its first samples): the robot left the ground in its stance or squat,
which is a fault of the jump, not its lift-off (:func:`squat_hop`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from wheeljump import kinematics
from wheeljump.estimate_summary import ESTIMATE_FIELDS as ESTIMATE_FIELDS  # read here by the benches
from wheeljump.estimate_summary import describe_estimates as describe_estimates
from wheeljump.estimate_summary import worst_estimates as worst_estimates
from wheeljump.robot import RobotSpec
from wheeljump.trajectory import FLIGHT, LANDING, PUSH, Trajectory


@dataclass(frozen=True)
class JumpMetrics:
    desired_height: float  # m
    wheel_clearance: float  # m, highest (lower-wheel) bottom point in flight
    height_error: float  # (achieved - desired) / desired
    energy: float  # J, positive knee work, push start -> touchdown
    pushoff_energy: float  # J, positive knee work, push start -> lift-off
    peak_knee_torque: float  # N·m, |applied| max over the jump
    max_torque_step: float  # N·m per ms, knee command rate, push start -> touchdown
    landing_torque_step: float  # N·m per ms, the same over the landing
    takeoff_speed: float  # m/s, body vertical speed at lift-off
    flight_time: float  # s
    landing_peak_force: float  # N, peak vertical ground force after touchdown
    landed: bool
    fell: bool
    failure: str | None = None
    recontacts: int = 0  # ground contacts between the first lift-off and the landing contact
    recontact_peak_force: float = 0.0  # N, peak normal force (both wheels) of those contacts
    liftoff_push_torque: float = 0.0  # N·m, knee push still commanded as the wheels first leave
    landing_peak_force_bw: float = math.nan  # landing_peak_force in the robot's body weights
    landing_bounces: int = 0  # times a wheel left the ground again after touchdown
    settle_time: float = math.nan  # s, touchdown -> `landed` (nan if it did not land)
    landing_stroke: float = 0.0  # m, leg compression used after touchdown (body over wheels)
    # The controller's estimates against the truth (estimation_errors): its lift-off and
    # touchdown events after the truth's contact changes (s), and its vertical-speed estimate at
    # the truth's lift-off over the true take-off speed, less one; the weight it measured
    # standing over the true weight, less one
    liftoff_detection_delay: float = math.nan
    touchdown_detection_delay: float = math.nan
    takeoff_speed_estimate_error: float = math.nan
    weighing_error: float = math.nan

    def as_dict(self) -> dict:
        return asdict(self)


def _positive_work(tr: Trajectory, i0: int, i1: int) -> float:
    if i1 <= i0:
        return 0.0
    power = tr.knee_torque[i0:i1] * tr.knee_speed[i0:i1]
    return float(np.sum(np.clip(power, 0.0, None)) * tr.timestep)


def landing_pitch(tr: Trajectory) -> float:
    """Largest |body pitch| (rad) from touchdown to the end (inf if there was no landing)."""
    after = tr.phase == LANDING
    return float(np.max(np.abs(tr.pitch[after]))) if after.any() else float("inf")


def least_knee_angle(tr: Trajectory) -> float | None:
    """Smallest knee angle (rad, 0 = straight) before touchdown (None if nothing recorded)."""
    knees = tr.knee_angle[tr.phase != LANDING]
    return float(knees.min()) if knees.size else None


def has_landed(tr: Trajectory) -> bool:
    """The episode reached `landed` (calm on its wheels), without a fall or a blow-up."""
    return "landed" in tr.events and not tr.fell and tr.diverged is None


def wheel_clearance(tr: Trajectory) -> float:
    """Highest height (m) of the lower wheel's lowest point during flight (0 if no flight)."""
    flying = tr.phase == FLIGHT
    if not np.any(flying):
        return 0.0
    return float(np.max(np.min(tr.wheel_bottom[flying], axis=1)))


CONTACT_FORCE = 1.0  # N: a wheel whose normal force exceeds this touches the ground


@dataclass(frozen=True)
class Contacts:
    """The take-off and landing contacts of a jump, as sample indices (see the module doc)."""

    liftoff: int | None  # first sample with both wheels off the ground after push start
    apex: int | None  # highest body sample after the lift-off
    landing: int | None  # first sample touching the ground after the apex
    recontacts: int  # spells of ground contact between liftoff and landing
    recontact_peak_force: float  # N, peak summed normal force of those spells


def contacts(tr: Trajectory, contact_force: float = CONTACT_FORCE) -> Contacts:
    """The lift-off, apex, landing contact and the re-contacts between (see the module doc)."""
    n = len(tr.time)
    pushing = np.flatnonzero(tr.phase == PUSH)
    if not len(pushing):
        return Contacts(None, None, None, 0, 0.0)
    touching = np.max(tr.ground_force, axis=1) > contact_force
    off = np.flatnonzero(~touching[pushing[0] :])
    if not len(off):
        return Contacts(None, None, None, 0, 0.0)
    i_lift = int(pushing[0] + off[0])
    landing = np.flatnonzero(tr.phase[i_lift:] == LANDING)
    i_end = i_lift + int(landing[0]) if len(landing) else n
    i_apex = i_lift + int(np.argmax(tr.body_height[i_lift : max(i_end, i_lift + 1)]))
    after = np.flatnonzero(touching[i_apex:])
    i_land = i_apex + int(after[0]) if len(after) else None
    span = touching[i_lift : i_land if i_land is not None else n]
    starts = np.flatnonzero(span[1:] & ~span[:-1]) + 1  # rising edges (span[0] is off)
    force = np.sum(tr.ground_force[i_lift : i_lift + len(span)], axis=1)
    peak = float(np.max(force[span])) if span.any() else 0.0
    return Contacts(i_lift, i_apex, i_land, len(starts), peak)


HOP_FAILURE = "the wheels left the ground before the push"  # how a hop's failure reason begins
HOP_TIME = 0.005  # s: both wheels off the ground this long before the push hop (contact_dwell_time)
SAMPLE_TOLERANCE = 1e-9  # s: a spell this close to HOP_TIME lasts it (sums of timesteps)


@dataclass(frozen=True)
class Hop:
    """The wheels' first hop before the push (see the module doc)."""

    time: float  # s, when the wheels were first read off the ground
    height: float  # m, the lower wheel's highest bottom point in the spell
    duration: float  # s, from the spell's first sample to its last

    def failure(self) -> str:
        """The hop as a jump's failure reason."""
        hop = f"a hop of {self.height:.3g} m at {self.time:.3f} s"
        return f"{HOP_FAILURE} ({hop})"


def squat_hop(tr: Trajectory, contact_force: float = CONTACT_FORCE, hop_time: float = HOP_TIME) -> Hop | None:
    """The first spell before the push (before the first push sample, or in the whole episode
    without one) with neither wheel touching that lasts ``hop_time`` s, after a wheel first
    touched; None without one. A sample's force is read at its period's start, one timestep
    before its ``time``."""
    pushing = np.flatnonzero(tr.phase == PUSH)
    n = int(pushing[0]) if len(pushing) else len(tr.time)
    touching = np.max(tr.ground_force[:n], axis=1) > contact_force
    first = np.flatnonzero(touching)
    if not len(first):
        return None
    off = ~touching
    off[: first[0]] = False
    edges = np.diff(off.astype(np.int8), prepend=np.int8(0), append=np.int8(0))
    for i, j in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True):
        duration = (j - 1 - i) * tr.timestep
        if duration >= hop_time - SAMPLE_TOLERANCE:
            height = float(np.max(np.min(tr.wheel_bottom[i:j], axis=1)))
            return Hop(float(tr.time[i] - tr.timestep), height, float(duration))
    return None


def liftoff_push_torque(tr: Trajectory, cont: Contacts | None = None) -> float:
    """The knee push (N·m, >= 0: the mean of both knees' extending command) still commanded
    at the first lift-off sample (0 without a lift-off). A push that has not ended when the
    wheels leave makes the take-off impulse depend on the simulation step the floor lets go
    in (a step in the clearance between neighbouring plans)."""
    cont = contacts(tr) if cont is None else cont
    if cont.liftoff is None:
        return 0.0
    return float(max(0.0, -np.mean(tr.knee_torque_cmd[cont.liftoff])))


def landing_figures(tr: Trajectory, i_touch: int, contact_force: float = CONTACT_FORCE) -> tuple[int, float]:
    """(wheel lift-offs after the touchdown sample ``i_touch``, the leg compression used m)."""
    if i_touch >= len(tr.time):
        return 0, 0.0
    both = np.min(tr.ground_force[i_touch:], axis=1) > contact_force
    bounces = int(np.count_nonzero(both[:-1] & ~both[1:]))
    span = tr.body_height[i_touch:] - np.min(tr.wheel_bottom[i_touch:], axis=1)  # m, body over wheels
    return bounces, float(max(span[0] - np.min(span), 0.0))


def failed_metrics(height: float, reason: str) -> JumpMetrics:
    """The metrics of an episode that could not be simulated (a missed jump, not landed)."""
    return JumpMetrics(height, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False, True, reason)


def height_error(achieved: float, desired: float) -> float:
    return (achieved - desired) / desired


@dataclass(frozen=True)
class EstimationErrors:
    """The controller's estimates of one jump against the truth (nan where either is missing)."""

    liftoff_delay: float  # s, its lift-off event after the truth's first read with both wheels off
    touchdown_delay: float  # s, its touchdown event after the truth's first read with a wheel on
    takeoff_speed_error: float  # body_vz_estimate / body_vz - 1 at the truth's lift-off
    weighing_error: float = math.nan  # the weight the controller measured standing / the true one - 1


def estimation_errors(tr: Trajectory, cont: Contacts | None = None) -> EstimationErrors:
    """:class:`EstimationErrors` of ``tr``: a row's truth is of the read at its period's start,
    one timestep before its time, the instant the controller's events name."""
    cont = contacts(tr) if cont is None else cont
    read, ev = tr.time - tr.timestep, tr.events
    lift = ev["liftoff"] - read[cont.liftoff] if cont.liftoff is not None and "liftoff" in ev else math.nan
    landed = cont.landing is not None and "touchdown" in ev
    touch = ev["touchdown"] - read[cont.landing] if landed else math.nan
    speed = math.nan
    if cont.liftoff is not None and tr.body_vz[cont.liftoff] > 0.0:
        speed = float(tr.body_vz_estimate[cont.liftoff] / tr.body_vz[cont.liftoff] - 1.0)
    weighed = tr.weight > 0.0 and tr.measured_weight > 0.0  # N, both recorded
    weighing = tr.measured_weight / tr.weight - 1.0 if weighed else math.nan
    return EstimationErrors(float(lift), float(touch), speed, float(weighing))


def jump_metrics(tr: Trajectory, desired_height: float) -> JumpMetrics:
    """All jump metrics of ``tr`` against the desired wheel clearance (m)."""
    n = len(tr.time)
    idx = np.arange(n)
    pushing = np.flatnonzero(tr.phase == PUSH)
    flying = np.flatnonzero(tr.phase == FLIGHT)
    landing = np.flatnonzero(tr.phase == LANDING)
    i_push = int(pushing[0]) if len(pushing) else n
    if len(pushing) and len(flying):  # the flight after the last push step (a withdrawn lift-off
        flying = flying[flying > pushing[-1]]  # flies a few steps and pushes on)
    i_lift = int(flying[0]) if len(flying) else n
    i_touch = int(landing[0]) if len(landing) else n
    clearance = wheel_clearance(tr)
    ms = tr.timestep * 1000.0
    cmd = tr.knee_torque_cmd
    rate = np.abs(np.diff(cmd, axis=0)) / ms if n > 1 else np.zeros((0, 2))
    jump_steps = rate[max(i_push - 1, 0) : max(i_push, i_touch - 1)]  # incl. the step into push
    land_steps = rate[max(i_touch - 1, 0) :]
    jump_span = (idx >= i_push) & (idx < i_touch)
    cont = contacts(tr)
    estimates = estimation_errors(tr, cont)
    bounces, stroke = landing_figures(tr, i_touch)
    peak = float(np.max(np.sum(tr.ground_force[i_touch:], axis=1))) if i_touch < n else 0.0
    landed = has_landed(tr)
    settle = tr.events["landed"] - tr.events["touchdown"] if landed and "touchdown" in tr.events else math.nan
    hop = squat_hop(tr)  # the fault came first: the push did not start from the ground
    failure = hop.failure() if hop is not None else tr.diverged
    if failure is None and tr.fell:
        failure = "fell"
    elif failure is None and not len(flying):
        failure = "no lift-off"
    elif failure is None and i_touch == n:
        failure = "no touchdown"
    return JumpMetrics(
        desired_height=desired_height,
        wheel_clearance=clearance,
        height_error=height_error(clearance, desired_height),
        energy=_positive_work(tr, i_push, i_touch),
        pushoff_energy=_positive_work(tr, i_push, i_lift),
        peak_knee_torque=float(np.max(np.abs(tr.knee_torque[jump_span]))) if jump_span.any() else 0.0,
        max_torque_step=float(np.max(jump_steps)) if jump_steps.size else 0.0,
        landing_torque_step=float(np.max(land_steps)) if land_steps.size else 0.0,
        takeoff_speed=float(tr.body_vz[i_lift]) if i_lift < n else 0.0,
        flight_time=float((i_touch - i_lift) * tr.timestep) if i_touch < n else 0.0,
        landing_peak_force=peak,
        landed=landed,
        fell=bool(tr.fell),
        failure=failure,
        recontacts=cont.recontacts,
        recontact_peak_force=cont.recontact_peak_force,
        liftoff_push_torque=liftoff_push_torque(tr, cont),
        landing_peak_force_bw=peak / tr.weight if tr.weight > 0 else math.nan,
        landing_bounces=bounces,
        settle_time=settle,
        landing_stroke=stroke,
        liftoff_detection_delay=estimates.liftoff_delay,
        touchdown_detection_delay=estimates.touchdown_delay,
        takeoff_speed_estimate_error=estimates.takeoff_speed_error,
        weighing_error=estimates.weighing_error,
    )


@dataclass(frozen=True)
class StandMetrics:
    height_target: float  # m
    height_rms_error: float  # m, after settling
    max_pitch: float  # rad, whole run
    steady_pitch: float  # rad, max |pitch| over the last second
    drift: float  # m of wheel travel, start to end, beyond the commanded speed's
    fell: bool
    speed_command: float = 0.0  # m/s
    speed_rms_error: float = math.nan  # m/s, axle speed - command, after SPEED_SETTLE_TIME
    mean_speed: float = math.nan  # m/s, axle speed over the same span

    def as_dict(self) -> dict:
        return asdict(self)


SETTLE_MARGIN = 0.5  # s after the squat ends before the height error counts
SPEED_SETTLE_TIME = 1.0  # s from the start before the speed error counts


def axle_speed(tr: Trajectory) -> np.ndarray:
    """Forward speed (m/s) of the axles' midpoint at every sample (central differences)."""
    return np.gradient(tr.axle_x.mean(axis=1), tr.time)


def stand_metrics(tr: Trajectory, height_target: float, spec: RobotSpec, speed: float = 0.0) -> StandMetrics:
    """Stand metrics; the leg height is read from the measured knee angles (FK); ``speed``
    (m/s) is the commanded forward speed (a minimum-jerk change from ``squat_start`` to the
    event ``speed_reached``)."""
    leg_lengths = np.array([kinematics.leg_length(spec, q) for q in tr.knee_angle.mean(axis=1)])
    after = tr.time >= tr.events["squat_end"] + SETTLE_MARGIN
    err = leg_lengths[after] - height_target
    last = tr.time >= tr.time[-1] - 1.0
    axle = tr.axle_x.mean(axis=1)
    rolling = tr.time >= SPEED_SETTLE_TIME
    v = axle_speed(tr)[rolling]
    travel = speed * (tr.time[-1] - tr.events.get("speed_reached", tr.time[0]))
    if speed:  # the commanded distance: the speed's after the change, half of it during
        travel += 0.5 * speed * (tr.events.get("speed_reached", tr.time[0]) - tr.events["squat_start"])
    return StandMetrics(
        height_target=height_target,
        height_rms_error=float(np.sqrt(np.mean(err**2))) if err.size else float("nan"),
        max_pitch=float(np.max(np.abs(tr.pitch))),
        steady_pitch=float(np.max(np.abs(tr.pitch[last]))),
        drift=float(abs(axle[-1] - axle[0] - travel)),
        fell=bool(tr.fell or tr.diverged is not None),
        speed_command=float(speed),
        speed_rms_error=float(np.sqrt(np.mean((v - speed) ** 2))) if v.size else math.nan,
        mean_speed=float(np.mean(v)) if v.size else math.nan,
    )


HIT_FORCE = CONTACT_FORCE  # N of contact with a step's or obstacle's side or edge: a hit
SPEED_WINDOW = 0.2  # s over which a speed before or after the jump is averaged
SPEED_AFTER = 1.0  # s after `landed` at which the speed after the jump is read
ON_SURFACE = 0.02  # m: wheels within this of a surface's height stand on it


@dataclass(frozen=True)
class SceneMetrics:
    """How a rolling jump went over the scene (:mod:`scene`): see :func:`scene_metrics`."""

    edge_clearance: float  # m, the wheels' least height above a top while over it
    hit_obstacle: bool  # any contact with a step's or obstacle's side or edge
    landed_on: str  # "step", "obstacle", "ground" or "none"
    speed_before: float  # m/s, axle speed over SPEED_WINDOW before the push
    speed_after: float  # m/s, axle speed SPEED_AFTER after `landed` (nan if it ends sooner)
    scene_peak_force: float  # N, the largest contact force on a side or edge

    def as_dict(self) -> dict:
        return asdict(self)


def _speed_over(tr: Trajectory, t0: float, t1: float) -> float:
    span = (tr.time >= t0) & (tr.time <= t1)
    if span.sum() < 2:
        return math.nan
    return float(np.mean(axle_speed(tr)[span]))


def _over_clearance(tr: Trajectory, feature: Any, i_end: int, wheel_radius: float) -> float:
    """The least height (m) of either wheel above ``feature``'s top where it is over it, in the
    samples before ``i_end`` (:func:`scene.wheel_gaps`; +inf if the wheels never were)."""
    from wheeljump.scene import wheel_gaps

    worst = math.inf
    for w in (0, 1):
        gaps = wheel_gaps(feature, tr.axle_x[:i_end, w], tr.wheel_bottom[:i_end, w], wheel_radius)
        if np.any(np.isfinite(gaps)):
            worst = min(worst, float(np.nanmin(gaps)))
    return worst


def scene_metrics(tr: Trajectory, wheel_radius: float, scene_dict: dict | None = None) -> SceneMetrics:
    """The scene figures of a rolling jump (the scene: ``scene_dict`` or the trajectory's own).

    ``edge_clearance``: the least height of the wheels' lowest point above a feature's top
    while any part of them is over it (their discs, of ``wheel_radius`` m, upright:
    :func:`scene.wheel_gaps`), before touchdown; over a step up to the sample whose axle
    passes its edge (then they come down on it); the least over the scene's features
    (+inf if the wheels were over none), negative when a wheel passed below a top.
    ``hit_obstacle``: the ``scene_force`` column above :data:`HIT_FORCE` anywhere.
    ``landed_on``: the surface under the axle at `landed` when the wheels stand on it
    (within :data:`ON_SURFACE`).
    """
    from wheeljump import scene as scene_mod

    sc = scene_mod.from_dict(tr.scene if scene_dict is None else scene_dict)
    ev = tr.events
    landing = np.flatnonzero(tr.phase == LANDING)
    i_touch = int(landing[0]) + 1 if len(landing) else len(tr.time)
    clearance = math.inf
    for f in sc.features:
        clearance = min(clearance, _over_clearance(tr, f, i_touch, wheel_radius))
    landed_on = "none"
    if "landed" in ev:
        i = min(int(np.searchsorted(tr.time, ev["landed"])), len(tr.time) - 1)
        x, bottom = float(np.mean(tr.axle_x[i])), float(np.min(tr.wheel_bottom[i]))
        z = sc.ground_height(x)
        if abs(bottom - z) < ON_SURFACE:
            under = [f for f in sc.features if f.start <= x < f.end and f.height == z]
            landed_on = (
                "ground" if not under else ("step" if isinstance(under[0], scene_mod.Step) else "obstacle")
            )
    t_push = ev.get("push_start", math.nan)
    t_after = ev.get("landed", math.nan) + SPEED_AFTER
    peak = float(np.max(tr.scene_force)) if len(tr.scene_force) else 0.0
    return SceneMetrics(
        edge_clearance=clearance,
        hit_obstacle=peak > HIT_FORCE,
        landed_on=landed_on,
        speed_before=_speed_over(tr, t_push - SPEED_WINDOW, t_push),
        speed_after=_speed_over(tr, t_after - SPEED_WINDOW / 2, t_after + SPEED_WINDOW / 2),
        scene_peak_force=peak,
    )
