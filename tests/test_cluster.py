"""The cluster path on a real PostgreSQL server: many processes, one storage, one study.

The server comes from ``WHEELJUMP_TEST_POSTGRES`` (a SQLAlchemy URL of a database the
tests may create databases with; ``.ci/run`` starts a throwaway cluster and sets it).
Every test works in a fresh database of its own, so the first processes to open it
race to create Optuna's tables.
"""

import json
import os
import signal
import subprocess
import sys
import time
import uuid

import optuna
import pytest

from wheeljump import botp
from wheeljump.botp._policy import best_trial, trial_result

URL = os.environ.get("WHEELJUMP_TEST_POSTGRES")
# CI sets WHEELJUMP_REQUIRE_POSTGRES=1: there a missing server fails the tests, never skips them.
if not URL and os.environ.get("WHEELJUMP_REQUIRE_POSTGRES") == "1":
    raise RuntimeError(
        "WHEELJUMP_REQUIRE_POSTGRES=1 but WHEELJUMP_TEST_POSTGRES is not set: "
        "the PostgreSQL server of .ci/run did not start (see its log above)"
    )
CLI = [sys.executable, "-m", "wheeljump.cli"]
HEIGHT = 0.3  # m

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        not URL, reason="WHEELJUMP_TEST_POSTGRES is not set (no PostgreSQL server; .ci/run starts one)"
    ),
]


@pytest.fixture
def fresh_db():
    """The URL of a new, empty database on the server (dropped afterwards)."""
    from sqlalchemy import create_engine, text
    from sqlalchemy.engine import make_url

    name = f"wj_{uuid.uuid4().hex[:12]}"
    admin = create_engine(URL, isolation_level="AUTOCOMMIT")
    with admin.connect() as conn:
        conn.execute(text(f'CREATE DATABASE "{name}"'))
    yield make_url(URL).set(database=name).render_as_string(hide_password=False)
    with admin.connect() as conn:
        conn.execute(text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
    admin.dispose()


def _trials(url: str, name: str) -> list:
    return optuna.load_study(study_name=name, storage=url).get_trials(deepcopy=False)


def _complete(url: str, name: str) -> list:
    return [t for t in _trials(url, name) if t.state == optuna.trial.TrialState.COMPLETE]


def _n_complete(url: str, name: str) -> int:
    try:
        return len(_complete(url, name))
    except Exception:  # noqa: BLE001 -- the tables or the study do not exist yet
        return 0


def _optimize(url: str, name: str, trials: int, *extra: str) -> list[str]:
    return CLI + [
        "optimize",
        "--height",
        str(HEIGHT),
        "--storage",
        url,
        "--study",
        name,
        "--trials",
        str(trials),
        "--patience",
        "0",
        "--landing",
        "hard",  # the take-off study is what is shared; the landing's would follow in each
        "--json",
        *extra,
    ]


def _start_together(commands: list[list[str]]) -> list[subprocess.Popen]:
    """Start the commands at one instant: each waits for the same wall-clock moment."""
    at = time.time() + 1.0
    gate = (
        f"import time, runpy, sys; time.sleep(max(0.0, {at!r} - time.time())); "
        f"sys.argv = ['wheeljump'] + sys.argv[1:]; runpy.run_module('wheeljump.cli', "
        f"run_name='__main__')"
    )
    return [
        subprocess.Popen(
            [sys.executable, "-c", gate, *cmd[len(CLI) :]],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for cmd in commands
    ]


def _open_at(url: str, at: float) -> str:
    """Open the storage at wall-clock time ``at`` (in a pool worker): 'ok' or the error."""
    time.sleep(max(0.0, at - time.time()))
    try:
        botp.open_storage(url)
    except Exception as exc:  # noqa: BLE001 -- reported to the test
        return str(exc)
    return "ok"


def test_processes_opening_a_fresh_database_at_once_create_its_tables_once(fresh_db):
    """Without the schema lock, 4 processes at one instant fail about one time in three
    with ``duplicate key value violates unique constraint`` (or ``relation already exists``)."""
    from wheeljump import pool

    at = time.time() + 3.0  # after the workers have started
    assert list(pool.imap(_open_at, [(fresh_db, at)] * 4, 4)) == ["ok"] * 4
    assert optuna.get_all_study_summaries(fresh_db) == []  # the tables are there and usable


def _assert_unique_params(trials) -> None:
    keys = [tuple(sorted(t.params.items())) for t in trials]
    assert len(set(keys)) == len(keys), "two COMPLETE trials share their parameters"


def test_two_processes_at_once_share_one_fresh_study_exactly(fresh_db):
    """Schema race, exact budget, no repeated trial, the answer is the study's best."""
    name, budget = "shared", 10
    procs = _start_together(
        [
            _optimize(fresh_db, name, budget, "--join"),
            _optimize(fresh_db, name, budget, "--join", "--workers", "2"),
        ]
    )
    outs = [p.communicate(timeout=600) for p in procs]
    for p, (_, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0, err
        assert "Traceback" not in err
    trials = _trials(fresh_db, name)
    done = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(done) == budget  # the budget holds exactly
    assert all(t.state == optuna.trial.TrialState.COMPLETE for t in trials)  # none lost or left
    _assert_unique_params(done)
    best = best_trial(trials)
    for out, _ in outs:
        res = json.loads(out)
        assert res["n_trials"] == budget
        assert res["params"] == trial_result(best)["params"]  # the answer is the best trial


def test_a_killed_process_loses_at_most_its_trial_in_flight(fresh_db):
    """kill -9 of one of two processes: the other ends the budget, --resume extends it."""
    name, budget = "kill-me", 10
    victim, survivor = (
        subprocess.Popen(
            _optimize(fresh_db, name, budget, "--join"),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(2)
    )
    t0 = time.monotonic()
    while _n_complete(fresh_db, name) < 3:
        assert time.monotonic() - t0 < 300 and victim.poll() is None, "no progress"
        time.sleep(0.2)
    os.kill(victim.pid, signal.SIGKILL)
    victim.communicate(timeout=30)
    before = {t.number: t.value for t in _complete(fresh_db, name)}
    out, err = survivor.communicate(timeout=600)
    assert survivor.returncode == 0, err
    assert json.loads(out)["n_trials"] == budget
    trials = _trials(fresh_db, name)
    states = [t.state for t in trials]
    assert states.count(optuna.trial.TrialState.COMPLETE) == budget
    assert states.count(optuna.trial.TrialState.FAIL) <= 1  # at most the trial in flight
    assert optuna.trial.TrialState.RUNNING not in states  # the dead trial was failed, not left
    done = subprocess.run(
        _optimize(fresh_db, name, budget + 3, "--resume"), capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    after = _complete(fresh_db, name)
    assert {t.number: t.value for t in after if t.number in before} == before  # kept as they were
    assert len(after) == budget + 3 and json.loads(done.stdout)["n_trials"] == budget + 3
    _assert_unique_params(after)


def test_library_build_from_two_processes_makes_one_library(fresh_db, tmp_path):
    outs = [tmp_path / "a.json", tmp_path / "b.json"]
    cmd = CLI + ["library", "build", "--heights", "0.25,0.35", "--trials", "4", "--storage", fresh_db]
    procs = _start_together([cmd + ["--out", str(o)] for o in outs])
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
    a, b = (json.loads(o.read_text()) for o in outs)
    assert a == b and [e["height"] for e in a["entries"]] == [0.25, 0.35]
    studies = optuna.get_all_study_summaries(fresh_db)
    assert sorted(s.study_name for s in studies) == sorted(e["study"] for e in a["entries"])
    for e in a["entries"]:
        done = _complete(fresh_db, e["study"])
        assert len(done) == 4 == e["n_trials"]
        _assert_unique_params(done)
