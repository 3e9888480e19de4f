"""The soft landing on robots whose drives differ from the spec's (robustness).

The robots are those of ``bench/soft_landing.py --drives-samples N``: the default robot
designed for a nominal 2 ms command delay, replayed on perturbed robots (the default model
errors and the real-drive ranges: delay within 1 ms of the nominal, torque lag 0-4 ms),
robot ``i`` drawn from ``default_rng((EVAL_STREAM, 0, i))``. Each case below fell before
the fix named in its test and lands now.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from wheeljump import botp, metrics, plans, robot, sim
from wheeljump import robustness as rb
from wheeljump.botp._settings import TOLERANCE
from wheeljump.plant import Disturbance

HEIGHT = 0.3  # m
NOMINAL_DELAY = 0.002  # s, the spec's motor_delay (bench/soft_landing.py)
MAX_PEAK_BW = 6.0  # body weights: the soft landing's peak on these robots (measured 3.0-5.1)
MAX_TORQUE_STEP = 2.0  # N·m/ms, the issue's bound on the landing's knee-torque step
MAX_BOUNCES = 1  # wheel lift-offs after touchdown on a perturbed robot (measured 0-1)

# The 0.3 m take-off of bench/soft_landing.py's drives rows (botp.optimize, 100 trials,
# seed 0, on the 2 ms robot) ...
TAKEOFF = {
    "profile": "sigmoid",
    "takeoff_speed": 1.766,  # m/s, BOTP's 1.75227 set to clear 0.3 m on the estimates
    "squat_length": 0.19335088037436587,
    "tuck_length": 0.1505261596910882,
    "tuck_time": 0.22864684066700885,
    "shape": {"steepness": 9.047769233371042},
    "flight_apex": 0.30233835340308285,  # its nominal jump's (botp.evaluate)
}
HARD_LANDING = {"landing_length": 0.19335088037436587}  # the take-off's own (compliant)
# ... with the landing a nominal landing study found for it (30 trials, seed 0) ...
NOMINAL_LANDING = {
    "landing_length": 0.2831506247032173,
    "landing": {"matching": 0.95, "retract_time": 0.21705517478654732},
}
# ... and the one a robust study found (6 drive-perturbed robots per trial, the worst).
ROBUST_LANDING = {
    "landing_length": 0.2522620374559297,
    "landing": {"matching": 0.9499999999999998, "retract_time": 0.2538283383085094},
}


def spec_2ms() -> robot.RobotSpec:
    base = robot.RobotSpec()
    return replace(base, actuators=replace(base.actuators, motor_delay=NOMINAL_DELAY))


def perturbed(spec: robot.RobotSpec, i: int) -> tuple[robot.RobotSpec, Disturbance]:
    """Robot ``i`` of the bench's drives replay (seed 0, the evaluation stream)."""
    pert = botp.Settings(ranges=rb.drive_ranges()).perturbation()
    return rb.sample(spec, pert, np.random.default_rng((rb.EVAL_STREAM, 0, i)))


def landing(landing: dict, i: int) -> tuple[metrics.JumpMetrics, robot.RobotSpec]:
    spec = spec_2ms()
    plant, dist = perturbed(spec, i)
    p = plans.BotpParams.from_dict(TAKEOFF | landing)
    tr = sim.jump(spec, plans.botp_plan(spec, p), plant=plant, disturbance=dist)
    return metrics.jump_metrics(tr, HEIGHT), plant


def assert_soft(m: metrics.JumpMetrics) -> None:
    assert m.landed, m.failure
    # A perturbed robot may lift a wheel once after touchdown (the issue asks for no bounce
    # on the nominal robot, and for these to land upright); they fell before their fixes.
    assert m.landing_bounces <= MAX_BOUNCES
    assert m.landing_peak_force_bw <= MAX_PEAK_BW
    assert m.landing_torque_step <= MAX_TORQUE_STEP + 1e-9


def test_a_light_robot_is_not_thrown_off_its_wheels():
    # Robot 29: 6.6 kg (the spec's 7.8), 1.7 ms delay, 2 ms lag. The stroke's planned force
    # stopped it before the planned end; the rest of that force threw the body up and the
    # stroke's damping pulled the wheels off the ground (4 bounces, fell). The stroke now
    # ends when the body will have stopped by the time its extra force is gone.
    m, plant = landing(NOMINAL_LANDING, 29)
    assert plant.total_mass < 0.9 * spec_2ms().total_mass
    assert_soft(m)


def test_a_late_touchdown_on_a_short_leg_gets_a_stroke_within_the_torque_limit():
    # Robot 73: the ground came 16 ms after the predicted touchdown, the leg had retracted
    # to 0.21 m: the stroke left asked for an unbounded deceleration (a step of the
    # references, the hips saturated, the body pitched over). The deceleration is now capped
    # at what the knees' torque limit holds, and the stroke goes deeper.
    m, _ = landing(NOMINAL_LANDING, 73)
    assert_soft(m)


def test_the_robust_landing_lands_a_light_robot_with_slow_drives():
    # Robot 22: 6.75 kg, 2.9 ms delay, 3.9 ms lag (the controller knows of 2 ms and no lag).
    # With the release read from the body speed alone (stopped once it no longer fell) the
    # torque still slewing down threw it up off its wheels; the release now leads the stop
    # by the known delay and lag and the slew limit's ramp down.
    m, plant = landing(ROBUST_LANDING, 22)
    assert plant.actuators.motor_delay > NOMINAL_DELAY and plant.actuators.torque_time_constant > 0.003
    assert_soft(m)


def test_the_robust_landing_on_the_nominal_robot_meets_the_issue_bounds():
    spec = spec_2ms()
    p = plans.BotpParams.from_dict(TAKEOFF | ROBUST_LANDING)
    m = metrics.jump_metrics(sim.jump(spec, plans.botp_plan(spec, p)), HEIGHT)
    assert m.landed and m.landing_bounces == 0
    assert m.landing_peak_force_bw == pytest.approx(3.25, abs=0.05)  # <= 4 BW at 0.2-0.4 m
    assert m.landing_torque_step <= MAX_TORQUE_STEP + 1e-9
    assert m.settle_time <= 1.0


def test_a_robust_landing_study_lands_every_trial_it_keeps_on_its_robots():
    spec = spec_2ms()
    training = botp.robots(spec, botp.Settings(robust_samples=1, ranges=rb.drive_ranges(), seed=0))
    p = plans.BotpParams.from_dict(TAKEOFF | HARD_LANDING)
    res = botp.optimize_landing(spec, HEIGHT, p, trials=3, seed=0, robots=training)
    assert len(res.history) == 3
    assert all("robots_landed" in e for e in res.history)
    assert all(e["robots_landed"] == 1 for e in res.history if e["feasible"])
    assert any(e["feasible"] for e in res.history)  # the hard landing's take-off lands softly
    assert res.params is not None and res.params.landing and res.metrics is not None
    assert res.metrics.landed


# A fast-tuck TITA take-off at 0.208 m: heavy legs that still retract after the flight has
# declared its apex. A BOTP take-off (bench/soft_landing.py, seed 0) with its flight's apex
# target set to 0.1668 m, where it clears 0.208 m within TOLERANCE. BOTP's own
# take-off there (``botp.optimize(tita, 0.208, botp.Settings(trials=100, seed=0))``) tucks
# slowly to 0.112 m: no landing moves its height, and no soft landing of botp's landing space
# lands it (each point of a 6x6x6 grid fell or ran its wheels into the ground).
TITA_TAKEOFF = plans.BotpParams(
    "sigmoid",
    0.8925,  # m/s, set to clear 0.208 m on the estimates (BOTP's was 0.94243)
    0.2019340483697663,
    0.19467557731741764,
    0.2019340483697663,
    {"steepness": 8.377965532639635},
    0.065,
    flight_apex=0.16063966355361234,  # its nominal jump's (botp.evaluate)
)
# Its soft landing with the glide started at the declared apex: lands, 2.7 body weights, but
# 1.7 % low (the shortest glide and a long leg of botp's landing space lower it the most).
TITA_LOWERED = replace(
    TITA_TAKEOFF,
    landing_length=0.295756,
    landing={"matching": 0.57, "retract_time": 0.030289126640769132},
)


def test_a_landing_that_lowers_the_take_off_is_infeasible():
    from pathlib import Path

    spec = robot.load(Path(__file__).parent / "data" / "tita.toml")
    own = metrics.jump_metrics(sim.jump(spec, plans.botp_plan(spec, TITA_TAKEOFF)), 0.208)
    assert abs(own.height_error) <= TOLERANCE
    lowered = TITA_LOWERED  # landed, 2.7 body weights, but 1.7 % low
    m = metrics.jump_metrics(sim.jump(spec, plans.botp_plan(spec, lowered)), 0.208)
    assert m.landed and m.height_error < -10 * TOLERANCE  # far outside the take-off's tolerance
    res = botp.optimize_landing(spec, 0.208, TITA_TAKEOFF, trials=4, seed=0, start=lowered)
    assert not res.history[0]["feasible"]  # the continuation start: the lowered landing
    # Every trial's soft landing moves the height here; the study's answer is the best of
    # them with its take-off speed put back on the height (retime_takeoff).
    assert res.params is not None and res.metrics is not None and res.retimed > 0
    assert res.metrics.landed and abs(res.metrics.height_error) <= TOLERANCE


def test_a_landing_that_misses_by_more_than_its_take_off_is_infeasible():
    from wheeljump.botp._landing import takeoff_violation

    bound = max(abs(-0.0006), TOLERANCE)  # a take-off within BOTP's tolerance
    assert takeoff_violation(-0.021, bound) > 0.0  # the 2.1 % low landing above
    assert takeoff_violation(0.0009, bound) <= 0.0
    assert takeoff_violation(0.004, max(0.005, TOLERANCE)) <= 0.0  # a take-off that misses more


def test_the_controller_measures_a_heavier_robot_standing_and_lands_it_with_its_own_force():
    # Robot 71 of the replay is 9.15 kg (the spec's 7.8): the legs' static ground force over
    # the stance before the push, from the drives' torques, is its weight within 8 % (measured
    # 7.2 % light: its joints' 0.14 N·m of friction, which the spec does not know, holds some
    # of it as it squats).
    spec = spec_2ms()
    plant, dist = perturbed(spec, 71)
    p = plans.BotpParams.from_dict(TAKEOFF | ROBUST_LANDING)
    tr = sim.jump(spec, plans.botp_plan(spec, p), plant=plant, disturbance=dist)
    assert plant.total_mass / spec.total_mass > 1.15
    assert tr.measured_weight == pytest.approx(tr.weight, rel=0.08)
    assert tr.measured_weight > 1.05 * spec.total_mass * spec.gravity  # heavier than the spec
    assert metrics.jump_metrics(tr, HEIGHT).landed


def test_a_soft_landing_that_moves_the_height_gets_its_take_off_put_back_on_it():
    # The 2.7 body-weight landing above, 1.7 % low: the take-off speed and the flight's apex
    # target raised by the miss (the trim, not the speed, sets the clearance), then secants.
    from pathlib import Path

    from wheeljump.botp._landing import RETIME_STEPS, retime_takeoff

    spec = robot.load(Path(__file__).parent / "data" / "tita.toml")
    lowered = TITA_LOWERED
    out = retime_takeoff(spec, 0.208, lowered)
    q, m, runs = out.params, out.metrics, out.sims
    assert q is not None
    assert runs <= RETIME_STEPS + 1 and abs(m.height_error) <= TOLERANCE
    assert m.landed and m.landing_peak_force_bw < 3.0  # measured 2.92 (one bounce: the landing is kept)
    assert q.landing == lowered.landing and q.takeoff_speed > lowered.takeoff_speed
