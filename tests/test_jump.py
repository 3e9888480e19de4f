"""A whole jump in MuJoCo: lift-off, flight, touchdown, landing, metrics."""

import functools
from dataclasses import replace

import numpy as np
import pytest

from wheeljump import metrics, plans, robot, sim
from wheeljump.mujoco_plant import MujocoPlant
from wheeljump.trajectory import FLIGHT, LANDING, PUSH

SPEC = robot.RobotSpec()


@pytest.fixture(scope="module")
def jump_03():
    tr = sim.jump(SPEC, plans.wjbd_plan(SPEC, 0.3))
    return tr, metrics.jump_metrics(tr, 0.3)


def test_wjbd_jump_lands_within_the_error_bound(jump_03):
    _, m = jump_03
    assert m.landed and not m.fell
    assert abs(m.height_error) <= 0.05
    assert m.recontacts == 0  # a clean take-off: the wheels leave once, land once


def test_phases_follow_in_order_and_detection_matches_contact(jump_03):
    tr, _ = jump_03
    ph = tr.phase
    firsts = [int(np.flatnonzero(ph == p)[0]) for p in (PUSH, FLIGHT, LANDING)]
    assert firsts == sorted(firsts)
    td = firsts[2]
    assert tr.ground_force[td].max() > 5.0  # touchdown detected on a loaded wheel ...
    loaded = np.flatnonzero(tr.ground_force[firsts[1] :].max(axis=1) > 5.0)[0] + firsts[1]
    assert td - 3 <= loaded <= td  # ... within 3 control periods of its first loaded read
    assert tr.wheel_bottom[td - 5 : td + 1].min() < 0.002  # wheel at the floor, m
    fl = np.flatnonzero(ph == FLIGHT)
    assert tr.wheel_bottom[fl].min(axis=1).max() > 0.2  # really airborne


def test_wjbd_keeps_its_torque_step(jump_03):
    _, m = jump_03
    assert m.max_torque_step >= 15.0  # N·m per ms: the baseline's defect, kept on purpose


def test_energy_is_positive_work_of_the_knees(jump_03):
    _, m = jump_03
    assert 0 < m.pushoff_energy <= m.energy


def test_recorded_torques_are_the_named_actuators_commands_and_forces():
    """The recorder's columns come from the actuators by name: each row holds what was written
    to (and applied by) the left and right knee, hip and wheel motors in that step."""
    plan = plans.botp_plan(SPEC, plans.BotpParams("sigmoid", 1.8, 0.2, 0.2, 0.2, {"steepness": 8.0}))
    ctrl, force = [], []
    tr = sim.jump(
        SPEC, plan, on_step=lambda d: (ctrl.append(d.ctrl.copy()), force.append(d.actuator_force.copy()))
    )
    m = MujocoPlant(SPEC).model
    act = {m.actuator(i).name: i for i in range(m.nu)}
    ctrl, force = np.array(ctrl), np.array(force)
    for column, joint, source in (
        ("knee_torque_cmd", "knee", ctrl),
        ("knee_torque", "knee", force),
        ("hip_torque", "hip", force),
        ("wheel_torque", "wheel", force),
    ):
        cols = [act[f"{side}_{joint}"] for side in ("left", "right")]
        assert np.array_equal(getattr(tr, column), source[: len(tr.time), cols]), column
    assert np.abs(tr.knee_torque_cmd).max() > 20.0  # a real push was recorded
    assert tr.events["push_start"] < tr.events["speed_cut"] < tr.events["liftoff"]


def test_the_flight_trims_the_tuck_to_the_plans_nominal_apex():
    """A plan that knows its nominal apex keeps its clearance on a robot whose drives lag;
    on the nominal robot the trim is exactly nothing."""
    from wheeljump.botp._objective import evaluate
    from wheeljump.botp._space import to_params, warm_start

    spec, height = robot.RobotSpec(), 0.3
    p = to_params(spec, height, "sigmoid", warm_start(spec, "sigmoid")[1])
    nominal = evaluate(spec, height, p)
    assert nominal.params.flight_apex is not None  # the nominal jump's apex, kept in the plan
    assert nominal.params.cut_share is not None  # and its CoM-to-body speed ratio at the cut
    trimmed, untrimmed = (plans.botp_plan(spec, q) for q in (nominal.params, p))
    again = metrics.jump_metrics(sim.jump(spec, trimmed), height)
    assert again.height_error == nominal.metrics.height_error  # bit-identical on the nominal robot
    lagging = replace(spec, actuators=replace(spec.actuators, torque_time_constant=0.004))  # s
    e_trim = metrics.jump_metrics(sim.jump(spec, trimmed, plant=lagging), height).height_error
    e_open = metrics.jump_metrics(sim.jump(spec, untrimmed, plant=lagging), height).height_error
    e_nominal = nominal.metrics.height_error
    assert abs(e_open - e_nominal) > 0.03  # 4 ms of lag moves the untrimmed clearance by > 3 %
    assert abs(e_trim - e_nominal) < 0.25 * abs(e_open - e_nominal)  # the trim takes 3/4 of it away


# Searched values are rounded to five significant digits (the 0.3 m plan's nominal clearance
# moves by 0.0004 %); what a nominal jump measures for its replays (flight_apex, apex_drift,
# cut_share) is measured here by botp.evaluate, as BOTP records it.
NOMINAL_DELAY = 0.002  # s, the command delay of the robot these plans were found on

# Near the 0.4 m BOTP plan of bench/soft_landing.py's drives rows (botp.optimize, 100
# trials, seed 0, then its robust landing study)
SEARCHED_04 = {
    "landing": {"matching": 0.95, "retract_time": 0.20854},
    "landing_length": 0.32496,
    "profile": "sigmoid",
    "shape": {"steepness": 4.5299},
    "squat_length": 0.15547,
    "takeoff_speed": 2.3152,  # m/s, set to clear 0.4 m on the estimates (BOTP's was 2.2997)
    "tuck_length": 0.1,
    "tuck_time": 0.22962,
}
# Near the 0.3 m BOTP plan (botp.optimize, 100 trials, seed 0)
SEARCHED_03 = {
    "landing_length": 0.19335,
    "profile": "sigmoid",
    "shape": {"steepness": 9.0485},
    "squat_length": 0.19335,
    "takeoff_speed": 1.766,  # m/s, set to clear 0.3 m on the estimates (BOTP's was 1.75237)
    "tuck_length": 0.15056,
    "tuck_time": 0.22866,
}


def spec_2ms() -> robot.RobotSpec:
    base = robot.RobotSpec()
    return replace(base, actuators=replace(base.actuators, motor_delay=NOMINAL_DELAY))


@functools.cache
def measured_plan(height: float) -> plans.BotpParams:
    """The plan near BOTP's at ``height`` (m) with its nominal jump's apex, apex predictions
    (``apex_drift``) and momentum share; the push's rate ratio left out (a test adds it)."""
    from wheeljump.botp._objective import evaluate

    searched = plans.BotpParams.from_dict({0.3: SEARCHED_03, 0.4: SEARCHED_04}[height])
    return replace(evaluate(spec_2ms(), height, searched).params, push_rate_ratio=None)


def test_the_flight_re_trims_to_the_nominal_robots_predictions_on_robots_with_other_masses():
    """With the nominal robot's later predictions (``apex_drift``) the flight trims again and
    again on the way up, and a robot whose body or legs are 15-20 % heavier or lighter clears
    within 0.5 % of the nominal jump, closer than with one trim at the brake's end. On the
    nominal robot the re-trims move nothing: its jump is bit-identical."""
    spec = spec_2ms()
    retrim = measured_plan(0.3)
    once = replace(retrim, apex_drift=None)

    def error(p: plans.BotpParams, plant: robot.RobotSpec | None = None) -> float:
        return metrics.jump_metrics(sim.jump(spec, plans.botp_plan(spec, p), plant=plant), 0.3).height_error

    e_nominal = error(retrim)
    assert e_nominal == error(once) and abs(e_nominal) < 0.001
    for body, legs in ((1.15, 0.85), (0.85, 1.15), (1.0, 1.2), (1.0, 0.8)):  # mass scales
        lg, wh = spec.leg, spec.wheel
        plant = replace(
            spec,
            body=replace(spec.body, mass=body * spec.body.mass),
            leg=replace(lg, thigh_mass=legs * lg.thigh_mass, calf_mass=legs * lg.calf_mass),
            wheel=replace(wh, mass=legs * wh.mass),
        )
        e_retrim, e_once = error(retrim, plant) - e_nominal, error(once, plant) - e_nominal
        assert abs(e_once) > 0.003, (body, legs)
        assert abs(e_retrim) < 0.005 and abs(e_retrim) < 0.9 * abs(e_once), (body, legs)
    # measured: -0.30 / +0.16 / +0.43 / -0.46 % against -0.49 / +0.32 / +0.51 / -0.57 %


def test_the_flights_trims_carry_the_legs_tracking_error_to_the_apex_on_robots_with_other_joints():
    """With ``tracking_carry`` the flight's apex predictions expect that share of the leg's
    tracking error (measured less the tuck's reference) still there at the apex, grown over
    the re-trims (``laws.carry_weight``). Carried whole, a joint's added friction (a lag that
    stays) leaves a tenth of its error; more or less knee damping (a lag the drive's PD takes
    out in time, and the later trims see less of) under a third. The nominal robot's trims,
    recorded with the same carry, hit their targets: its jump is the same to a micrometre
    per metre. Damping's share left is larger on the estimated signals than it was on the true
    ones (under a third then)."""
    from wheeljump.botp._objective import evaluate

    spec = spec_2ms()
    plain = measured_plan(0.3)
    a = spec.actuators

    def error(p: plans.BotpParams, friction: float = 0.0, damping: float = 1.0) -> float:
        joints = replace(a, joint_friction=a.joint_friction + friction, knee_damping=damping * a.knee_damping)
        tr = sim.jump(spec, plans.botp_plan(spec, p), plant=replace(spec, actuators=joints))
        return metrics.jump_metrics(tr, 0.3).height_error

    e_plain = error(plain)
    carried = replace(plain, tracking_carry=1.0, flight_apex=None, apex_drift=None)
    carried = evaluate(spec, 0.3, carried).params  # its own targets, with the carry
    e_carried = error(carried)
    assert abs(e_carried - e_plain) < 1e-6
    for friction, damping, most in ((0.3, 1.0, 0.15), (0.6, 1.0, 0.15), (0.0, 2.0, 0.5), (0.0, 0.5, 0.6)):
        e0 = error(plain, friction, damping) - e_plain  # N·m added, damping factor
        e1 = error(carried, friction, damping) - e_carried
        assert abs(e0) > 0.0025 and abs(e1) < most * abs(e0), (friction, damping)
    # measured: friction +0.3 / +0.6 N·m: -0.29 / -0.60 % -> -0.01 / -0.03 %;
    # damping x2 / x0.5: -0.91 / +0.39 % -> +0.38 / -0.21 %


def test_the_flight_measures_the_links_in_the_push_on_robots_with_other_link_lengths():
    """In the push the body rises as fast as the leg really extends: against the nominal
    robot's ratio of the two (``push_rate_ratio``, recorded by its jump), a robot whose thigh
    and calf are 3-4 % longer or shorter than the spec's scales the leg's motion in its apex
    predictions: with both links scaled alike it misses by less than a quarter of what it did,
    and by 0.6 % at most with any of them. On the nominal robot the ratio is its own: its
    jump is bit-identical."""
    from wheeljump.botp._objective import evaluate

    spec = spec_2ms()
    plain = measured_plan(0.3)
    measured = evaluate(spec, 0.3, plain).params
    assert plain.push_rate_ratio is None and 0.95 < measured.push_rate_ratio < 1.05

    def error(p: plans.BotpParams, plant: robot.RobotSpec | None = None) -> float:
        return metrics.jump_metrics(sim.jump(spec, plans.botp_plan(spec, p), plant=plant), 0.3).height_error

    e_nominal = error(plain)
    assert error(measured) == e_nominal
    lg = spec.leg
    for thigh, calf in ((1.04, 1.04), (0.96, 0.96), (1.04, 0.97), (0.97, 1.04)):  # length scales
        plant = replace(
            spec, leg=replace(lg, thigh_length=thigh * lg.thigh_length, calf_length=calf * lg.calf_length)
        )
        e_plain, e_measured = error(plain, plant) - e_nominal, error(measured, plant) - e_nominal
        assert abs(e_measured) < 0.006, (thigh, calf)
        if thigh == calf:  # the leg's whole stroke scaled: the rate ratio's own case
            assert abs(e_plain) > 0.008 and abs(e_measured) < 0.25 * abs(e_plain), (thigh, calf)
    # measured: +2.38 / -1.55 / +0.06 / +0.02 % -> +0.25 / -0.07 / -0.40 / -0.07 %


def test_the_push_cuts_on_the_coms_momentum_on_a_robot_with_other_masses():
    """Robot 97 of the drives replay: its body 18 % lighter, its legs 11 % heavier. At the
    plan's body speed it carries less momentum, and its tuck is already the deepest (the trim
    cannot lift it): cut on the body's speed it jumps 21 % low. Cut on the momentum (the
    ground's impulse over the weight measured standing, per unit of body speed, against the
    nominal robot's) it misses by 8.6 %; on the nominal robot the cut is the same. (With the
    wheels' force sensors it missed by 2.7 %; the momentum from the IMU and the encoders holds
    the weight the knees measure standing, but the spec's masses below the knees.)"""
    from wheeljump import botp
    from wheeljump import robustness as rb

    spec = spec_2ms()
    pert = botp.Settings(ranges=rb.drive_ranges()).perturbation()
    plant, dist = rb.sample(spec, pert, np.random.default_rng((rb.EVAL_STREAM, 0, 97)))
    assert plant.body.mass < 0.85 * spec.body.mass and plant.wheel.mass > 1.05 * spec.wheel.mass
    body_cut = replace(measured_plan(0.4), cut_share=None)
    nominal = sim.jump(spec, plans.botp_plan(spec, body_cut))
    assert nominal.cut_share is not None and 0.3 < nominal.cut_share < 1.5
    com_cut = replace(body_cut, cut_share=nominal.cut_share)
    again = sim.jump(spec, plans.botp_plan(spec, com_cut))
    e_nominal = metrics.jump_metrics(nominal, 0.4).height_error
    assert metrics.jump_metrics(again, 0.4).height_error == e_nominal  # the same cut
    e_body = metrics.jump_metrics(
        sim.jump(spec, plans.botp_plan(spec, body_cut), plant=plant, disturbance=dist), 0.4
    )
    e_com = metrics.jump_metrics(
        sim.jump(spec, plans.botp_plan(spec, com_cut), plant=plant, disturbance=dist), 0.4
    )
    assert e_body.height_error < -0.15
    # measured: -20.5 % and -8.6 %
    assert abs(e_com.height_error) < 0.45 * abs(e_body.height_error) and e_com.landed


def test_a_jump_that_falls_exits_3_with_one_line():
    """TITA's W-JBD jump to 0.37 m (the top of its 0.05-0.373 m range) rolling at 1 m/s
    falls: the command says so and fails."""
    import subprocess
    import sys
    from pathlib import Path

    tita = Path(__file__).parent / "data" / "tita.toml"
    done = subprocess.run(
        [sys.executable, "-m", "wheeljump.cli", "jump", "--robot", str(tita), "--height", "0.37"]
        + ["--speed", "1"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 3, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: the jump did not land (fell)")
    assert "Traceback" not in done.stderr


def test_a_short_fall_that_lands_before_the_tuck_ends_is_a_landing():
    # Upkie's library plan at 0.055 m (built with the size-scaled balance): a 0.26 s tuck that
    # ends after the wheels are back on the ground. The flight law had not seen its apex yet
    # (that waits for the tuck's end), so the touchdown went undetected for 0.14 s: the robot
    # bounced three times on flight-phase commands and fell.
    from pathlib import Path

    spec = robot.load(Path(__file__).parent / "data" / "upkie.toml")
    p = plans.BotpParams(
        "sigmoid",
        1.2113,  # m/s
        0.25177,  # m
        0.24905,  # m
        0.18988,  # m
        {"steepness": 19.993},
        0.25746,  # s
        landing={"matching": 0.94275, "retract_time": 0.26454},
    )
    tr = sim.jump(spec, plans.botp_plan(spec, p))
    m = metrics.jump_metrics(tr, 0.055)
    assert tr.events["touchdown"] < tr.events["liftoff"] + p.tuck_time  # the case: down mid-tuck
    assert m.landed and m.landing_bounces == 0
    # detected at the first ground contact after lift-off (within 3 ms), not after the tuck
    after = tr.time > tr.events["liftoff"] + 0.02
    contact = tr.time[after & (np.max(tr.ground_force, axis=1) > 0.5 * tr.weight)]
    assert tr.events["touchdown"] == pytest.approx(float(contact[0]), abs=0.003)
