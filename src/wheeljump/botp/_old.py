"""BOTP: Bayesian optimization of a take-off plan for one robot and one height (Optuna).

The sampler is Optuna's ``GPSampler`` (a Gaussian process with log-EI, and
q-batch log-EI while other workers' trials are running); the simulation is
deterministic, so it is told so.

**Search space** (:func:`search_space`). The paper searched the push only; we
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
(the leg must not slam into its straight stop). Optuna's GP models their
maximum as one constraint (one GP, not three: a quarter less suggest time); each
is kept in the trial. Torque limits and the torque step hold by construction
(profiles, slew limiter, motor clamp); the check stays as a guard. A simulation that diverges,
falls or raises is a trial with ``J`` of a missed jump and violated constraints,
never a crash.

**Height polish**: whenever a trial becomes the feasible one of least objective
while its ``|e| > tolerance / 2``, the next trial is enqueued at the same
parameters with the take-off speed scaled by ``(1 + e)^(-1/2)`` -- one Newton
step of the ballistic scaling ``h ~ v^2`` -- and from the polished trial the secant through
the two, up to ``MAX_POLISH`` steps. The GP finds the low-energy region; the polish puts it
on the height within one or two simulations (typically 5-10x less error per
step). Polish trials are ordinary trials of the study.

**The answer** is the feasible trial of least objective among those within
``tolerance`` of the height (else among all feasible ones): the objective alone
may prefer a plan 0.5 % low that saves 3 % energy.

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
function); the controller and the plan keep the nominal spec. The objective is the
mean of ``J`` over the K robots, ``mean(e_k^2) + w mean(E_k) / (M g h)``: the
squared bias of the height plus its variance over the robots, so a plan whose
height moves less with the model error wins (the mean square rather than a high
quantile: with K of 4-8 robots a quantile is one robot's error, the mean square
uses all K and is smooth in the plan). A trial is feasible when every constraint
holds on every robot (all K land). The stored ``metrics`` of a robust trial are
the means over the K robots (``height_error`` the mean signed error, so the height
polish and the tolerance act on the mean); the per-robot errors are kept beside
them. The answer is replayed on the nominal robot and on the K robots.

**Storage**: an Optuna storage URL (any SQLAlchemy URL; a SQLite file by
default), study names from the robot spec's hash, the profile and the height
(robust studies add ``-robustK-pSCALE-sSEED``: their objective is another function).
Trials of a killed worker are failed by Optuna's heartbeat and retried once.
"""

from __future__ import annotations

import math
import os
import signal
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before torch loads: GPSampler is faster so

import numpy as np

from wheeljump import metrics, plans, profiles, robot, robustness, sim, wjbd
from wheeljump.controller import ControllerConfig
from wheeljump.errors import InputError
from wheeljump.model import KNEE_RANGE
from wheeljump.robot import RobotSpec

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
DEFAULT_TRIALS = 100
DEFAULT_STORAGE = "sqlite:///wheeljump-studies.db"
CONSTRAINTS = ("torque_step", "landing", "knee_range")  # names of Evaluation.constraints
HEARTBEAT_S = 5  # s between a worker's heartbeats; its running trial is failed and retried
STALE_AFTER_S = 30  # s without a heartbeat (a loaded machine can delay one by seconds)
DEFAULT_ROBUST_SAMPLES = 6  # K, perturbed robots per trial of a robust study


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
    perturb: float = robustness.DEFAULT_SCALE  # perturbation scale of those robots

    def check(self) -> Settings:
        def integer(v: Any) -> bool:
            return isinstance(v, int) and not isinstance(v, bool)

        profiles.check_name(self.profile)
        if not integer(self.trials) or not 1 <= self.trials <= 100_000:
            raise InputError(f"--trials must be an integer in [1, 100000], got {self.trials!r}")
        if not integer(self.seed) or self.seed < 0:
            raise InputError(f"--seed must be a non-negative integer, got {self.seed!r}")
        if not integer(self.patience) or self.patience < 0:
            raise InputError(f"--patience must be >= 0 trials (0: never stop early), "
                             f"got {self.patience!r}")
        if not integer(self.n_startup_trials) or self.n_startup_trials < 0:
            raise InputError(f"n_startup_trials must be an integer >= 0, "
                             f"got {self.n_startup_trials!r}")
        if not (isinstance(self.tolerance, float | int) and 0 < self.tolerance < 1):
            raise InputError(f"tolerance must be a relative height error in (0, 1), "
                             f"got {self.tolerance!r}")
        if not (isinstance(self.energy_weight, float | int) and 0 <= self.energy_weight < math.inf):
            raise InputError(f"energy_weight must be a finite number >= 0, "
                             f"got {self.energy_weight!r}")
        if not integer(self.robust_samples) or not 0 <= self.robust_samples <= 1000:
            raise InputError(f"--robust-samples must be an integer in [1, 1000] (robots per "
                             f"trial; 0 in Settings: a nominal study), got {self.robust_samples!r}")
        robustness.check_scale(self.perturb)
        return self

    def robots(self, spec: RobotSpec) -> list[tuple[RobotSpec, sim.Disturbance]]:
        """The K perturbed robots of a robust study (none for a nominal one)."""
        if self.robust_samples <= 0:
            return []
        pert = robustness.Perturbation().scaled(self.perturb)
        return robustness.robots(spec, pert, self.robust_samples, self.seed,
                                 robustness.TRAIN_STREAM)


# ---------------------------------------------------------------- search space
def search_space(spec: RobotSpec, profile: str, narrowed: bool = True
                 ) -> dict[str, tuple[float, float]]:
    """Bounds of every searched parameter (SI), in a fixed order."""
    lg = spec.leg
    top = min(0.30, 0.75 * spec.max_length)
    space: dict[str, tuple[float, float]] = {}
    if narrowed:
        space["speed_ratio"] = (-SPEED_BAND, SPEED_BAND)
    else:
        space["takeoff_speed"] = (1.0, 5.0)  # m/s
    if profile == "sigmoid":
        # the original's range of a, [2, 20], capped so the rise is within the slew limit
        space["steepness"] = (2.0, min(20.0, 0.4 * plans.SMOOTH_TORQUE_RATE
                                       / spec.actuators.knee_torque_limit))
    else:
        for i in range(1, 5):
            space[f"knot{i}"] = (0.2, 1.0)  # fractions of the torque limit
        space["duration"] = (0.04, 0.20)  # s to the last knot
    space["squat_length"] = (lg.min_length + 0.03, top)
    space["tuck_length"] = (lg.min_length, top)
    space["tuck_time"] = (0.06, 0.35)  # s, after the brake
    return space


def warm_start(spec: RobotSpec, profile: str) -> list[dict[str, float]]:
    """Model-derived first trials: the paper's posture (tuck back to the squat), then a
    deeper, slower tuck (a slow tuck costs less flight work: kinetic energy of the legs
    ~ 1/T^2). The take-off speed is the model's (ratio 0)."""
    squat = plans.DEFAULT_SQUAT
    shape = ({"steepness": 8.0} if profile == "sigmoid" else
             {"knot1": 0.6, "knot2": 0.9, "knot3": 1.0, "knot4": 1.0, "duration": 0.08})
    deep = max(spec.leg.min_length, 0.6 * squat)
    return [
        {"speed_ratio": 0.0, **shape, "squat_length": squat, "tuck_length": squat,
         "tuck_time": 0.08},
        {"speed_ratio": 0.0, **shape, "squat_length": squat, "tuck_length": deep,
         "tuck_time": 0.20},
    ]


SPEED_XTOL = 2e-3  # m/s, tolerance of the W-JBD speed solve (0.1 % of a 2 m/s take-off)


def to_params(spec: RobotSpec, height: float, profile: str, x: dict[str, float],
              guess: float | None = None) -> plans.BotpParams:
    """Searched values -> absolute plan parameters (solves the W-JBD speed if narrowed;
    ``guess``, m/s, speeds the solve up without changing its answer beyond ``SPEED_XTOL``)."""
    shape = {k: x[k] for k in x if k == "steepness" or k.startswith("knot") or k == "duration"}
    squat, tuck, tuck_time = x["squat_length"], x["tuck_length"], x["tuck_time"]
    base = plans.BotpParams(profile, 1.0, squat, tuck, squat, shape, tuck_time)
    if "takeoff_speed" in x:
        return replace(base, takeoff_speed=x["takeoff_speed"])
    if guess is None:  # the printed model's speed for this tuck: a bracket, not the answer
        guess = 0.8 * wjbd.paper_takeoff_speed(spec, height, 0.9 * spec.max_length, tuck)
    v_model = wjbd.takeoff_speed_for(
        spec, lambda v: plans.make_profile(spec, replace(base, takeoff_speed=v)), height,
        squat, tuck, tuck_time, xtol=SPEED_XTOL, brake_time=ControllerConfig.brake_time,
        guess=guess)
    return replace(base, takeoff_speed=v_model * (1.0 + x["speed_ratio"]))


# ---------------------------------------------------------------- one evaluation
@dataclass(frozen=True)
class Evaluation:
    """One simulated trial: its metrics, objective value and constraint values."""

    params: plans.BotpParams
    metrics: metrics.JumpMetrics
    objective: float
    constraints: tuple[float, float, float]
    landing_pitch: float  # rad, max |pitch| after touchdown
    samples: tuple[metrics.JumpMetrics, ...] = ()  # per robot, for a robust evaluation

    @property
    def feasible(self) -> bool:
        return all(c <= 0.0 for c in self.constraints)


def objective_value(m: metrics.JumpMetrics, spec: RobotSpec, height: float,
                    energy_weight: float = ENERGY_WEIGHT) -> float:
    """``e^2 + w E / (M g h)`` (see the module docstring)."""
    e = m.height_error if math.isfinite(m.height_error) else -1.0
    energy = m.energy if math.isfinite(m.energy) else 0.0
    return e * e + energy_weight * energy / (spec.total_mass * spec.gravity * height)


def evaluate(spec: RobotSpec, height: float, p: plans.BotpParams,
             energy_weight: float = ENERGY_WEIGHT,
             robots: Sequence[tuple[RobotSpec, sim.Disturbance]] = ()) -> Evaluation:
    """Simulate the jump of ``p`` and score it; never raises on a bad simulation.

    With ``robots`` (plant spec, disturbance) pairs, the robust evaluation: the plan
    (made for ``spec``) on each robot; the objective is the mean, each constraint the
    worst over the robots, the metrics the means (:func:`mean_metrics`).
    """
    if not robots:
        return _evaluate_one(spec, height, p, energy_weight)
    evs = [_evaluate_one(spec, height, p, energy_weight, plant, dist) for plant, dist in robots]
    worst = tuple(max(ev.constraints[i] for ev in evs) for i in range(len(CONSTRAINTS)))
    return Evaluation(p, mean_metrics([ev.metrics for ev in evs]),
                      float(np.mean([ev.objective for ev in evs])), worst,
                      max(ev.landing_pitch for ev in evs), tuple(ev.metrics for ev in evs))


def mean_metrics(ms: Sequence[metrics.JumpMetrics]) -> metrics.JumpMetrics:
    """One summary of several robots' jumps: means of the heights, errors, energies,
    speeds and times; maxima of the torques, steps and forces; landed if all landed."""
    def mean(key: str) -> float:
        return float(np.mean([getattr(m, key) for m in ms]))

    def most(key: str) -> float:
        return float(max(getattr(m, key) for m in ms))

    failure = next((m.failure for m in ms if m.failure), None)
    return replace(ms[0], **{k: mean(k) for k in (
        "wheel_clearance", "height_error", "energy", "pushoff_energy", "takeoff_speed",
        "flight_time")}, **{k: most(k) for k in (
            "peak_knee_torque", "max_torque_step", "landing_torque_step", "landing_peak_force")},
        landed=all(m.landed for m in ms), fell=any(m.fell for m in ms), failure=failure)


def _evaluate_one(spec: RobotSpec, height: float, p: plans.BotpParams, energy_weight: float,
                  plant: RobotSpec | None = None,
                  disturbance: sim.Disturbance = sim.Disturbance()) -> Evaluation:
    try:
        tr = sim.jump(spec, plans.botp_plan(spec, p), plans.smooth_config(), plant=plant,
                      disturbance=disturbance)
    except Exception as exc:  # noqa: BLE001 -- a broken simulation is a failed trial
        m = metrics.JumpMetrics(height, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                                False, True, f"simulation error: {exc}")
        return Evaluation(p, m, objective_value(m, spec, height, energy_weight), (1.0, 1.0, 1.0),
                          math.inf)
    m = metrics.jump_metrics(tr, height)
    landing_pitch = metrics.landing_pitch(tr)
    c_land = (landing_pitch - MAX_LANDING_PITCH) if m.landed else 1.0
    knee = metrics.least_knee_angle(tr)
    c_knee = (KNEE_RANGE[0] + KNEE_MARGIN) - knee if knee is not None else 0.0
    c_step = m.max_torque_step - MAX_TORQUE_STEP
    return Evaluation(p, m, objective_value(m, spec, height, energy_weight),
                      (c_step, min(c_land, 1.0), c_knee), landing_pitch)


# ---------------------------------------------------------------- studies
def study_name(spec: RobotSpec, height: float, profile: str,
               settings: Settings | None = None) -> str:
    """The default study name; a robust study's says its K, scale and robot seed."""
    name = f"wheeljump-{spec.hash()}-{profile}-h{height:.3f}"
    if settings is not None and settings.robust_samples > 0:
        name += f"-robust{settings.robust_samples}-p{settings.perturb:g}-s{settings.seed}"
    return name


def _check_sqlite(url: str, create: bool) -> None:
    """Refuse a SQLite URL that cannot hold a shared, lasting study (before creating a file)."""
    from sqlalchemy.engine import make_url

    try:
        db = make_url(url).database
    except Exception:  # noqa: BLE001 -- left to RDBStorage's own message
        return
    if not db or db == ":memory:" or db.startswith("file::memory:"):
        raise InputError(f"--storage {url!r} is an in-memory SQLite database: it is lost on exit "
                         f"and not shared with workers; use a file, sqlite:///FILE.db")
    path = Path(db)
    if not path.parent.is_dir():
        raise InputError(f"cannot open storage {url!r}: directory {path.parent} does not exist "
                         f"(valid: sqlite:///FILE.db in an existing directory)")
    if not create and not path.exists():
        raise InputError(f"storage file not found: {path} (studies are created by "
                         f"`wheeljump optimize --storage {url}`)")


def open_storage(url: str, create: bool = True):
    """An Optuna RDB storage for ``url`` (any SQLAlchemy URL), with a worker heartbeat.

    ``create`` False refuses a SQLite file that does not exist yet (rather than making
    an empty one), for commands that only read a study.
    """
    if "://" not in url:
        raise InputError(f"--storage must be a database URL such as sqlite:///studies.db or "
                         f"postgresql://user@host/db, got {url!r}")
    if url.startswith("sqlite"):
        _check_sqlite(url, create)
    import optuna
    from optuna.storages import RDBStorage, RetryHeartbeatStaleTrialCallback

    kwargs: dict[str, Any] = {}
    if url.startswith("sqlite"):
        kwargs["connect_args"] = {"timeout": 60}
        _sqlite_wal()
    try:
        _quiet(optuna)
        return RDBStorage(url, engine_kwargs=kwargs, heartbeat_interval=HEARTBEAT_S,
                          grace_period=STALE_AFTER_S,
                          heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(1))
    except Exception as exc:  # noqa: BLE001 -- SQLAlchemy's errors are many
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"cannot open storage {url!r}: {first[:160]} (valid: a SQLAlchemy URL "
                         f"such as sqlite:///studies.db)") from None


_WAL_SET = False


def _sqlite_wal() -> None:
    """SQLite in WAL mode with ``synchronous=NORMAL``: several workers read while one
    writes, and a commit costs no fsync (safe against a killed process; only a power
    cut can lose the last commits)."""
    global _WAL_SET
    if _WAL_SET:
        return
    from sqlalchemy import event
    from sqlalchemy.engine import Engine

    @event.listens_for(Engine, "connect")
    def _pragmas(dbapi_conn, _record) -> None:
        if type(dbapi_conn).__module__.startswith("sqlite3"):
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.close()

    _WAL_SET = True


def _quiet(optuna) -> None:
    """Optuna's info logs and experimental-feature warnings off (we pin what we use)."""
    import warnings

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    # the second of two workers that took the same queued trial (see _run_worker)
    warnings.filterwarnings("ignore", message="The constraint value is ignored")


def _sampler(spec: RobotSpec, settings: Settings, seed: int):
    """GP-BO; the constraints are the trials' own (``Trial.set_constraint``)."""
    import optuna

    _quiet(optuna)
    return optuna.samplers.GPSampler(
        seed=seed, deterministic_objective=True, n_startup_trials=settings.n_startup_trials +
        (len(warm_start(spec, settings.profile)) if settings.narrowed else 0))


def create_or_load(spec: RobotSpec, height: float, settings: Settings, storage, name: str,
                   resume: bool):
    """The study ``name``: created (with its warm start enqueued) or, with ``resume``, loaded."""
    import optuna

    existing = {s.study_name: s for s in optuna.get_all_study_summaries(storage)}
    if name in existing and not resume:
        n = existing[name].n_trials
        raise InputError(f"study {name!r} already exists ({n} trials); pass --resume to "
                         f"continue it or --study NAME to start another")
    if name not in existing and resume:
        known = ", ".join(sorted(existing)) or "none"
        raise InputError(f"no study {name!r} to resume in this storage (studies: {known})")
    study = optuna.create_study(study_name=name, storage=storage, direction="minimize",
                                load_if_exists=True, sampler=_sampler(spec, settings, settings.seed))
    attrs = study.user_attrs
    if not attrs:
        study.set_user_attr("robot_hash", spec.hash())
        study.set_user_attr("robot", robot.to_dict(spec))
        study.set_user_attr("desired_height", height)
        study.set_user_attr("settings", settings.__dict__)
        if settings.narrowed:
            for x in warm_start(spec, settings.profile):
                study.enqueue_trial(x, skip_if_exists=True)
    elif attrs.get("robot_hash") != spec.hash():
        raise InputError(f"study {name!r} was made for robot {attrs.get('robot_hash')}, not this "
                         f"robot ({spec.hash()})")
    elif abs(float(attrs.get("desired_height", height)) - height) > 1e-12:
        raise InputError(f"study {name!r} is for height {attrs['desired_height']} m, not {height}")
    else:
        stored = attrs.get("settings", {})
        mine = (settings.robust_samples, settings.perturb, settings.seed)
        theirs = (stored.get("robust_samples", 0), stored.get("perturb", settings.perturb),
                  stored.get("seed", settings.seed))
        if mine[0] != theirs[0] or (mine[0] > 0 and mine != theirs):
            raise InputError(f"study {name!r} was made with robust_samples={theirs[0]}, "
                             f"perturb={theirs[1]:g}, seed={theirs[2]} (its objective), not "
                             f"robust_samples={mine[0]}, perturb={mine[1]:g}, seed={mine[2]}")
    return study


def load_study_plan(spec: RobotSpec, storage_url: str, name: str) -> tuple[float, plans.BotpParams]:
    """(desired height, best feasible params) of a stored study, for ``jump --study``."""
    import optuna

    storage = open_storage(storage_url, create=False)
    try:
        study = optuna.load_study(study_name=name, storage=storage)
    except KeyError:
        names = ", ".join(s.study_name for s in optuna.get_all_study_summaries(storage)) or "none"
        raise InputError(f"no study {name!r} in {storage_url} (studies: {names})") from None
    if study.user_attrs.get("robot_hash") != spec.hash():
        raise InputError(f"study {name!r} was made for robot {study.user_attrs.get('robot_hash')}, "
                         f"not this robot ({spec.hash()}); pass its --robot file")
    best = best_trial(study.get_trials(deepcopy=False))
    if best is None:
        raise InputError(f"study {name!r} has no feasible finished trial yet")
    return float(study.user_attrs["desired_height"]), plans.BotpParams.from_dict(
        _result(best)["params"])


# ---------------------------------------------------------------- progress and stopping
def polish_step(trial, tolerance: float) -> dict[str, float] | None:
    """The height-polish trial for finished ``trial`` (see the module docstring), or None.

    The first step is Newton's on the ballistic scaling ``h ~ v^2``; from a polished
    trial, the secant through it and the trial it was polished from.
    """
    e = _result(trial)["metrics"]["height_error"]
    if abs(e) <= tolerance / 2 or e <= -0.5:
        return None
    x = dict(trial.params)
    key = "speed_ratio" if "speed_ratio" in x else "takeoff_speed"
    v = x[key] + (1.0 if key == "speed_ratio" else 0.0)  # the take-off speed, up to a factor
    new = v * (1.0 + e) ** -0.5
    prev = trial.user_attrs.get("polish_from")  # (v, e) of the trial this one was polished from
    if prev is not None and (e - prev[1]) * (v - prev[0]) > 0.0:  # a rising secant
        new = v - e * (v - prev[0]) / (e - prev[1])
        new = min(max(new, 0.9 * v), 1.1 * v)  # a step of at most 10 %
    x[key] = new - (1.0 if key == "speed_ratio" else 0.0)
    if key == "speed_ratio":
        x[key] = min(max(x[key], -SPEED_BAND), SPEED_BAND)
    return x


def _polish_origin(trial) -> list[float]:
    """(v, e) of ``trial`` as :func:`polish_step` reads it from the next trial."""
    x = trial.params
    v = x["speed_ratio"] + 1.0 if "speed_ratio" in x else x["takeoff_speed"]
    return [v, _result(trial)["metrics"]["height_error"]]


def _result(trial) -> dict[str, Any]:
    """What :class:`_Objective` stored in a finished trial."""
    return trial.user_attrs["result"]


def _feasible(trial) -> bool:
    r = trial.user_attrs.get("result")
    return r is not None and all(c <= 0.0 for c in r["constraints"].values())


def _finished(trials) -> list:
    from optuna.trial import TrialState

    return sorted((t for t in trials if t.state == TrialState.COMPLETE), key=lambda t: t.number)


def _least_objective(trials):
    """The feasible finished trial of least objective (None if there is none)."""
    ok = [t for t in _finished(trials) if _feasible(t)]
    return min(ok, key=lambda t: (t.value, t.number)) if ok else None


def best_trial(trials, tolerance: float = TOLERANCE):
    """The answer: the feasible finished trial of least objective among those within
    ``tolerance`` of the height, else among all feasible ones (None if there is none)."""
    ok = [t for t in _finished(trials) if _feasible(t)]
    close = [t for t in ok if abs(_result(t)["metrics"]["height_error"]) <= tolerance]
    pool = close or ok
    return min(pool, key=lambda t: (t.value, t.number)) if pool else None


@dataclass
class Progress:
    """What a progress bar shows after each finished trial."""

    done: int
    budget: int
    best_error: float | None  # signed relative height error of the best trial
    best_energy: float | None  # J


def progress_of(trials, budget: int) -> Progress:
    done = _finished(trials)
    best = best_trial(trials)
    if best is None:
        return Progress(len(done), budget, None, None)
    m = _result(best)["metrics"]
    return Progress(len(done), budget, m["height_error"], m["energy"])


def should_stop(trials, settings: Settings) -> bool:
    """The documented early stop (module docstring); False when ``patience`` is 0."""
    if settings.patience <= 0:
        return False
    done = _finished(trials)
    best = best_trial(trials, settings.tolerance)
    if best is None or abs(_result(best)["metrics"]["height_error"]) > settings.tolerance:
        return False
    least = _least_objective(trials)
    if least.value < best.value * (1.0 - MIN_IMPROVEMENT):  # a better plan still off height
        return False
    best_j, since = math.inf, 0
    for t in done:
        if _feasible(t) and t.value < best_j * (1.0 - MIN_IMPROVEMENT):
            best_j, since = t.value, 0
        else:
            since += 1
    return since >= settings.patience


# ---------------------------------------------------------------- optimize
class _Objective:
    def __init__(self, spec: RobotSpec, height: float, settings: Settings) -> None:
        self.spec, self.height, self.settings = spec, height, settings
        self.space = search_space(spec, settings.profile, settings.narrowed)
        self.robots = settings.robots(spec)  # the same K robots for every trial
        self.sim_seconds = 0.0

    def __call__(self, trial) -> float:
        x = {k: trial.suggest_float(k, lo, hi) for k, (lo, hi) in self.space.items()}
        t0 = time.perf_counter()
        p = to_params(self.spec, self.height, self.settings.profile, x)
        ev = evaluate(self.spec, self.height, p, self.settings.energy_weight, self.robots)
        self.sim_seconds += time.perf_counter() - t0
        result = {
            "params": p.as_dict(), "metrics": ev.metrics.as_dict(),
            "constraints": dict(zip(CONSTRAINTS, ev.constraints, strict=True)),
            "landing_pitch": ev.landing_pitch if math.isfinite(ev.landing_pitch) else None}
        if ev.samples:
            result["robust"] = robust_summary(ev.samples)
        trial.set_user_attr("result", result)
        trial.set_constraint("feasibility", max(ev.constraints))
        return ev.objective


class _StopFlag:
    """SIGINT -> finish the trial in flight, then stop (a second Ctrl-C interrupts now)."""

    def __init__(self) -> None:
        self.set = False
        self._old = None

    def __enter__(self) -> _StopFlag:
        def handler(signum, frame):
            if self.set:
                raise KeyboardInterrupt
            self.set = True

        try:
            self._old = signal.signal(signal.SIGINT, handler)
        except ValueError:  # not the main thread
            self._old = None
        return self

    def __exit__(self, *exc) -> None:
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)


def _run_worker(spec: RobotSpec, height: float, settings: Settings, storage_url: str, name: str,
                seed: int, on_trial: Callable[[Progress], None] | None = None) -> tuple[bool, float]:
    """Optimize in this process until the budget, the early stop or Ctrl-C.

    Returns (interrupted, simulation seconds).
    """
    import optuna
    from optuna.trial import TrialState

    storage = open_storage(storage_url)
    study = optuna.load_study(study_name=name, storage=storage,
                              sampler=_sampler(spec, settings, seed))
    objective = _Objective(spec, height, settings)
    with _StopFlag() as flag:
        def callback(study, trial) -> None:
            trials = study.get_trials(deepcopy=False)
            if on_trial is not None:
                on_trial(progress_of(trials, settings.trials))
            n_done = sum(t.state == TrialState.COMPLETE for t in trials)
            if flag.set or n_done >= settings.trials or should_stop(trials, settings):
                study.stop()
                return
            # Polish only within the budget: a queued trial nobody runs would stay WAITING.
            planned = sum(t.state in (TrialState.COMPLETE, TrialState.RUNNING, TrialState.WAITING)
                          for t in trials)
            least = _least_objective(trials)
            depth = trial.user_attrs.get("polish_depth", 0)
            if settings.polish and planned < settings.trials and trial.state == TrialState.COMPLETE \
                    and _feasible(trial) and ((least is not None and least.number == trial.number)
                                              or 0 < depth < MAX_POLISH):
                x = polish_step(trial, settings.tolerance)
                if x is not None:
                    study.enqueue_trial(x, {"polish_depth": depth + 1,
                                            "polish_from": _polish_origin(trial)},
                                        skip_if_exists=True)

        trials = study.get_trials(deepcopy=False)
        left = settings.trials - sum(t.state == TrialState.COMPLETE for t in trials)
        while left > 0 and not should_stop(trials, settings) and not flag.set:
            try:
                study.optimize(objective, n_trials=None, callbacks=[callback],
                               catch=(Exception,), gc_after_trial=False)
                break
            except ValueError as exc:
                # On SQLite, Optuna's WAITING -> RUNNING pop of a queued (polish) trial is not
                # atomic (SELECT ... FOR UPDATE is a no-op there), so two workers can take the
                # same one; the slower one's tell then fails. The trial is complete (the
                # simulation is deterministic: the same values), so go on.
                if "Cannot tell a COMPLETE trial" not in str(exc):
                    raise
                trials = study.get_trials(deepcopy=False)
                left = settings.trials - sum(t.state == TrialState.COMPLETE for t in trials)
        return flag.set, objective.sim_seconds


def _worker_main(spec_dict: dict, height: float, settings: Settings, storage_url: str, name: str,
                 seed: int) -> tuple[bool, float]:
    return _run_worker(robot.from_dict(spec_dict), height, settings, storage_url, name, seed)


@dataclass
class Result:
    """The outcome of :func:`optimize` (the replayed best plan and how it was found)."""

    study: str
    storage: str
    params: plans.BotpParams | None
    metrics: metrics.JumpMetrics | None
    n_trials: int  # finished trials in the study
    trial_of_best: int | None  # 1-based position among the finished trials
    trials_to_tolerance: int | None  # first finished trial with |e| <= TRIALS_TOLERANCE
    wall_time: float  # s
    simulation_time: float  # s spent in the model solve and simulation (this process)
    interrupted: bool
    history: list[dict[str, Any]] = field(default_factory=list)  # per finished trial
    robust: dict[str, Any] | None = None  # robust study: the answer on its K robots


def robust_summary(samples: Sequence[metrics.JumpMetrics]) -> dict[str, Any]:
    """What a robust trial keeps of its K robots: signed errors, their mean and RMS."""
    e = [m.height_error for m in samples]
    return {"samples": len(e), "errors": e, "mean_error": float(np.mean(e)),
            "rms_error": float(np.sqrt(np.mean(np.square(e)))),
            "landed": sum(m.landed for m in samples)}


def summarize(trials) -> tuple[int | None, int | None, list[dict[str, Any]]]:
    """(trial_of_best, trials_to_tolerance, history) over the finished trials, 1-based."""
    done = _finished(trials)
    best = best_trial(trials)
    of_best = next((i + 1 for i, t in enumerate(done) if best and t.number == best.number), None)
    to_tol = next((i + 1 for i, t in enumerate(done)
                   if abs(_result(t)["metrics"]["height_error"]) <= TRIALS_TOLERANCE
                   and _feasible(t)), None)
    history = [{"trial": i + 1, "objective": t.value, **{
        k: _result(t)["metrics"][k] for k in ("height_error", "energy", "landed")},
        "feasible": _feasible(t), "params": _result(t)["params"]} for i, t in enumerate(done)]
    return of_best, to_tol, history


def optimize(spec: RobotSpec, height: float, settings: Settings = Settings(),
             storage_url: str = DEFAULT_STORAGE, name: str | None = None, resume: bool = False,
             workers: int = 1, on_trial: Callable[[Progress], None] | None = None) -> Result:
    """Run (or resume) BOTP for ``height`` (m) and replay the best plan.

    ``workers`` > 1 starts that many processes on the same study (each with its own
    sampler seed ``seed + i``); ``on_trial`` is called with the progress after each
    finished trial (polled from the storage when several workers run).
    """
    name = prepare(spec, height, settings, storage_url, name, resume, workers)
    return run(spec, height, settings, storage_url, name, workers, on_trial)


def prepare(spec: RobotSpec, height: float, settings: Settings, storage_url: str,
            name: str | None, resume: bool, workers: int = 1) -> str:
    """Check the inputs and create (or, with ``resume``, find) the study; returns its name."""
    settings.check()
    plans.check_height(spec, height)
    if not isinstance(workers, int) or not 1 <= workers <= 64:
        raise InputError(f"--workers must be an integer in [1, 64], got {workers!r}")
    name = name or study_name(spec, height, settings.profile, settings)
    create_or_load(spec, height, settings, open_storage(storage_url, create=not resume), name,
                   resume)
    return name


def run(spec: RobotSpec, height: float, settings: Settings, storage_url: str, name: str,
        workers: int = 1, on_trial: Callable[[Progress], None] | None = None) -> Result:
    """Optimize the prepared study ``name`` (see :func:`optimize`)."""
    import optuna

    t0 = time.perf_counter()
    storage = open_storage(storage_url)
    if workers == 1:
        interrupted, sim_s = _run_worker(spec, height, settings, storage_url, name, settings.seed,
                                         on_trial)
    else:
        interrupted, sim_s = _run_pool(spec, height, settings, storage_url, name, workers,
                                       storage, on_trial)
    study = optuna.load_study(study_name=name, storage=storage)
    trials = study.get_trials(deepcopy=False)
    of_best, to_tol, history = summarize(trials)
    best = best_trial(trials)
    params = m = robust = None
    if best is not None:
        params = plans.BotpParams.from_dict(_result(best)["params"])
        m = evaluate(spec, height, params, settings.energy_weight).metrics
        if settings.robust_samples > 0:
            robust = robust_summary(evaluate(spec, height, params, settings.energy_weight,
                                             settings.robots(spec)).samples)
    return Result(name, storage_url, params, m, len(_finished(trials)), of_best, to_tol,
                  time.perf_counter() - t0, sim_s, interrupted, history, robust)


def _run_pool(spec, height, settings, storage_url, name, workers, storage, on_trial
              ) -> tuple[bool, float]:
    """Several worker processes on one study; the parent shows progress and waits."""
    import multiprocessing as mp

    import optuna

    ctx = mp.get_context("spawn")
    spec_dict = robot.to_dict(spec)
    with _StopFlag() as flag, ctx.Pool(workers) as pool:
        jobs = [pool.apply_async(_worker_main, (spec_dict, height, settings, storage_url, name,
                                                settings.seed + i)) for i in range(workers)]
        study = optuna.load_study(study_name=name, storage=storage)
        while not all(j.ready() for j in jobs):
            time.sleep(0.5)
            if on_trial is not None:
                on_trial(progress_of(study.get_trials(deepcopy=False), settings.trials))
        outs = [j.get() for j in jobs]
    return flag.set or any(o[0] for o in outs), sum(o[1] for o in outs)
