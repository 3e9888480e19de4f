"""The constants of BOTP and :class:`Settings`, what one run searches and how (data: the
robots a robust study draws from them are :func:`~wheeljump.botp._objective.robots`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

from wheeljump import perturbations, profiles
from wheeljump.errors import InputError

ENERGY_WEIGHT = 5e-4  # weight of E / (M g h) against the squared relative height error
SPEED_BAND = 0.20  # +- relative band of the take-off speed around the W-JBD model's
MAX_TORQUE_STEP = 2.0  # N·m per ms, knee command, push-off start to touchdown
MAX_LANDING_PITCH = 0.5  # rad after touchdown
KNEE_MARGIN = 0.05  # rad above the straight-knee stop
TOLERANCE = 0.001  # |height error| for the early stop
TRIALS_TOLERANCE = 0.005  # |height error| that defines `trials_to_tolerance`
MAX_POLISH = 5  # Newton or secant steps in a row from one trial
PATIENCE = 30  # finished trials without a MIN_IMPROVEMENT of the best objective
MIN_IMPROVEMENT = 0.01  # relative
MAX_FAILED_IN_A_ROW = 10  # trials whose objective raised, in a row: the study stops with an error
DEFAULT_TRIALS = 100
DEFAULT_STORAGE = "sqlite:///wheeljump-studies.db"
RECONTACT_FORCE_SCALE = 100.0  # N: a re-contact's peak force per unit of its constraint
CONSTRAINTS = ("torque_step", "landing", "knee_range", "recontact")  # names of Evaluation.constraints
HEARTBEAT_S = 5  # s between a worker's heartbeats; its running trial is failed and retried
STALE_AFTER_S = 30  # s without a heartbeat (a loaded machine can delay one by seconds)
DEFAULT_ROBUST_SAMPLES = 6  # K, perturbed robots per trial of a robust study
# Robots per trial of a robust landing study (at least): a landing's tail comes from its
# timing (a drive quicker or slower than the spec's moves the touchdown by tens of ms), which
# 6 robots sample too coarsely (default robot at 0.3 m, 2 ms drives, a replay over 150 robots:
# p95 / nominal peak force 1.68 with 6, 1.40 with 12), and a landing that fails on a few
# per cent of robots 12 often miss (at 0.2 m with no delay, robust BOTP's deep tuck: its
# landing found on 12 robots landed 92.4 % of 250, on 24 robots 99.2 %).
LANDING_ROBUST_SAMPLES = 24


@dataclass(frozen=True)
class Settings:
    """What one BOTP run searches and how (the CLI's options)."""

    profile: str = "sigmoid"
    trials: int = DEFAULT_TRIALS
    seed: int = 0
    energy_weight: float = ENERGY_WEIGHT
    tolerance: float = TOLERANCE
    patience: int = PATIENCE  # 0 disables the early stop
    narrowed: bool = True  # W-JBD-relative take-off speed and warm start (else: raw, random)
    n_startup_trials: int = 4  # random trials after the warm start, before the GP
    polish: bool = True  # the height polish (off: the plain sampler, for benchmarks)
    robust_samples: int = 0  # K > 0: robust BOTP over K perturbed robots per trial
    perturb: float = perturbations.DEFAULT_SCALE  # perturbation scale of those robots
    ranges: tuple[tuple[str, float, float], ...] = ()  # (name, low, high): perturbation
    # ranges used as given (unscaled) instead of the scaled defaults, e.g. the drives' delay

    def check(self) -> Settings:
        """Self, or an InputError naming the CLI option that is out of range."""

        def integer(v: Any) -> bool:
            return isinstance(v, int) and not isinstance(v, bool)

        profiles.check_name(self.profile)
        if not integer(self.trials) or not 1 <= self.trials <= 100_000:
            raise InputError(f"--trials must be an integer in [1, 100000], got {self.trials!r}")
        if not integer(self.seed) or self.seed < 0:
            raise InputError(f"--seed must be a non-negative integer, got {self.seed!r}")
        if not integer(self.patience) or self.patience < 0:
            raise InputError(f"--patience must be >= 0 trials (0: never stop early), got {self.patience!r}")
        if not integer(self.n_startup_trials) or self.n_startup_trials < 0:
            raise InputError(f"n_startup_trials must be an integer >= 0, got {self.n_startup_trials!r}")
        if not (isinstance(self.tolerance, float | int) and 0 < self.tolerance < 1):
            raise InputError(f"tolerance must be a relative height error in (0, 1), got {self.tolerance!r}")
        if not (isinstance(self.energy_weight, float | int) and 0 <= self.energy_weight < math.inf):
            raise InputError(f"energy_weight must be a finite number >= 0, got {self.energy_weight!r}")
        if not integer(self.robust_samples) or not 0 <= self.robust_samples <= 1000:
            raise InputError(
                f"--robust-samples must be an integer in [1, 1000] (robots per "
                f"trial; 0 in Settings: a nominal study), got {self.robust_samples!r}"
            )
        perturbations.check_scale(self.perturb)
        self.perturbation()
        return self

    def perturbation(self) -> perturbations.Perturbation:
        """The ranges the robust study's robots are drawn from."""
        pert = perturbations.Perturbation().scaled(self.perturb)
        names = {f.name for f in fields(pert)}
        for name, _, _ in self.ranges:
            if name not in names:
                raise InputError(f"unknown perturbation range {name!r} (valid: {', '.join(sorted(names))})")
        return replace(pert, **{name: (lo, hi) for name, lo, hi in self.ranges})
