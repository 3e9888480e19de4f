"""The wheels' balance: the LQR on the wheels and the yaw loop, around a moving reference. No MuJoCo.

:class:`WheelBalance` turns a state snapshot and the leg length into the two wheel torques:
on the ground the balance of :mod:`wheeljump.balance` about a speed reference
(:class:`~wheeljump.motion.SpeedTrajectory`) and its odometry position, in the air a hold of
the wheels' spin at the ground's speed.
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING

from wheeljump import balance
from wheeljump.commands import FREE_WHEELS
from wheeljump.drive import lag_factor
from wheeljump.motion import SpeedTrajectory

if TYPE_CHECKING:
    from wheeljump.jump_plan import ControllerConfig
    from wheeljump.robot import RobotSpec
    from wheeljump.sensors import State


class WheelBalance:
    """The wheels' balance and yaw loops around a moving odometry reference.

    With a drive delay or lag in the spec the balance is the discrete LQR on the
    delay-augmented model (:func:`balance.delay_gains`): its state holds the estimated
    lagged torque and the summed wheel commands still in the drives' queue, which
    :meth:`sent` records every control step (the controller calls it with what it sent).
    """

    def __init__(self, spec: RobotSpec, cfg: ControllerConfig) -> None:
        self.gains = balance.schedule(spec, cfg.balance)
        self.delay_steps = spec.delay_steps
        self._alpha = lag_factor(spec.sim.timestep, spec.actuators.torque_time_constant)
        method = cfg.balance.delay_compensation
        if method not in ("augmented", "predictor", "none"):
            raise ValueError(f"delay_compensation must be augmented, predictor or none, got {method!r}")
        self.delay_aware = (self.delay_steps > 0 or self._alpha != 1.0) and method != "none"
        self.delay_gains = (
            balance.delay_schedule(spec, self.delay_steps, self._alpha, cfg.balance)
            if self.delay_aware and method == "augmented"
            else None
        )
        self.model = balance.model_schedule(spec) if self.delay_aware and method == "predictor" else None
        self.pending: deque[float] = deque([0.0] * self.delay_steps)  # N·m, u_{k-d} .. u_{k-1}
        self.torque_estimate = 0.0  # N·m, the drives' summed wheel torque of the last step
        self.yaw_kp, self.yaw_kd = balance.yaw_gains(spec, cfg.balance)
        self.speed = SpeedTrajectory()  # m/s, the forward speed reference over time
        self._x0: float | None = None  # m, odometry at the speed reference's zero distance
        self.feedforward = balance.feedforward_schedule(spec)  # balance.Feedforward's numbers
        self.yaw_ref = 0.0  # rad
        self._radius = spec.wheel.radius  # m
        self._limit = spec.actuators.wheel_torque_limit  # N·m
        self._spin_gain = balance.wheel_spin_inertia(spec) / cfg.flight_spin_time  # N·m per rad/s

    def axle_position(self, s: State) -> float:
        """Wheel odometry: axle x (m) from the wheels' absolute angles."""
        ang = 0.0
        for i in (0, 1):
            ang += s.pitch + s.q_hip[i] + s.q_knee[i] + s.q_wheel[i]
        return self._radius * ang / 2

    def axle_speed(self, s: State) -> float:
        """Axle forward speed (m/s) from the wheels' absolute rates."""
        rate = 0.0
        for i in (0, 1):
            rate += s.pitch_rate + s.dq_hip[i] + s.dq_knee[i] + s.dq_wheel[i]
        return self._radius * rate / 2

    def anchor(self, s: State) -> None:
        """Put the position reference at the axle now (at the start and at touchdown)."""
        self._x0 = self.axle_position(s) - self.speed.distance(s.t)

    @property
    def anchored(self) -> bool:
        """The position reference is set (:meth:`anchor`)."""
        return self._x0 is not None

    def set_speed(self, trajectory: SpeedTrajectory) -> None:
        """Follow ``trajectory`` from now on (its start speed should be today's reference),
        the position reference continuous."""
        if self._x0 is not None:
            t = trajectory.t0
            self._x0 += self.speed.distance(t) - trajectory.distance(t)
        self.speed = trajectory

    def torques(self, s: State, length: float) -> tuple[float, float]:
        """(left, right) wheel torques (N·m) at leg length ``length`` (m): the LQR about the
        speed reference's motion (:class:`balance.Feedforward`: the lean, the wheels' path
        and the torque that follow it exactly on the linear model), once anchored."""
        assert self._x0 is not None, "anchor() puts the position reference"
        v_ref, a_ref, jerk, snap = self.speed.at(s.t)
        x_ref = self._x0 + self.speed.distance(s.t)
        lean = lean_rate = u_ff = 0.0
        if a_ref != 0.0 or jerk != 0.0 or snap != 0.0:  # the flat output's reference (balance)
            ff = self.feedforward.at(length)
            lean, lean_rate = ff[0] * a_ref, ff[0] * jerk
            x_ref -= ff[1] * lean
            v_ref -= ff[1] * lean_rate
            u_ff = ff[2] * a_ref + ff[3] * snap
        x = self.axle_position(s) - x_ref
        v = self.axle_speed(s) - v_ref
        pitch, pitch_rate = s.pitch - lean, s.pitch_rate - lean_rate
        if self.model is not None:  # the state when this command acts, from the linear model
            z = balance.predict(
                self.model.at(length),
                [x, pitch, v, pitch_rate],
                self.torque_estimate - u_ff,
                [c - u_ff for c in self.pending],
                self._alpha,
            )
            k = self.gains.at(length)
            u = u_ff - (k[0] * z[0] + k[1] * z[1] + k[2] * z[2] + k[3] * z[3])
        elif self.delay_gains is None:
            k = self.gains.at(length)
            u = u_ff - (k[0] * x + k[1] * pitch + k[2] * v + k[3] * pitch_rate)
        else:
            kz = self.delay_gains.at(length)
            u = u_ff - (kz[0] * x + kz[1] * pitch + kz[2] * v + kz[3] * pitch_rate)
            extra = [self.torque_estimate] if self._alpha != 1.0 else []
            for kj, zj in zip(kz[4:], extra + list(self.pending), strict=True):
                u -= kj * (zj - u_ff)
        d = -(self.yaw_kp * (s.yaw - self.yaw_ref) + self.yaw_kd * s.yaw_rate)
        lim = self._limit
        return min(max(u / 2 - d, -lim), lim), min(max(u / 2 + d, -lim), lim)

    def spin(self, s: State) -> tuple[float, float]:
        """(left, right) wheel torques (N·m) in flight: each wheel's rim speed held at the
        speed reference, so that it meets the ground at the ground's speed; free wheels
        (no torque) when the reference is standing still."""
        v_ref = self.speed.at(s.t)[0]
        if v_ref == 0.0:
            return FREE_WHEELS
        target = v_ref / self._radius  # rad/s, absolute wheel rate
        lim = self._limit
        out = []
        for i in (0, 1):
            rate = s.pitch_rate + s.dq_hip[i] + s.dq_knee[i] + s.dq_wheel[i]
            out.append(min(max(-self._spin_gain * (rate - target), -lim), lim))
        return out[0], out[1]

    def sent(self, total: float) -> None:
        """Record the summed wheel torque command (N·m) sent this step (delay-aware mode)."""
        pending = self.pending
        if pending:
            executed = pending.popleft()
            pending.append(total)
        else:
            executed = total
        self.torque_estimate += self._alpha * (executed - self.torque_estimate)


__all__ = ["WheelBalance"]
