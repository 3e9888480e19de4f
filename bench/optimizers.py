"""Optimizer efficiency: BOTP against its peers on the identical objective.

    python -m bench --only optimizers [--quick]
    python bench/optimizers.py [--heights 0.2 0.3 0.4] [--seeds 5] [--trials 100]
                               [--optimizers botp tpe ...] [--out bench/results]

Every optimizer minimises the same objective on the default robot, sigmoid profile and
the same budget: the objective of a plan is ``botp._objective.evaluate(spec, h, params).objective``
(squared relative height error plus the weighted knee energy), its feasibility
``Evaluation.feasible`` (torque step, landing, knee range). The optimizers
(:data:`OPTIMIZERS`):

- ``botp``: ``botp.optimize`` as shipped (GPSampler with the constraints, the W-JBD-narrowed
  space via ``speed_ratio``, two warm-start trials, the height polish), early stop off;
- ``botp-raw``: the same with ``narrowed=False``: raw ``takeoff_speed`` in (1, 5) m/s, no
  warm start; the height polish still runs (it needs no model);
- ``gp-raw``: ``narrowed=False, polish=False``: Optuna's GPSampler with the constraints alone;
- ``advisor``: the paper's optimizer as it ran, Advisor 0.1.6's ``BayesianOptimization``
  written here from its description (:func:`advisor_suggest`): 25 uniform random trials,
  then a scikit-learn GP (Matern 5/2, ``alpha`` 1e-10, i.e. no noise term, no output
  normalisation, raw parameter units, 25 restarts of the kernel fit) scored on 100,000
  uniform random candidates, next point = argmin of mean + 5 std (the sign bug: it shuns
  uncertain regions). It knows no constraints: an infeasible trial just gives its objective;
- ``advisor-lcb``: the same with the sign fixed, argmin of mean - 5 std;
- ``tpe``: Optuna's TPESampler (defaults, with the constraints), ``cmaes``: CmaEsSampler
  (defaults; no constraints), ``random``: RandomSampler.

All but ``botp`` search the full raw space ``botp._space.search_space(spec, profile, narrowed=False)``
with no warm start. Counted per run: the first (feasible) trial with |height error| <= 0.5 %
and <= 0.2 %, the answer (the rule of ``botp._policy.best_trial``: the feasible trial of least
objective among those within ``botp._settings.TOLERANCE`` of the height, else among all feasible ones),
its height error and knee energy, the wall time, and the optimizer's overhead per trial (wall
time minus the time inside ``to_params`` + ``evaluate``; for ``botp*`` it also holds the
SQLite storage and the replay of the answer, as shipped).

Writes ``optimizers.json`` (per run and per optimizer and height) and ``optimizers_trials.json``
(every trial's objective, signed relative height error, knee energy in J and feasibility 0/1,
5 significant digits) to ``--out``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core per optimizer, before numpy loads

import numpy as np

from wheeljump import botp, robot
from wheeljump.botp._objective import Evaluation, evaluate
from wheeljump.botp._settings import TOLERANCE
from wheeljump.botp._space import search_space, to_params
from wheeljump.botp._storage import quiet_optuna
from wheeljump.files import dumps_json, write_json_atomic, write_text_atomic

HEIGHTS = (0.2, 0.3, 0.4)  # m
PROFILE = "sigmoid"
THRESHOLDS = (0.005, 0.002)  # |relative height error| counted as "trials to"
ADVISOR_KAPPA = 5.0
ADVISOR_RANDOM = 25  # random trials before the GP (the paper's runs)
ADVISOR_CANDIDATES = 100_000
ADVISOR_RESTARTS = 25  # n_restarts_optimizer of Advisor's GaussianProcessRegressor
ADVISOR_ALPHA = 1e-10  # scikit-learn's default jitter: no noise term
PREDICT_CHUNK = 2000  # candidates per GP prediction (same numbers, 3-5x faster than all at once)

OPTIMIZERS = {
    "botp": "BOTP (GPSampler, W-JBD-narrowed, warm start, polish)",
    "botp-raw": "BOTP un-narrowed (GPSampler, raw speed, no warm start, polish)",
    "gp-raw": "GPSampler alone (raw space, no warm start, no polish)",
    "advisor": "Advisor as it ran (GP, argmin mean + 5 std)",
    "advisor-lcb": "Advisor, sign fixed (GP, argmin mean - 5 std)",
    "tpe": "Optuna TPE",
    "cmaes": "Optuna CMA-ES",
    "random": "random search",
}


# ---------------------------------------------------------------- the shared objective
class Evaluator:
    """The one objective every peer calls: raw searched values -> ``botp._objective.evaluate``."""

    def __init__(self, spec: robot.RobotSpec, height: float) -> None:
        self.spec, self.height = spec, height
        self.space = search_space(spec, PROFILE, narrowed=False)
        self.records: list[dict[str, Any]] = []
        self.eval_s = 0.0

    def __call__(self, x: dict[str, float]) -> Evaluation:
        t0 = time.perf_counter()
        ev = evaluate(self.spec, self.height, to_params(self.spec, self.height, PROFILE, x))
        self.eval_s += time.perf_counter() - t0
        self.records.append(
            {
                "objective": ev.objective,
                "height_error": ev.metrics.height_error,
                "energy": ev.metrics.energy,
                "feasible": ev.feasible,
            }
        )
        return ev


def answer(records: list[dict[str, Any]], tolerance: float = TOLERANCE) -> dict[str, Any] | None:
    """The record ``botp._policy.best_trial`` would answer with (None without a feasible trial)."""
    ok = [r for r in records if r["feasible"]]
    close = [r for r in ok if abs(r["height_error"]) <= tolerance]
    pool = close or ok
    return min(pool, key=lambda r: r["objective"]) if pool else None


def trials_to(records: list[dict[str, Any]], threshold: float) -> int | None:
    """1-based index of the first feasible trial with |height error| <= ``threshold``."""
    return next(
        (i + 1 for i, r in enumerate(records) if r["feasible"] and abs(r["height_error"]) <= threshold), None
    )


# ---------------------------------------------------------------- Advisor, from its description
def advisor_suggest(
    x: np.ndarray,
    y: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    rng: np.random.Generator,
    kappa: float = ADVISOR_KAPPA,
    n_candidates: int = ADVISOR_CANDIDATES,
    restarts: int = ADVISOR_RESTARTS,
    random_state: int = 0,
) -> tuple[np.ndarray, int]:
    """Advisor's next point after the random start: argmin of ``mean + kappa * std``.

    ``kappa`` > 0 is Advisor as it ran when minimising (pessimistic); ``kappa`` < 0 is a
    lower confidence bound. The GP is scikit-learn's with a Matern 5/2 kernel of unit
    amplitude, fitted on raw parameter values and raw objective values. Should its
    Cholesky fail on near-duplicate points, ``alpha`` is raised 100-fold until it fits
    (Advisor itself would have failed the suggestion).

    Args:
        x: (n, d) evaluated points; y: (n,) their objective values.
        lower, upper: (d,) bounds of the search box.
        rng: draws the candidates.
    Returns:
        (the next point, the number of times ``alpha`` had to be raised).
    """
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import Matern

    alpha, raised = ADVISOR_ALPHA, 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        while True:
            gp = GaussianProcessRegressor(
                kernel=Matern(nu=2.5), alpha=alpha, n_restarts_optimizer=restarts, random_state=random_state
            )
            try:
                gp.fit(x, y)
                break
            except np.linalg.LinAlgError:
                if alpha > 1e-2:
                    raise
                alpha, raised = alpha * 100, raised + 1
    candidates = rng.uniform(lower, upper, size=(n_candidates, len(lower)))
    score = np.empty(n_candidates)
    for i in range(0, n_candidates, PREDICT_CHUNK):
        mean, std = gp.predict(candidates[i : i + PREDICT_CHUNK], return_std=True)
        score[i : i + PREDICT_CHUNK] = mean + kappa * std
    return np.clip(candidates[int(np.argmin(score))], lower, upper), raised


def advisor_minimize(
    f: Callable[[np.ndarray], float],
    lower: np.ndarray,
    upper: np.ndarray,
    trials: int,
    seed: int,
    kappa: float = ADVISOR_KAPPA,
    n_random: int = ADVISOR_RANDOM,
    n_candidates: int = ADVISOR_CANDIDATES,
    restarts: int = ADVISOR_RESTARTS,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Advisor's loop: ``n_random`` uniform trials, then :func:`advisor_suggest` each trial.

    Returns (points (trials, d), values (trials,), times ``alpha`` was raised).
    """
    from threadpoolctl import threadpool_limits

    rng = np.random.default_rng(seed)
    xs: list[np.ndarray] = []
    ys: list[float] = []
    raised = 0
    with threadpool_limits(1):
        for i in range(trials):
            if i < n_random:
                x = rng.uniform(lower, upper)
            else:
                x, r = advisor_suggest(
                    np.array(xs),
                    np.array(ys),
                    lower,
                    upper,
                    rng,
                    kappa,
                    n_candidates,
                    restarts,
                    random_state=seed * 1000 + i,
                )
                raised += r
            xs.append(x)
            ys.append(float(f(x)))
    return np.array(xs), np.array(ys), raised


# ---------------------------------------------------------------- one run of one optimizer
def _run_botp(spec, height: float, seed: int, trials: int, variant: str) -> dict[str, Any]:
    kw = {"narrowed": variant == "botp", "polish": variant != "gp-raw"}
    settings = botp.Settings(profile=PROFILE, trials=trials, seed=seed, patience=0, **kw)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        r = botp.optimize(spec, height, settings, f"sqlite:///{Path(tmp) / 'bench.db'}")
        wall = time.perf_counter() - t0
    records = [{k: h[k] for k in ("objective", "height_error", "energy", "feasible")} for h in r.history]
    best = None if r.metrics is None else {"height_error": r.metrics.height_error, "energy": r.metrics.energy}
    return {"records": records, "wall_s": wall, "eval_s": r.simulation_time, "best": best}


def _run_optuna(spec, height: float, seed: int, trials: int, variant: str) -> dict[str, Any]:
    import optuna

    quiet_optuna(optuna)
    ev = Evaluator(spec, height)
    constrained = variant == "tpe"
    if variant == "tpe":
        sampler = optuna.samplers.TPESampler(seed=seed)  # reads Trial.set_constraint
    elif variant == "cmaes":
        sampler = optuna.samplers.CmaEsSampler(seed=seed)
    else:
        sampler = optuna.samplers.RandomSampler(seed=seed)

    def objective(trial) -> float:
        e = ev({k: trial.suggest_float(k, lo, hi) for k, (lo, hi) in ev.space.items()})
        if constrained:  # CmaEsSampler would ignore them (and warn), random needs none
            trial.set_constraint("feasibility", max(e.constraints))
        return e.objective

    t0 = time.perf_counter()
    study = optuna.create_study(direction="minimize", sampler=sampler)
    study.optimize(objective, n_trials=trials, gc_after_trial=False)
    wall = time.perf_counter() - t0
    return {"records": ev.records, "wall_s": wall, "eval_s": ev.eval_s, "best": answer(ev.records)}


def _run_advisor(spec, height: float, seed: int, trials: int, variant: str) -> dict[str, Any]:
    ev = Evaluator(spec, height)
    names = list(ev.space)
    lower = np.array([ev.space[k][0] for k in names])
    upper = np.array([ev.space[k][1] for k in names])
    kappa = ADVISOR_KAPPA if variant == "advisor" else -ADVISOR_KAPPA
    t0 = time.perf_counter()
    _, _, raised = advisor_minimize(
        lambda x: ev(dict(zip(names, map(float, x), strict=True))).objective,
        lower,
        upper,
        trials,
        seed,
        kappa,
    )
    wall = time.perf_counter() - t0
    return {
        "records": ev.records,
        "wall_s": wall,
        "eval_s": ev.eval_s,
        "best": answer(ev.records),
        "alpha_raised": raised,
    }


RUNNERS = {
    "botp": _run_botp,
    "botp-raw": _run_botp,
    "gp-raw": _run_botp,
    "advisor": _run_advisor,
    "advisor-lcb": _run_advisor,
    "tpe": _run_optuna,
    "cmaes": _run_optuna,
    "random": _run_optuna,
}


def run_one(name: str, spec: robot.RobotSpec, height: float, seed: int, trials: int) -> dict[str, Any]:
    """One run of optimizer ``name``: its per-trial records and summary."""
    out = RUNNERS[name](spec, height, seed, trials, name)
    recs = out["records"]
    best = out["best"]
    return {
        "optimizer": name,
        "height": height,
        "seed": seed,
        "n_trials": len(recs),
        "n_feasible": sum(r["feasible"] for r in recs),
        **{f"trials_to_{100 * t:.1f}%": trials_to(recs, t) for t in THRESHOLDS},
        "best_height_error": None if best is None else best["height_error"],
        "best_energy_J": None if best is None else best["energy"],
        "wall_s": out["wall_s"],
        "eval_s": out["eval_s"],
        "overhead_ms_per_trial": 1000 * (out["wall_s"] - out["eval_s"]) / max(len(recs), 1),
        **({"alpha_raised": out["alpha_raised"]} if "alpha_raised" in out else {}),
        "records": recs,
    }


# ---------------------------------------------------------------- aggregation
def _median(values: list[float | None]) -> float | None:
    """Median with None (never reached) counted as +inf; None if that median is infinite."""
    m = statistics.median(math.inf if v is None else v for v in values)
    return None if math.isinf(m) else m


def aggregate(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (optimizer, height) over seeds, and one per optimizer over all heights."""
    rows = []
    keys = sorted(
        {(r["optimizer"], r["height"]) for r in runs}, key=lambda k: (list(OPTIMIZERS).index(k[0]), k[1])
    )
    groups = [
        ((name, h), [r for r in runs if (r["optimizer"], r["height"]) == (name, h)]) for name, h in keys
    ]
    groups += [
        ((name, None), [r for r in runs if r["optimizer"] == name])
        for name in OPTIMIZERS
        if any(r["optimizer"] == name for r in runs)
    ]
    for (name, h), rs in groups:
        row: dict[str, Any] = {"optimizer": name, "height": h, "seeds": len(rs)}
        for t in THRESHOLDS:
            v = [r[f"trials_to_{100 * t:.1f}%"] for r in rs]
            reached = [x for x in v if x is not None]
            row[f"trials_to_{100 * t:.1f}%"] = {
                "median": _median(v),
                "min": min(reached) if reached else None,
                "max": None if None in v else max(v),
                "reached": len(reached),
            }
        errs = [abs(r["best_height_error"]) for r in rs if r["best_height_error"] is not None]
        energies = [r["best_energy_J"] for r in rs if r["best_energy_J"] is not None]
        row["abs_error_median"] = statistics.median(errs) if errs else None
        row["abs_error_max"] = max(errs) if errs else None
        row["energy_J_median"] = statistics.median(energies) if energies else None
        row["wall_s_median"] = statistics.median(r["wall_s"] for r in rs)
        row["overhead_ms_median"] = statistics.median(r["overhead_ms_per_trial"] for r in rs)
        row["feasible_fraction"] = sum(r["n_feasible"] for r in rs) / sum(r["n_trials"] for r in rs)
        rows.append(row)
    return rows


TRIAL_COLUMNS = ("objective", "height_error", "energy", "feasible")  # of optimizers_trials.json


def _round(x: Any) -> Any:
    if isinstance(x, bool):
        return int(x)
    return float(f"{x:.5g}") if isinstance(x, float) and math.isfinite(x) else x


def _write(args, command: str, runs: list[dict[str, Any]], load0, total: float) -> dict:
    """Write both JSON files for the runs so far (a killed run keeps what it finished)."""
    out = {
        "command": command,
        "machine": f"{platform.node()} {platform.machine()}, Python "
        f"{platform.python_version()}, {os.cpu_count()} cores",
        "load_average_start_end": [load0[0], os.getloadavg()[0]],
        "heights": args.heights,
        "seeds": args.seeds,
        "trials": args.trials,
        "profile": PROFILE,
        "total_s": total,
        "complete": len(runs) == len(args.heights) * len(args.optimizers) * args.seeds,
        "optimizers": OPTIMIZERS,
        "rows": aggregate(runs),
        "runs": [{k: v for k, v in r.items() if k != "records"} for r in runs],
    }
    args.out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(args.out / "optimizers.json", out)
    write_text_atomic(
        args.out / "optimizers_trials.json",
        dumps_json(
            {
                "columns": list(TRIAL_COLUMNS),
                "runs": [
                    {
                        "optimizer": r["optimizer"],
                        "height": r["height"],
                        "seed": r["seed"],
                        "trials": [[_round(x[k]) for k in TRIAL_COLUMNS] for x in r["records"]],
                    }
                    for r in runs
                ],
            },
            separators=(",", ":"),
        )
        + "\n",
    )
    return out


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--heights", type=float, nargs="+", default=list(HEIGHTS))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--optimizers", nargs="+", choices=list(OPTIMIZERS), default=list(OPTIMIZERS))
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    spec = robot.RobotSpec()
    runs = []
    t_start = time.perf_counter()
    load0 = os.getloadavg()
    command = "python bench/optimizers.py " + " ".join(sys.argv[1:] if argv is None else argv)
    for h in args.heights:
        for name in args.optimizers:
            for seed in range(args.seeds):
                r = run_one(name, spec, h, seed, args.trials)
                runs.append(r)
                ttt = [r[f"trials_to_{100 * t:.1f}%"] for t in THRESHOLDS]
                err = r["best_height_error"]
                print(
                    f"{h:.2f} m {name:12s} seed {seed}: trials to 0.5 % {ttt[0]}, to 0.2 % "
                    f"{ttt[1]}, answer {'-' if err is None else f'{100 * err:+.3f} %'}, "
                    f"{r['wall_s']:.1f} s ({r['overhead_ms_per_trial']:.0f} ms/trial overhead)",
                    flush=True,
                )
                out = _write(args, command, runs, load0, time.perf_counter() - t_start)
    print(f"{len(runs)} runs in {out['total_s']:.0f} s -> {args.out / 'optimizers.json'}")
    return out


if __name__ == "__main__":
    main()
