"""`wheeljump robot import`: a real public URDF (Upkie's, upkie_description v2.2.0, Apache-2.0,
in tests/data/upkie_description/) lumped into the contract matches the hand-lumped
tests/data/upkie.toml; bad input fails in one line."""

from __future__ import annotations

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
    assert "not in the contract" in text  # the body CoM's forward offset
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

    from wheeljump import plans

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
    assert derived["reachable_clearance_max"] == plans.reachable_max(spec)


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
