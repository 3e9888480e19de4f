"""Take-off knee torque profiles: pure functions of time, parameters and the body speed. No MuJoCo.

A profile gives the knee torque *magnitude* per knee (N·m, >= 0, pushing) for
each control step of the push-off. Most end the push when the body's vertical
speed reaches a take-off speed threshold; the crossing is predicted within the
control step from the last step's acceleration (what a 1 kHz controller can
do), so the delivered impulse, and the clearance, is continuous in the
threshold rather than a 1 ms staircase.

That cut is the closed loop of the take-off: a robot that is heavier, weaker or
more damped than the model pushes a little longer and still leaves at the
planned speed. :func:`open_loop` makes the open-loop variant for comparison: the
same profile cut at a fixed time after push start (e.g. the nominal robot's
:func:`cut_time`), whatever the body speed.

Profiles:
- ``spring``: the paper's W-JBD virtual spring ``F = K_s (L_0 - L)`` shared by
  both legs, ``tau = F/2 |dL/dq|``, clipped at the limit (a torque step at start).
- ``velocity``: the original code's fallback: the torque limit until the cut, then 0.
- ``sigmoid``: the paper's BOTP curve, continuous from the holding torque towards
  the limit with steepness ``a``, released by a smooth ramp after the cut.
- ``spline``: a shape-preserving (PCHIP) curve through the holding torque and four
  torque knots at fractions of a push duration, released by the same ramp.
Every profile stays within ``[0, limit]`` by construction, and each follows
the :class:`PushProfile` protocol the controller drives.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from wheeljump.errors import InputError
from wheeljump.kinematics import MIN_JERK_PEAK, min_jerk


class PushProfile(Protocol):
    """A take-off knee torque profile, driven by the controller through one push-off."""

    name: str

    def reset(self, holding_torque: float) -> None:
        """Start a push; ``holding_torque`` (N·m, >= 0) is the knee torque magnitude just before."""

    def torque(self, t: float, vz: float, az: float, length: float, jac: float, dt: float) -> float:
        """Knee torque magnitude (N·m, >= 0, pushing) for the step ``[t, t + dt)``.

        ``t`` is the time since push start (s), ``vz`` the body's vertical speed (m/s),
        ``az`` its last-step vertical acceleration (m/s^2, for predicting the cut),
        ``length`` the leg length (m) and ``jac`` = |dL/dq_knee| (m/rad).
        """

    def cut_time(self) -> float | None:
        """When this push was cut (s since push start), or None (not yet, or no cut)."""

    def release_end(self) -> float | None:
        """When the torque reaches zero after the cut (s since push start), or None yet."""


def cut_fraction(vz: float, az: float, threshold: float, dt: float) -> float | None:
    """Fraction of the coming step ``[0, 1)`` spent before ``vz`` reaches ``threshold``.

    Returns None if the crossing is not within this step (prediction from ``az``).
    """
    if vz >= threshold:
        return 0.0
    if az <= 0.0:
        return None
    f = (threshold - vz) / (az * dt)
    return f if f < 1.0 else None


@dataclass
class _Cut:
    """Speed-threshold cut, then a smooth (minimum-jerk) ramp to zero of ``release_time`` s,
    lengthened so that its steepest slope stays within ``max_rate`` (N·m/s).

    With ``at_time`` set the cut ignores the speed and happens ``at_time`` s after push
    start (open loop)."""

    threshold: float  # m/s
    release_time: float  # s; 0 = a step to zero (the baselines)
    max_rate: float = math.inf  # N·m/s
    at_time: float | None = None  # s since push start: a time-based cut instead
    t_cut: float | None = None
    tau_cut: float = 0.0
    _duration: float = 0.0

    def reset(self) -> None:
        self.t_cut = None

    def ramp(self, t_since_cut: float) -> float:
        if self._duration <= 0.0:
            return 0.0
        return 1.0 - min_jerk(t_since_cut / self._duration)

    @property
    def end_time(self) -> float | None:
        """When the release ramp reaches zero (s since push start), once the cut happened."""
        return None if self.t_cut is None else self.t_cut + self._duration

    def duration(self, tau_cut: float) -> float:
        """The release ramp's duration (s) from ``tau_cut`` (N·m): 0 for a step."""
        # A minimum-jerk ramp's steepest slope is 1.875 * height / duration.
        return self.release_time and max(self.release_time, MIN_JERK_PEAK * tau_cut / self.max_rate)

    def _start(self, t_cut: float, tau_cut: float) -> None:
        self.t_cut, self.tau_cut = t_cut, tau_cut
        self._duration = self.duration(tau_cut)

    def apply(
        self,
        push: float,
        t: float,
        vz: float,
        az: float,
        dt: float,
        curve: Callable[[float], float] | None = None,
    ) -> float:
        """Torque for step ``[t, t+dt)`` given the un-cut push torque ``push`` (its value at
        the step's middle); ``curve(t)`` (N·m) is the un-cut torque at any time, so the
        release starts from the torque at the very cut time (else from ``push``): the ramp,
        and the jump, then move continuously with the cut instead of by the curve's rise over
        a step when the cut crosses a step boundary."""
        if self.t_cut is None:
            f: float | None
            if self.at_time is not None:
                f = max(0.0, (self.at_time - t) / dt)
                f = f if f < 1.0 else None
            else:
                f = cut_fraction(vz, az, self.threshold, dt)
            if f is None:
                return push
            self._start(t + f * dt, push if curve is None else curve(t + f * dt))
            after = self.tau_cut * self.ramp(0.5 * (1.0 - f) * dt)
            return f * push + (1.0 - f) * after
        return self.tau_cut * self.ramp(t + 0.5 * dt - self.t_cut)


@dataclass
class Spring:
    """The W-JBD virtual spring (N/m, m), clipped at the torque limit (N·m)."""

    stiffness: float
    rest_length: float
    limit: float
    name: str = "spring"

    def reset(self, holding_torque: float) -> None:
        pass

    def cut_time(self) -> float | None:
        """None: the spring pushes until the leg reaches its rest length, without a cut."""
        return None

    def release_end(self) -> float | None:
        """None: no release ramp."""
        return None

    def torque(self, t: float, vz: float, az: float, length: float, jac: float, dt: float) -> float:
        force = self.stiffness * max(0.0, self.rest_length - length)
        return min(self.limit, 0.5 * force * jac)


@dataclass
class Velocity:
    """Torque limit until the body reaches ``takeoff_speed`` (m/s), then a step to zero."""

    takeoff_speed: float
    limit: float
    name: str = "velocity"
    _cut: _Cut = field(init=False)

    def __post_init__(self) -> None:
        self._cut = _Cut(self.takeoff_speed, 0.0)

    def reset(self, holding_torque: float) -> None:
        self._cut.reset()

    def cut_time(self) -> float | None:
        """When the push was cut (s since push start), or None yet."""
        return self._cut.t_cut

    def release_end(self) -> float | None:
        """The cut time: the torque steps to zero there."""
        return self._cut.end_time

    def torque(self, t: float, vz: float, az: float, length: float, jac: float, dt: float) -> float:
        return self._cut.apply(self.limit, t, vz, az, dt)


@dataclass
class Sigmoid:
    """The paper's BOTP curve ``limit / (1 + exp(-10 a (t + t_s)))``, continuous at start.

    Args:
        steepness: ``a`` (1/s, scaled by 10 as the original: a in [2, 20]).
        takeoff_speed: body vertical speed (m/s) at which the push is released.
        limit: knee torque limit (N·m).
        release_time: shortest duration (s) of the smooth ramp to zero after the cut.
        max_rate: steepest torque slope (N·m/s) the release ramp may have.
    """

    steepness: float
    takeoff_speed: float
    limit: float
    release_time: float = 0.02
    max_rate: float = math.inf
    name: str = "sigmoid"
    _cut: _Cut = field(init=False)
    _t_shift: float = field(init=False, default=0.0)

    def __post_init__(self) -> None:
        self._cut = _Cut(self.takeoff_speed, self.release_time, self.max_rate)

    def cut_time(self) -> float | None:
        """When the push was cut (s since push start), or None yet."""
        return self._cut.t_cut

    def release_end(self) -> float | None:
        """Time (s since push start) the torque reaches zero after the cut, or None yet."""
        return self._cut.end_time

    def peak_rate(self) -> float:
        """Steepest slope (N·m/s) of the rising curve: ``limit * 10 a / 4``."""
        return self.limit * 10.0 * self.steepness / 4.0

    def reset(self, holding_torque: float) -> None:
        self._cut.reset()
        h = min(max(holding_torque, 1e-3 * self.limit), 0.999 * self.limit)
        self._t_shift = -math.log(self.limit / h - 1.0) / (10.0 * self.steepness)

    def curve(self, t: float) -> float:
        """The un-cut torque (N·m) at ``t`` s since push start."""
        x = -10.0 * self.steepness * (t + self._t_shift)
        return self.limit / (1.0 + math.exp(min(x, 700.0)))

    def torque(self, t: float, vz: float, az: float, length: float, jac: float, dt: float) -> float:
        return self._cut.apply(self.curve(t + 0.5 * dt), t, vz, az, dt, self.curve)


def pchip(xs: list[float], ys: list[float], x: float) -> float:
    """Monotone cubic (Fritsch-Carlson) interpolation; stays within the knots' range."""
    n = len(xs)
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    h = [xs[i + 1] - xs[i] for i in range(n - 1)]
    d = [(ys[i + 1] - ys[i]) / h[i] for i in range(n - 1)]
    m = [0.0] * n
    for i in range(1, n - 1):
        if d[i - 1] * d[i] > 0:
            w1, w2 = 2 * h[i] + h[i - 1], h[i] + 2 * h[i - 1]
            m[i] = (w1 + w2) / (w1 / d[i - 1] + w2 / d[i])
    m[0], m[-1] = 0.0, 0.0  # flat ends: the curve starts level with the holding torque
    i = 0
    while x > xs[i + 1]:
        i += 1
    t = (x - xs[i]) / h[i]
    h00, h10 = (1 + 2 * t) * (1 - t) ** 2, t * (1 - t) ** 2
    h01, h11 = t * t * (3 - 2 * t), t * t * (t - 1)
    return h00 * ys[i] + h10 * h[i] * m[i] + h01 * ys[i + 1] + h11 * h[i] * m[i + 1]


@dataclass
class Spline:
    """PCHIP through the holding torque at t=0 and ``knots`` (fractions of the limit) at
    ``duration * (1, 2, 3, 4) / 4``; held after; released at the speed cut by a smooth ramp.
    """

    knots: tuple[float, ...]
    duration: float  # s
    takeoff_speed: float  # m/s
    limit: float  # N·m
    release_time: float = 0.02
    max_rate: float = math.inf  # N·m/s, steepest slope of the release ramp
    name: str = "spline"
    _cut: _Cut = field(init=False)
    _xs: list[float] = field(init=False, default_factory=list)
    _ys: list[float] = field(init=False, default_factory=list)

    def __post_init__(self) -> None:
        self._cut = _Cut(self.takeoff_speed, self.release_time, self.max_rate)

    def reset(self, holding_torque: float) -> None:
        self._cut.reset()
        n = len(self.knots)
        self._xs = [self.duration * i / n for i in range(n + 1)]
        self._ys = [min(max(holding_torque, 0.0), self.limit)] + [
            self.limit * min(max(k, 0.0), 1.0) for k in self.knots
        ]

    def cut_time(self) -> float | None:
        """When the push was cut (s since push start), or None yet."""
        return self._cut.t_cut

    def release_end(self) -> float | None:
        """Time (s since push start) the torque reaches zero after the cut, or None yet."""
        return self._cut.end_time

    def curve(self, t: float) -> float:
        """The un-cut torque (N·m) at ``t`` s since push start."""
        return pchip(self._xs, self._ys, t)

    def torque(self, t: float, vz: float, az: float, length: float, jac: float, dt: float) -> float:
        return self._cut.apply(self.curve(t + 0.5 * dt), t, vz, az, dt, self.curve)


def cut_threshold(profile: PushProfile) -> float | None:
    """The body speed (m/s) ``profile``'s cut releases the push at; None without a cut (the
    spring)."""
    cut: _Cut | None = getattr(profile, "_cut", None)
    return None if cut is None else cut.threshold


def release_duration(profile: PushProfile, torque: float) -> float:
    """How long (s) ``profile``'s release ramp would take from ``torque`` (N·m): 0 for a step
    to zero or a profile without a cut (the spring)."""
    cut: _Cut | None = getattr(profile, "_cut", None)
    return 0.0 if cut is None else cut.duration(torque)


def cut_time(profile: PushProfile) -> float | None:
    """When ``profile``'s push was cut in its last push-off (s since push start), or None
    (no cut yet, or a profile without one: the spring)."""
    return profile.cut_time()


def open_loop(profile: PushProfile, at_time: float) -> PushProfile:
    """A copy of ``profile`` (velocity, sigmoid or spline) whose push is cut ``at_time`` s
    after push start, whatever the measured body speed; the release ramp is unchanged."""
    if getattr(profile, "_cut", None) is None:
        raise InputError(
            f"a {getattr(profile, 'name', type(profile).__name__)} profile has no "
            f"take-off cut to make open loop; valid: velocity, sigmoid, spline"
        )
    if not (math.isfinite(at_time) and at_time >= 0.0):
        raise InputError(f"an open-loop cut time must be a finite time >= 0 s, got {at_time!r}")
    out = copy.deepcopy(profile)
    cut: _Cut = getattr(out, "_cut")  # noqa: B009 -- every profile with a cut keeps it there
    cut.at_time = float(at_time)
    return out


PROFILES = ("sigmoid", "spline")  # the smooth, searchable families
ALL_PROFILES = ("spring", "velocity", *PROFILES)


def check_name(name: str) -> str:
    if name not in PROFILES:
        raise InputError(f"unknown profile {name!r}; valid profiles: {', '.join(PROFILES)}")
    return name
