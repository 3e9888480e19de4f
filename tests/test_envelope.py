"""The legs' collision envelope: in the robot file, its floor clearance by hand, the stroke it
cuts, Upkie's ankle imported from its URDF; a robot without one unchanged."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from wheeljump import envelope, importer, kinematics, leg_range, robot
from wheeljump.errors import InputError

DATA = Path(__file__).parent / "data"
UPKIE_URDF = DATA / "upkie_description" / "upkie.urdf"
UPKIE_TOML = DATA / "upkie.toml"
UPKIE_ENVELOPE = DATA / "upkie_envelope.toml"
DEFAULT = robot.RobotSpec()
# The specs' hashes before the envelope existed (main at e0834bf): studies and plans keep them
DEFAULT_HASH, UPKIE_HASH = "9b98cb845f4f", "6245a14d5c23"
# Upkie's ankle box (URDF left_ankle_base) in the calf's frame: (along from the knee, forward), m
UPKIE_ANKLE = [(0.139, -0.046), (0.139, 0.046), (0.207, -0.046), (0.207, 0.046)]


def with_leg(spec: robot.RobotSpec = DEFAULT, **changes) -> robot.RobotSpec:
    return dataclasses.replace(spec, leg=dataclasses.replace(spec.leg, **changes))


def test_the_envelope_round_trips_through_toml_and_an_empty_one_is_left_out():
    spec = with_leg(
        calf_envelope=((0.25, 0.04, 0.0), (0.25, -0.04, 0.01)), thigh_envelope=((0.0, 0.0, 0.03),)
    )
    text = robot.dumps(spec)
    data = tomllib.loads(text)
    assert data["leg"]["calf_envelope"] == [[0.25, 0.04, 0.0], [0.25, -0.04, 0.01]]
    assert robot.from_dict(data) == spec and spec.hash() != DEFAULT_HASH
    assert "envelope" not in robot.dumps(DEFAULT)
    assert with_leg(calf_envelope=()).hash() == DEFAULT.hash() == DEFAULT_HASH
    assert robot.load(UPKIE_TOML).hash() == UPKIE_HASH


def test_a_robot_without_an_envelope_keeps_its_stroke_bit_for_bit():
    assert leg_range.stroke(DEFAULT) == (0.10, DEFAULT.max_length)
    upkie = robot.load(UPKIE_TOML)
    assert leg_range.stroke(upkie) == (0.122, upkie.max_length)
    assert leg_range.cuts(upkie) == () and leg_range.stroke_note(upkie) is None
    assert envelope.floor_clearance(upkie, 0.25) == envelope.NO_ENVELOPE


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (0.1, "must be a list of [along, forward, radius] points in m"),
        ([[0.2, 0.0]], "point 0 must be [along, forward, radius] in m"),
        ([[0.2, 0.0, 0.0], [0.2, "x", 0.0]], "point 1 must be three finite numbers (m)"),
        ([[0.2, float("nan"), 0.0]], "point 0 must be three finite numbers (m)"),
        ([[0.2, 0.0, -0.01]], "point 0 must have a radius >= 0 m"),
        ([[0.2, 0.0, 0.0]] * 1001, "must have at most 1000 points"),
    ],
)
def test_bad_envelope_input_is_one_line_naming_the_key(value: object, message: str):
    with pytest.raises(InputError) as e:
        robot.from_dict({"leg": {"calf_envelope": value}})
    text = str(e.value)
    assert "\n" not in text and text.startswith("[leg] calf_envelope") and message in text


def test_the_clearance_by_hand_on_a_straight_leg_pitched():
    # Straight legs: the default robot's CoM is over the axle with the leg vertical, so the calf's
    # angle from straight down is the body pitch; a point `along` past the knee and `forward`
    # across the calf sits at z_axle - (along - l2) cos(pitch) - forward sin(pitch).
    l2, r = DEFAULT.leg.calf_length, DEFAULT.wheel.radius
    along, forward, radius = l2 + 0.02, 0.03, 0.005
    spec = with_leg(calf_envelope=((along, forward, radius),))
    straight = DEFAULT.max_length
    post = kinematics.inverse(spec, straight)
    assert abs(post.q_hip) < 1e-9 and abs(post.q_knee) < 1e-6
    for pitch in (0.0, 0.1, -0.2):
        by_hand = r - (along - l2) * math.cos(pitch) - forward * math.sin(pitch) - radius
        c = envelope.floor_clearance(spec, straight, pitch)
        assert c.height == pytest.approx(by_hand, abs=1e-6) and (c.link, c.point) == ("calf", 0)
    # A backward-knee robot is modelled mirrored: its forward is the model's -x
    mirrored = with_leg(spec, knee_direction="backward")
    by_hand = r - (along - l2) * math.cos(0.1) + forward * math.sin(0.1) - radius
    assert envelope.floor_clearance(mirrored, straight, 0.1).height == pytest.approx(by_hand, abs=1e-6)


def test_the_thigh_envelope_at_the_knee_is_a_calf_length_up():
    spec = with_leg(thigh_envelope=((DEFAULT.leg.thigh_length, 0.0, 0.0),))
    for length in (0.2, 0.3, 0.4):
        post = kinematics.inverse(spec, length)
        pts = kinematics.forward(spec, post.q_hip, post.q_knee)
        c = envelope.floor_clearance(spec, length)
        assert c.link == "thigh"
        assert c.height == pytest.approx(DEFAULT.wheel.radius + pts.knee[1] - pts.axle[1], abs=1e-12)


def test_the_lowest_over_a_pitch_range_is_the_swept_points_lowest():
    # a dense sweep of the pitch finds what the closed form does, ends and interior alike: the
    # point just forward of straight below the axle is lowest inside the range
    l2 = DEFAULT.leg.calf_length
    spec = with_leg(
        calf_envelope=((l2 + 0.04, 0.002, 0.0), (l2 - 0.03, 0.05, 0.001), (l2 + 0.01, -0.045, 0.0))
    )
    for length in (0.2, 0.3, 0.44):
        post = kinematics.inverse(spec, length)
        for span in (0.0, 0.05, 0.3):
            swept = min(
                envelope.clearance_at(spec, post.q_hip, post.q_knee, p).height
                for p in [span * (2 * i / 2000 - 1) for i in range(2001)]
            )
            closed = envelope.lowest_over_pitch(spec, post.q_hip, post.q_knee, span)
            assert closed <= swept + 1e-12 and closed == pytest.approx(swept, abs=1e-8)


def box_robot(spec: robot.RobotSpec = DEFAULT) -> robot.RobotSpec:
    """``spec`` with an ankle box like Upkie's (0.046 m either side of the calf, 0.032 m past
    and 0.036 m short of the axle): it reaches the floor as the calf tilts in a squat."""
    l2 = spec.leg.calf_length
    corners = tuple((l2 + d, f, 0.0) for d in (-0.036, 0.032) for f in (-0.046, 0.046))
    return with_leg(spec, calf_envelope=corners)


def test_the_envelope_cuts_the_stroke_where_it_comes_within_the_clearance():
    spec = box_robot()
    lo, hi = leg_range.stroke(spec)
    assert hi == DEFAULT.max_length and 0.10 < lo < hi

    def lowest(length: float) -> float:
        post = kinematics.inverse(spec, length)
        return envelope.lowest_over_pitch(spec, post.q_hip, post.q_knee, leg_range.STROKE_PITCH)

    # at the shortest leg the clearance is just the stated one, a micron shorter it is less
    assert lowest(lo) >= leg_range.FLOOR_CLEARANCE > lowest(lo - 2 * leg_range.EDGE_TOLERANCE)
    assert lo < leg_range.squat_length(spec) < leg_range.stance_length(spec) < hi
    assert leg_range.shortest_leg(spec) == lo
    (cut,) = leg_range.cuts(spec)
    assert (cut.part, cut.shortest) == ("calf envelope", 0.10) and cut.longest == pytest.approx(lo, abs=1e-5)
    note = leg_range.stroke_note(spec)
    assert note is not None and "\n" not in note
    assert f"calf envelope 0.100-{lo:.3f} m" in note and "3 mm of the floor" in note


def test_the_plans_squat_no_deeper_than_the_stroke():
    from wheeljump import plans

    spec = box_robot()
    lo = leg_range.shortest_leg(spec)
    plan = plans.wjbd_plan(spec, 0.5)  # a high jump: the spring asks the deepest squat
    assert plan.squat_length >= lo and plan.tuck_length >= lo and plan.landing_length >= lo
    assert plans.wjbd_plan(DEFAULT, 0.5).squat_length < lo  # where the robot without it squats


def test_upkies_hip_stops_with_their_margin_and_its_ankles_cut_its_stroke():
    spec = robot.load(UPKIE_ENVELOPE)
    assert spec.leg.hip_range == (-1.26, 1.26)
    lo, hi = leg_range.stroke(spec)
    hip_only = with_leg(spec, calf_envelope=())
    hip_lo, _ = leg_range.stroke(hip_only)
    # the hip's -1.21 rad (its stop less the margin) in the squat posture: 0.204 m
    assert kinematics.inverse(spec, hip_lo).q_hip == pytest.approx(
        -1.26 + leg_range.HIP_STOP_MARGIN, abs=1e-4
    )
    assert hip_lo == pytest.approx(0.204, abs=1e-3) and lo == pytest.approx(0.311, abs=1e-3)
    assert hi == spec.max_length
    note = leg_range.stroke_note(spec)
    assert "hip stop 0.122-0.204 m" in note and "calf envelope 0.122-0.311 m" in note


def test_the_importer_finds_upkies_ankle_box():
    imp = importer.import_model(UPKIE_URDF)
    lg = imp.spec.leg
    axle = lg.calf_length
    flat = [(a, f) for a, f, r in lg.calf_envelope if r == 0]
    for corner in UPKIE_ANKLE:
        assert min(math.dist(corner, p) for p in flat) < 5e-4, corner
    # its corners 56.0 (below the axle) and 58.4 mm (above) from the axle: the "57 mm" of the bench
    reach_ = {round(1000 * math.hypot(a - axle, f), 1) for a, f in flat if a > axle - 0.05}
    assert {56.0, 58.4} <= reach_ and max(reach_) == 58.4
    assert any("calf envelope: 10 points" in n and "reaches 58.4 mm from the axle" in n for n in imp.notes)
    # the lowest point at the 0.252 m stance: the ankle box, 1.5 mm below the tyres' bottom; PyBullet
    # puts that box 1.09 mm below the floor with the axle a tyre radius above it (measured by
    # bench/sim_to_sim.py's plant); its tyre hull reaches 1.0 mm below the radius
    upkie = with_leg(robot.load(UPKIE_TOML), calf_envelope=lg.calf_envelope, thigh_envelope=lg.thigh_envelope)
    c = envelope.floor_clearance(upkie, 0.252)
    assert c.link == "calf" and lg.calf_envelope[c.point][:2] == (0.207, 0.046)
    assert c.height == pytest.approx(-0.00109, abs=5e-4)
    assert leg_range.stroke(imp.spec)[0] == pytest.approx(
        leg_range.stroke(robot.load(UPKIE_ENVELOPE))[0], abs=1e-4
    )


def test_robot_show_and_check_say_what_cuts_the_stroke():
    cli = [sys.executable, "-m", "wheeljump.cli", "robot"]
    r = subprocess.run(
        [*cli, "show", "--robot", str(UPKIE_ENVELOPE), "--json"], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    derived = json.loads(r.stdout)["derived"]
    assert derived["stroke"][0] == pytest.approx(0.311, abs=1e-3)
    assert derived["stroke_cut"] == leg_range.stroke_note(robot.load(UPKIE_ENVELOPE))
    r = subprocess.run([*cli, "check", "--robot", str(UPKIE_ENVELOPE)], capture_output=True, text=True)
    assert r.returncode != 0 and len(r.stderr.strip().splitlines()) == 1
    assert "cannot jump" in r.stderr and "calf envelope 0.122-0.311 m" in r.stderr


def test_the_installed_upkie_description_gives_the_same_ankle():
    upkie_description = pytest.importorskip("upkie_description")
    urdf = Path(upkie_description.__file__).parent / "urdf" / "upkie.urdf"
    installed = importer.import_model(urdf).spec.leg
    ours = importer.import_model(UPKIE_URDF).spec.leg
    assert installed.calf_envelope == ours.calf_envelope and installed.thigh_envelope == ours.thigh_envelope
