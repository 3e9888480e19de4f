"""The wheels' contact as the controller reads it from its estimates. No MuJoCo here.

Each wheel's estimated ground force (:class:`~wheeljump.state_estimation.StateEstimator`) is
compared with two thresholds, shares of the robot's weight (:class:`ContactThresholds`): below
the first both wheels are off the ground (:func:`airborne`), above the second a wheel is on it.
:class:`ContactSpells` keeps the current spells by their first instants, and
:class:`ContactEvents` reads the lift-off's confirmation, the touchdown and a hop before the
push from them (the rules are the controller's, :mod:`wheeljump.controller`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from wheeljump.trajectory import PUSH, STANCE

if TYPE_CHECKING:
    from wheeljump.jump_plan import ControllerConfig
    from wheeljump.laws import LawContext
    from wheeljump.robot import RobotSpec
    from wheeljump.sensors import State
    from wheeljump.state_estimation import Estimate


@dataclass(frozen=True)
class ContactThresholds:
    """Each wheel's estimated ground force (N) below which it is off the ground and above which
    it is on it (between them: neither, the spell under way goes on)."""

    liftoff: float  # N
    touchdown: float  # N

    @classmethod
    def of(cls, spec: RobotSpec, cfg: ControllerConfig) -> ContactThresholds:
        """The config's shares of the spec's weight."""
        weight = spec.total_mass * spec.gravity  # N
        return cls(cfg.liftoff_weight_share * weight, cfg.touchdown_weight_share * weight)


def contact_forces(c: LawContext) -> tuple[float, float]:
    """N, each wheel's ground force as the contact reads it: the estimate's, and in the stance,
    where the legs' drives hold them stiff, no more than the leg's static force (so a robot
    lifted off its wheels reads off the ground, which the momentum balance alone cannot tell)."""
    (f0, f1), (l0, l1) = c.estimate.wheel_force, c.estimate.leg_loads
    return (min(f0, l0), min(f1, l1)) if c.phase == STANCE else (f0, f1)


def airborne(c: LawContext) -> bool:
    """Both wheels' ground forces (:func:`contact_forces`) below the lift-off threshold now."""
    f, (f0, f1) = c.thresholds.liftoff, contact_forces(c)
    return f0 < f and f1 < f


@dataclass
class ContactSpells:
    """The wheels' current spells by their first instants (None: not in one): both off the
    ground (both estimated forces below the lift-off threshold), a wheel on it (one above the
    touchdown threshold, :class:`ContactThresholds`).
    One off the ground begins only after they were on it: a robot set down on the floor reads
    no force for its first steps, before its contacts form, and has left nothing."""

    off_since: float | None = None  # s, first instant of the current spell with both wheels off
    on_since: float | None = None  # s, first instant of the current spell with a wheel loaded
    grounded: bool = False  # a wheel was on the ground (not airborne) at an instant so far

    def update(self, t: float, forces: tuple[float, float], thresholds: ContactThresholds) -> None:
        """Take the wheels' ground ``forces`` (N) of the instant ``t`` (s; the estimate's, which
        may lag the sensors' read): a spell goes on, begins or ends."""
        f0, f1 = forces
        off = f0 < thresholds.liftoff and f1 < thresholds.liftoff
        self.grounded = self.grounded or not off
        since = t if self.off_since is None else self.off_since
        self.off_since = since if off and self.grounded else None
        on = f0 > thresholds.touchdown or f1 > thresholds.touchdown
        self.on_since = (t if self.on_since is None else self.on_since) if on else None


TIME_TOLERANCE = 1e-9  # s: a spell this close to the dwell has lasted it (sums of control periods)


def lasted(since: float | None, t: float, dwell: float) -> bool:
    """A spell begun at ``since`` (s; None: no spell) has lasted ``dwell`` s by ``t`` (s)."""
    return since is not None and t - since >= dwell - TIME_TOLERANCE


class ContactEvents:
    """The controller's reading of the wheels' contact (the module's text): their spells, the
    lift-off it still confirms, the touchdown and a hop before the push."""

    def __init__(self) -> None:
        self.spells = ContactSpells()
        self.unconfirmed: float | None = None  # s, a lift-off the wheels' forces still confirm
        self.both_down = False  # both wheels on the ground since the touchdown (reset at the push)

    def bounced(self, c: LawContext) -> bool:
        """In the landing, once a step: both wheels off the ground again after both were on it
        since the touchdown (its first contacts may be one wheel's or both)."""
        if not self.both_down:
            force, (f0, f1) = c.thresholds.touchdown, c.estimate.wheel_force
            self.both_down = f0 > force and f1 > force
            return False
        return airborne(c)

    def update(self, c: LawContext, s: State, phase: int, push_start: float, events: dict) -> None:
        """Take the wheels' estimated forces (``c.estimate``) at ``s``; record the ``hop`` event in
        ``events`` (at its spell's first instant) once the wheels have been off the ground for
        ``contact_dwell_time`` in a spell begun before the push (or at its start, s)."""
        cfg = c.cfg
        self.spells.update(s.t - c.estimate.force_age, contact_forces(c), c.thresholds)
        since = self.spells.off_since
        before = phase == STANCE or (phase == PUSH and since is not None and since <= push_start)
        if before and "hop" not in events and lasted(since, s.t, cfg.contact_dwell_time):
            events["hop"] = since

    def lifted(self, cfg: ControllerConfig, s: State, t: float) -> None:
        """A lift-off at ``t`` (s), called at ``s``: one at the first instant of the wheels' spell
        off the ground is theirs, confirmed over the dwell (:meth:`withdrawn`) unless that has
        passed already; the leg's is final."""
        theirs = t == self.spells.off_since and not lasted(t, s.t, cfg.contact_dwell_time)
        self.unconfirmed = t if theirs else None

    def withdrawn(self, cfg: ControllerConfig, s: State) -> bool:
        """Whether the unconfirmed lift-off is withdrawn at ``s``: a wheel back on the ground
        (above the touchdown threshold; a lighter touch only brushes it) within ``contact_dwell_time``
        of it. Past the dwell it is confirmed."""
        if self.unconfirmed is None:
            return False
        back = self.spells.on_since is not None
        if back or lasted(self.unconfirmed, s.t, cfg.contact_dwell_time):
            self.unconfirmed = None
        return back

    def touchdown(self, cfg: ControllerConfig, s: State, est: Estimate, apex: float | None) -> float | None:
        """The touchdown's time (s) if it is confirmed at ``s``, the apex passed at ``apex`` (s;
        None: not yet), else None: a wheel on the ground while the body comes down (whatever
        the tuck) at once, or once the apex passed for the dwell; not a strike just after
        lift-off. ``est``: the controller's estimate at ``s``."""
        on = self.spells.on_since
        if on is None or (apex is None and est.body_vz >= 0.0):
            return None
        if est.body_vz < 0.0:  # the body comes down onto the wheel: since the spell's first
            # instant, once a later estimate has it too (one estimate alone is no contact)
            return on if lasted(on, s.t - est.force_age, cfg.touchdown_confirm_time) else None
        assert apex is not None
        since = max(on, apex)
        return since if lasted(since, s.t, cfg.contact_dwell_time) else None


__all__ = [
    "TIME_TOLERANCE",
    "ContactEvents",
    "ContactSpells",
    "ContactThresholds",
    "airborne",
    "contact_forces",
    "lasted",
]
