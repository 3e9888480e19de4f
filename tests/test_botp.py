"""BOTP: search space, polish, scoring, and real studies in real SQLite files with real processes."""

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import optuna
import pytest

from wheeljump import botp, plans, robot, wjbd
from wheeljump.botp._objective import evaluate
from wheeljump.botp._policy import polish_step
from wheeljump.botp._settings import ENERGY_WEIGHT, MAX_FAILED_IN_A_ROW, MAX_TORQUE_STEP, TOLERANCE
from wheeljump.botp._space import search_space, to_params, tuck_floor, warm_start
from wheeljump.botp._storage import storage_lock
from wheeljump.botp._workers import DUPLICATE_ATTR, SLOTS_ATTR, _claim, _take_slot
from wheeljump.controller import ControllerConfig
from wheeljump.errors import InputError
from wheeljump.robot import RobotSpec

HEIGHT = 0.3  # m
CLI = [sys.executable, "-m", "wheeljump.cli"]
ROBOTS = Path(__file__).resolve().parent / "data"  # real robots' specs


def _complete(url: str, name: str) -> list:
    study = optuna.load_study(study_name=name, storage=url)
    return [t for t in study.get_trials(deepcopy=False) if t.state == optuna.trial.TrialState.COMPLETE]


def _wait_for(predicate, timeout: float = 120.0) -> None:
    t0 = time.monotonic()
    while not predicate():
        if time.monotonic() - t0 > timeout:
            raise TimeoutError("condition not reached")
        time.sleep(0.2)


def _n_complete(url: str, name: str) -> int:
    try:
        return len(_complete(url, name))
    except KeyError:  # study not created yet
        return 0


def test_search_space_stays_within_the_spec():
    spec = RobotSpec()
    for profile in ("sigmoid", "spline"):
        space = search_space(spec, profile)
        assert space["tuck_length"][0] >= spec.leg.min_length
        assert space["squat_length"][1] < spec.max_length
        for lo, hi in space.values():
            assert lo < hi
        for x in warm_start(spec, profile):
            assert set(x) == set(space)
            assert all(space[k][0] <= v <= space[k][1] for k, v in x.items())
        # a robust study adds the carry and tucks no deeper than the trim's floor (what it ships)
        robust = search_space(spec, profile, robust=True)
        floor = tuck_floor(spec)
        assert spec.leg.min_length < floor < space["tuck_length"][1]
        tucks = {"tuck_length": (floor, space["tuck_length"][1])}
        assert robust == space | tucks | {"tracking_carry": (0.0, 1.0)}
        for x in warm_start(spec, profile, robust=True):
            assert set(x) == set(robust) and 0.0 < x["tracking_carry"] < 1.0
            assert all(robust[k][0] <= v <= robust[k][1] for k, v in x.items())
            assert to_params(spec, 0.3, profile, x).tracking_carry == x["tracking_carry"]
    # the sigmoid's steepest rise stays within the slew limit of smooth plans
    top = search_space(spec, "sigmoid")["steepness"][1]
    assert spec.actuators.knee_torque_limit * 10 * top / 4 <= plans.SMOOTH_TORQUE_RATE + 1e-9


def test_the_default_robot_keeps_the_space_botp_was_tuned_on():
    """Spec-derived bounds give exactly the numbers of the default robot's tuned space."""
    spec = RobotSpec()
    steep = min(20.0, 0.4 * plans.SMOOTH_TORQUE_RATE / spec.actuators.knee_torque_limit)
    legs = {"squat_length": (0.13, 0.30), "tuck_length": (0.10, 0.30), "tuck_time": (0.06, 0.35)}
    assert search_space(spec, "sigmoid") == {
        "speed_ratio": (-0.2, 0.2),
        "steepness": (2.0, steep),
        **legs,
    }
    assert list(search_space(spec, "sigmoid")) == ["speed_ratio", "steepness", *legs]
    assert search_space(spec, "spline", narrowed=False) == {
        "takeoff_speed": (1.0, 5.0),
        **{f"knot{i}": (0.2, 1.0) for i in range(1, 5)},
        "duration": (0.04, 0.20),
        **legs,
    }
    assert warm_start(spec, "sigmoid") == [
        {"speed_ratio": 0.0, "steepness": 8.0, "squat_length": 0.20, "tuck_length": 0.20, "tuck_time": 0.08},
        {
            "speed_ratio": 0.0,
            "steepness": 8.0,
            "squat_length": 0.20,
            "tuck_length": 0.6 * 0.20,
            "tuck_time": 0.20,
        },
    ]
    assert warm_start(spec, "spline")[0] == {
        "speed_ratio": 0.0,
        "knot1": 0.6,
        "knot2": 0.9,
        "knot3": 1.0,
        "knot4": 1.0,
        "duration": 0.08,
        "squat_length": 0.20,
        "tuck_length": 0.20,
        "tuck_time": 0.08,
    }


def _long_legs() -> RobotSpec:
    """Legs twice the default's: the paper's fixed bounds (squat <= 0.30 m) were empty here."""
    spec = RobotSpec()
    spec = replace(spec, leg=replace(spec.leg, thigh_length=0.45, calf_length=0.45, min_length=0.354))
    robot.validate(spec)
    return spec


@pytest.mark.parametrize("robot_file", ["tita.toml", "upkie.toml", None])
def test_the_search_space_follows_the_robot(robot_file):
    """Other robots (real ones, long legs): every range valid, the warm start inside it."""
    path = ROBOTS / robot_file if robot_file else None
    if path is not None and not path.exists():
        pytest.skip(f"{path} is not here")
    spec = robot.load(path) if path else _long_legs()
    for profile in ("sigmoid", "spline"):
        for narrowed in (True, False):
            space = search_space(spec, profile, narrowed)
            assert all(lo < hi for lo, hi in space.values()), space
            assert spec.leg.min_length <= space["tuck_length"][0]
            assert space["squat_length"][1] < spec.max_length
        space = search_space(spec, profile)
        for x in warm_start(spec, profile):
            assert set(x) == set(space)
            assert all(space[k][0] <= v <= space[k][1] for k, v in x.items()), (x, space)
        height = 0.5 * wjbd.model_reach_max(spec, ControllerConfig.tuck_time)
        for x in warm_start(spec, profile):  # plans the controller accepts
            plans.check_params(spec, to_params(spec, height, profile, x))
    top = search_space(spec, "sigmoid")["tuck_time"][0]
    speed = spec.actuators.joint_speed_limit
    if speed < float("inf"):  # the fastest tuck keeps the knee within its speed limit
        from wheeljump import kinematics

        lo, hi = search_space(spec, "sigmoid")["tuck_length"]
        travel = kinematics.knee_angle(spec, lo) - kinematics.knee_angle(spec, hi)
        assert kinematics.MIN_JERK_PEAK * travel / top <= speed * 1.01


def test_a_study_whose_trials_all_fail_stops_with_one_line(tmp_path, monkeypatch, capsys):
    def broken(*args, **kwargs):
        raise ValueError("low <= high must hold (low=0.384, high=0.3)")

    monkeypatch.setattr("wheeljump.botp._objective.to_params", broken)
    url = f"sqlite:///{tmp_path / 'fail.db'}"
    with pytest.raises(
        InputError,
        match=r"10 trials in a row failed, the last with ValueError: "
        r"low <= high",
    ) as exc:
        botp.optimize(RobotSpec(), HEIGHT, botp.Settings(trials=100, patience=0), url)
    assert "\n" not in str(exc.value)
    trials = optuna.load_study(
        study_name=botp.study_name(RobotSpec(), HEIGHT, "sigmoid"), storage=url
    ).get_trials()
    assert len(trials) == MAX_FAILED_IN_A_ROW
    assert {t.state for t in trials} == {optuna.trial.TrialState.FAIL}
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == MAX_FAILED_IN_A_ROW


def _falls_mostly(spec, height, p, energy_weight, robots=()):
    """A robot that cannot land: three trials in four fall, the fourth lands pitched too far."""
    from wheeljump import metrics
    from wheeljump.botp._objective import Evaluation

    _falls_mostly.calls += 1
    if _falls_mostly.calls % 4:
        return Evaluation(p, metrics.failed_metrics(height, "fell"), 1.0, (1.0, 1.0, 1.0, 1.0), 0.9)
    m = replace(metrics.failed_metrics(height, "x"), failure=None)
    return Evaluation(p, m, 1.0, (-1.0, 0.4, -1.0, -0.1), 0.9)


def test_a_study_none_of_whose_first_trials_is_feasible_stops_with_one_line(tmp_path, monkeypatch, capsys):
    from wheeljump.botp._policy import FIRST_TRIALS
    from wheeljump.botp._workers import StudyFailed
    from wheeljump.cli import main

    _falls_mostly.calls = 0
    monkeypatch.setattr("wheeljump.botp._objective.evaluate", _falls_mostly)
    url = f"sqlite:///{tmp_path / 'falls.db'}"
    with pytest.raises(
        StudyFailed,
        match=r"none of its first 20 trials is feasible; most often \(15 of 20\): "
        r"the jump fell; the robot falls; try a lower --height",
    ) as exc:
        botp.optimize(RobotSpec(), HEIGHT, botp.Settings(trials=100, patience=0), url)
    assert "\n" not in str(exc.value) and exc.value.exit_code == 3
    trials = optuna.load_study(
        study_name=botp.study_name(RobotSpec(), HEIGHT, "sigmoid"), storage=url
    ).get_trials()
    assert len(trials) == FIRST_TRIALS  # stopped at once, not after the budget
    # the command (resuming it: it stops after one more trial): one error line, exit 3, no traceback
    capsys.readouterr()
    argv = ["wheeljump", "optimize", "--height", str(HEIGHT), "--trials", "100", "--storage", url, "--resume"]
    monkeypatch.setattr(sys, "argv", argv)
    with pytest.raises(SystemExit) as code:
        main()
    err = capsys.readouterr().err
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    assert code.value.code == 3 and len(errors) == 1 and "Traceback" not in err
    assert errors[0].startswith("error: study ") and "of 20): the jump fell; the robot falls" in errors[0]


def test_the_failure_of_a_trial_names_its_kind():
    from optuna.trial import TrialState

    from wheeljump.botp._policy import failed_start, failure_of

    class T:
        def __init__(self, number, state=TrialState.COMPLETE, failure=None, constraints=None, error=None):
            self.number, self.state = number, state
            self.user_attrs = {} if error is None else {"failure": error}
            if state == TrialState.COMPLETE:
                landing = -1.0 if failure is None else 1.0  # a failed jump did not land
                c = constraints or {
                    "torque_step": -1.0,
                    "landing": landing,
                    "knee_range": -1.0,
                    "recontact": -0.1,
                }
                self.user_attrs["result"] = {"metrics": {"failure": failure}, "constraints": c}

    bad_knee = {"torque_step": 0.5, "landing": -1.0, "knee_range": 0.1, "recontact": -0.1}
    assert failure_of(T(0)) is None  # feasible
    assert failure_of(T(0, failure="no lift-off"))[0] == "no lift-off"
    assert failure_of(T(0, failure="simulation error: boom"))[0] == "simulation error"
    assert failure_of(T(0, failure="non-finite state")) == ("diverged", "non-finite state")
    hop = "the wheels left the ground before the push (a hop of 0.003 m at 0.698 s)"
    assert failure_of(T(0, failure=hop)) == ("hop", hop)
    assert failure_of(T(0, constraints=bad_knee))[0] == "knee_range"  # before torque_step
    assert failure_of(T(0, TrialState.FAIL, error="ValueError: x")) == ("raised", "ValueError: x")
    older = {"torque_step": -1.0, "landing": 0.3, "knee_range": -1.0}  # before the recontact constraint
    assert failure_of(T(0, constraints=older)) == ("landing", "the landing constraint (+0.3)")
    assert failure_of(T(0, TrialState.FAIL)) is None  # its worker died: it is retried
    raised = [T(i, TrialState.FAIL, error="KeyError: 'a'") for i in range(12)]
    knee = [T(12 + i, constraints=bad_knee) for i in range(8)]
    assert failed_start(raised + knee[:7]) is None  # 19 so far
    assert "(12 of 20): KeyError: 'a'; the search cannot run" in failed_start(raised + knee)
    assert failed_start([*raised, T(12), *knee]) is None  # one feasible trial among them
    assert failed_start([T(i, TrialState.FAIL) for i in range(30)]) is None  # retried, not failures


def test_polish_step_is_the_ballistic_newton_step():
    class T:
        params = {"speed_ratio": 0.02, "steepness": 8.0}
        user_attrs = {"result": {"metrics": {"height_error": 0.0404}}}  # 4.04 % too high

    x = polish_step(T, TOLERANCE)
    assert (1 + x["speed_ratio"]) == pytest.approx(1.02 / 1.0404**0.5, rel=1e-12)
    assert x["steepness"] == 8.0
    T.user_attrs = {"result": {"metrics": {"height_error": 0.0001}}}
    assert polish_step(T, TOLERANCE) is None  # already within tolerance / 2


def test_the_model_warm_start_lands_near_the_height():
    """The W-JBD-derived plan (ratio 0) is within 10 % and lands: the model narrows the search."""
    spec = RobotSpec()
    x = warm_start(spec, "sigmoid")[0]
    ev = evaluate(spec, HEIGHT, to_params(spec, HEIGHT, "sigmoid", x))
    assert ev.metrics.landed and ev.feasible
    assert abs(ev.metrics.height_error) < 0.10
    assert ev.metrics.max_torque_step <= MAX_TORQUE_STEP
    assert ev.objective == pytest.approx(
        ev.metrics.height_error**2
        + ENERGY_WEIGHT * ev.metrics.energy / (spec.total_mass * spec.gravity * HEIGHT),
        rel=1e-12,
    )


def test_an_answer_that_tucks_to_the_shortest_leg_is_moved_up_to_the_trims_floor():
    """A 0.4 m plan tucked to ``min_length`` gets the floor's tuck and a take-off speed that
    keeps its clearance (within RESERVE_TOLERANCE), feasible, with its nominal apex; one
    above the floor is kept as it is, with no simulation."""
    from wheeljump.botp._optimize import RESERVE_TOLERANCE, keep_trim_reserve
    from wheeljump.botp._space import tuck_floor

    spec, height = RobotSpec(), 0.4
    settings = botp.Settings()
    x = {**warm_start(spec, "sigmoid")[1], "tuck_length": spec.leg.min_length}
    p = to_params(spec, height, "sigmoid", x)
    low = evaluate(spec, height, p)
    assert low.feasible
    q, m, sims = keep_trim_reserve(spec, height, low.metrics.wheel_clearance, low.params, settings)
    floor = tuck_floor(spec)
    stroke = spec.max_length - spec.leg.min_length
    assert floor == pytest.approx(spec.leg.min_length + 0.06 * stroke, abs=5e-4)
    assert q.tuck_length == floor and m is not None and 2 <= sims <= 8
    assert q.takeoff_speed > p.takeoff_speed  # a shorter tuck lifts the wheels less: a faster take-off
    assert m.wheel_clearance == pytest.approx(low.metrics.wheel_clearance, rel=RESERVE_TOLERANCE)
    assert m.landed and q.flight_apex is not None and q.cut_share is not None
    assert evaluate(spec, height, q).feasible
    high = replace(low.params, tuck_length=floor + 0.01)
    assert keep_trim_reserve(spec, height, 0.4, high, settings) == (high, None, 0)


def test_a_broken_simulation_is_a_failed_trial_not_a_crash():
    spec = RobotSpec()
    bad = plans.BotpParams("sigmoid", float("nan"), 0.2, 0.2, 0.2, {"steepness": 8.0}, 0.1)
    ev = evaluate(spec, HEIGHT, bad)
    assert not ev.feasible
    assert ev.objective > 0.0


def test_a_short_study_reaches_two_percent_and_is_deterministic(tmp_path):
    spec = RobotSpec()
    settings = botp.Settings(trials=8, patience=0)
    results = []
    for i in range(2):
        url = f"sqlite:///{tmp_path / f's{i}.db'}"
        results.append(botp.optimize(spec, HEIGHT, settings, url))
    a, b = results
    assert a.n_trials == 8
    assert a.metrics.landed and abs(a.metrics.height_error) <= 0.02
    assert a.params == b.params and a.metrics == b.metrics  # same seed, same answer
    assert [h["objective"] for h in a.history] == [h["objective"] for h in b.history]


@pytest.mark.slow  # subprocesses
def test_sigint_stops_after_the_trial_and_resume_loses_nothing(tmp_path):
    url = f"sqlite:///{tmp_path / 'studies.db'}"
    name = "interrupt-me"
    args = CLI + [
        "optimize",
        "--height",
        str(HEIGHT),
        "--storage",
        url,
        "--study",
        name,
        "--patience",
        "0",
        "--json",
    ]
    proc = subprocess.Popen(
        args + ["--trials", "40"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    _wait_for(lambda: _n_complete(url, name) >= 3)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "--resume" in err and "Traceback" not in err
    before = {t.number: t.value for t in _complete(url, name)}
    study = optuna.load_study(study_name=name, storage=url)
    assert all(t.state != optuna.trial.TrialState.RUNNING for t in study.get_trials())
    n = len(before)
    done = subprocess.run(
        args + ["--trials", str(n + 3), "--resume"], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    after = {t.number: t.value for t in _complete(url, name)}
    assert {k: after[k] for k in before} == before  # every finished trial kept as it was
    assert len(after) == n + 3
    assert json.loads(done.stdout)["n_trials"] == n + 3


@pytest.mark.slow  # subprocesses
def test_a_killed_worker_loses_at_most_its_trial_in_flight(tmp_path):
    url = f"sqlite:///{tmp_path / 'studies.db'}"
    name = "kill-me"
    args = CLI + [
        "optimize",
        "--height",
        str(HEIGHT),
        "--storage",
        url,
        "--study",
        name,
        "--patience",
        "0",
        "--json",
    ]
    proc = subprocess.Popen(args + ["--trials", "40"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _wait_for(lambda: _n_complete(url, name) >= 4)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    before = {t.number: t.value for t in _complete(url, name)}
    n = len(before)
    done = subprocess.run(
        args + ["--trials", str(n + 4), "--resume"], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    after = {t.number: t.value for t in _complete(url, name)}
    assert {k: after[k] for k in before} == before
    assert len(after) == n + 4


@pytest.mark.slow  # subprocesses
def test_two_workers_share_one_study_without_losing_or_repeating_trials(tmp_path):
    url = f"sqlite:///{tmp_path / 'studies.db'}"
    name = "two-workers"
    done = subprocess.run(
        CLI
        + [
            "optimize",
            "--height",
            str(HEIGHT),
            "--storage",
            url,
            "--study",
            name,
            "--trials",
            "10",
            "--patience",
            "0",
            "--workers",
            "2",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    study = optuna.load_study(study_name=name, storage=url)
    every = study.get_trials()
    repeats = [t for t in every if t.state == optuna.trial.TrialState.PRUNED]
    assert all(DUPLICATE_ATTR in t.system_attrs for t in repeats)  # pruned only as repeats
    trials = [t for t in every if t not in repeats]
    states = {t.state for t in trials}
    assert states == {optuna.trial.TrialState.COMPLETE}  # none lost, none left running
    assert len(trials) == 10  # workers claim trials: the budget holds exactly
    assert sorted(t.number for t in every) == list(range(len(every)))
    keys = [tuple(sorted(t.params.items())) for t in trials]
    assert len(set(keys)) == len(keys)  # no trial evaluated twice
    assert json.loads(done.stdout)["n_trials"] == len(trials)
    assert (
        study._storage.get_study_system_attrs(study._study_id)[SLOTS_ATTR] == 2
    )  # two workers, two sampler seeds


def test_a_trial_orphaned_while_being_claimed_is_failed_and_retried(tmp_path):
    """A worker killed inside the sampler's fit leaves a RUNNING trial with no heartbeat."""
    url = f"sqlite:///{tmp_path / 'orphan.db'}"
    study = optuna.create_study(study_name="o", storage=botp.open_storage(url))
    orphan = study.ask({"x": optuna.distributions.FloatDistribution(0.0, 1.0)})  # its worker died
    claimed = _claim(study, url, "o", budget=5)
    assert study.get_trials()[orphan.number].state == optuna.trial.TrialState.FAIL
    assert claimed is not None and claimed.params == orphan.params  # the retry is claimed
    with storage_lock(None, "o") as locked:  # no lock, no way to tell an orphan
        assert locked is False


def test_a_claimed_trial_that_repeats_a_finished_one_is_replaced_by_a_new_point(tmp_path):
    """A converged sampler (or two workers at once) proposing a point already simulated."""
    url = f"sqlite:///{tmp_path / 'repeat.db'}"
    study = optuna.create_study(study_name="r", storage=botp.open_storage(url))
    space = {"x": (0.0, 1.0), "y": (-1.0, 1.0)}
    study.enqueue_trial({"x": 0.5, "y": 0.0})
    first = _claim(study, url, "r", budget=5, space=space)
    study.tell(first, 1.0)
    study.enqueue_trial({"x": 0.5, "y": 0.0}, skip_if_exists=False)  # the same point again
    claimed = _claim(study, url, "r", budget=5, space=space)
    assert claimed is not None and claimed.params != first.params
    assert all(lo <= claimed.params[k] <= hi for k, (lo, hi) in space.items())
    pruned = study.get_trials()[1]
    assert pruned.state == optuna.trial.TrialState.PRUNED
    assert pruned.system_attrs[DUPLICATE_ATTR] == first.number
    running = _claim(study, url, "r", budget=5, space=space)  # no repeat of a RUNNING trial either
    assert running is not None and running.params != claimed.params


def test_workers_that_join_a_study_take_distinct_slots(tmp_path):
    """Separate commands on one study seed their samplers apart (seed + slot)."""
    url = f"sqlite:///{tmp_path / 'slots.db'}"
    study = optuna.create_study(study_name="s", storage=url)
    assert [_take_slot(study, url, "s") for _ in range(3)] == [0, 1, 2]
    again = optuna.load_study(study_name="s", storage=url)
    assert _take_slot(again, url, "s") == 3


def test_an_off_height_trial_of_low_energy_is_worth_a_polish():
    from types import SimpleNamespace

    from wheeljump.botp import _policy

    def trial(e, energy_term):
        return SimpleNamespace(
            value=e * e + energy_term, user_attrs={"result": {"metrics": {"height_error": e}}}
        )

    least = trial(0.0001, 0.0011)  # on the height
    assert _policy.promising(trial(0.018, 0.00082), least)  # 1.8 % high, 25 % less energy
    assert not _policy.promising(trial(0.018, 0.00112), least)  # no saving on the height
    assert not _policy.promising(trial(-0.04, 0.00105), least)  # low: its energy scales up
    assert not _policy.promising(trial(0.15, 0.0005), least)  # too far off the height
    assert not _policy.promising(trial(0.01, 0.0005), None)


def test_a_robust_study_draws_its_robots_from_the_ranges_it_is_given():
    lag = ("torque_time_constant", 0.003, 0.004)  # s, used as given (not scaled)
    settings = botp.Settings(robust_samples=4, perturb=0.1, ranges=(lag,))
    lags = [plant.actuators.torque_time_constant for plant, _ in botp.robots(RobotSpec(), settings)]
    assert all(0.003 <= x <= 0.004 for x in lags)
    assert settings.perturbation().body_mass == pytest.approx((-0.1, 0.1))  # the rest scaled
    assert botp.study_name(RobotSpec(), HEIGHT, "sigmoid", settings) != botp.study_name(
        RobotSpec(), HEIGHT, "sigmoid", replace(settings, ranges=())
    )
    with pytest.raises(InputError, match="unknown perturbation range 'lagg'"):
        botp.Settings(ranges=(("lagg", 0.0, 0.1),)).check()


def test_the_landing_study_finds_a_softer_landing_for_the_same_take_off():
    from wheeljump.botp._space import to_params, warm_start

    spec = RobotSpec()
    p = evaluate(spec, HEIGHT, to_params(spec, HEIGHT, "sigmoid", warm_start(spec, "sigmoid")[1])).params
    hard = evaluate(spec, HEIGHT, p).metrics
    soft = botp.optimize_landing(spec, HEIGHT, p, trials=3, seed=0)
    assert soft.params is not None and soft.metrics is not None and soft.n_trials == 3
    assert soft.params.landing and set(soft.params.landing) == set(plans.LANDING_KEYS)
    m = soft.metrics
    assert m.landed and m.landing_bounces == 0
    assert m.landing_peak_force_bw < 0.5 * hard.landing_peak_force_bw  # at least halved
    assert m.landing_torque_step <= plans.SMOOTH_TORQUE_RATE / 1000 + 1e-9  # N·m/ms: slewed
    assert m.height_error == pytest.approx(hard.height_error, abs=1e-4)  # the take-off kept
