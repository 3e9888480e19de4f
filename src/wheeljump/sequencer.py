"""The jump sequencer: when to squat, when to push, when the jump is over. No MuJoCo here.

A :class:`JumpSequencer` is called every control step, before the
controller, with the controller and the state it will see
(:func:`wheeljump.sim.run`'s hook): it starts the squat to the plan's take-off
posture after ``settle_time``, starts the push ``squat_time + hold_time`` later,
records the ``landed`` event once the robot has been calm on both wheels for
``balanced_for`` after touchdown, and ends the episode (returns True) when the
flight or the landing take too long or the robot has landed. Its thresholds
are the named fields of :class:`JumpTiming`.

The wheels' contact it reads is the controller's estimate of the last step
(:attr:`~wheeljump.controller.Controller.estimate`). The push starts only with a wheel on
the ground (not both of them below the lift-off threshold,
:class:`~wheeljump.contact.ContactThresholds`): wheels off the ground at the push time are a
hop in the squat, not the push's to lift. A hop before the push (the controller's ``hop``
event: both wheels off the ground for the config's ``contact_dwell_time``,
:mod:`controller`) is a fault: no push follows, and the episode ends at the first step from
the push time on with a wheel on the ground: the whole hop is recorded
(:func:`wheeljump.metrics.squat_hop`), and what the stance does after it (a fall, a
recovery) until the push would have started.

A rolling jump (a :class:`~wheeljump.moving.RunUp`) speeds up along its speed change
from ``settle_time`` and squats meanwhile (from ``settle_time``, as in place); it pushes
once squatted, held and at the end speed or, with a take-off point (``push_at``), from
then on when the wheels' odometry (from the start) reaches the point, moved back by the
measured speed's excess over the planned one times ``speed_lead`` (the push-to-apex time).
After a faster approach than the roll's, its ``roll_on`` speed change starts at the touchdown.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from wheeljump.contact import airborne
from wheeljump.trajectory import LANDING, STANCE

if TYPE_CHECKING:
    from wheeljump.controller import Controller
    from wheeljump.jump_plan import ControllerConfig, JumpPlan
    from wheeljump.moving import RunUp
    from wheeljump.sensors import State


@dataclass(frozen=True)
class JumpTiming:
    """How long a jump episode may run, and when a landing counts as balanced."""

    after_touchdown: float = 2.0  # s: `landed` must happen within this
    max_flight: float = 1.5  # s: no touchdown by then ends the episode
    balanced_for: float = 0.2  # s of calm before `landed`
    settle_after_landed: float = 0.0  # s recorded after `landed`
    calm_pitch: float = 0.05  # rad: calm means |pitch| below this ...
    calm_pitch_rate: float = 0.3  # rad/s: ... and |pitch rate| below this, both wheels loaded
    max_push: float = 0.5  # s from push start to lift-off the episode's horizon allows
    time_tolerance: float = 1e-9  # s: a step this close to the push time starts the push


class JumpSequencer:
    """The sequence of one jump: squat, push, then wait for the landing."""

    def __init__(
        self,
        plan: JumpPlan,
        cfg: ControllerConfig,
        timing: JumpTiming = JumpTiming(),
        run_up: RunUp | None = None,
    ) -> None:
        self.plan, self.cfg, self.timing, self.run_up = plan, cfg, timing, run_up
        self.t_squat = cfg.settle_time  # s, the squat starts here (a time trigger)
        self._ready_time = cfg.squat_time + cfg.hold_time  # s from the squat's start to the push
        self.t_push_at_the_latest = 0.0  # s, an estimate of the push start (the horizon's)
        if run_up is not None:  # squat while speeding up; push once squatted, held, at speed
            ramp = run_up.speed
            self.t_push_at_the_latest = (
                max(ramp.t_end, cfg.settle_time + self._ready_time) + run_up.roll_after
            )
            if run_up.push_at is not None and ramp.end != 0.0:
                self.t_push_at_the_latest += max(0.0, (run_up.push_at - ramp.distance(ramp.t_end)) / ramp.end)
        self.t_push = self.t_squat + self._ready_time  # s, the push here (a time trigger)
        if run_up is not None:
            self.t_push = max(self.t_push, run_up.speed.t_end) + (
                run_up.roll_after if run_up.push_at is None else 0.0
            )
        self._push_after = self.t_push - timing.time_tolerance  # s, the first push step's t
        self.squat_started = False
        self.speed_set = False
        self._odometry0: float | None = None  # m, the axle's odometry at the first step
        self.push_travel: float | None = None  # m, the odometry's travel at the push start
        self.ramp_end_travel: float | None = None  # m, the odometry's travel at the speed's end
        self.push_speed: float | None = None  # m/s, the odometry's speed at the push start
        self.calm_since: float | None = None  # s, start of the current calm spell
        self.rolled_on = False  # the run-up's roll_on speed change set

    @property
    def horizon(self) -> float:
        """The longest episode (s): push, the longest flight and the landing allowed."""
        tm = self.timing
        t_push = max(self.t_push, self.t_push_at_the_latest)
        return t_push + tm.max_push + tm.max_flight + tm.after_touchdown + tm.settle_after_landed

    def _travel(self, c: Controller, st: State) -> float:
        """m the axle has rolled since the start (odometry)."""
        x = c.wheels.axle_position(st)
        if self._odometry0 is None:
            self._odometry0 = x
        return x - self._odometry0

    def _start(self, c: Controller, st: State) -> None:
        """Speed up, squat and push at their time (or take-off point)."""
        run_up = self.run_up
        if run_up is not None and not self.speed_set and st.t >= self.cfg.settle_time:
            c.wheels.set_speed(run_up.speed)
            self.speed_set = True
        if not self.squat_started and st.t >= self.t_squat:
            c.set_height(self.plan.squat_length, st.t)
            self.squat_started = True
        if not self.squat_started or c.phase != STANCE or "push_start" in c.events:
            return
        at_point = run_up is None or run_up.push_at is None
        if run_up is not None and run_up.push_at is not None:
            planned = run_up.speed.end if run_up.lead_speed is None else run_up.lead_speed
            lead = (c.wheels.axle_speed(st) - planned) * run_up.speed_lead
            at_point = self._travel(c, st) + lead >= run_up.push_at
        if st.t >= self._push_after and at_point and not airborne(c) and "hop" not in c.events:
            c.start_push(self.plan, st)
        if "push_start" in c.events and self.push_travel is None and run_up is not None:
            self.push_travel = self._travel(c, st)
            self.push_speed = c.wheels.axle_speed(st)

    def __call__(self, c: Controller, st: State) -> bool:
        """Act on ``c`` before its step at state ``st``; True ends the episode."""
        if self.run_up is not None:
            travel = self._travel(c, st)
            if self.ramp_end_travel is None and st.t >= self.run_up.speed.t_end:
                self.ramp_end_travel = travel
        self._start(c, st)
        ev, tm = c.events, self.timing
        if "hop" in ev and "push_start" not in ev:  # a fault: no push, then the end
            return st.t >= self._push_after and not airborne(c)
        roll_on = None if self.run_up is None else self.run_up.roll_on
        if roll_on is not None and "touchdown" in ev and not self.rolled_on:
            # back to the roll's speed after a faster approach, from the touchdown's anchor on
            c.wheels.set_speed(replace(roll_on, t0=ev["touchdown"] + roll_on.t0))
            self.rolled_on = True
        if "liftoff" in ev and "touchdown" not in ev:
            return st.t > ev["liftoff"] + tm.max_flight
        if c.phase != LANDING:
            return False
        if "landed" in ev:
            return st.t >= ev["landed"] + tm.settle_after_landed
        if self.calm(c, st):
            if self.calm_since is None:
                self.calm_since = st.t
            if st.t - self.calm_since >= tm.balanced_for:
                ev["landed"] = st.t
        else:
            self.calm_since = None
        return st.t > ev["touchdown"] + tm.after_touchdown

    def calm(self, c: Controller, st: State) -> bool:
        """Upright, nearly still in pitch, both wheels loaded (``c``'s estimate)."""
        tm, f, (f0, f1) = self.timing, c.thresholds.touchdown, c.estimate.wheel_force
        return abs(st.pitch) < tm.calm_pitch and abs(st.pitch_rate) < tm.calm_pitch_rate and f0 > f and f1 > f
