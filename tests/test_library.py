"""The jump parameter library: heights grammar, interpolation, files, continuation, the
dense check's summary, a real small build."""

import json
from dataclasses import replace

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


def test_continuation_starts_at_the_top_and_walks_down():
    order = library.continuation_order([0.3, 0.2, 0.5, 0.25, 0.35, 0.4, 0.45])
    assert order[0] == (0.5, None)
    assert order[1:] == [(0.45, 0.5), (0.4, 0.45), (0.35, 0.4), (0.3, 0.35), (0.25, 0.3), (0.2, 0.25)]


def _trial(number: int, value: float, error: float, squat: float):
    import optuna

    p = plans.BotpParams("sigmoid", 2.0, squat, 0.12, squat, {"steepness": 8.0}, 0.2)
    result = {"params": p.as_dict(), "metrics": {"height_error": error}, "constraints": {"c": -1.0}}
    t = optuna.trial.create_trial(value=value, params={}, distributions={}, user_attrs={"result": result})
    t.number = number
    return t


def test_keep_posture_moves_only_for_a_clear_gain():
    spec = RobotSpec()
    space = botp.search_space(spec, "sigmoid")
    neighbour = _entry(0.3, 0.20, 0.12, 8.0, 0.95)
    near, far = _trial(0, 1.00, 0.0002, 0.20), _trial(1, 0.99, 0.0001, 0.15)  # 1 % better, far
    assert library.keep_posture([near, far], neighbour, space, 0.001) is near
    much = _trial(2, 0.95, 0.0001, 0.15)  # 5 % better: worth another posture
    assert library.keep_posture([near, far, much], neighbour, space, 0.001) is much
    off = _trial(3, 0.5, 0.01, 0.20)  # 1 % off the height: not an answer
    assert library.keep_posture([near, off], neighbour, space, 0.001) is near
    assert library.keep_posture([off], neighbour, space, 0.001) is None


def test_summary_reports_quantiles_and_energy_monotonicity():
    rows = [
        {"height": 0.2 + 0.01 * i, "height_error": e, "energy": energy, "landed": True, "recontacts": 0}
        for i, (e, energy) in enumerate([(0.001, 30.0), (-0.003, 31.0), (0.0005, 30.5), (0.0, 32.0)])
    ]
    s = library.summary(rows)
    assert s["heights"] == 4 == s["landed"] and s["recontacts"] == 0
    assert s["worst_abs_error"] == pytest.approx(0.003) and s["worst_height"] == pytest.approx(0.21)
    assert s["median_abs_error"] == pytest.approx(0.00075)
    assert s["energy_drop"] == pytest.approx(0.5 / 31.0) and s["energy_monotone"]  # 1.6 % < 2 %
    rows[2]["energy"] = 30.0  # a 3.2 % fall between neighbouring heights
    assert not library.summary(rows)["energy_monotone"]
    assert library.energy_drop([0.2, 0.3, 0.4], [30.0, 35.0, 40.0]) == 0.0


def test_dense_heights_cover_the_range_every_step():
    lib = _lib(RobotSpec())
    hs = library.dense_heights(lib)
    assert len(hs) == 81 and hs[0] == 0.2 and hs[-1] == 0.4
    assert max(b - a for a, b in zip(hs, hs[1:], strict=False)) == pytest.approx(library.CHECK_STEP)


def test_a_small_real_build_and_check(tmp_path):
    import optuna

    spec = RobotSpec()
    out = tmp_path / "lib.json"
    url = f"sqlite:///{tmp_path / 'studies.db'}"
    settings = botp.Settings(trials=6, patience=0)
    lib, interrupted = library.build(spec, [0.25, 0.35], settings, url, out)
    assert not interrupted and lib.heights == [0.25, 0.35]
    assert library.load(out, spec) == lib
    for e in lib.entries:
        assert e.n_trials == 6 and 0.8 < e.speed_ratio < 1.2
    # 0.35 m (the middle) first; 0.25 m starts from 0.35 m's optimum
    first = optuna.load_study(study_name=lib.entries[0].study, storage=url).get_trials()[0]
    top = lib.entries[1].params
    assert first.params["squat_length"] == pytest.approx(top.squat_length)
    assert first.params["tuck_time"] == pytest.approx(top.tuck_time)
    # every trial, one replay per height, and the calibration's runs (deterministic)
    again_calibrated, runs = library.calibrate(spec, replace(lib, calibration=()))
    assert again_calibrated == lib and runs >= 1
    assert lib.simulations == 2 * (6 + 1) + runs
    assert all(0.25 < h < 0.35 for h, _ in lib.calibration)
    mid = library.check(spec, lib, [0.3])[0]  # tested (and calibrated if it missed) there
    assert mid["landed"] and abs(mid["height_error"]) <= library.REFINE_TOLERANCE + 1e-9
    rows = library.check(spec, lib, [0.275, 0.325])
    assert all(r["landed"] and r["recontacts"] == 0 and abs(r["height_error"]) < 0.10 for r in rows)
    again, _ = library.build(spec, [0.25, 0.35], settings, url, out)
    assert again == lib  # the stored studies are resumed, not redone


def test_check_command_refuses_heights_outside_the_library(tmp_path):
    from click.testing import CliRunner

    from wheeljump.cli import library_group

    path = tmp_path / "lib.json"
    library.save(path, _lib(RobotSpec()))
    res = CliRunner().invoke(library_group, ["check", str(path), "--heights", "0.35:0.45:0.01"])
    assert res.exit_code != 0 and "library's range" in str(res.exception or res.output)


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
