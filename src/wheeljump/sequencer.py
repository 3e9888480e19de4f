"""The jump sequencer: when to squat, when to push, when the jump is over. No MuJoCo here.

A :class:`JumpSequencer` is called every control step, before the
controller, with the controller and the state it will see
(:func:`wheeljump.sim.run`'s hook): it starts the squat to the plan's take-off
posture after ``settle_time``, starts the push ``squat_time + hold_time`` later,
records the ``landed`` event once the robot has been calm on both wheels for
``balanced_for`` after touchdown, and ends the episode (returns True) when the
flight or the landing take too long or the robot has landed. Its thresholds
are the named fields of :class:`JumpTiming`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from wheeljump.trajectory import LANDING, STANCE

if TYPE_CHECKING:
    from wheeljump.controller import Controller, ControllerConfig, JumpPlan, State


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

    def __init__(self, plan: JumpPlan, cfg: ControllerConfig, timing: JumpTiming = JumpTiming()) -> None:
        self.plan, self.cfg, self.timing = plan, cfg, timing
        self.t_squat = cfg.settle_time  # s, the squat starts here
        self.t_push = self.t_squat + cfg.squat_time + cfg.hold_time  # s, the push here
        self._push_after = self.t_push - timing.time_tolerance  # s, the first push step's t
        self.squat_started = False
        self.calm_since: float | None = None  # s, start of the current calm spell

    @property
    def horizon(self) -> float:
        """The longest episode (s): push, the longest flight and the landing allowed."""
        tm = self.timing
        return self.t_push + tm.max_push + tm.max_flight + tm.after_touchdown

    def __call__(self, c: Controller, st: State) -> bool:
        """Act on ``c`` before its step at state ``st``; True ends the episode."""
        if not self.squat_started and st.t >= self.t_squat:
            c.set_height(self.plan.squat_length, st.t)
            self.squat_started = True
        ev, tm = c.events, self.timing
        if c.phase == STANCE and st.t >= self._push_after and "push_start" not in ev:
            c.start_push(self.plan, st)
        if "liftoff" in ev and "touchdown" not in ev:
            return st.t > ev["liftoff"] + tm.max_flight
        if c.phase != LANDING:
            return False
        if "landed" in ev:
            return st.t >= ev["landed"] + tm.settle_after_landed
        if self.calm(st):
            if self.calm_since is None:
                self.calm_since = st.t
            if st.t - self.calm_since >= tm.balanced_for:
                ev["landed"] = st.t
        else:
            self.calm_since = None
        return st.t > ev["touchdown"] + tm.after_touchdown

    def calm(self, st: State) -> bool:
        """Upright, nearly still in pitch, both wheels loaded."""
        tm, f = self.timing, self.cfg.touchdown_force
        return (
            abs(st.pitch) < tm.calm_pitch
            and abs(st.pitch_rate) < tm.calm_pitch_rate
            and st.wheel_force[0] > f
            and st.wheel_force[1] > f
        )
