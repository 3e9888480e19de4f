"""One process pool for every parallel job of wheeljump (library build, robustness, optimize).

Workers are *spawned* (a fresh interpreter each: no forked MuJoCo or database state),
so a job's function and arguments must be picklable and every job carries its own
seed. :func:`imap` yields the results in job order or as they finish, and calls
``poll`` about every ``poll_s`` while it waits (progress bars read shared state there).

**Threads**: a spawned worker starts with ``OMP_NUM_THREADS=1`` unless the caller's
environment sets it (:func:`limit_threads`): several workers on one machine share its
cores, and PyTorch (behind Optuna's GP sampler) is faster so. The variable is set in the
worker before any job runs, never by importing this module.

**Ctrl-C**: with ``ignore_sigint`` (the default) the workers ignore SIGINT and the parent
alone reacts (an interrupt in the parent ends the pool). Jobs that stop cleanly on
their own (a BOTP worker finishes its trial in flight, :class:`StopFlag`) pass
``ignore_sigint=False`` and are left to do so; the parent then waits for them.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterable, Iterator
from typing import Any

DEFAULT_POLL_S = 0.5  # s between calls of ``poll`` while waiting for a result
THREADS_VARIABLE = "OMP_NUM_THREADS"


def limit_threads() -> None:
    """``OMP_NUM_THREADS=1`` unless set: call before PyTorch is first imported (it reads it once)."""
    os.environ.setdefault(THREADS_VARIABLE, "1")


def check_workers(workers: Any) -> int:
    """``workers`` as a process count in [1, 64], else an InputError naming ``--workers``."""
    from wheeljump.errors import InputError

    if not isinstance(workers, int) or isinstance(workers, bool) or not 1 <= workers <= 64:
        raise InputError(f"--workers must be an integer in [1, 64], got {workers!r}")
    return workers


class StopFlag:
    """SIGINT -> finish the work in flight, then stop (a second Ctrl-C interrupts at once).

    A context manager: inside it the first Ctrl-C only sets :attr:`set`; the previous
    handler comes back on exit. Outside the main thread it does nothing.
    """

    def __init__(self) -> None:
        self.set = False
        self._old: Any = None
        self._installed = False

    def __enter__(self) -> StopFlag:
        def handler(signum, frame):
            if self.set:
                raise KeyboardInterrupt
            self.set = True

        try:
            self._old = signal.signal(signal.SIGINT, handler)
            self._installed = True
        except ValueError:  # not the main thread
            self._installed = False
        return self

    def __exit__(self, *exc) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._old)


def _start_worker(ignore_sigint: bool, initializer: Callable[..., None] | None, initargs: tuple) -> None:
    limit_threads()
    if ignore_sigint:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    if initializer is not None:
        initializer(*initargs)


def _call(job: tuple[Callable[..., Any], tuple]) -> Any:
    fn, args = job
    return fn(*args)


def imap(
    fn: Callable[..., Any],
    jobs: Iterable[tuple],
    workers: int,
    *,
    ordered: bool = True,
    initializer: Callable[..., None] | None = None,
    initargs: tuple = (),
    ignore_sigint: bool = True,
    poll: Callable[[], None] | None = None,
    poll_s: float = DEFAULT_POLL_S,
) -> Iterator[Any]:
    """``fn(*args)`` for every ``args`` of ``jobs`` in ``workers`` spawned processes.

    Args:
        fn: a module-level (picklable) function.
        jobs: argument tuples, one per call.
        workers: processes (at least 1; a pool is started even for 1).
        ordered: yield in job order (else as the jobs finish).
        initializer, initargs: run once in every worker, after the thread limit.
        ignore_sigint: workers ignore Ctrl-C (see the module docstring).
        poll: called about every ``poll_s`` seconds while no result is ready.

    Yields:
        The results of ``fn``.
    """
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    tasks = [(fn, tuple(a)) for a in jobs]
    with ctx.Pool(
        workers, initializer=_start_worker, initargs=(ignore_sigint, initializer, tuple(initargs))
    ) as pool:
        it = pool.imap(_call, tasks) if ordered else pool.imap_unordered(_call, tasks)
        for _ in range(len(tasks)):
            while True:
                try:
                    result = it.next(timeout=poll_s)
                    break
                except mp.TimeoutError:
                    if poll is not None:
                        poll()
            yield result
