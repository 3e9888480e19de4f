"""Standing: balance at a leg height, squat smoothly, recover a push."""

import dataclasses

import numpy as np
import pytest

from wheeljump import metrics, robot, sim
from wheeljump.controller import ControllerConfig
from wheeljump.mujoco_plant import MujocoPlant

CFG = ControllerConfig()


def _stand(spec, height, duration=3.0, push=0.0):
    return metrics.stand_metrics(sim.stand(spec, height, duration, push, CFG), height, spec)


def test_stands_and_squats_default_robot():
    m = _stand(robot.RobotSpec(), 0.2)
    assert not m.fell
    assert m.height_rms_error < 0.002  # m
    assert m.steady_pitch < 0.02  # rad
    assert m.drift < 0.02  # m


def test_recovers_a_push():
    m = _stand(robot.RobotSpec(), 0.3, 4.0, push=1.0)
    assert not m.fell and m.steady_pitch < 0.02


def test_other_robot_stands_with_its_own_gains():
    spec = robot.RobotSpec(
        body=robot.Body(mass=6.0),
        leg=dataclasses.replace(robot.Leg(), thigh_length=0.20, calf_length=0.20),
        wheel=dataclasses.replace(robot.Wheel(), radius=0.06),
    )
    m = _stand(spec, 0.3)
    assert not m.fell and m.steady_pitch < 0.02 and m.height_rms_error < 0.002


def test_rolls_without_slip_at_rest():
    tr = sim.stand(robot.RobotSpec(), 0.3, 1.5, 0.0, CFG)
    assert tr.axle_x[-1].mean() - tr.axle_x[0].mean() == pytest.approx(0.0, abs=0.005)
    assert tr.wheel_bottom[-1].min() > -0.002  # m of rest penetration (tyre-like contact)


def test_squat_from_040_to_020_and_back_within_a_second_each_way():
    from wheeljump.controller import Controller

    spec = robot.RobotSpec()
    simulator = MujocoPlant(spec)
    simulator.reset(0.4)
    ctrl = Controller(spec, dataclasses.replace(CFG, stance_length=0.4))

    def hook(c, st):
        if abs(st.t - 0.5) < 1e-9:
            c.set_height(0.2, st.t, 1.0)
        if abs(st.t - 2.0) < 1e-9:
            c.set_height(0.4, st.t, 1.0)
        return False

    tr = sim.run(simulator, ctrl, 3.5, hook)
    assert not tr.fell and tr.diverged is None
    assert np.abs(tr.pitch).max() < 0.05  # rad


def _delayed(motor_delay, torque_time_constant=0.0):
    base = robot.RobotSpec()
    act = dataclasses.replace(
        base.actuators, motor_delay=motor_delay, torque_time_constant=torque_time_constant
    )
    return dataclasses.replace(base, actuators=act)


def test_stands_and_recovers_a_push_with_a_5_ms_drive_delay():
    """The drives run the leg PD loops; the balance is designed on the delayed model."""
    spec = _delayed(0.005)
    m = _stand(spec, 0.3, 4.0, push=1.0)
    assert not m.fell and m.steady_pitch < 0.02 and m.height_rms_error < 0.002


def test_the_delay_aware_balance_holds_a_delay_that_fells_the_plain_lqr():
    spec = _delayed(0.030)
    aware = _stand(spec, 0.3, 4.0, push=1.0)
    assert not aware.fell and aware.steady_pitch < 0.02
    plain = ControllerConfig(balance=dataclasses.replace(CFG.balance, delay_compensation="none"))
    tr = sim.stand(spec, 0.3, 3.0, 1.0, plain)
    assert metrics.stand_metrics(tr, 0.3, spec).fell


def test_it_rolls_at_a_commanded_speed_and_tracks_it():
    from wheeljump import metrics

    tr = sim.stand(robot.DEFAULT_ROBOT, 0.30, 3.0, speed=1.0)
    m = metrics.stand_metrics(tr, 0.30, robot.DEFAULT_ROBOT, 1.0)
    assert not m.fell
    assert m.speed_rms_error < 0.05  # m/s after the first second
    assert m.mean_speed == pytest.approx(1.0, abs=0.03)
    assert m.max_pitch < 0.3  # rad: the lean of the speed change, then upright
    assert m.steady_pitch < 0.02
