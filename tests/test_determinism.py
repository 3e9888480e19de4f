"""Determinism through the CLI: the same inputs and seed give the same output to the last digit.

Every run is a fresh process with its own ``PYTHONHASHSEED``, so nothing may hang on
set or dict order, on the clock or on memory addresses. (The in-process twin of the
optimize check is ``test_botp.test_a_short_study_reaches_two_percent_and_is_deterministic``.)
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

CLI = [sys.executable, "-m", "wheeljump.cli"]
HEIGHT = "0.3"
VOLATILE = ("wall_time", "storage")  # the clock and the file name: all else must agree


def _start(args: list[str], cwd: Path, hash_seed: int) -> subprocess.Popen:
    env = {**os.environ, "PYTHONHASHSEED": str(hash_seed)}
    return subprocess.Popen(
        CLI + args, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _finish(procs: list[subprocess.Popen]) -> list[str]:
    outs = []
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        outs.append(out)
    return outs


def _twice(args: list[str], cwd: Path, tag: str = "") -> list[str]:
    """``args`` run twice at once (``{i}`` in an argument becomes the run's index)."""
    return _finish([_start([a.replace("{i}", f"{tag}{i}") for a in args], cwd, 1 + 17 * i) for i in range(2)])


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("determinism")
    # 8 trials: the 2 model warm starts, 4 random ones, then 2 from the GP (or the polish)
    opt = _twice(
        [
            "optimize",
            "--height",
            HEIGHT,
            "--trials",
            "8",
            "--patience",
            "0",
            "--storage",
            "sqlite:///s{i}.db",
            "--out",
            "plan{i}.json",
            "--json",
        ],
        d,
    )
    wjbd = _twice(
        ["jump", "--height", HEIGHT, "--method", "wjbd", "--json", "--save-trajectory", "tr{i}.csv"],
        d,
        "wjbd",
    )
    botp = _twice(
        [
            "jump",
            "--height",
            HEIGHT,
            "--method",
            "botp",
            "--plan",
            "plan0.json",
            "--json",
            "--save-trajectory",
            "tr{i}.npz",
        ],
        d,
        "botp",
    )
    return d, opt, wjbd, botp


def test_wjbd_jump_is_identical_to_the_last_digit(runs):
    d, _, (a, b), _ = runs
    assert a == b
    assert json.loads(a)["landed"]
    assert (d / "trwjbd0.csv").read_bytes() == (d / "trwjbd1.csv").read_bytes()  # every sample


def test_botp_plan_jump_is_identical_to_the_last_digit(runs):
    d, _, _, (a, b) = runs
    assert a == b
    import numpy as np

    with np.load(d / "trbotp0.npz") as x, np.load(d / "trbotp1.npz") as y:
        assert sorted(x.files) == sorted(y.files)
        for k in x.files:
            assert np.array_equal(x[k], y[k]), k


def test_the_plan_replays_what_the_optimizer_measured(runs):
    """`jump --plan` in a new process gives exactly the metrics optimize stored with the plan."""
    d, _, _, (a, _) = runs
    stored = json.loads((d / "plan0.json").read_text())["metrics"]
    replayed = {k: v for k, v in json.loads(a).items() if k in stored}
    assert replayed == stored


def test_optimize_with_one_worker_gives_the_same_best_trial(runs):
    d, (a, b), _, _ = runs
    x, y = json.loads(a), json.loads(b)
    for k in VOLATILE:
        x.pop(k), y.pop(k)
    assert x == y  # params, metrics, trial_of_best, n_trials: to the last digit
    p0, p1 = (json.loads((d / f"plan{i}.json").read_text()) for i in range(2))
    assert p0["params"] == p1["params"] and p0["metrics"] == p1["metrics"]
