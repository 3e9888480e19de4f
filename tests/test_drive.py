"""The joint drives (:mod:`wheeljump.drive`, no MuJoCo): delay, inner PD loop, slew, limits, lag."""

import math

import pytest

from wheeljump import robot
from wheeljump.drive import DriveCommand, Drives, for_robot, lag_factor, torque_command
from wheeljump.robot import TorqueSpeed

DT = 0.001  # s


def one(delay_steps=0, time_constant=0.0, limit=35.0, derated=True, speed_limit=math.inf) -> Drives:
    return Drives(DT, [limit], [derated], speed_limit, delay_steps, time_constant)


@pytest.mark.parametrize("d", [0, 1, 2, 5, 10])
def test_a_delayed_command_takes_effect_exactly_d_steps_later(d):
    drv = one(delay_steps=d)
    out = [drv.step([torque_command(float(k))], [0.0], [0.0])[0] for k in range(30)]
    # the first command fills the queue: steps 0 .. d apply command 0, step k applies k - d
    assert out == [float(max(0, k - d)) for k in range(30)]


def test_the_pd_loop_runs_on_the_joint_state_when_the_command_acts():
    drv = one(delay_steps=3)
    cmd = DriveCommand(position=1.0, velocity=0.5, torque=2.0, kp=100.0, kd=4.0)
    for _ in range(3):  # queued: the command of step 0 acts from step 0 (it fills the queue)
        drv.step([cmd], [0.2], [0.1])
    tau = drv.step([cmd], [0.9], [0.7])[0]  # the joint has moved since the command was sent
    assert tau == 2.0 + 100.0 * (1.0 - 0.9) + 4.0 * (0.5 - 0.7)
    # the same floating-point order as torque + kp e + kd de, then the offset
    off = cmd._replace(torque_offset=-2.0)
    assert one().step([off], [0.9], [0.7])[0] == (2.0 + 100.0 * (1.0 - 0.9) + 4.0 * (0.5 - 0.7)) - 2.0


@pytest.mark.parametrize("tc", [0.002, 0.004, 0.010])
def test_the_lag_reaches_63_percent_of_a_step_in_one_time_constant(tc):
    drv = one(time_constant=tc)
    drv.step([torque_command(0.0)], [0.0], [0.0])  # settled at zero torque
    n = int(round(tc / DT))
    out = [drv.step([torque_command(10.0)], [0.0], [0.0])[0] for _ in range(4 * n)]
    assert out[n - 1] / 10.0 == pytest.approx(1.0 - math.exp(-1.0), rel=0.05)  # after n steps
    assert all(a < b for a, b in zip(out, out[1:], strict=False))  # monotonic, no overshoot
    assert out[-1] < 10.0 and out[-1] == pytest.approx(10.0 * (1 - math.exp(-4.0)), rel=1e-9)
    assert lag_factor(DT, 0.0) == 1.0


def test_no_delay_no_lag_is_the_pd_law_clamped():
    drv = one()
    cmd = DriveCommand(0.5, 0.0, -3.0, 300.0, 5.0)
    assert drv.step([cmd], [0.4], [1.0])[0] == -3.0 + 300.0 * (0.5 - 0.4) + 5.0 * (0.0 - 1.0)
    assert drv.step([cmd], [-1.0], [0.0])[0] == 35.0  # the torque limit
    assert drv.commanded == [35.0] and drv.demand[0] > 35.0


def test_the_torque_limit_and_the_speed_derating_hold():
    drv = one(speed_limit=20.0)
    assert drv.step([torque_command(100.0)], [0.0], [10.0])[0] == pytest.approx(17.5)  # half speed
    assert drv.step([torque_command(-100.0)], [0.0], [10.0])[0] == -35.0  # braking: all of it
    assert drv.step([torque_command(100.0)], [0.0], [25.0])[0] == 0.0  # beyond the speed limit
    wheel = one(derated=False, limit=5.0, speed_limit=20.0)
    assert wheel.step([torque_command(100.0)], [0.0], [25.0])[0] == 5.0  # wheels: limit only
    # the envelope may see another speed than the PD loop (the joint's now, not its sample)
    assert drv.step([torque_command(100.0)], [0.0], [0.0], [10.0])[0] == pytest.approx(17.5)


def test_the_slew_limit_holds_from_the_last_demand():
    drv = one()
    drv.step([torque_command(-5.0)], [0.0], [0.0])
    rate = 1500.0  # N·m/s: 1.5 N·m per step
    out = [drv.step([DriveCommand(torque=-35.0, torque_rate_limit=rate)], [0.0], [0.0])[0] for _ in range(25)]
    steps = [b - a for a, b in zip([-5.0, *out], out, strict=False)]
    assert max(abs(s) for s in steps) <= 1.5 * (1 + 1e-12)
    assert out[0] == pytest.approx(-6.5) and out[-1] == -35.0
    # the limits hold on the lagged torque too
    lagged = one(time_constant=0.004)
    out = [lagged.step([torque_command(1e3)], [0.0], [0.0])[0] for _ in range(20)]
    assert max(out) == 35.0


def test_a_negative_delay_is_refused():
    with pytest.raises(ValueError, match="delay_steps"):
        one(delay_steps=-1)


def test_a_torque_speed_curve_limits_the_drive_in_the_direction_of_motion():
    curve = TorqueSpeed(peak_torque=48.0, derate_speed=10.0, no_load_speed=30.0)
    drv = Drives(DT, [curve])
    assert drv.derates and drv.limits == [48.0]
    for w in (0.0, 5.0, 10.0, 20.0, 30.0, 40.0):
        assert drv.step([torque_command(100.0)], [0.0], [w])[0] == curve.available(w)
        assert drv.step([torque_command(-100.0)], [0.0], [w])[0] == -48.0  # braking: the peak
        assert drv.step([torque_command(-100.0)], [0.0], [-w])[0] == -curve.available(w)
    assert drv.step([torque_command(100.0)], [0.0], [20.0])[0] == pytest.approx(24.0)  # halfway down
    # a number is the old limit: derated from zero speed, as before the curves
    old = Drives(DT, [35.0], [True], 20.0)
    new = Drives(DT, [TorqueSpeed(35.0, 0.0, 20.0)])
    for w in (0.0, 3.0, 10.0, 19.0, 25.0):
        assert old.step([torque_command(100.0)], [0.0], [w]) == new.step([torque_command(100.0)], [0.0], [w])


def test_the_drives_of_a_robot_have_their_groups_curves():
    spec = robot.from_dict(
        {
            "actuators": {
                "joint_speed_limit": 25.0,
                "knee_peak_torque": 50.0,
                "knee_derate_speed": 5.0,
                "wheel_no_load_speed": 100.0,
                "motor_delay": 0.002,
            }
        }
    )
    groups = ("hip", "knee", "wheel")
    drv = for_robot(spec, groups, extra_delay_steps=1)
    assert drv.curves == [spec.actuators.torque_speed(g) for g in groups]
    assert drv.limits == [35.0, 50.0, 5.0] and drv.delay_steps == 3
    assert not for_robot(robot.RobotSpec(), groups).derates  # the default robot: no curve bites
