"""Jump plans: the wjbd, velocity and botp plans and plan files (no simulation), and
planning.resolve with its argument errors (named for Python, or for a caller's options)."""

import json
import subprocess
import sys
from dataclasses import replace

import pytest

import wheeljump
from wheeljump import laws, leg_range, planning, plans, profiles, reach, robot, wjbd
from wheeljump.controller import ControllerConfig
from wheeljump.errors import InputError

SPEC = robot.RobotSpec()
PARAMS = plans.BotpParams("sigmoid", 1.8, 0.21, 0.19, 0.22, {"steepness": 9.0}, 0.1)
CLI_NAMES = {
    "method": "--method",
    "plan_file": "--plan",
    "study": "--study",
    "library": "--library",
    "height": "--height",
}


def test_wjbd_plan_squats_as_the_model_solves_and_keeps_the_posture_in_flight():
    p = plans.wjbd_plan(SPEC, 0.3)
    squat = wjbd.solve_spring_squat(
        SPEC, 0.3, plans.DEFAULT_STIFFNESS, plans.DEFAULT_REST_LENGTH, ControllerConfig().tuck_time
    )
    assert p.squat_length == pytest.approx(squat, rel=1e-12)
    assert SPEC.leg.min_length <= p.squat_length < plans.DEFAULT_REST_LENGTH
    assert p.tuck_length == p.landing_length == p.squat_length
    assert isinstance(p.profile, profiles.Spring)
    assert p.profile.stiffness == plans.DEFAULT_STIFFNESS
    assert p.profile.limit == SPEC.actuators.knee_torque_limit
    paper = plans.wjbd_plan(SPEC, 0.3, "paper")
    assert paper.squat_length != p.squat_length  # another model, another squat


def test_the_spring_is_the_original_codes_on_the_paper_robot_and_scales_by_similarity():
    paper_spring = (plans.DEFAULT_STIFFNESS, plans.DEFAULT_REST_LENGTH)
    assert plans.spring(SPEC) == pytest.approx(paper_spring, rel=1e-12)
    heavy = robot.from_dict(
        {"body": {"mass": 3 * SPEC.body.mass}, "leg": {"thigh_length": 0.33, "calf_length": 0.33}}
    )
    k, rest = plans.spring(heavy)
    # the rest length keeps its share of the straight leg: 0.40 of 0.44 m
    assert rest == pytest.approx(plans.DEFAULT_REST_LENGTH * 0.66 / SPEC.max_length, rel=1e-12)
    # the spring force per lifted weight at a given share of the rest length is the paper's
    ratio = plans.DEFAULT_STIFFNESS * plans.DEFAULT_REST_LENGTH / (SPEC.lifted_mass * SPEC.gravity)
    assert k * rest / (heavy.lifted_mass * heavy.gravity) == pytest.approx(ratio, rel=1e-12)
    assert k > plans.DEFAULT_STIFFNESS  # 3x the body on 1.5x the leg: stiffer
    p = plans.wjbd_plan(heavy, 0.2)
    assert isinstance(p.profile, profiles.Spring)
    assert (p.profile.stiffness, p.profile.rest_length) == pytest.approx((k, rest), rel=1e-12)


def test_wjbd_plan_stiffens_the_spring_where_the_deepest_squat_falls_short():
    top = wjbd.model_reach_max(SPEC, ControllerConfig.tuck_time)  # the model's highest jump
    p = plans.wjbd_plan(SPEC, top)
    assert p.squat_length == SPEC.leg.min_length
    assert p.profile.stiffness > plans.DEFAULT_STIFFNESS


def test_velocity_plan_cuts_at_the_models_take_off_speed():
    p = plans.velocity_plan(SPEC, 0.3)
    assert isinstance(p.profile, profiles.Velocity) and p.squat_length == leg_range.squat_length(SPEC)
    # higher jumps need a faster take-off
    assert plans.velocity_plan(SPEC, 0.4).profile.takeoff_speed > p.profile.takeoff_speed > 1.0


def test_botp_plan_carries_its_parameters_smooth_flight_and_slew_limited_config():
    p = plans.botp_plan(SPEC, PARAMS)
    assert (p.squat_length, p.tuck_length, p.landing_length, p.tuck_time) == (0.21, 0.19, 0.22, 0.1)
    assert isinstance(p.profile, profiles.Sigmoid) and p.profile.steepness == 9.0
    assert p.profile.takeoff_speed == 1.8 and p.profile.max_rate == plans.SMOOTH_TORQUE_RATE
    assert isinstance(p.flight, laws.SmoothTuckFlight)
    assert p.config == plans.smooth_config()
    assert p.config.knee_torque_rate_limit == plans.SMOOTH_TORQUE_RATE
    stiff = replace(ControllerConfig(), knee_kp=200.0)
    assert plans.botp_plan(SPEC, PARAMS, stiff).config.knee_kp == 200.0  # the rest is kept
    spline = replace(
        PARAMS,
        profile="spline",
        shape={"knot1": 0.5, "knot2": 0.8, "knot3": 1.0, "knot4": 1.0, "duration": 0.1},
    )
    assert isinstance(plans.botp_plan(SPEC, spline).profile, profiles.Spline)


def test_plan_file_round_trip(tmp_path):
    f = tmp_path / "plan.json"
    plans.save_plan(f, SPEC, 0.3, PARAMS, {"study": "s"})
    doc = json.loads(f.read_text())
    assert doc["kind"] == "wheeljump-plan" and doc["robot_hash"] == SPEC.hash() and doc["study"] == "s"
    height, params = plans.load_plan(f, SPEC)
    assert height == 0.3 and params == PARAMS
    assert plans.BotpParams.from_dict(PARAMS.as_dict()) == PARAMS
    with_apex = replace(PARAMS, flight_apex=0.54)  # m, what the flight trims to
    assert plans.BotpParams.from_dict(with_apex.as_dict()) == with_apex
    assert "flight_apex" not in PARAMS.as_dict()  # plans without one keep their files' shape
    with_share = replace(PARAMS, cut_share=0.686)  # the nominal robot's CoM / body speed at the cut
    assert plans.BotpParams.from_dict(with_share.as_dict()) == with_share
    assert plans.botp_plan(SPEC, with_share).cut_share == 0.686
    assert "cut_share" not in PARAMS.as_dict() and plans.botp_plan(SPEC, PARAMS).cut_share is None
    drift = ((0.06, 0.0016), (0.07, 0.0038))  # (s after lift-off, m): the nominal predictions
    with_drift = replace(PARAMS, flight_apex=0.54, apex_drift=drift)
    assert plans.BotpParams.from_dict(json.loads(json.dumps(with_drift.as_dict()))) == with_drift
    assert plans.botp_plan(SPEC, with_drift).apex_drift == drift
    assert "apex_drift" not in PARAMS.as_dict() and plans.botp_plan(SPEC, PARAMS).apex_drift is None
    carried = replace(PARAMS, tracking_carry=0.5)  # a robust study's share of the leg's lag
    assert plans.BotpParams.from_dict(json.loads(json.dumps(carried.as_dict()))) == carried
    assert plans.botp_plan(SPEC, carried).tracking_carry == 0.5
    assert "tracking_carry" not in PARAMS.as_dict() and plans.botp_plan(SPEC, PARAMS).tracking_carry == 0.0
    with_ratio = replace(PARAMS, push_rate_ratio=0.993)  # the nominal robot's body speed per leg rate
    assert plans.BotpParams.from_dict(json.loads(json.dumps(with_ratio.as_dict()))) == with_ratio
    assert plans.botp_plan(SPEC, with_ratio).push_rate_ratio == 0.993
    assert "push_rate_ratio" not in PARAMS.as_dict() and plans.botp_plan(SPEC, PARAMS).push_rate_ratio is None


def test_check_params_refuses_what_the_controller_cannot_fly():
    with pytest.raises(InputError, match="squat_length must be in"):
        plans.check_params(SPEC, replace(PARAMS, squat_length=0.9))
    with pytest.raises(InputError, match="needs steepness"):
        plans.check_params(SPEC, replace(PARAMS, shape={}))
    with pytest.raises(InputError, match="flight_apex must be in"):
        plans.check_params(SPEC, replace(PARAMS, flight_apex=-0.1))
    with pytest.raises(InputError, match="cut_share must be in"):
        plans.check_params(SPEC, replace(PARAMS, cut_share=0.0))
    with pytest.raises(InputError, match="apex_drift must have increasing times"):
        plans.check_params(SPEC, replace(PARAMS, apex_drift=((0.07, 0.0), (0.06, 0.0))))
    with pytest.raises(InputError, match="apex_drift must be in"):
        plans.check_params(SPEC, replace(PARAMS, apex_drift=((0.06, 2.0),)))
    with pytest.raises(TypeError, match="apex_drift must be a list"):
        plans.BotpParams.from_dict(PARAMS.as_dict() | {"apex_drift": [0.06, 0.0]})
    with pytest.raises(InputError, match=r"tracking_carry must be in \[0, 1\]"):
        plans.check_params(SPEC, replace(PARAMS, tracking_carry=1.5))
    with pytest.raises(InputError, match="push_rate_ratio must be in"):
        plans.check_params(SPEC, replace(PARAMS, push_rate_ratio=0.0))
    assert plans.check_params(SPEC, PARAMS) is PARAMS


# ---------------------------------------------------------------- resolve
def test_resolve_gives_the_plans_of_each_method(tmp_path):
    assert planning.resolve(SPEC, 0.3) == plans.wjbd_plan(SPEC, 0.3)  # the default method
    w = planning.resolve(SPEC, 0.3, "wjbd", model="paper", stiffness=1200.0)
    assert w == plans.wjbd_plan(SPEC, 0.3, "paper", 1200.0)
    assert planning.resolve(SPEC, 0.3, "velocity") == plans.velocity_plan(SPEC, 0.3)
    f = tmp_path / "plan.json"
    plans.save_plan(f, SPEC, 0.3, PARAMS)
    for method in ("botp", None):  # a plan file picks botp
        b = planning.resolve(SPEC, 0.3, method, plan_file=f)
        assert b == plans.botp_plan(SPEC, PARAMS)
    assert planning.pick_method(None, study="s") == "botp" and planning.pick_method() == "wjbd"


@pytest.mark.parametrize(
    "kwargs, python, cli",
    [
        (
            {"method": "botp"},
            "method=botp needs plan_file=PLAN.json or study=NAME",
            "--method botp needs --plan PLAN.json or --study NAME",
        ),
        (
            {"method": "wjbd", "plan_file": "p.json"},
            "plan_file and study take an optimized plan for method=botp, not method=wjbd; add method=botp",
            "--plan and --study take an optimized plan for --method botp, not --method wjbd; "
            "add --method botp",
        ),
        (
            {"library": "lib.json", "plan_file": "p.json"},
            "give one of library, plan_file, study, not several",
            "give one of --library, --plan, --study, not several",
        ),
        (
            {"method": "velocity", "library": "lib.json"},
            "library gives a BOTP plan, not method=velocity",
            "--library gives a BOTP plan, not --method velocity",
        ),
    ],
)
def test_resolve_names_its_arguments_and_a_caller_can_name_its_options(kwargs, python, cli):
    with pytest.raises(planning.PlanChoiceError) as e:
        planning.resolve(SPEC, 0.3, **kwargs)
    assert python in str(e.value)
    assert cli in e.value.spelled(CLI_NAMES)
    assert isinstance(e.value, InputError)


def test_resolve_refuses_a_plan_for_another_height(tmp_path):
    f = tmp_path / "plan.json"
    plans.save_plan(f, SPEC, 0.4, PARAMS)
    with pytest.raises(
        planning.PlanChoiceError, match="is for height 0.4 m, not 0.3 m; pass height=0.4"
    ) as e:
        planning.resolve(SPEC, 0.3, plan_file=f)
    assert "pass --height 0.4 or optimize for 0.3 m" in e.value.spelled(CLI_NAMES)


def test_resolve_checks_the_height_and_the_model():
    with pytest.raises(InputError, match="height must be a clearance"):
        planning.resolve(SPEC, 2.0)
    with pytest.raises(InputError, match="unknown model 'exact'"):
        planning.resolve(SPEC, 0.3, model="exact")
    with pytest.raises(InputError, match="unknown method 'spring'; valid methods: wjbd, velocity, botp"):
        planning.resolve(SPEC, 0.3, "spring")


def test_resolve_refuses_what_the_simulated_robot_cannot_reach_as_the_cli_does():
    """One reach: a height the model would take but the simulated robot cannot jump is
    refused by the Python API with the very line `wheeljump jump` prints."""
    top, model_top = reach.reachable_max(SPEC), wjbd.model_reach_max(SPEC, ControllerConfig.tuck_time)
    assert top < 0.9 < model_top
    with pytest.raises(InputError) as e:
        planning.resolve(SPEC, 0.9)
    with pytest.raises(InputError) as api:
        wheeljump.check_height(wheeljump.DEFAULT_ROBOT, 0.9)
    assert str(api.value) == str(e.value) and f"[0.05, {top:.3f}] m" in str(e.value)
    assert wheeljump.reachable_max(wheeljump.DEFAULT_ROBOT) == top
    r = subprocess.run(
        [sys.executable, "-m", "wheeljump.cli", "jump", "--height", "0.9"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and r.stderr.strip().splitlines() == [f"error: {api.value}"]


def test_a_plan_choice_makes_the_plan_of_any_height_without_checking_it_again():
    choice = planning.PlanChoice("velocity")
    assert choice.picked == "velocity" and planning.PlanChoice(study="s").picked == "botp"
    assert choice.plan(SPEC, 0.3) == planning.resolve(SPEC, 0.3, "velocity") == plans.velocity_plan(SPEC, 0.3)


def test_plans_build_a_baseline_free_of_the_simulator_and_optimizer():
    code = (
        "import sys; from wheeljump import plans, robot; "
        "plans.velocity_plan(robot.RobotSpec(), 0.3); "
        "print(sorted(m for m in ('mujoco', 'optuna') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
