"""The ground's steps and obstacles: parsing, checks, the surface, and the MuJoCo geoms."""

import mujoco
import pytest

from wheeljump import model, robot, scene
from wheeljump.errors import InputError


def test_steps_and_obstacles_parse_and_give_the_surface_under_the_wheels():
    sc = scene.parse(("0.15@1.0",), ("0.1@0.5:0.2",))
    assert sc.features == (scene.Obstacle(0.1, 0.5, 0.2), scene.Step(0.15, 1.0))
    assert sc.ground_height(0.4) == 0.0
    assert sc.ground_height(0.6) == 0.1  # on the obstacle
    assert sc.ground_height(0.8) == 0.0  # between
    assert sc.ground_height(3.0) == 0.15  # on the step
    assert sc.next_feature(0.6) == scene.Step(0.15, 1.0)
    assert scene.from_dict(sc.as_dict()) == sc
    assert scene.from_dict(None) == scene.FLAT and scene.FLAT.flat


@pytest.mark.parametrize(
    ("steps", "obstacles", "match"),
    [
        (("abc",), (), "S@D"),
        (("0.1@",), (), "S@D"),
        (("0.1@1@2",), (), "S@D"),
        (("-0.1@1",), (), "must be > 0"),
        ((), ("0.1@1",), "S@D:W"),
        ((), ("0.1@1:0",), "must be > 0"),
        ((), ("0.1@1:nan",), "S@D:W"),
    ],
)
def test_a_malformed_feature_is_one_line(steps, obstacles, match):
    with pytest.raises(InputError, match=match):
        scene.parse(steps, obstacles)


def test_a_scene_the_robot_cannot_start_in_or_reach_is_refused():
    with pytest.raises(InputError, match="at least 0.30 m ahead"):
        scene.check(scene.parse(("0.1@0.2",)), 0.3, 0.5)
    with pytest.raises(InputError, match="can clear at most 0.500 m"):
        scene.check(scene.parse(("0.6@1",)), 0.3, 0.5)
    with pytest.raises(InputError, match="lies on or beyond"):
        scene.check(scene.parse(("0.1@1",), ("0.1@2:0.1",)), 0.3, 0.5)
    with pytest.raises(InputError, match="lies on or beyond"):  # two obstacles overlapping
        scene.check(scene.parse((), ("0.1@1:0.5", "0.1@1.2:0.1")), 0.3, 0.5)
    ok = scene.parse(("0.2@2",), ("0.1@1:0.2",))
    assert scene.check(ok, 0.3, 0.5) is ok


def test_the_model_holds_the_scene_as_boxes_the_wheels_collide_with():
    sc = scene.parse(("0.15@1.0",), ("0.1@0.5:0.2",))
    m = model.build(robot.DEFAULT_ROBOT, scene=sc)
    step = m.geom(f"{model.TERRAIN_PREFIX}1")
    obstacle = m.geom(f"{model.TERRAIN_PREFIX}0")
    assert obstacle.size.tolist()[0] == pytest.approx(0.1) and obstacle.pos[0] == pytest.approx(0.6)
    assert step.pos[2] == pytest.approx(0.075) and step.pos[0] - step.size[0] == pytest.approx(1.0)
    wheel = m.geom("left_wheel")
    assert step.conaffinity & wheel.contype  # the wheels collide with it
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    flat = model.build(robot.DEFAULT_ROBOT)
    assert m.ngeom == flat.ngeom + 2
