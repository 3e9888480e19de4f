"""Results of deterministic simulations kept on disk between processes.

A result is stored under its kind (``"reach"``), its input's key (a robot spec's hash) and a
digest of the code that made it: every source file of this package and the versions of
MuJoCo and NumPy. Any change to the code, the physics engine or the numbers' library makes a
new digest, so a stored result is never read by other code than the one that made it.

The directory is ``$WHEELJUMP_CACHE_DIR`` if set (an empty value: no cache), else
``$XDG_CACHE_HOME/wheeljump`` or ``~/.cache/wheeljump``. A cache that cannot be read or written
is skipped: the result is computed again, never lost or wrong.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from importlib import metadata
from pathlib import Path
from typing import Any

from wheeljump.files import write_json_atomic

CACHE_DIR_ENV = "WHEELJUMP_CACHE_DIR"


def directory() -> Path | None:
    """The cache's directory (the module's text), or None when it is switched off."""
    chosen = os.environ.get(CACHE_DIR_ENV)
    if chosen is not None:
        return Path(chosen) if chosen else None
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "wheeljump"


@functools.cache
def code_digest() -> str:
    """A digest of this package's source files and of the MuJoCo and NumPy versions."""
    h = hashlib.sha256()
    package = Path(__file__).parent
    for path in sorted(package.rglob("*.py")):
        h.update(str(path.relative_to(package)).encode())
        h.update(path.read_bytes())
    for dist in ("mujoco", "numpy"):
        try:
            h.update(f"{dist}=={metadata.version(dist)}".encode())
        except metadata.PackageNotFoundError:
            h.update(f"{dist} absent".encode())
    return h.hexdigest()[:20]


def _path(kind: str, key: str) -> Path | None:
    where = directory()
    return None if where is None else where / kind / f"{key}-{code_digest()}.json"


def load(kind: str, key: str) -> dict[str, Any] | None:
    """The stored result of ``kind`` for ``key`` made by this code, or None."""
    path = _path(kind, key)
    try:
        data = json.loads(path.read_text()) if path is not None else None
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def store(kind: str, key: str, result: dict[str, Any]) -> None:
    """Keep ``result`` (JSON-able) of ``kind`` for ``key``; a cache that cannot be written is skipped."""
    path = _path(kind, key)
    if path is None:
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(path, result)
    except OSError:
        pass


__all__ = ["CACHE_DIR_ENV", "code_digest", "directory", "load", "store"]
