"""Perturbed robots: seeded sampling within the ranges, the plant/controller split, the
motor delay and sensor noise, open-loop cuts, the distribution summary, TOML ranges,
robust BOTP's evaluation and the CLI."""

import json
import math
from dataclasses import fields, replace

import numpy as np
import pytest
from click.testing import CliRunner

from wheeljump import botp, metrics, mujoco_plant, plans, profiles, robot, sim
from wheeljump import robustness as rb
from wheeljump.botp._objective import evaluate
from wheeljump.botp._optimize import SEED_CARRIES
from wheeljump.botp._policy import best_trial
from wheeljump.botp._settings import CONSTRAINTS, LANDING_ROBUST_SAMPLES
from wheeljump.botp._space import search_space
from wheeljump.cli import cli
from wheeljump.errors import InputError
from wheeljump.plant import Disturbance

SPEC = robot.RobotSpec()
H = 0.3
# The nominal BOTP plan for 0.3 m (bench/results/botp_acceptance.json).
PARAMS = plans.BotpParams(
    "sigmoid",
    1.6783867046838168,
    0.20823588504973106,
    0.1705165900271653,
    0.20823588504973106,
    {"steepness": 11.62005295364807},
    0.20404448645244427,
)


def botp_plan():
    return plans.botp_plan(SPEC, PARAMS)


@pytest.fixture(scope="module")
def nominal():
    return sim.jump(SPEC, botp_plan())


def same(a, b) -> bool:
    return all(
        np.array_equal(getattr(a, k), getattr(b, k))
        for k in ("time", "body_height", "body_vz", "knee_torque", "hip_torque", "pitch")
    )


# ---------------------------------------------------------------- sampling
def test_sampling_is_seeded_and_independent_of_n():
    pert = rb.Perturbation()
    a, b = rb.robots(SPEC, pert, 5, seed=3), rb.robots(SPEC, pert, 8, seed=3)
    assert a == b[:5]
    assert rb.robots(SPEC, pert, 5, seed=4) != a
    assert rb.robots(SPEC, pert, 5, seed=3, stream=rb.TRAIN_STREAM) != a
    rng1, rng2 = np.random.default_rng(7), np.random.default_rng(7)
    assert rb.sample(SPEC, pert, rng1) == rb.sample(SPEC, pert, rng2)


def test_samples_stay_within_the_ranges():
    pert = rb.Perturbation()
    n = SPEC
    for plant, dist in rb.robots(SPEC, pert, 40, seed=0):

        def within(value, nominal, lo_hi):
            lo, hi = lo_hi
            return nominal * (1 + lo) - 1e-12 <= value <= nominal * (1 + hi) + 1e-12

        assert within(plant.body.mass, n.body.mass, pert.body_mass)
        for key in ("thigh_mass", "calf_mass", "knee_motor_mass"):
            assert within(getattr(plant.leg, key), getattr(n.leg, key), pert.leg_mass)
        for key in ("mass", "axle_mass"):
            assert within(getattr(plant.wheel, key), getattr(n.wheel, key), pert.leg_mass)
        for key in ("thigh_length", "calf_length"):
            assert within(getattr(plant.leg, key), getattr(n.leg, key), pert.link_length)
        f = plant.actuators.knee_damping / n.actuators.knee_damping
        assert pert.knee_damping[0] - 1e-12 <= f <= pert.knee_damping[1] + 1e-12
        assert 0.0 <= plant.actuators.joint_friction <= pert.joint_friction[1]
        assert within(plant.actuators.knee_torque_limit, n.actuators.knee_torque_limit, pert.torque_limit)
        assert plant.actuators.hip_torque_limit / n.actuators.hip_torque_limit == pytest.approx(
            plant.actuators.knee_torque_limit / n.actuators.knee_torque_limit
        )
        assert within(plant.ground.friction, n.ground.friction, pert.ground_friction)
        assert plant.delay_steps in (0, 1, 2) and dist.motor_delay_steps == 0  # the plant's drives
        assert plant.actuators.torque_time_constant == 0.0
        assert 0.0 <= dist.pitch_rate_noise <= pert.pitch_rate_noise[1]
        assert 0.0 <= dist.accelerometer_noise <= pert.accelerometer_noise[1]
        assert plant.body.size == n.body.size and plant.sim == n.sim  # untouched


def test_scale_zero_is_the_nominal_robot_and_scale_widens_the_ranges():
    zero = rb.Perturbation().scaled(0.0)
    for plant, dist in rb.robots(SPEC, zero, 3, seed=1):
        assert plant == SPEC
        assert (dist.motor_delay_steps, dist.pitch_rate_noise, dist.accelerometer_noise) == (0, 0, 0)
    wide = rb.Perturbation().scaled(0.4)
    assert wide.body_mass == pytest.approx((-0.4, 0.4))
    assert wide.knee_damping == pytest.approx((0.25, 4.0))  # a factor: squared
    assert wide.motor_delay == pytest.approx((0.0, 0.004))


# ---------------------------------------------------------------- the plant/controller split
def test_plant_is_simulated_and_the_controller_keeps_the_nominal_spec(monkeypatch):
    seen = {}

    class Sim(mujoco_plant.MujocoPlant):
        def __init__(self, spec, *a):
            seen["plant"] = spec
            super().__init__(spec, *a)

    class Ctrl(sim.Controller):
        def __init__(self, spec, *a):
            seen["controller"] = spec
            super().__init__(spec, *a)

    monkeypatch.setattr(sim, "MujocoPlant", Sim)
    monkeypatch.setattr(sim, "Controller", Ctrl)
    plant, _ = rb.robots(SPEC, rb.Perturbation(), 1, seed=0)[0]
    heavy = replace(plant, body=replace(plant.body, mass=6.0))
    tr = sim.jump(SPEC, botp_plan(), plant=heavy)
    assert seen["controller"] is SPEC and seen["plant"] is heavy and heavy != SPEC
    assert metrics.jump_metrics(tr, H).wheel_clearance > 0.1  # it still jumps


def test_no_delay_and_no_noise_reproduce_the_nominal_episode_exactly(nominal):
    tr = sim.jump(SPEC, botp_plan(), plant=SPEC, disturbance=Disturbance(0, 0.0, 0.0, seed=5))
    assert same(tr, nominal)
    m = rb.episode(
        SPEC,
        botp_plan(),
        H,
        *rb.robots(SPEC, rb.Perturbation().scaled(0.0), 1, seed=2)[0],
    )
    assert m == metrics.jump_metrics(nominal, H)


def test_motor_delay_and_noise_change_the_episode_and_are_seeded(nominal):
    late = sim.jump(SPEC, botp_plan(), disturbance=Disturbance(motor_delay_steps=1))
    # the disturbance's delay steps add to the plant's drives' own (the controller knows neither)
    plant = replace(SPEC, actuators=replace(SPEC.actuators, motor_delay=SPEC.sim.timestep))
    assert same(late, sim.jump(SPEC, botp_plan(), plant=plant))
    assert not same(late, nominal)
    noisy = Disturbance(0, 0.01, 0.002, seed=9)
    a = sim.jump(SPEC, botp_plan(), disturbance=noisy)
    b = sim.jump(SPEC, botp_plan(), disturbance=noisy)
    assert same(a, b) and not same(a, nominal)
    # the recorded body speed is the true one, not the noisy reading (steps of 0.07 m/s)
    loud = sim.jump(SPEC, botp_plan(), disturbance=Disturbance(0, 0.0, 0.05, seed=1))
    assert np.abs(np.diff(loud.body_vz[:300])).max() < 0.01


# ---------------------------------------------------------------- open loop
def test_open_loop_cut_at_the_nominal_cut_time_reproduces_the_nominal_jump(nominal):
    plan = botp_plan()
    open_plan, t_cut, m = rb.open_loop_plan(SPEC, plan, H)
    assert t_cut == profiles.cut_time(plan.profile) and 0.0 < t_cut < 0.2
    assert nominal.events["speed_cut"] == nominal.events["push_start"] + t_cut
    tr = sim.jump(SPEC, open_plan)
    assert profiles.cut_time(open_plan.profile) == pytest.approx(t_cut, abs=1e-12)
    assert metrics.jump_metrics(tr, H).height_error == pytest.approx(m.height_error, abs=1e-9)
    with pytest.raises(InputError, match="no take-off cut"):
        rb.open_loop_plan(SPEC, plans.wjbd_plan(SPEC, H), H)


# ---------------------------------------------------------------- the distribution
def jm(e, landed=True, energy=10.0, failure=None):
    return metrics.JumpMetrics(
        H, H * (1 + e), e, energy, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, landed, not landed, failure
    )


def test_summary_math():
    errors = [0.01 * i for i in range(-10, 10)]  # -0.10 .. 0.09
    ms = [jm(e) for e in errors]
    ms[0] = jm(-0.10, landed=False, energy=99.0, failure="fell")
    ms[1] = jm(math.nan, landed=False, failure="diverged")
    s = rb.summarize(ms)
    a = np.abs(errors)
    a[1] = rb.MISSED_ERROR
    assert s.n == 20
    assert s.median_abs_error == pytest.approx(np.median(a))
    assert s.p95_abs_error == pytest.approx(np.percentile(a, 95))
    assert s.worst_abs_error == rb.MISSED_ERROR
    finite = [e for i, e in enumerate(errors) if i != 1]
    assert s.mean_error == pytest.approx(np.mean(finite))
    assert s.std_error == pytest.approx(np.std(finite))
    assert s.fall_rate == pytest.approx(2 / 20)
    assert s.energy_mean == pytest.approx(10.0) and s.energy_std == pytest.approx(0.0)
    assert s.failures == {"fell": 1, "diverged": 1}
    hops = [
        jm(math.nan, landed=False, failure=f"{metrics.HOP_FAILURE} (a hop of {h} m at 0.7 s)")
        for h in (0.001, 0.002)
    ]
    assert rb.summarize(ms[:2] + hops).failures == {"fell": 1, "diverged": 1, metrics.HOP_FAILURE: 2}
    assert rb.summarize([jm(0.02), jm(-0.04)]).median_abs_error == pytest.approx(0.03)
    # the knee command's largest step over the episodes that landed
    from dataclasses import replace

    steps = [replace(jm(0.0), max_torque_step=1.5), replace(jm(0.0, landed=False), max_torque_step=9.0)]
    assert rb.summarize(steps).worst_torque_step == 1.5
    with pytest.raises(ValueError):
        rb.summarize([])


def test_replay_in_a_process_pool_matches_in_process():
    robots = rb.robots(SPEC, rb.Perturbation(), 2, seed=0)
    plan = plans.wjbd_plan(SPEC, H)
    done = []
    pool = rb.replay(SPEC, plan, H, robots, workers=2, on_episode=done.append)
    alone = rb.replay(SPEC, plan, H, robots, workers=1)
    # the same figures, nan where either has none (a jump that fell has no settle time)
    assert [repr(m) for m in pool] == [repr(m) for m in alone]
    assert done == [1, 2]


# ---------------------------------------------------------------- TOML ranges
@pytest.mark.parametrize(
    "text, message",
    [
        ("knee_damping = [2.0, 0.5]", r"knee_damping \(factor\) must have low <= high"),
        ("body_mass = [-1.5, 0.2]", r"body_mass \(relative\) must lie within \[-0.9, 10\]"),
        ("wheel_mass = [0, 0.1]", r"unknown perturbation 'wheel_mass'; valid: body_mass, leg_mass"),
        ("motor_delay = 'long'", r"motor_delay \(added, s\) must be \[low, high\] or one number"),
        ("motor_delay = [0, 0.001, 0.002]", r"must be \[low, high\]"),
        ("accelerometer_noise = [-0.1, 0.0]", r"accelerometer_noise \(absolute, m/s\^2\) must lie within"),
        ("link_length = [nan, 0.01]", r"must be finite"),
        ("knee_damping = [0.5, 2.0", r"is not valid TOML"),
    ],
)
def test_bad_toml_ranges_are_one_line_input_errors(tmp_path, text, message):
    f = tmp_path / "pert.toml"
    f.write_text(text + "\n")
    with pytest.raises(InputError, match=message) as e:
        rb.load(f)
    assert "\n" not in str(e.value)


def test_toml_ranges_are_read_and_a_number_fixes_a_value(tmp_path):
    f = tmp_path / "pert.toml"
    f.write_text("knee_damping = [0.8, 1.25]\naccelerometer_noise = 0\n")
    p = rb.load(f)
    assert p.knee_damping == (0.8, 1.25) and p.accelerometer_noise == (0.0, 0.0)
    assert p.body_mass == rb.Perturbation().body_mass
    with pytest.raises(InputError, match="not found"):
        rb.load(tmp_path / "missing.toml")
    with pytest.raises(InputError, match=r"--perturb must be a scale in \[0, 1\]"):
        rb.Perturbation().scaled(-0.1)
    with pytest.raises(InputError, match="scales the ranges too far"):
        rb.Perturbation().scaled(1.0)
    assert {f.name for f in fields(rb.Perturbation)} == set(rb.KINDS)


# ---------------------------------------------------------------- robust BOTP
def test_robust_settings_evaluation_and_study_name():
    s = botp.Settings(robust_samples=2, seed=1).check()
    robots = botp.robots(SPEC, s)
    assert robots == botp.robots(SPEC, s) == rb.robots(SPEC, rb.Perturbation(), 2, 1, rb.TRAIN_STREAM)
    assert botp.robots(SPEC, botp.Settings()) == []
    # its landing study lands on more robots, the take-off's first (the same stream and seed)
    landing = botp.landing_robots(SPEC, s)
    assert len(landing) == LANDING_ROBUST_SAMPLES > 2 and landing[:2] == robots
    assert botp.landing_robots(SPEC, botp.Settings()) == []
    ev = evaluate(SPEC, H, PARAMS, robots=robots)
    one = [evaluate(SPEC, H, PARAMS, robots=[r]) for r in robots]
    assert ev.metrics.height_error == pytest.approx(np.mean([o.metrics.height_error for o in one]))
    assert ev.objective == pytest.approx(np.mean([o.objective for o in one]))
    assert ev.constraints == tuple(max(o.constraints[i] for o in one) for i in range(len(CONSTRAINTS)))
    assert [m.height_error for m in ev.samples] == [o.metrics.height_error for o in one]
    assert ev.metrics.landed == all(o.metrics.landed for o in one)
    name = botp.study_name(SPEC, H, "sigmoid", s)
    assert name == botp.study_name(SPEC, H, "sigmoid") + "-robust2-p0.2-s1"
    with pytest.raises(InputError, match="--robust-samples"):
        botp.Settings(robust_samples=-1).check()
    with pytest.raises(InputError, match="--perturb"):
        botp.Settings(robust_samples=2, perturb=2.0).check()


# ---------------------------------------------------------------- CLI
def test_cli_robustness_json_and_bad_input(tmp_path):
    runner = CliRunner()
    res = runner.invoke(cli, ["robustness", "--height", "0.3", "--samples", "2", "--workers", "1", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["method"] == "wjbd" and len(doc["episodes"]) == 2
    assert doc["summary"]["n"] == 2 and doc["perturbations"]["motor_delay"] == [0.0, 0.002]
    bad = tmp_path / "bad.toml"
    bad.write_text("knee_damping = [3, 1]\n")
    res = runner.invoke(cli, ["robustness", "--height", "0.3", "--perturbations", str(bad)])
    assert isinstance(res.exception, InputError) and "low <= high" in str(res.exception)
    res = runner.invoke(cli, ["robustness", "--height", "0.3", "--open-loop", "--samples", "1"])
    assert isinstance(res.exception, InputError) and "no take-off cut" in str(res.exception)
    res = runner.invoke(cli, ["optimize", "--height", "0.3", "--robust-samples", "4"])
    assert isinstance(res.exception, InputError) and "add --robust" in str(res.exception)


def test_cli_optimize_robust_names_its_study_and_reports_the_robots(tmp_path):
    url = f"sqlite:///{tmp_path / 's.db'}"
    res = CliRunner().invoke(
        cli,
        [
            "optimize",
            "--height",
            "0.3",
            "--trials",
            "2",
            "--robust",
            "--robust-samples",
            "1",
            "--landing",
            "hard",  # the take-off study is what this tests (a robust landing study takes minutes)
            "--storage",
            url,
            "--json",
        ],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout[res.stdout.index("{") :])
    assert doc["study"].endswith("-robust1-p0.2-s0")
    assert doc["robust"]["samples"] == 1 and len(doc["robust"]["errors"]) == 1
    # It started from the nominal study's answer (run first, in the same storage), within
    # its own space (a tuck no deeper than the trim's floor), with each tracking carry it seeds
    import optuna

    nominal = optuna.load_study(study_name=doc["study"].split("-robust")[0], storage=url)
    answer = best_trial(nominal.get_trials())
    robust = optuna.load_study(study_name=doc["study"], storage=url).get_trials(
        states=(optuna.trial.TrialState.COMPLETE,)
    )
    assert answer is not None and len(robust) == 2
    space = search_space(robot.RobotSpec(), "sigmoid", robust=True)
    within = {k: min(max(v, space[k][0]), space[k][1]) for k, v in answer.params.items()}
    for trial, carry in zip(robust, SEED_CARRIES, strict=False):
        assert trial.params == within | {"tracking_carry": carry}


def test_a_weaker_motor_is_weaker_at_its_peak_too():
    import dataclasses

    import numpy as np

    from wheeljump import perturbations, robot

    base = robot.DEFAULT_ROBOT
    a = dataclasses.replace(base.actuators, knee_peak_torque=50.0, hip_peak_torque=40.0)
    spec = dataclasses.replace(base, actuators=a)
    plant, _ = perturbations.sample(spec, perturbations.Perturbation(), np.random.default_rng(3))
    factor = plant.actuators.knee_torque_limit / a.knee_torque_limit
    assert factor < 1.0
    assert plant.actuators.knee_peak_torque == pytest.approx(50.0 * factor)
    assert plant.actuators.hip_peak_torque == pytest.approx(40.0 * factor)
