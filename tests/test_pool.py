"""The one process pool: results in order or as they come, polling, the worker's thread limit."""

import os
import subprocess
import sys
import time

import pytest

from wheeljump import pool
from wheeljump.errors import InputError


def test_results_in_job_order_or_as_they_finish():
    jobs = [(2, 10), (3, 4), (5, 2)]
    assert list(pool.imap(pow, jobs, 2)) == [1024, 81, 25]
    assert sorted(pool.imap(pow, jobs, 2, ordered=False)) == [25, 81, 1024]


def test_poll_runs_while_the_workers_work():
    calls = []
    t0 = time.monotonic()
    assert list(pool.imap(time.sleep, [(1.0,)], 1, poll=lambda: calls.append(1), poll_s=0.1)) == [None]
    assert time.monotonic() - t0 >= 1.0 and len(calls) >= 3


def test_workers_get_one_thread_and_importing_changes_no_environment(monkeypatch):
    monkeypatch.delenv(pool.THREADS_VARIABLE, raising=False)
    assert list(pool.imap(os.getenv, [(pool.THREADS_VARIABLE,)], 1)) == ["1"]
    assert pool.THREADS_VARIABLE not in os.environ  # set in the worker, not here
    monkeypatch.setenv(pool.THREADS_VARIABLE, "3")
    assert list(pool.imap(os.getenv, [(pool.THREADS_VARIABLE,)], 1)) == ["3"]  # the caller's wins
    env = {k: v for k, v in os.environ.items() if k != pool.THREADS_VARIABLE}
    code = (
        "import os, sys, wheeljump.botp, wheeljump.pool, wheeljump.library; "
        "print(os.environ.get('OMP_NUM_THREADS'), 'optuna' in sys.modules, "
        "'torch' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    ).stdout.split()
    assert out == ["None", "False", "False"]


@pytest.mark.parametrize("bad", [0, 65, True, 1.5, "2"])
def test_worker_counts_are_checked(bad):
    with pytest.raises(InputError, match=r"--workers must be an integer in \[1, 64\]"):
        pool.check_workers(bad)
