"""``optimize``: prepare a study, run its workers (in this process or a pool), replay the answer
(its tuck kept above the flight trim's floor)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

from wheeljump import metrics, plans, pool, robot
from wheeljump.robot import RobotSpec

from ._landing import retime_takeoff
from ._objective import evaluate, robots, robust_summary, unmeasured
from ._policy import Progress, best_trial, finished_trials, progress_of, summarize, trial_result
from ._settings import DEFAULT_STORAGE, Settings
from ._space import clip_to_space, search_space, tuck_floor
from ._storage import create_or_load, open_storage, study_exists, study_name
from ._workers import run_worker, worker_main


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
    reserve_sims: int = 0  # simulations that moved the answer's tuck up to its floor (keep_trim_reserve)


def optimize(
    spec: RobotSpec,
    height: float,
    settings: Settings = Settings(),
    storage_url: str = DEFAULT_STORAGE,
    name: str | None = None,
    resume: bool = False,
    workers: int = 1,
    on_trial: Callable[[Progress], None] | None = None,
    join: bool = False,
) -> Result:
    """Run (or resume) BOTP for ``height`` (m) and replay the best plan.

    Args:
        spec: the robot.
        height: desired wheel clearance (m), within the robot's reachable range
            (:func:`wheeljump.reach.check_height`).
        settings: what to search and how.
        storage_url: an Optuna storage (SQLAlchemy URL).
        name: the study (default: :func:`study_name`).
        resume: continue the stored study ``name`` (it must exist).
        workers: processes on the study, each with its own sampler seed (``seed`` plus
            its slot in the study).
        on_trial: called with the progress after each finished trial (polled from the
            storage when several workers run).
        join: create the study, or continue it if another process made it (the same
            command on many machines).

    Returns:
        The replayed answer and the study's history. The first call in a process sets
        ``OMP_NUM_THREADS=1`` unless it is set (PyTorch behind the GP sampler is faster so).
    """
    from wheeljump import reach  # MuJoCo: one simulation of the robot's highest push

    reach.check_height(spec, height)
    name = prepare(spec, height, settings, storage_url, name, resume, workers, join)
    return run(spec, height, settings, storage_url, name, workers, on_trial)


def prepare(
    spec: RobotSpec,
    height: float,
    settings: Settings,
    storage_url: str,
    name: str | None,
    resume: bool,
    workers: int = 1,
    join: bool = False,
    first: tuple[dict[str, float], ...] = (),
) -> str:
    """Check the settings and create (or, with ``resume`` or ``join``, find) the study; its
    name. The height is the caller's to check (:func:`optimize` does). A new robust study
    runs (or continues) the nominal study first and starts from its answer
    (:func:`nominal_seeds`); ``first``: searched values enqueued before the warm start when
    the study is created (e.g. a neighbouring height's optimum)."""
    settings.check()
    pool.check_workers(workers)
    search_space(spec, settings.profile, settings.narrowed)  # an empty range: one-line error
    name = name or study_name(spec, height, settings.profile, settings)
    robust_new = settings.robust_samples > 0 and settings.narrowed and not resume
    if robust_new and not study_exists(storage_url, name):  # a new robust study's first trials
        first = (*first, *nominal_seeds(spec, height, settings, storage_url, workers))
    create_or_load(
        spec,
        height,
        settings,
        open_storage(storage_url, create=not (resume and not join)),
        name,
        resume,
        join,
        first,
    )
    return name


SEED_CARRIES = (0.5, 0.0, 1.0)  # tracking_carry of a robust study's first trials (plans.py)


def nominal_seeds(
    spec: RobotSpec, height: float, settings: Settings, storage_url: str, workers: int = 1
) -> tuple[dict[str, float], ...]:
    """A robust study's first trials: the nominal study's answer (its searched values; the
    study run, or continued, in the same storage) with each of ``SEED_CARRIES``. The robust
    study starts from the plan that is exact on the nominal robot and asks its K robots
    what to change, rather than finding that plan again from its warm start on a rougher
    objective (on the default robot at 0.3 m its answer was the warm start, polished: p95
    |height error| 2.0 % over 300 robots, BOTP's 1.5 %)."""
    import optuna

    nominal = replace(settings, robust_samples=0)
    name = study_name(spec, height, nominal.profile, nominal)
    storage = open_storage(storage_url)
    create_or_load(spec, height, nominal, storage, name, resume=False, join=True)
    run_workers(spec, height, nominal, storage_url, name, workers)
    best = best_trial(optuna.load_study(study_name=name, storage=storage).get_trials(deepcopy=False))
    if best is None:
        return ()
    space = search_space(spec, settings.profile, settings.narrowed, robust=True)
    x = clip_to_space(space, dict(best.params))  # a tuck below the floor: the floor
    return tuple(x | {"tracking_carry": c} for c in SEED_CARRIES)


def run_workers(
    spec: RobotSpec,
    height: float,
    settings: Settings,
    storage_url: str,
    name: str,
    workers: int = 1,
    on_trial: Callable[[Progress], None] | None = None,
) -> tuple[bool, float]:
    """The study ``name``'s trials, by ``workers`` processes (this one for 1) up to its
    budget; (interrupted, s of simulation in this process)."""
    pool.limit_threads()
    if workers == 1:
        return run_worker(spec, height, settings, storage_url, name, on_trial)
    return _run_pool(spec, height, settings, storage_url, name, workers, on_trial)


def run(
    spec: RobotSpec,
    height: float,
    settings: Settings,
    storage_url: str,
    name: str,
    workers: int = 1,
    on_trial: Callable[[Progress], None] | None = None,
) -> Result:
    """Optimize the prepared study ``name`` (see :func:`optimize`) and replay its answer."""
    import optuna

    t0 = time.perf_counter()
    interrupted, sim_s = run_workers(spec, height, settings, storage_url, name, workers, on_trial)
    study = optuna.load_study(study_name=name, storage=open_storage(storage_url))
    trials = study.get_trials(deepcopy=False)
    of_best, to_tol, history = summarize(trials)
    best = best_trial(trials)
    params = m = robust = None
    reserve_sims = 0
    if best is not None:
        params = plans.BotpParams.from_dict(trial_result(best)["params"])
        m = evaluate(spec, height, params, settings.energy_weight).metrics
        params, moved, reserve_sims = keep_trim_reserve(spec, height, m.wheel_clearance, params, settings)
        m = m if moved is None else moved
        if settings.robust_samples > 0:
            robust = robust_summary(
                evaluate(spec, height, params, settings.energy_weight, robots(spec, settings)).samples
            )
    return Result(
        name,
        storage_url,
        params,
        m,
        len(finished_trials(trials)),
        of_best,
        to_tol,
        time.perf_counter() - t0,
        sim_s,
        interrupted,
        history,
        robust,
        reserve_sims,
    )


RESERVE_TOLERANCE = 1e-4  # |relative error| of the moved plan's clearance against the answer's


def keep_trim_reserve(
    spec: RobotSpec, height: float, clearance: float, p: plans.BotpParams, settings: Settings
) -> tuple[plans.BotpParams, metrics.JumpMetrics | None, int]:
    """The answer ``p`` with its tuck kept at or above :func:`tuck_floor`.

    An answer that tucks below the floor (BOTP's optimum at 0.4-0.5 m on the default robot
    tucks to ``min_length``) gets the floor's tuck, and its take-off speed and apex target
    re-solved (:func:`~wheeljump.botp._landing.retime_takeoff`) so that its nominal jump
    clears ``clearance`` m, the answer's own (within ``RESERVE_TOLERANCE``); replayed on
    another robot its flight can then tuck deeper and lift a robot that leaves low. Kept if
    that plan is feasible, else ``p``. Returns (plan, its nominal metrics at ``height`` m or
    None if ``p`` is kept, simulations).
    """
    floor = tuck_floor(spec)
    if p.tuck_length >= floor:
        return p, None, 0
    # Flown untrimmed first, for the apex the controller predicts of this tuck: the flight
    # then trims to the apex target the re-solve moves (the clearance is not a smooth
    # function of the take-off speed alone once the drives lag: steps of 0.5 %).
    own = evaluate(spec, clearance, unmeasured(replace(p, tuck_length=floor), apex=True))
    if own.params.flight_apex is None:
        return p, None, 1
    # the momentum share and rate ratio are measured again at the end
    solved = retime_takeoff(spec, clearance, unmeasured(own.params), tolerance=RESERVE_TOLERANCE)
    if solved.params is None:
        return p, None, 1 + solved.sims
    ev = evaluate(spec, height, solved.params, settings.energy_weight)  # records its momentum share
    return (ev.params, ev.metrics, solved.sims + 2) if ev.feasible else (p, None, solved.sims + 2)


def _run_pool(spec, height, settings, storage_url, name, workers, on_trial) -> tuple[bool, float]:
    """Several worker processes on one study; the parent shows progress and waits."""
    import optuna

    study = optuna.load_study(study_name=name, storage=open_storage(storage_url))

    def poll() -> None:
        if on_trial is not None:
            on_trial(progress_of(study.get_trials(deepcopy=False), settings.trials))

    spec_dict = robot.to_dict(spec)
    jobs = [(spec_dict, height, settings, storage_url, name)] * workers
    with pool.StopFlag() as flag:
        outs = list(pool.imap(worker_main, jobs, workers, ordered=False, ignore_sigint=False, poll=poll))
    return flag.set or any(o[0] for o in outs), sum(o[1] for o in outs)
