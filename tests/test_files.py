"""Atomic writes: a failed or killed write leaves the old file, never a part of the new one."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from wheeljump import files, plans
from wheeljump.errors import InputError
from wheeljump.robot import RobotSpec


def _leftovers(directory) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if ".tmp" in p.name)


@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_the_new_file_has_the_mode_open_would_give(tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        files.write_text_atomic(tmp_path / "a.txt", "new\n")
        with files.atomic_path(tmp_path / "b.bin") as tmp:
            tmp.write_bytes(b"\x00")
    finally:
        os.umask(old)
    for name in ("a.txt", "b.bin"):
        assert (tmp_path / name).stat().st_mode & 0o777 == mode
    assert (tmp_path / "a.txt").read_text() == "new\n"
    assert _leftovers(tmp_path) == []


def test_a_failing_writer_leaves_the_old_file(tmp_path):
    p = tmp_path / "plan.json"
    p.write_text("old\n")
    with pytest.raises(RuntimeError, match="encoder crashed"), files.atomic_path(p) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".json"
        tmp.write_text("half of the ne")
        raise RuntimeError("encoder crashed")
    assert p.read_text() == "old\n"
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("step", ["fsync", "replace"])
def test_a_failing_disk_leaves_the_old_file_and_says_so_in_one_line(tmp_path, monkeypatch, step):
    p = tmp_path / "plan.json"
    p.write_text("old\n")

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(files.os, step, full)
    with pytest.raises(InputError, match=r"cannot write .*plan\.json: No space left on device"):
        files.write_json_atomic(p, {"new": True})
    monkeypatch.undo()
    assert p.read_text() == "old\n"
    assert _leftovers(tmp_path) == []


def _writers(tmp_path):
    """Every writer of the package, each writing one file of its own kind."""
    from wheeljump import render, report
    from wheeljump.trajectory import COLUMNS, Trajectory

    spec = RobotSpec()
    n = 5
    tr = Trajectory(
        **{k: np.zeros((n, 2)) if c == 2 else np.linspace(0, 0.004, n) for k, (_, c) in COLUMNS.items()}
    )
    tr.phase = np.zeros(n, dtype=int)
    params = plans.BotpParams("sigmoid", 2.0, 0.2, 0.2, 0.2, {"steepness": 8.0})
    return {
        "plan.json": lambda p: plans.save_plan(p, spec, 0.3, params),
        "trajectory.csv": tr.save,
        "trajectory.npz": tr.save,
        "figure.png": lambda p: report.plot_trajectory(tr, p),
        "afterimage.png": lambda p: render._write_png(p, np.zeros((16, 16, 3), np.uint8)),
        "robot.toml": lambda p: files.write_text_atomic(p, "[body]\nmass = 5.0\n"),
    }


def test_every_writer_is_atomic(tmp_path, monkeypatch):
    for name, write in _writers(tmp_path).items():
        p = tmp_path / name
        write(p)  # the first version
        first = p.read_bytes()
        assert first
        monkeypatch.setattr(
            files.os, "replace", lambda *a: (_ for _ in ()).throw(OSError(errno.EIO, os.strerror(errno.EIO)))
        )
        with pytest.raises(InputError, match="cannot write"):
            write(p)
        monkeypatch.undo()
        assert p.read_bytes() == first, name
    assert _leftovers(tmp_path) == []


def test_check_writable_refuses_before_the_work(tmp_path):
    (tmp_path / "afile").write_text("x")
    assert files.check_writable(tmp_path / "new" / "dirs" / "out.json", "--out")
    with pytest.raises(InputError, match=r"--out .* is a directory"):
        files.check_writable(tmp_path, "--out")
    with pytest.raises(InputError, match=r"afile is not a directory"):
        files.check_writable(tmp_path / "afile" / "x.json", "--out")
    assert not (tmp_path / "new").exists()  # checking creates nothing


CHILD = """
import sys
from wheeljump.files import write_json_atomic
docs = [{"v": c * 300_000} for c in "ab"]
write_json_atomic(sys.argv[1], docs[0])
print("ready", flush=True)
i = 1
while True:
    write_json_atomic(sys.argv[1], docs[i % 2])
    i += 1
"""


@pytest.mark.parametrize("delay", [0.05, 0.13, 0.31])
def test_a_kill_at_any_moment_leaves_the_old_or_the_new_file(tmp_path, delay):
    p = tmp_path / "library.json"
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(p)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(delay)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        proc.stdout.close()
    doc = json.loads(p.read_text())  # whole: one of the two versions
    assert doc["v"] in ("a" * 300_000, "b" * 300_000)


HEADER = {"kind": "wheeljump-plan", "version": 1, "robot_hash": "abc"}


@pytest.mark.parametrize(
    ("doc", "expected"),
    [
        ([1, 2], "is not a wheeljump plan (expected kind 'wheeljump-plan')"),
        ({**HEADER, "kind": "wheeljump-library"}, "is not a wheeljump plan"),
        ({**HEADER, "version": 2}, "has format version 2; this wheeljump reads versions 1 to 1"),
        ({**HEADER, "version": "1"}, "has format version '1'"),
        ({**HEADER, "robot_hash": "def"}, "was made for robot def, not this robot (abc); optimize again"),
    ],
)
def test_the_header_check_refuses_another_kind_version_or_robot_in_one_line(doc, expected):
    with pytest.raises(InputError) as e:
        files.check_header(doc, "p.json", "wheeljump-plan", 1, "abc", "optimize again for this robot")
    assert expected in str(e.value) and "\n" not in str(e.value)


def test_the_header_check_passes_a_good_header_and_one_without_a_version():
    for doc in (HEADER, {k: v for k, v in HEADER.items() if k != "version"}):
        assert files.check_header(doc, "p.json", "wheeljump-plan", 1, "abc", "x") is doc


def test_a_file_that_is_not_json_is_one_line(tmp_path):
    p = tmp_path / "plan.json"
    p.write_text('{"kind": ')
    with pytest.raises(
        InputError, match=r"plan file .* is not valid JSON \(truncated or not a plan\); hint$"
    ):
        files.read_json(p, "plan file", "hint")


def _strict(text: str):
    """``json.loads`` that refuses NaN and Infinity, as JSON itself does."""

    def refuse(name: str):
        raise ValueError(f"not JSON: {name}")

    return json.loads(text, parse_constant=refuse)


def test_json_output_writes_non_finite_floats_as_null(tmp_path):
    doc = {"a": float("nan"), "b": [1.5, float("inf"), (np.float64("-inf"), 2)], "c": {"d": np.nan}}
    expected = {"a": None, "b": [1.5, None, [None, 2]], "c": {"d": None}}
    assert _strict(files.dumps_json(doc)) == expected
    files.write_json_atomic(tmp_path / "x.json", doc)
    assert _strict((tmp_path / "x.json").read_text()) == expected
    finite = {"z": 0.1 + 0.2, "y": [np.float64(1e-300), 3], "x": "s"}
    assert files.dumps_json(finite, indent=2) == json.dumps(finite, indent=2)  # the same otherwise


def test_the_json_of_a_robot_that_falls_at_once_is_strict_json(tmp_path):
    """Upkie on ice (ground friction 0.001) slips and falls before its squat ends: the
    stand's height and speed errors have no samples; its ``--json`` says null, not NaN."""
    upkie = (Path(__file__).parent / "data" / "upkie.toml").read_text()
    assert "[ground]" not in upkie
    weak = upkie + "\n[ground]\nfriction = 0.001\n"
    (tmp_path / "weak.toml").write_text(weak)
    done = subprocess.run(
        [sys.executable, "-m", "wheeljump.cli", "stand", "--robot", str(tmp_path / "weak.toml"), "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 3, done.stderr  # it fell
    doc = _strict(done.stdout)
    assert doc["fell"] is True and doc["height_rms_error"] is None
