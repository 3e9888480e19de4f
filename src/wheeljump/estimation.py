"""What the controller knows beyond its sensors: the legs' load, and the state a command meets.

:class:`LegLoad` is the weight each leg carries and the knee's reduced mass (from the spec).
:class:`WeightEstimate` is the robot's weight as measured standing (the wheels' ground force),
:class:`PushMomentum` the CoM's speed in the push (the ground's impulse over that weight) and
:class:`ApexEstimate` the CoM's flight and the wheels' apex it gives.
:class:`CommandTiming` is the drives' known delay and lag (``[actuators] motor_delay``,
``torque_time_constant``): when a command sent now acts, and the push-off state predicted to
then. With no delay and no lag the predictions are the measured state. No MuJoCo here.
"""

from __future__ import annotations

import functools
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from wheeljump import kinematics
from wheeljump.robot import RobotSpec

if TYPE_CHECKING:
    from wheeljump.sensors import State


class LegLoad:
    """What each leg carries: the weight above its axle and the knee's reduced mass."""

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        lg, wh = spec.leg, spec.wheel
        # Weight each leg carries above its axle (N): everything but wheel, axle mass and calf.
        self.weight = (spec.total_mass - 2 * (wh.mass + wh.axle_mass + lg.calf_mass)) * spec.gravity / 2
        lower = lg.calf_mass + wh.mass + wh.axle_mass  # kg below the knee, per leg
        upper = (spec.total_mass - 2 * lower) / 2  # kg above it, per leg
        self.reduced_mass = upper * lower / (upper + lower)  # kg

    def gravity_knee_torque(self, q_knee: float) -> float:
        """Knee torque that carries the robot's weight statically (N·m, negative)."""
        return self.weight * kinematics.dlength_dknee(self.spec, q_knee)


@functools.lru_cache(maxsize=16)
def com_height_table(spec: RobotSpec, n: int = 241) -> tuple[np.ndarray, np.ndarray]:
    """(leg lengths m, :func:`kinematics.com_height` m) over the leg's range, for ``np.interp``."""
    lengths = np.linspace(spec.leg.min_length, 0.99 * spec.max_length, n)
    return lengths, np.array([kinematics.com_height(spec, x) for x in lengths])


class ApexEstimate:
    """The CoM's flight, measured from the push and flight, and the wheels' apex it gives.

    The axle's height is reset to the wheel radius at every step with a wheel on the ground
    and integrated in the air from the body's speed less the leg's extension rate (squat
    posture: the axle under the hip), a kinematic sum free of the robot's masses. In the
    air the CoM is ballistic: the body's speed ``v`` plus ``g t`` is the CoM's (constant)
    plus ``k`` times the leg's extension rate, ``k`` the share of the leg's motion the body
    takes (one minus the slope of :func:`kinematics.com_height`). A least-squares line
    through the airborne steps gives both, from the robot's own motion rather than the
    spec's masses, with the sensors' noise averaged out (the spec's slope while the leg
    barely moves). The wheels' apex is the highest the lowest wheel point gets on that
    parabola while the leg follows a tuck (:meth:`wheel_apex`), the tuck lifting the wheels
    by the measured share of the CoM's height change. Two apexes predicted alike (a plan's
    on the nominal robot, and this robot's) differ by what this robot's lift-off adds or
    lacks.

    The leg's rate comes from the spec's link lengths. In the push, with the wheels on the
    ground, the body rises as fast as the leg really extends: the body's speed per unit of
    that rate (:meth:`push_ratio`, least squares over the push's steps) measures the links,
    and against the nominal robot's own (``nominal_ratio``, the plan's ``push_rate_ratio``)
    it scales the leg's rate and lift in the air: a robot whose links are a few per cent
    longer or shorter than the spec's then predicts its own apex (links alone, 150 robots
    at 0.3 m: p95 |height error| 0.9 % -> 0.2 %). Without a nominal ratio the scale is 1.
    """

    min_rate_spread = 0.05  # m/s, of the extension rates below which the spec's slope is used
    min_push_rate = 0.1  # m/s, of the leg's extension below which a push step does not count
    horizon = 1.0  # s, the flight searched for the wheels' apex

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        self.dt = spec.sim.timestep  # s
        self.axle_height = spec.wheel.radius  # m above the ground
        self.length = 0.0  # m, the leg length of the last step
        self._sums = np.zeros(6)  # n, rate, speed, rate^2, rate * speed, length (airborne)
        self._table = com_height_table(spec)
        self._push = np.zeros(2)  # body speed * rate, rate^2 (m^2/s^2) over the push's steps
        self._push_ratio: float | None = None  # the push's, fixed at the first airborne step
        self.nominal_ratio: float | None = None  # the nominal robot's (None: no scale)
        self.rate_scale = 1.0  # this robot's push ratio over the nominal one

    def com_height(self, length: float | np.ndarray) -> float | np.ndarray:
        """The CoM's height (m) above the axle at leg length ``length`` (m), from the spec."""
        return np.interp(length, *self._table)

    def spec_slope(self, length: float) -> float:
        """d com_height / d length at ``length`` (m), from the spec."""
        h = 1e-4  # m
        return float(self.com_height(length + h) - self.com_height(length - h)) / (2 * h)

    def add(self, t: float, body_vz: float, length: float, rate: float, on_ground: bool) -> None:
        """One step at ``t`` (s): the body rising at ``body_vz`` (m/s), leg length ``length``
        (m) extending at ``rate`` (m/s), a wheel on the ground or not."""
        self.length = length
        if on_ground:
            if self._push_ratio is None and rate > self.min_push_rate:
                self._push += (body_vz * rate, rate * rate)
            self.axle_height = self.spec.wheel.radius
            self._sums[:] = 0.0
            return
        if self._push_ratio is None and self._push[1] > 0.0:  # the first step in the air
            self._push_ratio = float(self._push[0] / self._push[1])
            if self.nominal_ratio is not None:
                self.rate_scale = self._push_ratio / self.nominal_ratio
        self.axle_height += (body_vz - self.rate_scale * rate) * self.dt
        y = body_vz + self.spec.gravity * t
        self._sums += (1.0, rate, y, rate * rate, rate * y, length)

    def fit(self) -> tuple[float, float] | None:
        """(the CoM's speed plus ``g t`` m/s, the body's share ``k`` of the leg's motion),
        or None before an airborne step."""
        n, sx, sy, sxx, sxy, sl = (float(x) for x in self._sums)
        if n < 1:
            return None
        var = sxx / n - (sx / n) ** 2
        if n >= 3 and var > self.min_rate_spread**2:
            k = (sxy / n - sx * sy / n**2) / var
        else:
            k = 1.0 - self.spec_slope(sl / n)
        return sy / n - k * sx / n, k

    def push_ratio(self) -> float | None:
        """The body's speed per unit of the leg's extension rate (from the spec's links) in
        the push, or None before the first airborne step after one."""
        return self._push_ratio

    def share(self) -> float | None:
        """The measured slope of the CoM's height over the leg length over the spec's (1 for
        the nominal robot's masses), or None before an airborne step."""
        fit = self.fit()
        if fit is None:
            return None
        return (1.0 - fit[1]) / max(self.spec_slope(self._sums[5] / self._sums[0]), 1e-6)

    def com_speed(self, t: float) -> float | None:
        """The CoM's vertical speed (m/s) at ``t`` (s), or None before an airborne step."""
        fit = self.fit()
        return None if fit is None else fit[0] - self.spec.gravity * t

    def wheel_heights(self, t: float, times: np.ndarray, lengths: np.ndarray) -> np.ndarray | None:
        """The lowest wheel point's height (m) ``times`` s after ``t`` (s, the last step) if
        the leg then has ``lengths`` (m), or None before an airborne step."""
        share, v = self.share(), self.com_speed(t)
        if share is None or v is None:
            return None
        g = self.spec.gravity
        lift = self.rate_scale * share * (self.com_height(lengths) - self.com_height(self.length))
        return self.axle_height - self.spec.wheel.radius + v * times - 0.5 * g * times * times - lift

    def wheel_apex(self, t: float, lengths: Callable[[np.ndarray], np.ndarray]) -> float | None:
        """The wheels' apex (m, lowest wheel point above the ground) if from ``t`` (s) the leg
        length follows ``lengths`` (times s -> lengths m), or None before the flight."""
        times = np.arange(0.0, self.horizon, self.dt)
        heights = self.wheel_heights(t, times, lengths(t + times))
        return None if heights is None else float(np.max(heights))


class WeightEstimate:
    """The robot's weight as measured standing, against the spec's.

    The legs' load (the knees' torques through the legs' Jacobian plus the spec's legs below
    the knees, :attr:`~wheeljump.state_estimation.Estimate.legs_load`), what the wheels press
    on the ground, summed over the stance before a push: over any interval that starts and
    ends at rest the ground's impulse is the weight's (the CoM's vertical momentum is back to
    zero), so the mean load is the weight, whatever the squat and the balance did in between.
    The IMU alone cannot weigh the robot (its momentum balance holds the spec's masses). A
    robot heavier or lighter than its spec (a payload, a battery) then lands with the force its
    own mass needs, and its estimator weighs on it (``StateEstimator.weigh``).
    """

    def __init__(self, spec: RobotSpec) -> None:
        self.spec_weight = spec.total_mass * spec.gravity  # N
        self._impulse = 0.0  # N·s
        self._time = 0.0  # s

    def add(self, load: float, dt: float) -> None:
        """Add one control step (``dt`` s) of standing with the legs holding ``load`` (N)."""
        self._impulse += load * dt
        self._time += dt

    def ratio(self) -> float:
        """Measured weight over the spec's; 1 before any standing was measured."""
        if self._time <= 0.0 or self._impulse <= 0.0:
            return 1.0
        return self._impulse / self._time / self.spec_weight

    def measured(self) -> float:
        """The measured weight (N); the spec's before any standing was measured."""
        return self.ratio() * self.spec_weight


class PushMomentum:
    """The CoM's vertical speed in the push, from the ground's impulse.

    From rest at the push start, the wheels' ground force (estimated) less the weight measured
    standing (:class:`WeightEstimate`) is the whole robot's rate of vertical momentum: its
    integral over the mass is the CoM's speed, whatever the masses and their split between
    the body and the legs. The body's speed is not: at the same body speed, a robot whose legs
    are heavier than its spec's (or its body lighter) carries less momentum, and its jump is
    low (on the default robot at 0.4 m, an 18 % lighter body and 11 % heavier legs: -21 %).
    """

    def __init__(self, weight: float, gravity: float) -> None:
        self.weight = weight  # N
        self.mass = weight / gravity  # kg
        self.speed = 0.0  # m/s, the CoM's, from the push start to the last step
        self.acceleration = 0.0  # m/s^2, the CoM's over the last step

    def step(self, ground_force: float, dt: float, lead: float) -> float:
        """Add one push step (``dt`` s) on both wheels' ``ground_force`` (N); the CoM's speed
        (m/s) predicted ``lead`` s ahead of this step (from its measured acceleration)."""
        self.acceleration = (ground_force - self.weight) / self.mass
        predicted = self.speed + self.acceleration * lead
        self.speed += self.acceleration * dt
        return predicted


class CommandTiming:
    """The drives' known delay: what a command sent now meets when it acts.

    A command acts from ``command_delay`` s after it is sent; a torque cut's effect lasts
    ``cut_lead`` s more (the delay and the lag's time constant). The push-off reads the
    state predicted to then, including the push torques still queued in the drives (the
    push law keeps those it sent, :meth:`push_queue`).
    """

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        self.dt = spec.sim.timestep  # s, control period
        self.command_delay = spec.delay_steps * self.dt  # s
        self.cut_lead = self.command_delay + spec.actuators.torque_time_constant  # s
        self._prev_vz = 0.0  # m/s, body vertical speed of the last step

    def vertical_acceleration(self, body_vz: float) -> float:
        """Body vertical acceleration (m/s², from the last step's speed ``body_vz`` m/s); call
        once a step."""
        az = (body_vz - self._prev_vz) / self.dt
        self._prev_vz = body_vz
        return az

    def reference(self, t: float) -> float:
        """The time (s) a reference should be read at for a command sent at ``t``: when the
        command will act (``t + command_delay``)."""
        return t + self.command_delay

    def push_queue(self, torque: float) -> deque[float]:
        """The push torques (N·m) sent in the last delay + 1 steps, oldest first (the last
        one applied, then those still queued in the drives), for a push that starts from
        ``torque`` (N·m, the push torque already applied and queued)."""
        n = self.spec.delay_steps + 1
        return deque([torque] * n, maxlen=n)

    def queued_speed_gain(self, q_knee: float, sent: deque[float]) -> float:
        """Body speed (m/s) the push torques queued in the drives (``sent``,
        :meth:`push_queue`) add beyond the measured acceleration: their excess over the last
        applied one, two knees on the lifted mass."""
        if len(sent) < 2:
            return 0.0
        last = sent[0]
        excess = sum(sent) - len(sent) * last  # N·m, summed over the queued steps
        jac = -kinematics.dlength_dknee(self.spec, q_knee)  # m/rad
        return 2.0 * excess / (jac * self.spec.lifted_mass) * self.dt

    def push_state(self, s: State, body_vz: float, az: float, sent: deque[float]) -> tuple[float, float]:
        """(mean knee angle rad, body vertical speed m/s) when a push command acts,
        ``cut_lead`` s ahead (the measured knees and the estimated ``body_vz`` m/s without
        delay or lag); ``sent``: the push torques sent (:meth:`push_queue`)."""
        q_knee = 0.5 * (s.q_knee[0] + s.q_knee[1])
        lead = self.cut_lead
        if not lead:
            return q_knee, body_vz
        q_knee += 0.5 * (s.dq_knee[0] + s.dq_knee[1]) * lead
        return q_knee, body_vz + az * lead + self.queued_speed_gain(q_knee, sent)

    def hip_state(self, s: State) -> tuple[float, list[float]]:
        """(pitch rad, knee angles rad) predicted to when a command sent now acts."""
        delay = self.command_delay
        if not delay:
            return s.pitch, list(s.q_knee)
        knees = [qk + dqk * delay for qk, dqk in zip(s.q_knee, s.dq_knee, strict=True)]
        return s.pitch + s.pitch_rate * delay, knees
