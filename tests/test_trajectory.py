"""Trajectory save/load: CSV and NPZ keep the time series, events, timestep and flags."""

import io
import json

import numpy as np
import pytest

from wheeljump.errors import InputError
from wheeljump.trajectory import COLUMNS, FLIGHT, LANDING, PHASE_NAMES, PUSH, STANCE, Trajectory

N = 50
DT = 0.002


def _trajectory(**flags) -> Trajectory:
    rng = np.random.default_rng(7)
    cols = {k: rng.normal(size=(N, c)) if c == 2 else rng.normal(size=N) for k, (_, c) in COLUMNS.items()}
    cols["time"] = np.arange(N) * DT
    cols["phase"] = np.repeat([STANCE, PUSH, FLIGHT, LANDING], [10, 10, 15, 15])
    events = {"push_start": 0.02, "liftoff": 0.04, "touchdown": 0.07, "speed_cut": 1 / 3}
    return Trajectory(
        **cols,
        events=events,
        timestep=DT,
        predicted_apex=0.5386,
        cut_share=0.6861,
        push_rate_ratio=0.9934,
        measured_weight=75.9,
        **flags,
    )


def _assert_same(a: Trajectory, b: Trajectory, rtol: float) -> None:
    for k in COLUMNS:
        x, y = getattr(a, k), getattr(b, k)
        assert x.shape == y.shape, k
        np.testing.assert_allclose(y, x, rtol=rtol, atol=0, err_msg=k)
    assert b.phase.dtype.kind == "i" and np.array_equal(a.phase, b.phase)
    assert b.events == a.events  # exactly: the metadata is JSON
    assert b.timestep == a.timestep
    assert b.fell is a.fell and b.diverged == a.diverged
    assert b.predicted_apex == a.predicted_apex
    assert b.cut_share == a.cut_share and b.measured_weight == a.measured_weight
    assert b.push_rate_ratio == a.push_rate_ratio


def test_phase_constants():
    assert (STANCE, PUSH, FLIGHT, LANDING) == (0, 1, 2, 3)
    assert PHASE_NAMES[FLIGHT] == "flight" and len(PHASE_NAMES) == 4


@pytest.mark.parametrize("flags", [{}, {"fell": True}, {"fell": True, "diverged": "qacc is NaN at t=0.05"}])
def test_npz_round_trip_is_exact(tmp_path, flags):
    tr = _trajectory(**flags)
    tr.save(tmp_path / "t.npz")
    back = Trajectory.load(tmp_path / "t.npz")
    _assert_same(tr, back, rtol=0)
    for k in COLUMNS:
        assert np.array_equal(getattr(tr, k), getattr(back, k)), k


@pytest.mark.parametrize("flags", [{}, {"fell": True}, {"fell": True, "diverged": "qacc is NaN at t=0.05"}])
def test_csv_round_trip_keeps_events_and_flags(tmp_path, flags):
    tr = _trajectory(**flags)
    tr.save(tmp_path / "t.csv")
    back = Trajectory.load(tmp_path / "t.csv")
    _assert_same(tr, back, rtol=1e-8)  # 9 significant digits in the rows


def test_csv_is_a_plain_table_after_one_comment_line(tmp_path):
    tr = _trajectory(fell=True)
    tr.save(tmp_path / "t.csv")
    lines = (tmp_path / "t.csv").read_text().splitlines()
    assert lines[0].startswith("# wheeljump trajectory {")
    meta = json.loads(lines[0].removeprefix("# wheeljump trajectory"))
    assert meta["fell"] is True and meta["events"]["liftoff"] == 0.04 and meta["timestep"] == DT
    assert lines[1].split(",")[:3] == ["time", "phase", "body_height"]
    assert len(lines) == 2 + N
    # what a spreadsheet or numpy reads, skipping the comment line
    table = np.genfromtxt(io.StringIO("\n".join(lines)), delimiter=",", names=True, skip_header=1)
    assert len(table) == N and np.allclose(table["time"], tr.time)


def test_csv_without_the_metadata_line_still_loads(tmp_path):
    """Files written before the metadata was kept: timestep from the time column, no events."""
    tr = _trajectory()
    tr.save(tmp_path / "t.csv")
    text = (tmp_path / "t.csv").read_text()
    (tmp_path / "old.csv").write_text(text.split("\n", 1)[1])
    back = Trajectory.load(tmp_path / "old.csv")
    np.testing.assert_allclose(back.knee_torque, tr.knee_torque, rtol=1e-8)
    assert back.events == {} and not back.fell and back.diverged is None
    assert back.timestep == pytest.approx(DT, rel=1e-9)


def test_npz_without_metadata_still_loads(tmp_path):
    tr = _trajectory()
    np.savez_compressed(
        tmp_path / "old.npz",
        **{k: getattr(tr, k) for k in COLUMNS},
        **{f"event_{k}": v for k, v in tr.events.items()},
    )
    back = Trajectory.load(tmp_path / "old.npz")
    assert back.events == tr.events and back.timestep == pytest.approx(DT)
    assert np.array_equal(back.ground_force, tr.ground_force)


def test_a_file_saved_before_the_scene_force_column_loads_with_zeros(tmp_path):
    tr = _trajectory()
    tr.save(tmp_path / "new.csv")
    lines = (tmp_path / "new.csv").read_text().splitlines()
    names = lines[1].split(",")
    keep = [i for i, n in enumerate(names) if n != "scene_force"]
    old = [lines[0]] + [",".join(row.split(",")[i] for i in keep) for row in lines[1:]]
    (tmp_path / "old.csv").write_text("\n".join(old) + "\n")
    back = Trajectory.load(tmp_path / "old.csv")
    assert np.array_equal(back.scene_force, np.zeros(len(tr.time)))
    assert np.array_equal(back.ground_force, Trajectory.load(tmp_path / "new.csv").ground_force)


def _bad_files(tmp_path):
    tr = _trajectory()
    tr.save(tmp_path / "good.csv")
    good = (tmp_path / "good.csv").read_text().splitlines()
    short = good[:4] + [",".join(good[4].split(",")[:-1])] + good[5:]
    n = len(good[1].split(","))  # columns
    files = {
        "empty.csv": ("", "no column names"),
        "other.csv": ("a,b,c\n1,2,3\n4,5,6\n", "no column time"),
        "header-only.csv": ("\n".join(good[:2]) + "\n", "no time series"),
        "one-row.csv": ("\n".join(good[:3]) + "\n", "no time series"),
        "short-row.csv": ("\n".join(short) + "\n", rf"Line #5 \(got {n - 1} columns instead of {n}\)"),
        "bad-json.csv": ("# wheeljump trajectory {oops\n" + "\n".join(good[1:]), "not JSON"),
        "json-list.csv": ("# wheeljump trajectory [1, 2]\n" + "\n".join(good[1:]), "not a JSON object"),
        "foreign-comment.csv": ("# made by a spreadsheet\n" + "\n".join(good[1:]), "is not '# wheeljump"),
        "bad-events.csv": (
            '# wheeljump trajectory {"events": {"liftoff": "soon"}}\n' + "\n".join(good[1:]),
            "bad metadata",
        ),
        "nan-time.csv": ("\n".join(good[:2] + ["x" + good[2]] + good[3:]), "time column"),
    }
    for name, (text, _) in files.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "fake.npz").write_bytes(b"PK\x03\x04 not really a zip")
    np.savez(tmp_path / "partial.npz", time=tr.time, phase=tr.phase)
    (tmp_path / "binary.csv").write_bytes(b"\xff\xfe\x00\x81garbage")
    return {
        **{k: v for k, (_, v) in files.items()},
        "fake.npz": "not a zip file",
        "partial.npz": "no column body_height",
        "binary.csv": "utf-8",
    }


def test_a_malformed_file_is_one_clear_line(tmp_path):
    for name, match in _bad_files(tmp_path).items():
        with pytest.raises(InputError, match=match) as e:
            Trajectory.load(tmp_path / name)
        msg = str(e.value)
        assert f"{tmp_path / name} is not a wheeljump trajectory" in msg and "\n" not in msg, name


def test_a_missing_file_says_so(tmp_path):
    with pytest.raises(InputError, match="trajectory file not found"):
        Trajectory.load(tmp_path / "nope.npz")
