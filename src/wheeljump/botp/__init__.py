"""BOTP: Bayesian optimization of a take-off plan for one robot and one height (Optuna).

The sampler is Optuna's ``GPSampler`` (a Gaussian process with log-EI, and
q-batch log-EI while other workers' trials are running); the simulation is
deterministic, so it is told so.

**Search space** (:func:`search_space`, derived from the spec: see
:mod:`wheeljump.botp._space`). The paper searched the push only; we
also search what it left fixed:

- ``speed_ratio``: the take-off speed threshold *relative to the refined W-JBD
  model's* for the trial's own posture and profile shape,
  ``takeoff_speed = v_model * (1 + speed_ratio)``, within ``+-SPEED_BAND``. The
  model carries the height, the GP corrects its last few per cent: this is how
  W-JBD narrows the search.
- the profile's shape: ``steepness`` (sigmoid) or four knots and a duration (spline);
- ``squat_length`` (take-off posture), ``tuck_length`` (leg length at the top of
  the flight, down to the spec's collision-free minimum) and ``tuck_time``. The
  legs land in the take-off posture (``landing_length = squat_length``); the
  re-extension for landing starts at the apex.

**Objective** (minimised): ``J = e^2 + ENERGY_WEIGHT * E / (M g h)`` with ``e``
the signed relative height error, ``E`` the knee energy (J, push-off and flight)
and ``M g h`` the potential energy of the asked height (J), which makes the
energy term dimensionless and of order 1-3. With ``E`` roughly proportional to
the height, the optimum of ``J`` undershoots by about ``ENERGY_WEIGHT * E/(M g h)
/ 2``, i.e. 0.05 % at the default weight; a 1 % energy saving is worth as much as
a 0.5 % height error near the optimum.

**Constraints** (feasible when ``<= 0``): the knee command's largest step
(``max_torque_step - MAX_TORQUE_STEP``), the landing (``max |pitch| after
touchdown - MAX_LANDING_PITCH``, 1 if the robot did not land) and the knee range
(the leg must not slam into its straight stop) and a clean take-off (no wheel
touches the ground between the first lift-off and the landing: ``recontacts`` = 0,
:func:`recontact_constraint`). Optuna's GP models their
maximum as one constraint (one GP, not four: less suggest time); each
is kept in the trial. Torque limits and the torque step hold by construction
(profiles, slew limiter, motor clamp); the check stays as a guard. A simulation that diverges,
falls or raises is a trial with ``J`` of a missed jump and violated constraints,
never a crash.

**Height polish**: whenever a trial becomes the feasible one of least objective
while its ``|e| > tolerance / 2`` (or is feasible, within ``PROMISING_ERROR`` of the
height and, its energy scaled to the height, would beat the least objective by
``MIN_IMPROVEMENT``: :func:`_policy.promising`), the next trial is enqueued at the same
parameters with the take-off speed scaled by ``(1 + e)^(-1/2)`` -- one Newton
step of the ballistic scaling ``h ~ v^2`` -- and from the polished trial the secant through
the two, up to ``MAX_POLISH`` steps. The GP finds the low-energy region; the polish puts it
on the height within one or two simulations (typically 5-10x less error per
step). Polish trials are ordinary trials of the study.

**The answer** is the feasible trial of least objective among those within
``tolerance`` of the height (else among all feasible ones): the objective alone
may prefer a plan 0.5 % low that saves 3 % energy. An answer that tucks closer than
``TRIM_RESERVE`` of the stroke to ``min_length`` is moved up to that floor, its take-off
speed and apex target re-solved for its clearance (``_optimize.keep_trim_reserve``, a
few simulations, ``Result.reserve_sims``): its flight's trim keeps room to tuck deeper
on a robot that leaves low (at 0.4 m with 2 ms of delay, 300 perturbed robots: p95
|height error| 2.5 % against 3.8 %, for 0.5 % more energy).

**Stopping**: the budget (``trials``, counted as finished trials in the study, so
a resumed study continues to the same total), or earlier when all three hold:
an answer within ``tolerance`` exists; no feasible trial off the height has an
objective more than ``MIN_IMPROVEMENT`` (relative) better than the answer's (the
polish has caught up with the GP); and the least objective has improved by less
than ``MIN_IMPROVEMENT`` over the last ``patience`` finished trials.

**Robust BOTP** (``Settings.robust_samples = K > 0``, ``wheeljump optimize
--robust``): every trial jumps the plan on the same K perturbed robots
(:mod:`robustness`, scale ``Settings.perturb``, drawn once from ``Settings.seed``
on the training stream: common random numbers, so the GP sees a deterministic
function); the controller and the plan keep the nominal spec. Beyond the nominal space it
searches the plan's ``tracking_carry`` in ``[0, 1]``: how much of the leg's tracking error in
flight the trims expect still there at the apex (a joint's friction leaves all of it, a
knee's damping the drive's PD takes out in time). On the nominal robot the trims hit their
targets whatever it is, so only perturbed robots can tell; nominal studies fly with 0, as
plans did before it. Its first trials are the nominal study's answer (run first, or
continued, in the same storage: :func:`nominal_seeds`) with each of ``SEED_CARRIES``, so it
starts from the plan that is exact on the nominal robot. The objective is the
mean of ``J`` over the K robots, ``mean(e_k^2) + w mean(E_k) / (M g h)``: the
squared bias of the height plus its variance over the robots, so a plan whose
height moves less with the model error wins (the mean square rather than a high
quantile: with K of 4-8 robots a quantile is one robot's error, the mean square
uses all K and is smooth in the plan). A trial is feasible when every constraint
holds on every robot (all K land). The stored ``metrics`` of a robust trial are
the means over the K robots (``height_error`` the mean signed error, so the height
polish and the tolerance act on the mean); the per-robot errors are kept beside
them. Its tucks start at the trim's floor (:func:`tuck_floor`), so its robots fly the plans it
ships (a nominal answer below the floor is moved up after the study; on the default robot at
0.4 m with 2 ms of delay, robust answers searched below it and moved up had a p95 |height
error| of 1.66 % over 500 robots, searched from it 0.96 %). The answer is replayed on the
nominal robot and on the K robots.

**Storage**: an Optuna storage URL (any SQLAlchemy URL; a SQLite file by
default), study names from the robot spec's hash, the profile and the height
(robust studies add ``-robustK-pSCALE-sSEED``: their objective is another function).
Workers claim trials under a lock of the storage, so a study shared by many processes
or machines ends with exactly ``trials`` COMPLETE trials, none with another's
parameters (:mod:`wheeljump.botp._workers`); trials of a killed worker are failed
(by Optuna's heartbeat, or at once when its process on this machine is gone) and
retried once. A study whose trials raise ``MAX_FAILED_IN_A_ROW`` times in a row stops
with a one-line error.

Layout (Optuna-style: this module is the public face, the modules behind it are private):
``_settings`` (constants, :class:`Settings`), ``_space`` (search space, warm start,
:func:`to_params`), ``_objective`` (:func:`evaluate`, the trial objective), ``_policy``
(the answer, polish, progress, early stop), ``_storage`` (storages, study names, locks),
``_workers`` (the worker that claims trials), ``_optimize`` (:func:`optimize`). Importing
this package imports neither Optuna nor PyTorch; :func:`optimize` does, and sets
``OMP_NUM_THREADS=1`` first unless it is set.
"""

from ._landing import LANDING_ROBUST_TRIALS, LANDING_TRIALS, LandingResult, optimize_landing
from ._objective import (
    Evaluation,
    evaluate,
    mean_metrics,
    objective_value,
    recontact_constraint,
    robust_summary,
)
from ._optimize import SEED_CARRIES, Result, keep_trim_reserve, nominal_seeds, optimize, prepare, run
from ._policy import (
    Progress,
    best_trial,
    finished_trials,
    is_feasible,
    polish_step,
    progress_of,
    should_stop,
    summarize,
    trial_result,
)
from ._settings import (
    CONSTRAINTS,
    DEFAULT_ROBUST_SAMPLES,
    DEFAULT_STORAGE,
    DEFAULT_TRIALS,
    ENERGY_WEIGHT,
    HEARTBEAT_S,
    KNEE_MARGIN,
    LANDING_ROBUST_SAMPLES,
    MAX_FAILED_IN_A_ROW,
    MAX_LANDING_PITCH,
    MAX_POLISH,
    MAX_TORQUE_STEP,
    MIN_IMPROVEMENT,
    PATIENCE,
    RECONTACT_FORCE_SCALE,
    SPEED_BAND,
    STALE_AFTER_S,
    TOLERANCE,
    TRIALS_TOLERANCE,
    Settings,
)
from ._space import SPEED_XTOL, TRIM_RESERVE, check_space, search_space, to_params, tuck_floor, warm_start
from ._storage import create_or_load, load_study_plan, open_storage, quiet_optuna, storage_lock, study_name

__all__ = [
    "LANDING_ROBUST_TRIALS",
    "LANDING_TRIALS",
    "LandingResult",
    "optimize_landing",
    "CONSTRAINTS",
    "DEFAULT_ROBUST_SAMPLES",
    "LANDING_ROBUST_SAMPLES",
    "DEFAULT_STORAGE",
    "DEFAULT_TRIALS",
    "ENERGY_WEIGHT",
    "HEARTBEAT_S",
    "KNEE_MARGIN",
    "MAX_FAILED_IN_A_ROW",
    "MAX_LANDING_PITCH",
    "MAX_POLISH",
    "MAX_TORQUE_STEP",
    "MIN_IMPROVEMENT",
    "PATIENCE",
    "RECONTACT_FORCE_SCALE",
    "SPEED_BAND",
    "SPEED_XTOL",
    "STALE_AFTER_S",
    "TOLERANCE",
    "TRIALS_TOLERANCE",
    "Evaluation",
    "Progress",
    "Result",
    "Settings",
    "SEED_CARRIES",
    "best_trial",
    "check_space",
    "create_or_load",
    "evaluate",
    "finished_trials",
    "is_feasible",
    "load_study_plan",
    "mean_metrics",
    "objective_value",
    "open_storage",
    "nominal_seeds",
    "optimize",
    "polish_step",
    "keep_trim_reserve",
    "tuck_floor",
    "TRIM_RESERVE",
    "prepare",
    "progress_of",
    "quiet_optuna",
    "recontact_constraint",
    "robust_summary",
    "run",
    "search_space",
    "should_stop",
    "storage_lock",
    "study_name",
    "summarize",
    "to_params",
    "trial_result",
    "warm_start",
]
