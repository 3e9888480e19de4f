"""The jump parameter library: heights grammar, interpolation, files, a real small build."""

import json

import pytest

from wheeljump import botp, library, plans, reproduce
from wheeljump.errors import InputError
from wheeljump.robot import RobotSpec


def _entry(h: float, squat: float, tuck: float, steep: float, ratio: float) -> library.Entry:
    p = plans.BotpParams("sigmoid", 2.0, squat, tuck, squat, {"steepness": steep}, 0.15)
    return library.Entry(h, p, ratio, {"height_error": 0.0, "energy": 30.0}, f"s{h}", 10)


def _lib(spec: RobotSpec) -> library.Library:
    return library.Library(
        spec.hash(),
        "sigmoid",
        (
            _entry(0.2, 0.20, 0.18, 8.0, 0.94),
            _entry(0.3, 0.18, 0.14, 10.0, 0.95),
            _entry(0.4, 0.16, 0.12, 14.0, 0.97),
        ),
    )


def test_heights_grammar():
    assert library.parse_heights("0.15:0.50:0.05") == pytest.approx(
        [0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]
    )
    assert library.parse_heights("0.3,0.2") == [0.2, 0.3]
    for bad in ("0.5:0.2:0.1", "a:b:c", "0.2:0.3:0", "", "0.2:0.3"):
        with pytest.raises(InputError):
            library.parse_heights(bad)


def test_interpolation_is_exact_on_the_grid_and_monotone_between():
    spec = RobotSpec()
    lib = _lib(spec)
    assert lib.params_at(spec, 0.3) == lib.entries[1].params
    p = lib.params_at(spec, 0.25)
    assert 0.18 < p.squat_length < 0.20 and 0.14 < p.tuck_length < 0.18
    assert 8.0 < p.shape["steepness"] < 10.0
    ratio = p.takeoff_speed / library.model_speed(spec, 0.25, p)
    assert 0.94 < ratio < 0.95  # the W-JBD-relative speed is what is interpolated
    with pytest.raises(InputError, match="library's range"):
        lib.params_at(spec, 0.45)


def test_files_round_trip_and_refuse_other_robots(tmp_path):
    spec = RobotSpec()
    path = tmp_path / "lib.json"
    library.save(path, _lib(spec))
    assert library.load(path, spec) == _lib(spec)
    doc = json.loads(path.read_text())
    doc["robot_hash"] = "0123456789ab"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match="made for robot"):
        library.load(path, spec)
    path.write_text(path.read_text()[:50])
    with pytest.raises(InputError, match="not valid JSON"):
        library.load(path, spec)


def test_a_small_real_build_and_check(tmp_path):
    spec = RobotSpec()
    out = tmp_path / "lib.json"
    url = f"sqlite:///{tmp_path / 'studies.db'}"
    lib, interrupted = library.build(spec, [0.25, 0.35], botp.Settings(trials=6, patience=0), url, out)
    assert not interrupted and lib.heights == [0.25, 0.35]
    assert library.load(out, spec) == lib
    for e in lib.entries:
        assert e.n_trials == 6 and 0.8 < e.speed_ratio < 1.2
    assert [h for h, _ in lib.calibration] == [0.3]
    mid = library.check(spec, lib, [0.3])[0]
    assert mid["landed"] and abs(mid["height_error"]) < 0.002  # calibrated there
    rows = library.check(spec, lib)
    assert [r["height"] for r in rows] == [0.275, 0.325]
    assert all(r["landed"] and abs(r["height_error"]) < 0.10 for r in rows)
    again, _ = library.build(spec, [0.25, 0.35], botp.Settings(trials=6, patience=0), url, out)
    assert again == lib  # the stored studies are resumed, not redone


def test_headline_ratios_are_the_papers_definitions():
    from wheeljump.metrics import JumpMetrics

    def m(e, energy):
        return JumpMetrics(
            0.3, 0.3 * (1 + e), e, energy, energy / 2, 30.0, 1.0, 1.0, 2.0, 0.4, 500.0, True, False
        )

    rows = [reproduce.Row(0.3, "wjbd", m(0.04, 80.0)), reproduce.Row(0.3, "botp", m(0.001, 40.0), 50, 20, 10)]
    head = reproduce.headline(rows)
    assert head["height_error_reduction"] == pytest.approx(1 - 0.001 / 0.04)
    assert head["energy_reduction"] == pytest.approx(0.5)
    assert head["mean_trials_to_tolerance"] == 10
