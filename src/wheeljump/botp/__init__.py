"""BOTP: Bayesian optimization of a take-off plan for one robot and one height (Optuna).

The sampler is Optuna's ``GPSampler`` (a Gaussian process with log-EI, and
q-batch log-EI while other workers' trials are running); the simulation is
deterministic, so it is told so.

**Search space** (``_space.search_space``, derived from the spec: see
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
``_objective.recontact_constraint``). Optuna's GP models their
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
continued, in the same storage: ``_optimize.nominal_seeds``) with each of ``SEED_CARRIES``, so it
starts from the plan that is exact on the nominal robot. The objective is the
mean of ``J`` over the K robots, ``mean(e_k^2) + w mean(E_k) / (M g h)``: the
squared bias of the height plus its variance over the robots, so a plan whose
height moves less with the model error wins (the mean square rather than a high
quantile: with K of 4-8 robots a quantile is one robot's error, the mean square
uses all K and is smooth in the plan). A trial is feasible when every constraint
holds on every robot (all K land). The stored ``metrics`` of a robust trial are
the means over the K robots (``height_error`` the mean signed error, so the height
polish and the tolerance act on the mean); the per-robot errors are kept beside
them. Its tucks start at the trim's floor (``_space.tuck_floor``), so its robots fly the plans it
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
``_settings`` (constants, :class:`Settings`: data), ``_space`` (search space, warm start,
``to_params``), ``_objective`` (``evaluate``, the trial objective, the robust study's
:func:`robots`), ``_policy`` (the answer, polish, progress, early stop), ``_storage``
(storages, study names, the sampler, locks), ``_workers`` (the worker that claims trials),
``_landing`` (:func:`optimize_landing`), ``_optimize`` (:func:`optimize`). Code that needs
an internal (a test, a bench, the library's continuation) imports it from its private
module by name. Importing this package imports neither Optuna nor PyTorch;
:func:`optimize` does, and sets ``OMP_NUM_THREADS=1`` first unless it is set.

The face: :func:`optimize` (checks the height, then :func:`prepare` and :func:`run`, for a
caller that shows the stages or continues a study from its own first trials), its
:class:`Settings`, :class:`Result` and :class:`Progress`; the robust study's
:func:`robots` and :func:`landing_robots`; :func:`optimize_landing` and its
``LANDING_TRIALS``; the storage: ``DEFAULT_STORAGE``, :func:`open_storage`,
:func:`study_name`, :func:`load_study_plan`.
"""

from ._landing import LANDING_TRIALS, optimize_landing
from ._objective import landing_robots, robots
from ._optimize import Result, optimize, prepare, run
from ._policy import Progress
from ._settings import DEFAULT_ROBUST_SAMPLES, DEFAULT_STORAGE, Settings
from ._storage import load_study_plan, open_storage, study_name

__all__ = [
    "DEFAULT_ROBUST_SAMPLES",
    "DEFAULT_STORAGE",
    "LANDING_TRIALS",
    "Progress",
    "Result",
    "Settings",
    "landing_robots",
    "load_study_plan",
    "open_storage",
    "optimize",
    "optimize_landing",
    "prepare",
    "robots",
    "run",
    "study_name",
]
