"""`wheeljump robot import`: a real public URDF (Upkie's, upkie_description v2.2.0, Apache-2.0,
in tests/data/upkie_description/) lumped into the contract matches the hand-lumped
tests/data/upkie.toml; bad input fails in one line."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from wheeljump import importer, robot
from wheeljump.errors import InputError

DATA = Path(__file__).parent / "data"
UPKIE_URDF = DATA / "upkie_description" / "upkie.urdf"
UPKIE_TOML = DATA / "upkie.toml"
CLI = [sys.executable, "-m", "wheeljump.cli"]

# Every mass and length of the contract (the acceptance: within 2 % of the hand-lumped file).
COMPARED = [
    ("body", "mass"),
    ("body", "size"),
    ("leg", "thigh_length"),
    ("leg", "calf_length"),
    ("leg", "thigh_mass"),
    ("leg", "calf_mass"),
    ("leg", "knee_motor_mass"),
    ("leg", "hip_spacing"),
    ("leg", "min_length"),
    ("wheel", "radius"),
    ("wheel", "width"),
    ("wheel", "mass"),
    ("wheel", "axle_mass"),
]


@pytest.fixture(scope="module")
def upkie() -> importer.Imported:
    return importer.import_model(UPKIE_URDF)


def comparison(imp: importer.Imported, ref: robot.RobotSpec) -> list[tuple[str, float, float, float]]:
    """(field, imported, reference, % difference) for every mass and length."""
    rows = []
    for section, key in COMPARED:
        a, b = getattr(getattr(imp.spec, section), key), getattr(getattr(ref, section), key)
        pairs = zip(a, b, strict=True) if isinstance(a, tuple) else [(a, b)]
        for i, (x, y) in enumerate(pairs):
            name = f"{section}.{key}" + (f"[{i}]" if isinstance(a, tuple) else "")
            rows.append((name, x, y, 100 * (x / y - 1)))
    return rows


def test_upkie_urdf_matches_the_hand_lumped_spec(upkie: importer.Imported) -> None:
    ref = robot.load(UPKIE_TOML)
    rows = comparison(upkie, ref)
    bad = [r for r in rows if abs(r[3]) > 2.0]
    assert not bad, bad
    assert upkie.spec.total_mass == pytest.approx(ref.total_mass, rel=1e-3)
    assert upkie.spec.total_mass == pytest.approx(upkie.source_mass, rel=1e-4)
    act, ref_act = upkie.spec.actuators, ref.actuators
    assert (act.hip_torque_limit, act.knee_torque_limit, act.wheel_torque_limit) == (16.0, 16.0, 1.7)
    assert act.joint_speed_limit == ref_act.joint_speed_limit == 28.8


def test_upkie_import_keeps_com_height_and_leg_inertia(upkie: importer.Imported) -> None:
    from wheeljump import kinematics

    spec = upkie.spec
    assert kinematics.com_height(spec, spec.max_length) == pytest.approx(upkie.source_com_height, rel=0.01)
    for leg in upkie.legs.values():
        assert leg.lumped_inertia_about_hip == pytest.approx(leg.inertia_about_hip, rel=0.02)
        assert set(leg.joints.values()) <= {f"{s}_{r}" for s in ("left", "right") for r in importer.ROLES}
    assert upkie.legs["left"].joints["hip"] == "left_hip"  # left is +y


def test_upkie_import_says_what_it_did(upkie: importer.Imported) -> None:
    text = "\n".join(upkie.notes)
    assert "dropped the URDF's <visual> geoms" in text
    assert "com_offset" in text  # the body CoM's forward offset
    assert "min_length" in text


def test_map_names_the_joints_and_refuses_unknown_ones() -> None:
    names = {f"{r}_{s}": f"{s}_{r}" for s in ("left", "right") for r in importer.ROLES}
    mapped = importer.import_model(UPKIE_URDF, names)
    assert mapped.spec == importer.import_model(UPKIE_URDF).spec
    with pytest.raises(InputError, match="no joint named"):
        importer.import_model(UPKIE_URDF, {"hip_left": "nope"})
    with pytest.raises(InputError, match="unknown key"):
        importer.import_model(UPKIE_URDF, {"hip_middle": "left_hip"})


def test_the_written_toml_loads_to_the_same_spec(upkie: importer.Imported, tmp_path: Path) -> None:
    out = tmp_path / "robot.toml"
    out.write_text(importer.toml_text(upkie, "upkie.urdf"))
    assert robot.load(out) == upkie.spec


INERTIA = '<inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/>'
NO_WHEEL = f"""<robot name="stick">
  <link name="base"><inertial><mass value="1"/>{INERTIA}</inertial></link>
  <link name="leg"><inertial><mass value="0.1"/>{INERTIA}</inertial></link>
  <joint name="hip" type="revolute"><parent link="base"/><child link="leg"/><axis xyz="0 1 0"/>
    <limit effort="1" lower="-1" upper="1" velocity="1"/></joint>
</robot>
"""


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "not found"),
        ("<robot name='x'><link name='a'></robot", "cannot be read"),
        (NO_WHEEL, "wheel joints"),
    ],
    ids=["missing", "unparseable", "no-wheel"],
)
def test_bad_input_is_one_line_exit_2(tmp_path: Path, content: str | None, message: str) -> None:
    src = tmp_path / "model.urdf"
    if content is not None:
        src.write_text(content)
    out = tmp_path / "robot.toml"
    r = subprocess.run(
        [*CLI, "robot", "import", str(src), "--out", str(out)], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], r.stderr
    assert "Traceback" not in r.stderr and not out.exists()


def test_robot_show_prints_the_derived_quantities() -> None:
    import json

    from wheeljump import plans, reach, wjbd
    from wheeljump.controller import ControllerConfig

    r = subprocess.run(
        [*CLI, "robot", "show", "--robot", str(UPKIE_TOML), "--json"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 0, r.stderr
    derived = json.loads(r.stdout)["derived"]
    spec = robot.load(UPKIE_TOML)
    assert derived["total_mass"] == pytest.approx(5.339, abs=1e-3)
    assert 0 < derived["com_height_at_stance"] < derived["stance_length"] + spec.body.size[2]
    assert derived["reachable_clearance_min"] == 0.05
    model_top = wjbd.model_reach_max(spec, ControllerConfig.tuck_time)
    assert derived["reachable_clearance_max"] == reach.reachable_max(spec) < model_top
    assert derived["model_clearance_max"] == model_top
    assert (derived["wjbd_spring_stiffness"], derived["wjbd_spring_rest_length"]) == pytest.approx(
        plans.spring(spec), rel=1e-9
    )
    curves = json.loads(r.stdout)["torque_speed"]
    assert curves["knee"] == {
        "continuous_torque": 16.0,
        "peak_torque": 16.0,
        "derate_speed": 0.0,
        "no_load_speed": 28.8,
    }


def test_com_height_of_the_default_robot_by_hand() -> None:
    from wheeljump import kinematics

    spec = robot.RobotSpec()
    lg = spec.leg
    # straight legs: body CoM at L + half the box, thigh at L, knee motor at the calf length
    length = spec.max_length
    moment = spec.body.mass * (length + spec.body.size[2] / 2) + 2 * (
        lg.thigh_mass * length + lg.knee_motor_mass * lg.calf_length
    )
    assert kinematics.com_height(spec, length) == pytest.approx(moment / spec.total_mass, abs=1e-4)
    assert kinematics.com_height(spec, 0.3) < kinematics.com_height(spec, length)


def test_rich_import_adds_the_stops_and_the_wheel_inertia(upkie: importer.Imported) -> None:
    lg, wh = upkie.spec.leg, upkie.spec.wheel
    assert lg.hip_range == (-1.26, 1.26)
    assert lg.knee_range == (robot.KNEE_RANGE[0], 2.51)  # the URDF's knee stop, not past straight
    assert lg.knee_direction == "forward"
    assert wh.inertia == pytest.approx(0.0001746, rel=1e-3)  # the disc would say 0.000231
    assert upkie.spec.body.com_offset is None and lg.thigh_com is None  # full only
    # the wheels' URDF velocity (111 rad/s) is their no-load speed; the legs' (28.8) the speed limit
    act = upkie.spec.actuators
    assert act.torque_speed("wheel") == robot.TorqueSpeed(1.7, 0.0, 111.0)
    assert act.torque_speed("knee") == robot.TorqueSpeed(16.0, 0.0, 28.8) and act.knee_no_load_speed is None
    assert any(n.startswith("torque-speed curves") and "wheel 111 rad/s" in n for n in upkie.notes)
    basic = importer.import_model(UPKIE_URDF, contract="basic").spec
    assert basic.leg.hip_range is None and basic.wheel.inertia is None
    assert basic.actuators.torque_speed("wheel").no_load_speed == math.inf
    assert (basic.leg.thigh_mass, basic.body.size) == (lg.thigh_mass, upkie.spec.body.size)


def test_full_import_keeps_the_leg_inertia_in_the_model() -> None:
    import mujoco
    import numpy as np

    from wheeljump import model

    imp = importer.import_model(UPKIE_URDF, contract="full")
    spec = imp.spec
    assert spec.total_mass == pytest.approx(imp.source_mass, rel=1e-4)
    assert spec.body.com_offset == pytest.approx((-0.01145, 0.04523), abs=1e-4)
    m = model.build(spec)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    hip = d.xanchor[m.joint("left_hip").id]
    bodies = [m.body("left_thigh").id, m.body("left_calf").id]
    inertia = 0.0
    for b in bodies:
        rot = d.ximat[b].reshape(3, 3)
        r = d.xipos[b] - hip
        inertia += (rot @ np.diag(m.body_inertia[b]) @ rot.T)[1, 1]
        inertia += m.body_mass[b] * (r[0] ** 2 + r[2] ** 2)
    assert inertia == pytest.approx(imp.legs["left"].inertia_about_hip, rel=0.02)
    assert spec.leg.thigh_mass + spec.leg.knee_motor_mass + spec.leg.calf_mass + spec.wheel.axle_mass == (
        pytest.approx(0.1003 + 0.6934 + 0.0224 + 0.2717, rel=1e-3)
    )


SYNTHETIC = DATA / "synthetic" / "roll_biped.xml"


def test_mjcf_with_a_hip_roll_backward_knees_and_a_missing_mesh() -> None:
    from wheeljump import model

    imp = importer.import_model(SYNTHETIC)
    text = "\n".join(imp.notes)
    assert "locked left_hip_roll" in text and "locked right_hip_roll" in text
    assert "dropped 1 mesh geoms" in text and "floating-base joint root" in text
    spec = imp.spec
    assert spec.body.mass == pytest.approx(16.0)  # base + both roll links (locked)
    assert spec.total_mass == pytest.approx(26.2)
    assert spec.leg.knee_direction == "backward"
    assert spec.leg.knee_range == pytest.approx((0.698, 2.67))
    assert spec.leg.hip_range == pytest.approx((-1.9, 3.4))
    assert (spec.leg.thigh_length, spec.leg.calf_length, spec.leg.hip_spacing) == pytest.approx(
        (0.2, 0.2, 0.56)
    )
    act = spec.actuators
    assert (act.hip_torque_limit, act.knee_torque_limit, act.wheel_torque_limit) == (60.0, 60.0, 20.0)
    assert (act.hip_armature, act.knee_armature, act.wheel_armature) == (0.01, 0.01, 0.01)
    assert (act.knee_damping, act.joint_friction, act.joint_speed_limit) == (0.1, 0.2, math.inf)
    assert spec.wheel.inertia == pytest.approx(0.0069)
    model.build(spec)  # compiles


def test_cli_import_with_a_map(tmp_path: Path) -> None:
    out = tmp_path / "robot.toml"
    maps = [
        "--map=hip_left=left_hip_pitch",
        "--map=knee_left=left_knee",
        "--map=hip_right=right_hip_pitch",
        "--map",
        "wheel_right=right_wheel",
    ]
    r = subprocess.run(
        [*CLI, "robot", "import", str(SYNTHETIC), "--out", str(out), *maps],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 0, r.stderr
    assert "locked left_hip_roll" in r.stdout and "wrote" in r.stdout
    assert robot.load(out) == importer.import_model(SYNTHETIC).spec
    bad = subprocess.run(
        [*CLI, "robot", "import", str(SYNTHETIC), "--out", str(out), "--map", "knee_left"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "ROLE_SIDE=JOINT" in bad.stderr


def test_wheels_without_the_name_are_the_last_hinges_turning_a_cylinder(tmp_path: Path) -> None:
    text = SYNTHETIC.read_text()
    for side in ("left", "right"):
        text = text.replace(f'name="{side}_wheel"', f'name="{side}_leg_4"').replace(
            f'joint="{side}_wheel"', f'joint="{side}_leg_4"'
        )
    src = tmp_path / "unnamed.xml"
    src.write_text(text)
    imp = importer.import_model(src)
    assert imp.legs["left"].joints["wheel"] == "left_leg_4"
    assert any("last hinges of their chains" in n for n in imp.notes)
    assert imp.spec == importer.import_model(SYNTHETIC).spec


def test_mesh_wheels_take_their_radius_from_the_command_line(tmp_path: Path) -> None:
    text = SYNTHETIC.read_text().replace(
        '<geom type="cylinder" size="0.0925 0.017" zaxis="0 1 0" mass="0"/>',
        '<geom type="mesh" mesh="shell"/>',
    )
    src = tmp_path / "mesh_wheels.xml"
    src.write_text(text)
    out = tmp_path / "robot.toml"
    r = subprocess.run(
        [*CLI, "robot", "import", str(src), "--out", str(out)], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 2 and "--wheel-radius" in r.stderr and r.stderr.count("\n") == 1
    imp = importer.import_model(src, wheel=(0.0925, 0.034))
    ref = importer.import_model(SYNTHETIC).spec
    assert (imp.spec.wheel.radius, imp.spec.wheel.width) == (0.0925, 0.034)
    assert imp.spec.leg.hip_spacing == pytest.approx(ref.leg.hip_spacing)
    assert imp.spec.total_mass == pytest.approx(ref.total_mass)
