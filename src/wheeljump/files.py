"""Atomic file writes: a kill at any moment leaves either the old file or the new one.

Every file the tool writes goes through here: the bytes go to a temporary file
beside the target (same directory, so the rename stays on one file system), are
fsynced, and the temporary file is renamed over the target; the directory is then
fsynced so the rename itself survives a power cut. A writer that needs a path of
its own (an encoder, ``savefig``) writes inside :func:`atomic_path`. The final file
gets the mode a plain ``open()`` would give it (``0o666`` less the umask), not
``mkstemp``'s ``0o600``.

What the tool's JSON files share is here too: JSON written without NaN or Infinity
(:func:`dumps_json`), read with a one-line error (:func:`read_json`), and the header check
of its plan and library files (:func:`check_header`).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from wheeljump.errors import InputError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:  # e.g. a platform without directory descriptors
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _cannot_write(target: Path, e: OSError) -> InputError:
    return InputError(
        f"cannot write {target}: {e.strerror or e} (check the directory exists, is writable and has space)"
    )


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path``; if the block succeeds, the file written there is
    fsynced and renamed over ``path``; if it raises, ``path`` is left as it was.

    The temporary name keeps ``path``'s suffix (encoders pick the format by it).

    Raises:
        InputError: the directory cannot be created or written (one line, no traceback).
    """
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(
            prefix=f".{target.name}.", suffix=f".tmp{target.suffix}", dir=target.parent
        )
        os.close(fd)
    except OSError as e:
        raise _cannot_write(target, e) from None
    tmp = Path(tmp_name)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise _cannot_write(target, e) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(target.parent)


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (see the module docstring)."""
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(data)


def write_text_atomic(path: str | Path, text: str) -> None:
    write_bytes_atomic(path, text.encode())


def finite_json(obj: Any) -> Any:
    """``obj`` with every float that is not finite (NaN, an infinity) replaced by None, in
    dicts, lists and tuples at any depth; anything else as it is. JSON has no NaN or
    Infinity: written as ``null``, a strict parser reads the file."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_json(v) for v in obj]
    return obj


def dumps_json(obj: Any, **kwargs: Any) -> str:
    """``json.dumps(obj, **kwargs)`` with non-finite floats written as ``null``
    (:func:`finite_json`); every JSON the tool writes or prints goes through here."""
    return json.dumps(finite_json(obj), allow_nan=False, **kwargs)


def write_json_atomic(path: str | Path, obj: Any) -> None:
    """Write ``obj`` as JSON (indented, keys sorted, non-finite floats as ``null``) to
    ``path`` atomically."""
    write_text_atomic(path, dumps_json(obj, indent=2, sort_keys=True) + "\n")


def check_writable(path: str | Path, option: str = "output") -> Path:
    """Refuse, before any long job, an output ``path`` that cannot be written.

    The nearest existing ancestor must be a writable directory (missing directories
    below it are created on write) and ``path`` must not be a directory.

    Args:
        path: the file to be written.
        option: how the user named it (e.g. ``--out``), for the message.

    Returns:
        ``path`` as a Path.
    """
    target = Path(path)
    if target.is_dir():
        raise InputError(f"{option} {target} is a directory; give a file name")
    parent = target.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise InputError(
            f"{option} {target}: {parent} is not a directory; give a path in "
            f"an existing or creatable directory"
        )
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{option} {target}: directory {parent} is not writable")
    return target


def read_text(path: str | Path, what: str) -> str:
    """The text of a file the user named. A missing or unreadable file is one
    :class:`InputError` naming ``what`` (e.g. ``"plan file"``); bytes that are not UTF-8
    raise ``UnicodeDecodeError``, for the caller to name its format."""
    p = Path(path)
    try:
        return p.read_text()
    except FileNotFoundError:
        raise InputError(f"{what} not found: {p}") from None
    except OSError as e:
        raise InputError(f"cannot read {what} {p}: {e.strerror or e}") from None


def read_json(path: str | Path, what: str, hint: str = "") -> object:
    """The decoded JSON of a file the user named (``what``, e.g. ``"plan file"``).

    A missing, unreadable, truncated or non-JSON file is one :class:`InputError`; ``hint``
    (e.g. how to write a good one) follows the message after ``; ``.
    """
    p = Path(path)
    try:
        return json.loads(read_text(p, what))
    except (json.JSONDecodeError, UnicodeDecodeError):
        noun = what.split()[0]
        raise InputError(
            f"{what} {p} is not valid JSON (truncated or not a {noun})" + (f"; {hint}" if hint else "")
        ) from None


def check_header(
    doc: object, path: str | Path, kind: str, version: int, robot_hash: str, remake: str
) -> dict[str, Any]:
    """``doc`` (a decoded file) as a dict, once its header says it is a ``kind`` file of a
    format version this code reads (at most ``version``), made for the robot ``robot_hash``.

    Pure: it reads nothing. ``kind`` is ``"wheeljump-<noun>"`` (the noun names the file in
    the messages); ``remake`` says how to make one for this robot (e.g. ``"optimize again
    for this robot"``).

    Raises:
        InputError: the kind, the version or the robot differ (one line).
    """
    noun = kind.removeprefix("wheeljump-")
    if not isinstance(doc, dict) or doc.get("kind") != kind:
        raise InputError(f"{path} is not a wheeljump {noun} (expected kind {kind!r})")
    found = doc.get("version", version)
    if not isinstance(found, int) or isinstance(found, bool) or not 1 <= found <= version:
        raise InputError(
            f"{noun} {path} has format version {found!r}; this wheeljump reads versions 1 to {version} "
            f"(upgrade wheeljump, or {remake})"
        )
    if doc.get("robot_hash") != robot_hash:
        raise InputError(
            f"{noun} {path} was made for robot {doc.get('robot_hash')}, not this robot "
            f"({robot_hash}); {remake} or pass its --robot file"
        )
    return doc
