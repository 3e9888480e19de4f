"""The MuJoCo model built from a spec: names, masses, wheels and joint limits as the spec says."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from wheeljump import model, robot
from wheeljump.robot import KNEE_RANGE, POINT_RADIUS

# a real robot with other proportions (longer calves than thighs, light wheels, speed limits)
SPECS = {"default": robot.RobotSpec(), "upkie": robot.load(Path(__file__).parent / "data" / "upkie.toml")}


@pytest.fixture(scope="module", params=sorted(SPECS))
def built(request):
    spec = SPECS[request.param]
    return spec, model.build(spec)


def test_the_mjcf_compiles_from_its_text(built):
    spec, _ = built
    xml = model.mjcf(spec)
    assert f'model="wheeljump_{spec.hash()}"' in xml
    m = mujoco.MjModel.from_xml_string(xml)
    assert m.nq == 7 + 6 and m.nv == 6 + 6 and m.nu == 6


def test_named_joints_actuators_and_sensors(built):
    spec, m = built
    lim = {
        "hip": spec.actuators.hip_torque_limit,
        "knee": spec.actuators.knee_torque_limit,
        "wheel": spec.actuators.wheel_torque_limit,
    }
    assert m.joint("root").type == mujoco.mjtJoint.mjJNT_FREE
    for side in model.SIDES:
        for j in model.JOINTS:
            jnt = m.joint(f"{side}_{j}")
            assert jnt.type == mujoco.mjtJoint.mjJNT_HINGE
            act = m.actuator(f"{side}_{j}")
            assert act.trnid[0] == jnt.id
            np.testing.assert_allclose(act.ctrlrange, [-lim[j], lim[j]], rtol=1e-9)
            for kind in ("pos", "vel"):
                assert m.sensor(f"{side}_{j}_{kind}").dim[0] == 1
        assert m.sensor(f"{side}_wheel_force").dim[0] == 1
        assert m.sensor(f"{side}_axle_pos").dim[0] == 3
    for name, dim in (("base_quat", 4), ("base_gyro", 3), ("base_pos", 3), ("base_linvel", 3)):
        assert m.sensor(name).dim[0] == dim


def test_total_mass_is_the_specs(built):
    spec, m = built
    assert abs(mujoco.mj_getTotalmass(m) - spec.total_mass) < 1e-9
    assert abs(m.body_mass[m.body("base").id] - spec.body.mass) < 1e-9


def test_wheels_are_cylinders_of_the_specs_size(built):
    spec, m = built
    for side in model.SIDES:
        g = m.geom(f"{side}_wheel")
        assert g.type == mujoco.mjtGeom.mjGEOM_CYLINDER
        np.testing.assert_allclose(g.size[:2], [spec.wheel.radius, spec.wheel.width / 2], rtol=1e-9)
        assert abs(m.body_mass[m.body(f"{side}_wheel").id] - spec.wheel.mass) < 1e-9


def test_knee_range_and_point_masses(built):
    _, m = built
    for side in model.SIDES:
        knee = m.joint(f"{side}_knee")
        assert knee.limited[0] == 1
        np.testing.assert_allclose(knee.range, KNEE_RANGE, rtol=0, atol=1e-12)
        assert m.joint(f"{side}_hip").limited[0] == 0
        for point in ("hip_mass", "knee_motor", "axle_mass"):
            g = m.geom(f"{side}_{point}")
            assert g.type == mujoco.mjtGeom.mjGEOM_SPHERE and g.size[0] == POINT_RADIUS
            assert g.contype[0] == 0 and g.conaffinity[0] == 0  # inertia only, never a contact


def test_the_spec_constants_are_still_model_names():
    assert model.KNEE_RANGE is robot.KNEE_RANGE and model.POINT_RADIUS is robot.POINT_RADIUS


def test_timestep_and_gravity_from_the_spec(built):
    spec, m = built
    assert m.opt.timestep == spec.sim.timestep
    np.testing.assert_allclose(m.opt.gravity, [0, 0, -spec.gravity])


def test_build_is_cached_per_spec():
    spec = SPECS["default"]
    assert model.build(spec) is model.build(robot.RobotSpec())
