"""The BOTP worker: claims trials of a shared study within its budget, runs them, polishes.

Any number of workers (processes of one ``--workers`` pool, or of many machines) work
on one study. A worker *claims* a trial under the study's lock
(:func:`~wheeljump.botp._storage.storage_lock`): it asks Optuna for one only while the
COMPLETE and RUNNING trials number fewer than the budget, so the study ends with
exactly ``trials`` COMPLETE ones. A worker that finds the budget claimed waits for the
others' trials: one of them may fail, and its claim is then free again. A RUNNING
trial is dead when its worker stops beating (Optuna's heartbeat, ``STALE_AFTER_S``)
or, on this machine, when its process is gone; it is failed and retried once. Polish
trials are enqueued under the same lock, and not when a trial with the same
parameters exists, and a claimed trial that repeats another's values is replaced by a
random point (:func:`_claim`): no two COMPLETE trials share their parameters. Each worker that
joins a study takes the next *slot* (a counter in the study, under the same lock) and
seeds its sampler with ``settings.seed + slot``: the first worker of a study samples as
a single process does, and no two workers -- of one pool or of separate commands --
draw the same random trials.
"""

from __future__ import annotations

import os
import socket
import sys
import time
from collections.abc import Callable

import numpy as np

from wheeljump import robot
from wheeljump.errors import EXIT_FAILED, InputError
from wheeljump.pool import StopFlag
from wheeljump.robot import RobotSpec

from ._objective import Objective
from ._policy import (
    FAILURE_ATTR,
    Progress,
    failed_start,
    is_feasible,
    least_objective,
    polish_origin,
    polish_step,
    progress_of,
    promising,
    should_stop,
)
from ._settings import MAX_FAILED_IN_A_ROW, MAX_POLISH, Settings
from ._storage import open_storage, sampler, storage_lock

CLAIM_POLL_S = 0.5  # s between looks at a study whose budget other workers hold
WORKER_ATTR = "wheeljump:worker"  # trial system attribute: [host, pid] of its worker
SLOTS_ATTR = "wheeljump:worker_slots"  # study system attribute: workers that joined so far
DUPLICATE_ATTR = "wheeljump:repeats"  # a PRUNED trial's system attribute: the trial it repeated


class StudyFailed(InputError):
    """A study stopped because its trials fail (one line: why, and what to change)."""

    exit_code = EXIT_FAILED


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _fail_dead(study, locked: bool) -> None:
    """Fail (and retry once) the RUNNING trials whose workers are gone.

    Called while holding the study's lock. A trial becomes RUNNING only inside
    :func:`_claim`, which names its worker before it lets the lock go; so, under a real
    lock (``locked``), a RUNNING trial that names no worker is an orphan: its worker died
    while claiming it (in the sampler's fit), before any heartbeat. Other trials are
    failed when their worker is on this host and its process is gone.
    """
    from optuna.trial import TrialState

    storage = study._storage
    host = socket.gethostname()
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        who = t.system_attrs.get(WORKER_ATTR)
        if who and (who[0] != host or who[1] == os.getpid() or _alive(int(who[1]))):
            continue
        if not who and not locked:
            continue
        try:
            if not storage.set_trial_state_values(t._trial_id, state=TrialState.FAIL):
                continue
        except Exception:  # noqa: BLE001 -- another worker finished or failed it first
            continue
        callback = storage.get_heartbeat_stale_trial_callback()
        if callback is not None:
            callback(study, storage.get_trial(t._trial_id))


def _take_slot(study, url: str, name: str) -> int:
    """This worker's slot in the study: 0 for the first worker to join, then 1, 2, ..."""
    with storage_lock(url, f"study:{name}"):
        storage = study._storage
        slot = int(storage.get_study_system_attrs(study._study_id).get(SLOTS_ATTR, 0))
        storage.set_study_system_attr(study._study_id, SLOTS_ATTR, slot + 1)
    return slot


def _random_point(space: dict[str, tuple[float, float]], seed: int) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    return {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in space.items()}


def _claim(study, url: str, name: str, budget: int, space: dict[str, tuple[float, float]] | None = None):
    """A new or queued trial of the budget, or None while the budget is claimed.

    With ``space`` (name -> (low, high)), the trial's values are drawn here, under the
    lock: the other workers' samplers then see them as a RUNNING trial. A trial whose
    values repeat a COMPLETE or RUNNING trial's (a sampler that has converged, or two
    that proposed the same point) is PRUNED (``DUPLICATE_ATTR`` names the trial it
    repeats) and a random point of the space is claimed instead: the objective is
    deterministic, a repeat would only cost a simulation.
    """
    from optuna.distributions import FloatDistribution
    from optuna.trial import TrialState

    dists = {k: FloatDistribution(lo, hi) for k, (lo, hi) in (space or {}).items()}
    with storage_lock(url, f"study:{name}") as locked:
        _fail_dead(study, locked)
        trials = study.get_trials(deepcopy=False)
        if sum(t.state in (TrialState.COMPLETE, TrialState.RUNNING) for t in trials) >= budget:
            return None
        seen = {
            tuple(sorted(t.params.items())): t.number
            for t in trials
            if t.state in (TrialState.COMPLETE, TrialState.RUNNING)
        }
        trial = study.ask(dists)
        repeats = seen.get(tuple(sorted(trial.params.items()))) if dists else None
        if repeats is not None:
            study._storage.set_trial_system_attr(trial._trial_id, DUPLICATE_ATTR, repeats)
            study.tell(trial, state=TrialState.PRUNED)
            study.enqueue_trial(_random_point(space or {}, trial.number), skip_if_exists=True)
            trial = study.ask(dists)
        study._storage.set_trial_system_attr(
            trial._trial_id, WORKER_ATTR, [socket.gethostname(), os.getpid()]
        )
        return trial


def _polish(study, url: str, name: str, trial, settings: Settings) -> None:
    """Enqueue the height polish of the finished ``trial`` (see the package docstring)."""
    from optuna.trial import TrialState

    depth = trial.user_attrs.get("polish_depth", 0)
    with storage_lock(url, f"study:{name}"):
        trials = study.get_trials(deepcopy=False)
        # Polish only within the budget: a queued trial nobody runs would stay WAITING.
        planned = sum(
            t.state in (TrialState.COMPLETE, TrialState.RUNNING, TrialState.WAITING) for t in trials
        )
        least = least_objective(trials)
        if (
            planned >= settings.trials
            or trial.state != TrialState.COMPLETE
            or not is_feasible(trial)
            or not (
                (least is not None and least.number == trial.number)
                or 0 < depth < MAX_POLISH
                or (depth == 0 and promising(trial, least))
            )
        ):
            return
        x = polish_step(trial, settings.tolerance)
        if x is not None:
            study.enqueue_trial(
                x, {"polish_depth": depth + 1, "polish_from": polish_origin(trial)}, skip_if_exists=True
            )


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0][:200] if text else ''}"


def run_worker(
    spec: RobotSpec,
    height: float,
    settings: Settings,
    storage_url: str,
    name: str,
    on_trial: Callable[[Progress], None] | None = None,
) -> tuple[bool, float]:
    """Optimize in this process until the budget, the early stop or Ctrl-C.

    The sampler's seed is ``settings.seed`` plus this worker's slot in the study.

    Returns (interrupted, simulation seconds). Raises :class:`StudyFailed` (one line)
    rather than failing trials without end: when ``MAX_FAILED_IN_A_ROW`` trials in a row
    raised (a robot or setting the objective cannot run), or when none of the study's
    first :data:`~wheeljump.botp._policy.FIRST_TRIALS` trials is feasible (the most
    common failure and what to change).
    """
    import optuna
    from optuna.storages import fail_stale_trials
    from optuna.storages._heartbeat import get_heartbeat_thread
    from optuna.trial import TrialState

    storage = open_storage(storage_url)
    study = optuna.load_study(study_name=name, storage=storage)
    study.sampler = sampler(spec, settings, settings.seed + _take_slot(study, storage_url, name))
    objective = Objective(spec, height, settings)
    failed = 0
    with StopFlag() as flag:
        while not flag.set:
            trials = study.get_trials(deepcopy=False)
            n_done = sum(t.state == TrialState.COMPLETE for t in trials)
            if n_done >= settings.trials or should_stop(trials, settings):
                break
            fail_stale_trials(study)
            trial = _claim(study, storage_url, name, settings.trials, objective.space)
            if trial is None:
                time.sleep(CLAIM_POLL_S)
                continue
            error: Exception | None = None
            with get_heartbeat_thread(trial._trial_id, study._storage):
                try:
                    value = objective(trial)
                except Exception as exc:  # noqa: BLE001 -- counted, then a one-line error
                    error = exc
                    trial.set_user_attr(FAILURE_ATTR, _one_line(exc))
            try:
                if error is None:
                    frozen = study.tell(trial, value)
                else:
                    frozen = study.tell(trial, state=TrialState.FAIL)
            except (RuntimeError, ValueError) as exc:
                # Another worker failed this trial as stale (a heartbeat delayed beyond the
                # grace period) and runs its retry: that copy counts, this one is dropped.
                if "Cannot tell" not in str(exc):
                    raise
                continue
            if error is not None:
                failed += 1
                print(f"trial {trial.number} failed: {_one_line(error)}", file=sys.stderr)
                if failed >= MAX_FAILED_IN_A_ROW:
                    raise StudyFailed(
                        f"study {name!r} stopped: {failed} trials in a row failed, "
                        f"the last with {_one_line(error)}"
                    )
            else:
                failed = 0
            trials = study.get_trials(deepcopy=False)
            why = failed_start(trials)
            if why is not None:
                raise StudyFailed(f"study {name!r} stopped: {why}")
            if error is not None:
                continue
            if on_trial is not None:
                on_trial(progress_of(trials, settings.trials))
            n_done = sum(t.state == TrialState.COMPLETE for t in trials)
            if flag.set or n_done >= settings.trials or should_stop(trials, settings):
                break
            if settings.polish:
                _polish(study, storage_url, name, frozen, settings)
        return flag.set, objective.sim_seconds


def worker_main(
    spec_dict: dict, height: float, settings: Settings, storage_url: str, name: str
) -> tuple[bool, float]:
    """:func:`run_worker` in a pool process (the spec travels as a dict)."""
    return run_worker(robot.from_dict(spec_dict), height, settings, storage_url, name)
