"""Our drive commands as the moteus servo actions of Upkie's env (:mod:`wheeljump.upkie_plant`).

Each servo computes ``clamp(ff + kp kp_scale (q* - q) + kd kd_scale (dq* - dq))`` at every
1 ms substep; our command's gains become scales of the servo's own gains, its position,
velocity and feed-forward torque take Upkie's signs, and its torque limit is the spec's. The
servo has no slew limit: a slew-limited command is computed here on the last read's encoders
and sent as a pure feed-forward.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from wheeljump.commands import ACTUATORS
from wheeljump.drive import DriveCommand
from wheeljump.errors import InputError


class ServoCommands:
    """The env's action (one dict per joint), set from our commands each period.

    Args:
        signs: Upkie's joint of each of ours (:data:`ACTUATORS` order).
        maximum_torque: N·m, each servo's torque limit (:data:`ACTUATORS` order).
        servo_kp, servo_kd: the servos' own gains (N·m/rad, N·m·s/rad) the scales multiply.
        max_gain_scale: the env's largest gain scale.
        bounds: each servo's (position, velocity, feed-forward torque) ranges, Upkie's
            convention: the env's own (its URDF's limits).
        neutral: the env's neutral action (its keys per joint).
    """

    def __init__(
        self,
        signs: list[float],
        maximum_torque: list[float],
        servo_kp: float,
        servo_kd: float,
        max_gain_scale: float,
        bounds: list[tuple[tuple[float, float], ...]],
        neutral: dict[str, Any],
    ) -> None:
        if not (servo_kp > 0 and servo_kd > 0):
            raise InputError(
                "the Upkie plant needs the servos' gains: pass servo_kp and servo_kd (N·m/rad, N·m·s/rad)"
            )
        self.signs, self.maximum_torque, self.bounds = signs, maximum_torque, bounds
        self.servo_kp, self.servo_kd, self.max_gain_scale = servo_kp, servo_kd, max_gain_scale
        self.action = {name: dict(neutral[name]) for name in ACTUATORS}
        self.demand = [0.0] * len(ACTUATORS)  # N·m, the last host-side demand (slew-limited commands)

    def stop(self) -> None:
        """Every servo's loops off and no torque, within its limit (a reset)."""
        self.demand = [0.0] * len(ACTUATORS)
        for name, limit in zip(ACTUATORS, self.maximum_torque, strict=True):
            self.action[name].update(
                position=math.nan,
                velocity=0.0,
                feedforward_torque=0.0,
                kp_scale=0.0,
                kd_scale=0.0,
                maximum_torque=limit,
            )

    def set(
        self, commands: Sequence[DriveCommand], q: Sequence[float], dq: Sequence[float], period: float
    ) -> bool:
        """Set each servo's action from our ``commands`` (position NaN where ``kp`` is 0: the
        servo's position loop off), ``q`` and ``dq`` the last read's encoders (ours,
        :data:`ACTUATORS` order) and ``period`` (s) the slew's; True if a value was beyond the
        env's bounds and clamped to them (as the env would, without its warning each time).

        Raises:
            InputError: a gain is beyond what the servo expresses (``max_gain_scale`` times
                its own gain).
        """
        clamped = False
        for i, (name, cmd) in enumerate(zip(ACTUATORS, commands, strict=True)):
            position, velocity, torque, kp, kd, rate, offset = cmd
            action, s = self.action[name], self.signs[i]
            demand = torque + kp * (position - q[i]) + kd * (velocity - dq[i]) + offset  # N·m, ours
            if rate != math.inf:
                prev, step = self.demand[i], rate * period
                demand = min(max(demand, prev - step), prev + step)
                torque, kp, kd, offset = demand, 0.0, 0.0, 0.0
            self.demand[i] = demand
            kp_scale, kd_scale = kp / self.servo_kp, kd / self.servo_kd
            for gain, value, scale in (("kp", kp, kp_scale), ("kd", kd, kd_scale)):
                if scale > self.max_gain_scale:
                    servo = self.servo_kp if gain == "kp" else self.servo_kd
                    raise InputError(
                        f"{name}: {gain} {value:.4g} is beyond the servo's {self.max_gain_scale:g} x "
                        f"{servo:g} = {self.max_gain_scale * servo:.4g}"
                    )
            values = (s * position if kp else math.nan, s * velocity, s * (torque + offset))
            bounded = [
                min(max(v, lo), hi) if v == v else v
                for v, (lo, hi) in zip(values, self.bounds[i], strict=True)
            ]
            clamped = clamped or any(
                b != v for b, v in zip(bounded, values, strict=True) if v == v
            )  # NaN: none
            action["position"], action["velocity"], action["feedforward_torque"] = bounded
            action["kp_scale"], action["kd_scale"] = kp_scale, kd_scale
        return clamped


__all__ = ["ServoCommands"]
