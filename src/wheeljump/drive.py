"""Joint drives like the real ones: a command in, a torque out, at the physics rate. No MuJoCo.

Real servo drives (moteus, Unitree, T-motor) run the joint PD loop themselves at
kHz rates; the host sends each a :class:`DriveCommand` (position, velocity,
feed-forward torque, kp, kd) that arrives after the bus and host delay. A
:class:`Drives` is the six drives of one robot (ordered like the controller's
actuators); each physics step it

1. takes the command sent ``delay`` steps ago (a FIFO; the first command fills it),
2. computes ``torque + kp (position - q) + kd (velocity - dq)`` from the joint's
   *current* position ``q`` and speed ``dq`` (the drive's own fast loop),
3. limits its change to ``torque_rate_limit`` N·m/s from the last step's demand
   (the smooth plans' knee slew limit; ``inf``: none),
4. clamps it to the joint's peak torque and, in the direction of motion, to its
   torque-speed curve (:class:`~wheeljump.robot.TorqueSpeed`: the peak up to the
   derating speed, then linearly down to zero at the no-load speed),
5. passes it through a first-order lag of ``torque_time_constant`` s (the current
   loop), discretised exactly for a torque held over each step:
   ``tau += (1 - exp(-dt / T)) (demand - tau)``, settled on the first step's torque
   (the drives were on before the episode).

With no delay and no lag a drive is exactly the PD law and the clamps the
controller used to apply itself (same floating-point operations).
:func:`for_robot` makes the drives of a robot spec, each joint with its group's curve.
"""

from __future__ import annotations

import functools
import math
from collections import deque
from collections.abc import Callable, Sequence
from typing import NamedTuple, cast

from wheeljump.robot import RobotSpec, TorqueSpeed


class DriveCommand(NamedTuple):
    """One joint drive's command: ``torque + kp (position - q) + kd (velocity - dq)`` (N·m).

    The wheels take a pure torque (``kp = kd = 0``). ``torque_offset`` is a second
    feed-forward, added after the PD terms: ``(torque + kp (...) + kd (...)) + torque_offset``.
    The flight laws put the gravity feed-forward in ``torque`` and their change of it in
    ``torque_offset``, which keeps the floating-point order of the direct-torque controller
    (a zero-delay jump is bit-identical to it); a real host may send their sum.
    """

    position: float = 0.0  # rad
    velocity: float = 0.0  # rad/s
    torque: float = 0.0  # N·m, feed-forward
    kp: float = 0.0  # N·m/rad
    kd: float = 0.0  # N·m·s/rad
    torque_rate_limit: float = math.inf  # N·m/s, slew limit of the demanded torque
    torque_offset: float = 0.0  # N·m, added after the PD terms (see below)


# All seven fields of a command, in order
CommandFields = tuple[float, float, float, float, float, float, float]

#: ``new_command((position, velocity, torque, kp, kd, torque_rate_limit, torque_offset))``:
#: the :class:`DriveCommand` of all seven fields, in order. The same command as the
#: constructor's, built in C (the constructor is a Python call); the control loop
#: builds six commands a step with it.
new_command = cast(Callable[[CommandFields], DriveCommand], functools.partial(tuple.__new__, DriveCommand))


def torque_command(torque: float) -> DriveCommand:
    """A pure torque command (N·m)."""
    return new_command((0.0, 0.0, torque, 0.0, 0.0, math.inf, 0.0))


def lag_factor(timestep: float, time_constant: float) -> float:
    """The first-order lag's per-step factor ``1 - exp(-dt / T)`` (1: no lag)."""
    return 1.0 - math.exp(-timestep / time_constant) if time_constant > 0.0 else 1.0


class Drives:
    """The drives of ``len(limits)`` joints.

    Args:
        timestep: the physics step (s), the drives' loop period.
        limits: each joint's torque-speed curve, or its torque limit (N·m), then derated
            linearly from zero speed to ``speed_limit`` where ``derated`` says so.
        derated: for torque limits given as numbers, whether each is derated with speed
            (None: none is).
        speed_limit: joint speed (rad/s) where a derated torque limit reaches zero
            (``inf``: none).
        delay_steps: command delay in physics steps (>= 0).
        time_constant: the produced torque's first-order lag (s, 0: none).
    """

    def __init__(
        self,
        timestep: float,
        limits: Sequence[float | TorqueSpeed],
        derated: Sequence[bool] | None = None,
        speed_limit: float = math.inf,
        delay_steps: int = 0,
        time_constant: float = 0.0,
    ) -> None:
        if delay_steps < 0:
            raise ValueError(f"delay_steps must be >= 0, got {delay_steps}")
        derated = [False] * len(limits) if derated is None else list(derated)
        self.curves = [
            lim if isinstance(lim, TorqueSpeed) else TorqueSpeed(lim, 0.0, speed_limit if der else math.inf)
            for lim, der in zip(limits, derated, strict=True)
        ]
        self.dt = timestep
        self.limits = [c.peak_torque for c in self.curves]  # N·m, the clamp of each joint
        self.delay_steps = delay_steps
        self.time_constant = time_constant
        self._alpha = lag_factor(timestep, time_constant)
        self._fifo: deque[Sequence[DriveCommand]] = deque()
        n = len(self.limits)
        self.demand = [0.0] * n  # N·m, the last step's demanded torques (after the slew limit)
        self.commanded = [0.0] * n  # N·m, the same within the torque limits (recorded)
        self.torque = [0.0] * n  # N·m, the produced torques (after limits and lag)
        self._settled = False  # the lag starts settled on the first command's torque
        # Per joint, fixed for the episode: (peak torque, derated with speed?, derating
        # speed, span from it to the no-load speed). Derated where the no-load speed is
        # finite (the usual case: no joint is).
        self._joints = [
            (c.peak_torque, c.no_load_speed != math.inf, c.derate_speed, c.no_load_speed - c.derate_speed)
            for c in self.curves
        ]
        #: whether any joint's torque depends on its speed (then :meth:`step` wants the speeds)
        self.derates = any(der for _, der, _, _ in self._joints)
        # The usual drives: no derated joint and no lag (a delay is only the FIFO). Their
        # step is the PD law, the slew limit and the torque limit alone.
        self._plain = self._alpha == 1.0 and not self.derates

    def step(
        self,
        commands: Sequence[DriveCommand],
        q: Sequence[float],
        dq: Sequence[float],
        speed: Sequence[float] | None = None,
    ) -> list[float]:
        """Torques (N·m) to apply over this step, given the commands sent now, the joints'
        measured positions ``q`` (rad) and speeds ``dq`` (rad/s, the PD loop's), and the
        speeds the torque-speed envelope sees (rad/s; None: ``dq``)."""
        if self.delay_steps:
            fifo = self._fifo
            if not fifo:
                fifo.extend([commands] * self.delay_steps)
            fifo.append(commands)
            commands = fifo.popleft()
        demand, commanded, out, dt = self.demand, self.commanded, self.torque, self.dt
        # Each clamp ``min(max(tau, lo), hi)`` is written as two comparisons: the same
        # result (NaN and signed zeros included), without two calls per joint and step.
        if self._plain:  # the loop below without the envelope and the lag (the same operations)
            limits = self.limits
            for i, (position, velocity, tau, kp, kd, rate, offset) in enumerate(commands):
                if kp or kd:
                    tau = tau + kp * (position - q[i]) + kd * (velocity - dq[i])
                if offset:
                    tau = tau + offset
                if rate != math.inf:
                    step, prev = rate * dt, demand[i]
                    if tau < prev - step:
                        tau = prev - step
                    if tau > prev + step:
                        tau = prev + step
                demand[i] = tau
                lim = limits[i]
                if tau < -lim:
                    tau = -lim
                if tau > lim:
                    tau = lim
                commanded[i] = out[i] = tau
            return out.copy()
        alpha = self._alpha if self._settled else 1.0  # the lag's first step: settled on it
        for i, ((position, velocity, tau, kp, kd, rate, offset), (lim, derated, w_derate, span)) in enumerate(
            zip(commands, self._joints, strict=True)
        ):
            if kp or kd:
                tau = tau + kp * (position - q[i]) + kd * (velocity - dq[i])
            if offset:
                tau = tau + offset
            if rate != math.inf:  # the slew limit around the last step's demand
                step, prev = rate * dt, demand[i]
                if tau < prev - step:
                    tau = prev - step
                if tau > prev + step:
                    tau = prev + step
            demand[i] = tau
            lo, hi = -lim, lim
            if tau < lo:
                tau = lo
            if tau > hi:
                tau = hi
            commanded[i] = tau
            if derated:  # the torque-speed curve, in the direction of motion (within the
                # peak: clamping to it first changes nothing); as TorqueSpeed.available
                w = dq[i] if speed is None else speed[i]
                a = abs(w)
                avail = lim if a <= w_derate else lim * max(0.0, 1.0 - (a - w_derate) / span)
                if w > 0:
                    hi = avail
                elif w < 0:
                    lo = -avail
                if tau < lo:
                    tau = lo
                if tau > hi:
                    tau = hi
            if alpha != 1.0:
                tau = out[i] + alpha * (tau - out[i])
            out[i] = tau
        self._settled = True
        return out.copy()


def for_robot(spec: RobotSpec, groups: Sequence[str], extra_delay_steps: int = 0) -> Drives:
    """The drives of ``spec``'s joints, one per entry of ``groups`` (``"hip"``, ``"knee"``,
    ``"wheel"``): each with its group's torque-speed curve, the spec's command delay (plus
    ``extra_delay_steps``) and torque lag."""
    act = spec.actuators
    return Drives(
        spec.sim.timestep,
        [act.torque_speed(group) for group in groups],
        delay_steps=spec.delay_steps + extra_delay_steps,
        time_constant=act.torque_time_constant,
    )
