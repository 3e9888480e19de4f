"""Where BOTP studies live: Optuna RDB storages, study names, creating and joining studies.

Several processes (``--workers``, or the same command on many machines) may share one
storage and one study. What must not interleave between them -- creating the tables of
a fresh database, creating a study and enqueuing its warm start, claiming a trial of the
budget -- runs under :func:`storage_lock`: a PostgreSQL advisory lock on a server, a
file lock (``flock``) named after a SQLite file, in the temporary directory. Other
SQLAlchemy databases get no lock (the budget may then overshoot by a trial per worker).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
import time
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from wheeljump import plans, robot
from wheeljump.errors import InputError
from wheeljump.pool import limit_threads
from wheeljump.robot import RobotSpec

from ._policy import best_trial, trial_result
from ._settings import HEARTBEAT_S, STALE_AFTER_S, Settings
from ._space import warm_start

SCHEMA_ATTEMPTS = 5  # opening a storage whose tables another process is creating


def study_name(spec: RobotSpec, height: float, profile: str, settings: Settings | None = None) -> str:
    """The default study name; a robust study's says its K, scale and robot seed."""
    name = f"wheeljump-{spec.hash()}-{profile}-h{height:.3f}"
    if settings is not None and settings.robust_samples > 0:
        name += f"-robust{settings.robust_samples}-p{settings.perturb:g}-s{settings.seed}"
        if settings.ranges:
            name += "-r" + hashlib.sha1(repr(settings.ranges).encode()).hexdigest()[:8]
    return name


def quiet_optuna(optuna) -> None:
    """Optuna's info logs and experimental-feature warnings off (we pin what we use)."""
    import warnings

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    # a worker that asks for a trial outside Study.optimize (ours claim trials under a lock)
    warnings.filterwarnings("ignore", message="Heartbeat of storage is supposed to be used")
    # a trial told twice on a database without a lock (two workers popped one queued trial)
    warnings.filterwarnings("ignore", message="The constraint value is ignored")


# ---------------------------------------------------------------- locks
_ENGINES: dict[str, Any] = {}


def _pg_engine(url: str):
    if url not in _ENGINES:
        from sqlalchemy import create_engine
        from sqlalchemy.pool import NullPool

        _ENGINES[url] = create_engine(url, poolclass=NullPool)
    return _ENGINES[url]


@contextlib.contextmanager
def storage_lock(url: str | None, key: str) -> Iterator[bool]:
    """Hold the inter-process lock ``key`` of storage ``url`` (see the module docstring).

    Yields whether a lock is really held (False for a storage without one). A lock is
    let go when its holder's process dies (the server ends its session; the kernel
    closes its file).
    """
    if not url:
        yield False
        return
    if url.startswith("postgresql"):
        from sqlalchemy import text

        k = zlib.crc32(f"wheeljump:{key}".encode())
        with _pg_engine(url).connect() as conn:
            conn.execute(text("SELECT pg_advisory_lock(:k)"), {"k": k})
            try:
                yield True
            finally:
                conn.execute(text("SELECT pg_advisory_unlock(:k)"), {"k": k})
        return
    path = _sqlite_path(url)
    try:
        import fcntl
    except ImportError:  # not POSIX
        path = None
    if path is None:
        yield False
        return
    digest = hashlib.sha1(f"{path.resolve()}\0{key}".encode()).hexdigest()[:16]
    folder = Path(tempfile.gettempdir()) / f"wheeljump-locks-{os.getuid()}"
    folder.mkdir(mode=0o700, exist_ok=True)
    lock = folder / f"{digest}.lock"
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield True
    finally:
        os.close(fd)  # releases the flock


def _sqlite_path(url: str) -> Path | None:
    if not url.startswith("sqlite"):
        return None
    from sqlalchemy.engine import make_url

    try:
        db = make_url(url).database
    except Exception:  # noqa: BLE001 -- left to RDBStorage's own message
        return None
    if not db or db == ":memory:" or db.startswith("file::memory:"):
        return None
    return Path(db)


# ---------------------------------------------------------------- storages
def _check_sqlite(url: str, create: bool) -> None:
    """Refuse a SQLite URL that cannot hold a shared, lasting study (before creating a file)."""
    from sqlalchemy.engine import make_url

    try:
        db = make_url(url).database
    except Exception:  # noqa: BLE001 -- left to RDBStorage's own message
        return
    if not db or db == ":memory:" or db.startswith("file::memory:"):
        raise InputError(
            f"--storage {url!r} is an in-memory SQLite database: it is lost on exit "
            f"and not shared with workers; use a file, sqlite:///FILE.db"
        )
    path = Path(db)
    if not path.parent.is_dir():
        raise InputError(
            f"cannot open storage {url!r}: directory {path.parent} does not exist "
            f"(valid: sqlite:///FILE.db in an existing directory)"
        )
    if not create and not path.exists():
        raise InputError(
            f"storage file not found: {path} (studies are created by `wheeljump optimize --storage {url}`)"
        )


def open_storage(url: str, create: bool = True):
    """An Optuna RDB storage for ``url`` (any SQLAlchemy URL), with a worker heartbeat.

    ``create`` False refuses a SQLite file that does not exist yet (rather than making
    an empty one), for commands that only read a study. Two processes opening a fresh
    database at once do not both create its tables (:func:`storage_lock`, and a retry
    for databases without a lock).
    """
    if "://" not in url:
        raise InputError(
            f"--storage must be a database URL such as sqlite:///studies.db or "
            f"postgresql://user@host/db, got {url!r}"
        )
    if url.startswith("sqlite"):
        _check_sqlite(url, create)
    import optuna
    from optuna.storages import RDBStorage, RetryHeartbeatStaleTrialCallback

    kwargs: dict[str, Any] = {}
    if url.startswith("sqlite"):
        kwargs["connect_args"] = {"timeout": 60}
        _sqlite_wal()
    quiet_optuna(optuna)
    for attempt in range(SCHEMA_ATTEMPTS):
        try:
            with storage_lock(url, "schema"):
                return RDBStorage(
                    url,
                    engine_kwargs=kwargs,
                    heartbeat_interval=HEARTBEAT_S,
                    grace_period=STALE_AFTER_S,
                    heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(1),
                )
        except Exception as exc:  # noqa: BLE001 -- SQLAlchemy's errors are many
            text = str(exc).strip()
            if "already exists" in text and attempt + 1 < SCHEMA_ATTEMPTS:
                time.sleep(0.2 * (attempt + 1))  # another process created the tables meanwhile
                continue
            first = text.splitlines()[0] if text else type(exc).__name__
            raise InputError(
                f"cannot open storage {url!r}: {first[:160]} (valid: a SQLAlchemy "
                f"URL such as sqlite:///studies.db)"
            ) from None
    raise AssertionError("unreachable")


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


def storage_url(storage) -> str | None:
    """The URL of an RDB storage (None for another kind)."""
    return getattr(storage, "url", None)


# ---------------------------------------------------------------- studies
def sampler(spec: RobotSpec, settings: Settings, seed: int):
    """GP-BO; the constraints are the trials' own (``Trial.set_constraint``).

    Sets ``OMP_NUM_THREADS=1`` (unless set) before PyTorch is first imported.
    """
    limit_threads()
    import optuna

    quiet_optuna(optuna)
    # The GP's note that its acquisition search is cut short once the study has converged
    # is no warning to the user (it printed amid the progress bar).
    optuna.logging.get_logger("optuna._gp.optim_mixed").setLevel(optuna.logging.ERROR)
    return optuna.samplers.GPSampler(
        seed=seed,
        deterministic_objective=True,
        n_startup_trials=settings.n_startup_trials
        + (len(warm_start(spec, settings.profile)) if settings.narrowed else 0),
    )


def study_exists(url: str, name: str) -> bool:
    """Whether the storage at ``url`` holds a study ``name`` (False if it does not exist yet)."""
    import optuna

    try:
        storage = open_storage(url, create=False)
    except InputError:
        return False
    return any(s.study_name == name for s in optuna.get_all_study_summaries(storage))


def create_or_load(
    spec: RobotSpec,
    height: float,
    settings: Settings,
    storage,
    name: str,
    resume: bool,
    join: bool = False,
    first: tuple[dict[str, float], ...] = (),
):
    """The study ``name``: created (with its warm start enqueued) or, with ``resume``, loaded.

    ``first``: searched values (as :func:`warm_start`'s) enqueued before the warm start
    when the study is created, e.g. a neighbouring height's optimum (continuation).

    With ``join``, the study is loaded when it exists and created when it does not: the
    same command on many processes or machines shares one study. Creation runs under
    the study's lock, so the warm start is enqueued once.
    """
    import optuna

    with storage_lock(storage_url(storage), f"study:{name}"):
        existing = {s.study_name: s for s in optuna.get_all_study_summaries(storage)}
        if name in existing and not (resume or join):
            n = existing[name].n_trials
            raise InputError(
                f"study {name!r} already exists ({n} trials); pass --resume to continue "
                f"it, --join to share it with other processes, or --study NAME to start another"
            )
        if name not in existing and resume and not join:
            known = ", ".join(sorted(existing)) or "none"
            raise InputError(f"no study {name!r} to resume in this storage (studies: {known})")
        study = optuna.create_study(
            study_name=name,
            storage=storage,
            direction="minimize",
            load_if_exists=True,
            sampler=sampler(spec, settings, settings.seed),
        )
        attrs = study.user_attrs
        if not attrs:
            study.set_user_attr("robot_hash", spec.hash())
            study.set_user_attr("robot", robot.to_dict(spec))
            study.set_user_attr("desired_height", height)
            study.set_user_attr("settings", settings.__dict__)
            if settings.narrowed:
                for x in (*first, *warm_start(spec, settings.profile, settings.robust_samples > 0)):
                    study.enqueue_trial(x, skip_if_exists=True)
        else:
            _check_matches(spec, height, settings, name, attrs)
    return study


def _check_matches(
    spec: RobotSpec, height: float, settings: Settings, name: str, attrs: dict[str, Any]
) -> None:
    if attrs.get("robot_hash") != spec.hash():
        raise InputError(
            f"study {name!r} was made for robot {attrs.get('robot_hash')}, not this robot ({spec.hash()})"
        )
    if abs(float(attrs.get("desired_height", height)) - height) > 1e-12:
        raise InputError(f"study {name!r} is for height {attrs['desired_height']} m, not {height}")
    stored = attrs.get("settings", {})
    mine = (settings.robust_samples, settings.perturb, settings.seed)
    theirs = (
        stored.get("robust_samples", 0),
        stored.get("perturb", settings.perturb),
        stored.get("seed", settings.seed),
    )
    ranges = [list(r) for r in settings.ranges]
    if mine[0] > 0 and ranges != stored.get("ranges", []):
        raise InputError(
            f"study {name!r} was made with perturbation ranges {stored.get('ranges', [])}, not {ranges}"
        )
    if mine[0] != theirs[0] or (mine[0] > 0 and mine != theirs):
        raise InputError(
            f"study {name!r} was made with robust_samples={theirs[0]}, "
            f"perturb={theirs[1]:g}, seed={theirs[2]} (its objective), not "
            f"robust_samples={mine[0]}, perturb={mine[1]:g}, seed={mine[2]}"
        )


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
        raise InputError(
            f"study {name!r} was made for robot {study.user_attrs.get('robot_hash')}, "
            f"not this robot ({spec.hash()}); pass its --robot file"
        )
    best = best_trial(study.get_trials(deepcopy=False))
    if best is None:
        raise InputError(f"study {name!r} has no feasible finished trial yet")
    return float(study.user_attrs["desired_height"]), plans.BotpParams.from_dict(trial_result(best)["params"])
