"""The moving jump's planner (pure) and a rolling jump onto a step in MuJoCo."""

import math
from pathlib import Path

import numpy as np
import pytest

from wheeljump import crossing, metrics, motion, moving, plans, reach, robot, rolling, scene
from wheeljump.errors import InputError

SPEC = robot.DEFAULT_ROBOT
R = SPEC.wheel.radius


def _run(travel, bottom):
    travel, bottom = np.asarray(travel, float), np.asarray(bottom, float)
    i = int(np.argmax(bottom))
    return moving.JumpRun(float(travel[i]), 0.1, 0.2, travel, bottom)


def test_the_crossing_puts_the_apex_over_a_steps_edge_and_over_an_obstacles_middle():
    c = moving.crossing(scene.Step(0.15, 1.0), 1.0, 0.03, 9.81, R)
    assert (c.apex_x, c.clearance, c.descent_delay) == (1.0, pytest.approx(0.18), 0.0)
    o = moving.crossing(scene.Obstacle(0.1, 1.5, 0.2), 2.0, 0.03, 9.81, R)
    assert o.apex_x == pytest.approx(1.6)
    assert o.clearance == pytest.approx(0.13 + 0.5 * 9.81 * (0.1 / 2.0) ** 2)  # the arc's drop
    assert o.descent_delay == pytest.approx((0.2 + R) / 2.0)  # tucked until past it
    with pytest.raises(InputError, match="at least 0.2 m/s"):
        moving.crossing(scene.Step(0.15, 1.0), 0.0, 0.03, 9.81, R)


def test_the_path_clearance_is_the_discs_distance_to_the_box():
    ob = scene.Obstacle(0.1, 1.0, 0.2)
    run = _run([0.0, 0.1, 0.2, 0.3, 0.4, 0.6], [0.0, 0.2, 0.2, 0.2, 0.2, 0.0])  # 0.2 m up
    # pushed at 0.75 the axles pass 0.75 .. 1.35: the least distance is over the top
    assert moving.path_clearance(run, 0.75, ob, 0.05) == pytest.approx(0.2 - 0.1)
    # pushed at 0.7 the last disc, down on the ground 0.1 m past the far edge, is nearest
    assert moving.path_clearance(run, 0.7, ob, 0.05) == pytest.approx(0.1 - 0.05)
    corner = _run([0.0], [0.25])  # one disc 0.3 m up (centre), 0.1 m short of the box
    assert moving.path_clearance(corner, 0.9, ob, 0.05) == pytest.approx(math.hypot(0.1, 0.2) - 0.05)
    assert moving.path_clearance(run, 1.05, ob, 0.05) < 0  # the first disc is in the box
    step = scene.Step(0.1, 1.0)  # a step: up to the sample that passes its edge
    assert moving.path_clearance(run, 0.75, step, 0.05) == pytest.approx(0.2 - 0.1)
    assert moving.path_clearance(run, 0.0, step, 0.05) == -math.inf  # never reaches it


def test_the_path_gap_is_the_wheels_height_over_the_top():
    ob = scene.Obstacle(0.1, 1.0, 0.2)
    run = _run([0.0, 0.1, 0.2, 0.3, 0.4, 0.6], [0.0, 0.2, 0.2, 0.2, 0.2, 0.0])
    assert moving.path_gap(run, 0.75, ob, 0.05) == pytest.approx(0.2 - 0.1)  # over it at 1.05, 1.15
    corner = _run([0.0], [0.25])  # a disc 0.03 m short of the box: its rim over the top is higher
    rim = 0.25 + 0.05 - math.sqrt(0.05**2 - 0.03**2)
    assert moving.path_gap(corner, 0.97, ob, 0.05) == pytest.approx(rim - 0.1)
    assert moving.path_gap(corner, 0.9, ob, 0.05) == -math.inf  # never over it
    assert moving.path_gap(run, 1.05, ob, 0.05) == pytest.approx(-0.1)  # rolls into it
    assert moving.path_gap(run, 0.75, scene.Step(0.1, 1.0), 0.05) == pytest.approx(0.2 - 0.1)


def test_the_best_take_off_point_clears_an_obstacle_and_lands_beyond_it():
    x = np.linspace(0.0, 0.5, 101)
    bottom = np.maximum(0.0, 0.3 - 4.8 * (x - 0.25) ** 2)  # an arc 0.3 m high, 0.5 m long
    run = _run(x, bottom)
    ob = scene.Obstacle(0.1, 1.0, 0.1)
    p, clear, slack = moving.best_push_point(run, ob, R, guess=1.05 - 0.25)
    assert clear > 0.1  # well over the 0.1 m box
    assert p + x[-1] >= ob.end + R  # lands beyond it
    assert p <= ob.start - R  # pushes short of it
    assert slack == clear  # no slack asked: its own clearance
    # with 2 cm of slack: clear by what it reports even 2 cm late, landing beyond even 2 cm early
    p2, _, worst = moving.best_push_point(run, ob, R, guess=1.05 - 0.25, slack=0.02)
    assert moving.path_clearance(run, p2 + 0.02, ob, R) >= worst - 1e-9
    assert p2 - 0.02 + x[-1] >= ob.end + R - 1e-9
    assert worst <= clear
    low = _run(x, 0.3 * bottom)  # a 9 cm arc cannot clear a 0.1 m box
    assert moving.best_push_point(low, ob, R, guess=0.8)[1] < 0


def test_the_robust_take_off_point_clears_for_every_robot_and_each_its_own_push_start():
    x = np.linspace(0.0, 0.5, 101)
    arc = np.maximum(0.0, 0.3 - 4.8 * (x - 0.25) ** 2)  # 0.3 m high, 0.5 m long
    ob = scene.Obstacle(0.1, 1.0, 0.1)
    nominal, low = _run(x, arc), _run(x, 0.75 * arc)  # another robot's lower arc ...
    late = 0.03  # ... whose push starts 3 cm past the point asked
    paths = [(nominal, 0.0), (low, late)]
    p, clear, _ = moving.best_push_point_of(paths, ob, R, guess=0.8)
    assert clear == pytest.approx(
        min(moving.path_clearance(nominal, p, ob, R), moving.path_clearance(low, p + late, ob, R))
    )
    assert clear > 0.0 and p + late <= ob.start - R  # the late robot pushes short of it too
    assert p + x[-1] >= ob.end + R  # and the early one lands beyond it
    alone = moving.best_push_point(nominal, ob, R, guess=0.8)
    assert alone == moving.best_push_point_of([(nominal, 0.0)], ob, R, guess=0.8)
    assert moving.path_clearance(low, alone[0] + late, ob, R) < clear  # planned for one, worse


def test_a_take_off_too_close_to_the_edge_is_refused():
    ramp = motion.speed_change(SPEC, 0.0, 1.0, 0.1)
    with pytest.raises(InputError, match="too close for a run-up at 1 m/s"):
        moving.check_run_up(moving.RunUp(ramp, 0.3), 0.1, 0.5, 0.1)
    ok = moving.RunUp(ramp, 0.8)
    assert moving.check_run_up(ok, 0.1, 0.5, 0.1) is ok


@pytest.mark.slow  # two episodes (calibration and the jump): ~3 s
def test_a_rolling_jump_lands_on_a_step_over_its_edge_at_the_margin():
    sc = scene.parse(("0.15@1.0",))
    c = moving.first_crossing(sc, 1.0, 0.03, SPEC.gravity, R)
    tr, run, run_up, flown = crossing.jump_over(
        SPEC, lambda h: plans.wjbd_plan(SPEC, h), 1.0, sc, c, reach.reachable_max(SPEC)
    )
    m = metrics.jump_metrics(tr, flown.clearance)
    s = metrics.scene_metrics(tr, SPEC.wheel.radius)
    assert m.landed and s.landed_on == "step" and not s.hit_obstacle
    assert 0.0 <= s.edge_clearance <= 0.03 + 0.01  # m, within a centimetre of the margin
    # planned on a flat-ground run with the jump's own run-up: the path it flies (0.2 mm)
    planned = moving.path_gap(run, flown.push_at, sc.features[0], R)
    assert s.edge_clearance == pytest.approx(planned, abs=3e-4)
    assert s.speed_after == pytest.approx(1.0, rel=0.1)
    assert s.speed_before == pytest.approx(1.0, rel=0.1)
    assert run_up.push_at is not None and run_up.push_at < 1.0 - R
    i_push = int(np.searchsorted(tr.time, tr.events["push_start"]))
    assert tr.axle_x[i_push].mean() == pytest.approx(flown.push_at, abs=0.003)  # at the point (m)
    assert tr.events["push_start"] >= run_up.speed.t_end  # at constant speed
    assert flown.approach_speed is None and run_up.roll_on is None  # the roll's speed gets there


UPKIE = robot.resolve(str(Path(__file__).parent / "data" / "upkie.toml"))


@pytest.mark.slow  # four approaches of a few episodes each: ~20 s
def test_a_robot_whose_flight_is_too_short_at_the_rolls_speed_approaches_faster():
    # Upkie at 0.5 m/s onto 0.12 m: no take-off point carries its wheels over the edge at that
    # speed (their flight, raised to its reach, still meets the step), and the refusal says to
    # roll faster. From a faster approach it lands on the step and rolls on at 0.5 m/s.
    sc = scene.parse(("0.12@1.0",))
    c = moving.first_crossing(sc, 0.5, 0.03, UPKIE.gravity, UPKIE.wheel.radius)
    top = reach.reachable_max(UPKIE)
    with pytest.raises(InputError, match="no take-off point carries the wheels over .* roll faster"):
        crossing.choose_over(UPKIE, lambda h: plans.wjbd_plan(UPKIE, h), 0.5, c, top)
    o = crossing.plan_over(UPKIE, lambda h: plans.wjbd_plan(UPKIE, h), 0.5, sc, c, top)
    assert o.approach_speed > 0.5 and o.crossing.approach_speed == o.approach_speed
    assert crossing.gets_over(o.trajectory, sc.features[0], UPKIE.wheel.radius)
    s = metrics.scene_metrics(o.trajectory, UPKIE.wheel.radius)
    assert s.landed_on == "step" and not s.hit_obstacle and 0.0 <= s.edge_clearance <= 0.03 + 0.01
    assert s.speed_before == pytest.approx(o.approach_speed, rel=0.1)
    # rolls on at the roll's speed (within 15 %: SPEED_AFTER after landing the balance is still
    # taking out the landing's surge)
    assert s.speed_after == pytest.approx(0.5, rel=0.15)


def test_a_run_grid_interpolates_runs_in_height_and_speed_and_round_trips():
    def run(h, v):
        t = np.linspace(0.0, v * 0.4, 50)
        return moving.JumpRun(0.3 * v, 0.1, 0.2 + h, t, h * np.sin(np.linspace(0, np.pi, 50)), 0.98, v, 2 * v)

    grid = moving.RunGrid(
        (0.2, 0.3), (0.5, 1.0), ((run(0.2, 0.5), run(0.2, 1.0)), (run(0.3, 0.5), run(0.3, 1.0)))
    )
    corner = grid.at(0.3, 1.0)
    assert corner.apex_distance == pytest.approx(0.3) and corner.bottom.max() == pytest.approx(0.3, abs=1e-3)
    mid = grid.at(0.25, 0.75)
    assert mid.apex_distance == pytest.approx(0.3 * 0.75)
    assert mid.apex_time == pytest.approx(0.45)
    assert mid.odometry_at(mid.x_at(1.2)) == pytest.approx(1.2)
    back = moving.run_grid_from_dict(grid.as_dict())
    assert back.at(0.25, 0.75).apex_distance == pytest.approx(mid.apex_distance)
    assert np.allclose(back.at(0.25, 0.75).bottom, mid.bottom, atol=1e-5)
    with pytest.raises(InputError, match="outside the library's rolling-jump grid"):
        grid.at(0.25, 1.2)


def test_one_jump_per_run_refuses_a_feature_the_robot_would_roll_into():
    from wheeljump.cli._jump import ONE_RUN_ROLL
    from wheeljump.sequencer import JumpTiming

    assert ONE_RUN_ROLL == pytest.approx(JumpTiming().after_touchdown + rolling.ROLL_AFTER_LANDING)
    with pytest.raises(InputError, match="would roll into step 0.2@1.2"):
        moving.check_one_jump(scene.parse(("0.2@1.2",), ("0.05@0.8:0.05",)), 1.0, ONE_RUN_ROLL)
    far = scene.parse((), ("0.05@0.8:0.05", "0.1@6:0.1"))
    assert moving.check_one_jump(far, 1.0, ONE_RUN_ROLL) is far  # beyond the run: scenery
    with pytest.raises(InputError, match="no feature can follow a step"):
        step_first = scene.Scene((scene.Step(0.1, 1.0),), (scene.Obstacle(0.1, 9.0, 0.1),))
        moving.check_one_jump(step_first, 1.0, 3.0)


def test_the_command_lines_margin_is_the_planners():
    from wheeljump.cli._common import DEFAULT_MARGIN

    assert DEFAULT_MARGIN == moving.DEFAULT_MARGIN


@pytest.mark.slow  # a nominal plan, then one for two drive robots too: ~20 s
def test_a_robust_take_off_lands_the_robots_it_was_planned_for():
    from dataclasses import replace

    from wheeljump import botp
    from wheeljump import robustness as rb

    spec = replace(SPEC, actuators=replace(SPEC.actuators, motor_delay=0.002))
    robots = botp.robots(spec, botp.Settings(ranges=rb.drive_ranges(), robust_samples=2))
    sc = scene.parse(("0.25@1.0",))
    c = moving.first_crossing(sc, 1.0, 0.03, spec.gravity, R)
    make_plan, top = (lambda h: plans.wjbd_plan(spec, h)), reach.reachable_max(spec)
    nominal = crossing.plan_over(spec, make_plan, 1.0, sc, c, top)
    robust = crossing.plan_over(spec, make_plan, 1.0, sc, c, top, robots=robots)
    assert robust.crossing.clearance >= nominal.crossing.clearance - 1e-9  # never lower
    assert crossing.gets_over(robust.trajectory, sc.features[0], R)  # the nominal robot still gets there
    for plant, disturbance in robots:  # and each robot it was planned for, with the margin less tolerance
        tr, _ = crossing.fly_over(spec, robust, sc, plant, disturbance)
        assert crossing.gets_over(tr, sc.features[0], R)
        assert metrics.scene_metrics(tr, R).edge_clearance >= 0.03 - crossing.RAISE_TOLERANCE - 0.002
