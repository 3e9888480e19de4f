"""The jump parameter library: heights grammar, interpolation, files, continuation, the
dense check's summary, a real small build."""

import json
from dataclasses import replace

import pytest

from wheeljump import botp, library, plans, reproduce
from wheeljump.botp._space import search_space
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
    space = search_space(spec, "sigmoid")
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
        {
            "height": 0.2 + 0.01 * i,
            "height_error": e,
            "energy": energy,
            "landed": True,
            "recontacts": 0,
            "landing_peak_force_bw": peak,
            "landing_bounces": bounces,
        }
        for i, (e, energy, peak, bounces) in enumerate(
            [(0.001, 30.0, 3.0, 0), (-0.003, 31.0, 4.5, 1), (0.0005, 30.5, 3.5, 0), (0.0, 32.0, 4.0, 0)]
        )
    ]
    s = library.summary(rows)
    assert s["heights"] == 4 == s["landed"] and s["recontacts"] == 0
    assert s["worst_landing_peak_force_bw"] == 4.5 and s["landing_bounces"] == 1
    fell = [dict(r, landed=False, landing_peak_force_bw=20.0) if i == 3 else r for i, r in enumerate(rows)]
    assert library.summary(fell)["worst_landing_peak_force_bw"] == 4.5  # over the landed jumps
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


# ---------------------------------------------------------------- soft landings
REPRODUCTION = "docs/reproduction/library.json"  # the paper's heights, hard landings
OLD_LIBRARY = "tests/data/pre-landing-library.json"  # built before libraries had landings
# params_at of that file by the code before soft landings (takeoff_speed m/s at 3 heights, and
# the SHA-256 of json.dumps of params_at(h).as_dict() over its 121 dense heights)
OLD_SPEEDS = {0.2125: 1.4068150675979858, 0.3375: 2.0501719701759837, 0.4875: 2.687134543315507}
OLD_DENSE_SHA256 = "52b384eeece17a88e8f84a9f6ac00b6ce9be45e2730c4b1060207998733da6b0"
LANDING_TRIALS = 8  # per height in these tests (the build's 30 take seconds each)


def test_an_old_library_file_loads_and_interpolates_as_before(tmp_path):
    import hashlib

    spec = RobotSpec()
    lib = library.load(OLD_LIBRARY, spec)
    assert not lib.soft and all(e.landing_simulations == 0 for e in lib.entries)
    for h, v in OLD_SPEEDS.items():
        p = lib.params_at(spec, h)
        assert p.takeoff_speed == v and p.landing == {} and p.landing_length == p.squat_length
    dense = [lib.params_at(spec, h).as_dict() for h in library.dense_heights(lib)]
    assert len(dense) == 121
    assert hashlib.sha256(json.dumps(dense).encode()).hexdigest() == OLD_DENSE_SHA256
    library.save(tmp_path / "again.json", lib)  # no new keys written for it
    assert json.loads((tmp_path / "again.json").read_text()) == json.loads(open(OLD_LIBRARY).read())


def _two_heights(spec: RobotSpec) -> library.Library:
    """0.30 and 0.35 m of the reproduction library (one posture), with its knots between."""
    full = library.load(REPRODUCTION, spec)
    entries = tuple(e for e in full.entries if e.height in (0.3, 0.35))
    cal = tuple(c for c in full.calibration if 0.3 < c[0] < 0.35)
    return replace(full, entries=entries, calibration=cal, simulations=100)


def test_soft_landings_interpolate_and_land_softer_with_the_same_take_off():
    from wheeljump import metrics, sim

    spec = RobotSpec()
    hard = _two_heights(spec)
    soft, rep = library.build_landings(spec, hard, trials=LANDING_TRIALS)
    per_height = 2 * LANDING_TRIALS  # each trial lands from its take-off and the midpoint's
    assert (rep.soft, rep.kept, rep.hard, rep.simulations) == (2, 0, 0, 2 * per_height)
    assert soft.soft and soft.simulations == hard.simulations + 2 * per_height
    for h, s in zip(hard.entries, soft.entries, strict=True):
        assert s.landing_simulations == per_height and set(s.params.landing) == set(plans.LANDING_KEYS)
        assert library._takeoff(s.params) == h.params and s.speed_ratio == h.speed_ratio  # take-off kept
        assert abs(s.metrics["height_error"] - h.metrics["height_error"]) <= library.TAKEOFF_TOLERANCE
        assert s.metrics["landing_bounces"] == 0
    mid = 0.325
    p_soft, p_hard = soft.params_at(spec, mid), hard.params_at(spec, mid)
    assert library._takeoff(p_soft) == p_hard  # the landing alone is interpolated in addition
    lo, hi = (e.params for e in soft.entries)
    for k in plans.LANDING_KEYS:  # two knots: PCHIP is the straight line between them
        assert min(lo.landing[k], hi.landing[k]) <= p_soft.landing[k] <= max(lo.landing[k], hi.landing[k])
    for h in (0.3125, mid, 0.3375):  # the midpoint (each landing study also landed there) and two others
        m_soft = metrics.jump_metrics(sim.jump(spec, plans.botp_plan(spec, soft.params_at(spec, h))), h)
        m_hard = metrics.jump_metrics(sim.jump(spec, plans.botp_plan(spec, hard.params_at(spec, h))), h)
        assert m_hard.landed and m_soft.landed and m_soft.landing_bounces == 0
        # measured: 5.0-6.3 against 11.9-12.3 body weights; ask for a clear margin, not only "lower"
        assert m_soft.landing_peak_force_bw < 0.6 * m_hard.landing_peak_force_bw
        assert abs(m_soft.height_error - m_hard.height_error) <= 1e-6  # the same take-off
    row = library.check(spec, soft, [h])[0]  # check reads the same metrics (of the last height)
    assert row["landing_peak_force_bw"] == m_soft.landing_peak_force_bw and row["landing_bounces"] == 0
    # a resumed build keeps them: nothing simulated, the same library
    again, rep2 = library.build_landings(spec, hard, trials=LANDING_TRIALS, previous=soft)
    assert again == soft and (rep2.kept, rep2.simulations) == (2, 0)
    # a library whose entries do not all land soft interpolates the hard landing, as before
    mixed = replace(soft, entries=(soft.entries[0], hard.entries[1]))
    assert not mixed.soft and mixed.params_at(spec, mid) == p_hard


def test_the_landing_continuation_starts_from_the_neighbours_landing():
    from wheeljump import metrics, sim
    from wheeljump.botp._landing import landing_params, landing_values

    spec = RobotSpec()
    p = _two_heights(spec).entries[0].params
    x = {"length": 0.5, "matching": 0.4, "retract": 0.3}
    assert landing_values(spec, landing_params(spec, p, x)) == pytest.approx(x, abs=1e-12)
    start = landing_params(spec, p, {"length": 0.7, "matching": 0.7, "retract": 0.2})
    first = botp.optimize_landing(spec, 0.3, p, trials=1, start=start).history[0]  # start's landing
    warm = botp.optimize_landing(spec, 0.3, p, trials=1).history[0]  # the usual warm start
    own = metrics.jump_metrics(sim.jump(spec, plans.botp_plan(spec, start)), 0.3)
    assert first["peak_bw"] == own.landing_peak_force_bw != warm["peak_bw"]
