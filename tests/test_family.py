"""wheeljump.family: a seeded family of valid robots over its ranges; the bench's per-robot run."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from wheeljump import family, kinematics, leg_range, reach, robot, spec_checks

N = 200  # robots of the coverage checks
FAMILY = family.draw_family(N, 0)
ROBOTS = FAMILY.robots


def quantities(spec: robot.RobotSpec) -> dict[str, float]:
    act = spec.actuators
    return {
        "total_mass": spec.total_mass,
        "body_share": spec.body.mass / spec.total_mass,
        "body_pitch_inertia": family.body_pitch_inertia(spec),
        "thigh_length": spec.leg.thigh_length,
        "calf_length": spec.leg.calf_length,
        "wheel_radius": spec.wheel.radius,
        "wheel_mass": spec.wheel.mass,
        "hip_torque": act.hip_torque_limit,
        "knee_torque": act.knee_torque_limit,
        "wheel_torque": act.wheel_torque_limit,
    }


RANGES = {
    "total_mass": (family.TOTAL_MASS, True),
    "body_share": (family.BODY_SHARE, False),
    "body_pitch_inertia": (family.BODY_PITCH_INERTIA, True),
    "thigh_length": (family.LINK_LENGTH, False),
    "calf_length": (family.LINK_LENGTH, False),
    "wheel_radius": (family.WHEEL_RADIUS, False),
    "wheel_mass": (family.WHEEL_MASS, True),
    "hip_torque": (family.LEG_TORQUE, True),
    "knee_torque": (family.LEG_TORQUE, True),
    "wheel_torque": (family.WHEEL_TORQUE, True),
}


def test_the_ranges_are_the_ones_asked():
    assert family.TOTAL_MASS == (3.0, 40.0) and family.BODY_SHARE == (0.3, 0.8)
    assert family.BODY_PITCH_INERTIA == (0.005, 0.3) and family.LINK_LENGTH == (0.08, 0.45)
    assert family.WHEEL_RADIUS == (0.04, 0.15) and family.WHEEL_MASS == (0.1, 2.0)
    assert family.LEG_TORQUE == (5.0, 120.0) and family.WHEEL_TORQUE == (1.0, 20.0)


def test_the_same_seed_gives_the_same_robots_and_another_seed_others():
    assert family.generate(12, 0) == list(ROBOTS[:12])  # robot i does not depend on n
    assert family.generate(5, 3) == family.generate(5, 3)
    assert all(a != b for a, b in zip(family.generate(5, 3), ROBOTS[:5], strict=True))
    assert family.generate(0, 0) == []


@pytest.mark.parametrize("bad", [-1, 1.5, True])
def test_bad_counts_and_seeds_are_refused(bad):
    with pytest.raises(ValueError):
        family.generate(bad, 0)
    with pytest.raises(ValueError):
        family.generate(1, bad)


def test_every_robot_is_valid_and_round_trips_through_its_dict():
    assert len(ROBOTS) == N and len(FAMILY.redraws) == N
    assert sum(FAMILY.redraws) == sum(FAMILY.reasons.values())
    for spec in ROBOTS:
        spec_checks.validate(spec)
        assert robot.from_dict(robot.to_dict(spec)) == spec
        assert family.stops_allow(spec) is None


def test_the_draws_cover_the_ranges():
    for name, ((lo, hi), log) in RANGES.items():
        values = np.array([quantities(s)[name] for s in ROBOTS])
        assert values.min() >= lo - 1e-9 and values.max() <= hi + 1e-9, name
        span = np.log(values.max() / values.min()) / np.log(hi / lo) if log else np.ptp(values) / (hi - lo)
        assert span > 0.85, (name, values.min(), values.max())


def test_min_length_is_a_share_of_the_reach_above_its_floors():
    shares = np.array([s.leg.min_length / s.max_length for s in ROBOTS])
    assert shares.min() >= family.MIN_LENGTH_SHARE[0] - 1e-9
    assert np.median(shares) <= family.MIN_LENGTH_SHARE[1]  # raised only by the floors
    for spec in ROBOTS:
        lg = spec.leg
        assert lg.min_length >= family.WHEEL_CLEARANCE * spec.wheel.radius - 1e-12
        assert lg.min_length > abs(lg.thigh_length - lg.calf_length)
        assert lg.min_length >= kinematics.leg_length(spec, lg.knee_stops[1]) - 1e-12
        assert leg_range.knee_allowed_longest(spec) - lg.min_length >= 0.05


def test_the_options_are_all_drawn():
    directions = {s.leg.knee_direction for s in ROBOTS}
    assert directions == {"forward", "backward"}
    for field in ("hip_range", "knee_range", "thigh_com", "calf_com", "thigh_inertia", "calf_inertia"):
        set_ = sum(getattr(s.leg, field) is not None for s in ROBOTS)
        assert 0.2 * N < set_ < 0.8 * N, field
    assert 0.2 * N < sum(s.body.com_offset is not None for s in ROBOTS) < 0.8 * N


def test_the_box_gives_the_drawn_inertia_at_a_plausible_shape():
    for spec in ROBOTS:
        sx, _, sz = spec.body.size
        assert family.BODY_ASPECT[0] - 1e-9 <= sz / sx <= family.BODY_ASPECT[1] + 1e-9
        k = math.sqrt(family.body_pitch_inertia(spec) / spec.body.mass)
        assert family.GYRATION_RADIUS[0] - 1e-9 <= k <= family.GYRATION_RADIUS[1] + 1e-9


def test_every_robot_stands_inside_its_stroke_well_clear_of_its_ends():
    for spec in ROBOTS:
        lo, hi = leg_range.stroke(spec)
        assert hi - lo >= 0.05
        assert lo + 0.5 * (hi - lo) < leg_range.stance_length(spec) < hi - 0.3 * (hi - lo)


def test_stops_allow_names_a_stop_that_blocks():
    spec = robot.RobotSpec()
    assert family.stops_allow(spec) is None
    blocked = robot.RobotSpec(leg=robot.Leg(hip_range=(-0.2, 0.2)))  # the deep squat needs more hip
    assert family.stops_allow(blocked) == "the hip stop blocks the 0.100 m leg"


def test_describe_is_one_short_line():
    for spec in ROBOTS[:20]:
        line = family.describe(spec)
        assert "\n" not in line and len(line) < 200 and "kg" in line and "N·m" in line
    assert family.describe(robot.RobotSpec()).startswith(
        "7.8 kg, body 64 %, I 0.031 kg m², links 0.22/0.22 m"
    )


def test_the_bench_runs_a_robot_standing_only():
    from bench.robot_family import Options, robot_row

    options = Options(stand_time=1.0, jump=False, botp=False)
    for i in (0, 2):
        spec = ROBOTS[i]
        row = robot_row(i, spec, options)
        assert row["index"] == i and row["describe"] == family.describe(spec)
        assert row["wjbd"] is None and row["botp"] is None and row["reach"] is None
        assert isinstance(row["stood"], bool) and isinstance(row["reasons"], list)
        assert (row["reason"] is None) == (not row["reasons"]) == row["stood"]
        assert row["stand"] is None or row["stand"]["push"] == pytest.approx(spec.total_mass / 7.8)


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "wheeljump.cli", *args], capture_output=True, text=True, timeout=300
    )


@pytest.mark.slow  # a few robots checked, two flown through the CLI: ~60 s
def test_robots_the_check_passes_stand_jump_and_optimize_with_no_height_and_the_others_are_refused(
    tmp_path,
):
    passed, refused = [], []
    for i, spec in enumerate(ROBOTS[:12]):
        (refused if reach.refusal(spec) is not None else passed).append(i)
    assert len(passed) >= 2 and refused  # the first twelve of seed 0 hold both
    for i in passed[:2]:
        spec = ROBOTS[i]
        path = tmp_path / f"robot{i}.toml"
        path.write_text(robot.dumps(spec))
        stand = _cli("stand", "--robot", str(path), "--duration", "2", "--json")
        assert stand.returncode == 0, stand.stderr
        assert json.loads(stand.stdout)["height_target"] == pytest.approx(
            leg_range.stance_length(spec), abs=1e-9
        )
        jump = _cli("jump", "--robot", str(path), "--method", "wjbd", "--json")
        assert jump.returncode in (0, 3), jump.stderr  # 3: it ran and fell (the bench counts those)
        assert json.loads(jump.stdout)["desired_height"] == pytest.approx(reach.default_height(spec))
        study = tmp_path / f"studies{i}.db"
        opt = _cli(
            "optimize", "--robot", str(path), "--trials", "3", "--storage", f"sqlite:///{study}", "--json"
        )
        assert "Traceback" not in opt.stderr and opt.returncode in (0, 2, 3), opt.stderr
        assert opt.returncode != 2 or len(opt.stderr.strip().splitlines()) == 1
    i = refused[0]
    path = tmp_path / f"refused{i}.toml"
    path.write_text(robot.dumps(ROBOTS[i]))
    check = _cli("robot", "check", "--robot", str(path))
    lines = check.stderr.strip().splitlines()
    assert check.returncode == 2 and len(lines) == 1 and "Traceback" not in check.stderr
    assert lines[0].removeprefix("error: ") == reach.refusal(ROBOTS[i])
