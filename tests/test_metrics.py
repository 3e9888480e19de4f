"""Jump metrics of a hand-made trajectory whose answers are known (no simulation)."""

import math

import numpy as np
import pytest

from wheeljump import metrics
from wheeljump.trajectory import COLUMNS, FLIGHT, LANDING, PUSH, STANCE, Trajectory

DT = 0.001  # s
I_PUSH, I_LIFT, I_TOUCH, N = 200, 300, 500, 700  # first sample of push, flight, landing; length
APEX = 400  # sample of the highest wheel bottom
CLEARANCE = 0.30  # m, lower (left) wheel's bottom at the apex
TAKEOFF_SPEED = 2.5  # m/s, body vz at the first flight sample
PUSH_TORQUE, PUSH_SPEED = 20.0, 5.0  # N·m, rad/s on both knees: 100 W each for 0.1 s
FLIGHT_TORQUE, FLIGHT_SPEED = 1.0, 2.0  # positive work for the first 50 flight samples: 2 W each
PUSHOFF_ENERGY = 2 * PUSH_TORQUE * PUSH_SPEED * (I_LIFT - I_PUSH) * DT  # J = 20
ENERGY = PUSHOFF_ENERGY + 2 * FLIGHT_TORQUE * FLIGHT_SPEED * 50 * DT  # J = 20.2
LANDING_FORCE = 150.0 + 120.0  # N, both wheels at the peak sample after touchdown


def _trajectory(**kw) -> Trajectory:
    t = np.arange(N) * DT
    z = {k: np.zeros((N, c)) if c == 2 else np.zeros(N) for k, (_, c) in COLUMNS.items()}
    z["time"] = t
    z["phase"] = np.repeat(
        [STANCE, PUSH, FLIGHT, LANDING], [I_PUSH, I_LIFT - I_PUSH, I_TOUCH - I_LIFT, N - I_TOUCH]
    )
    z["body_vz"][I_LIFT] = TAKEOFF_SPEED
    z["body_vz"][I_LIFT + 1] = TAKEOFF_SPEED + 1.0  # after lift-off: not the take-off speed
    # wheel bottoms: a parabola over the flight peaking at APEX; the right wheel 1 cm higher
    k = np.arange(I_LIFT, I_TOUCH)
    left = CLEARANCE - 1e-5 * (k - APEX) ** 2
    z["wheel_bottom"][I_LIFT:I_TOUCH] = np.column_stack([left, left + 0.01])
    z["wheel_bottom"][:I_LIFT] = 0.5  # higher before lift-off: must not count
    # knee torque and speed: positive work in the stance (ignored), the push and early flight;
    # negative work later in the flight (not credited); a big torque in the landing (not "peak")
    tq, sp = z["knee_torque"], z["knee_speed"]
    tq[:I_PUSH], sp[:I_PUSH] = 5.0, 1.0
    tq[I_PUSH:I_LIFT], sp[I_PUSH:I_LIFT] = PUSH_TORQUE, PUSH_SPEED
    tq[I_LIFT : I_LIFT + 50], sp[I_LIFT : I_LIFT + 50] = FLIGHT_TORQUE, FLIGHT_SPEED
    tq[I_LIFT + 50 : I_TOUCH], sp[I_LIFT + 50 : I_TOUCH] = -2.0, 3.0
    tq[I_TOUCH:], sp[I_TOUCH:] = 30.0, 0.5
    tq[I_PUSH + 10, 1] = -25.0  # the largest |torque| of the jump, on the right knee ...
    sp[I_PUSH + 10, 1] = -4.0  # ... at the same 100 W
    # commanded torque: steps of known size (N·m per 1 ms sample)
    cmd = z["knee_torque_cmd"]
    cmd[:I_PUSH] = 5.0
    cmd[100] = 45.0  # a 40 N·m step in the stance: before the jump, ignored
    cmd[I_PUSH:I_LIFT] = 20.0  # 15 into the push
    cmd[I_LIFT:I_TOUCH] = [-2.0, -3.0]  # 22 (left) and 23 (right) into the flight: the largest
    cmd[I_TOUCH:] = 30.0  # 32 (left), 33 (right) into the landing
    cmd[I_TOUCH + 5 :, 1] = 10.0  # then a 20 step on the right
    # ground force: high in the stance (ignored), a peak after touchdown
    gf = z["ground_force"]
    gf[:I_LIFT] = 300.0
    gf[I_TOUCH:] = 40.0
    gf[I_TOUCH + 20] = [150.0, 120.0]
    z["pitch"][I_TOUCH:] = 0.1 * np.sin(np.arange(N - I_TOUCH) * 0.05)
    z["knee_angle"][:] = 1.0
    z["knee_angle"][I_LIFT + 30] = [0.4, 0.6]
    z["knee_angle"][I_TOUCH + 3] = 0.1  # after touchdown: not the least knee angle
    events = {"push_start": I_PUSH * DT, "liftoff": I_LIFT * DT, "touchdown": I_TOUCH * DT, "landed": 0.65}
    return Trajectory(**z, events=kw.pop("events", events), timestep=DT, **kw)


def test_a_clean_jump():
    m = metrics.jump_metrics(_trajectory(), desired_height=0.25)
    assert m.wheel_clearance == pytest.approx(CLEARANCE, abs=1e-12)
    assert m.height_error == pytest.approx((CLEARANCE - 0.25) / 0.25, rel=1e-12)
    assert m.flight_time == pytest.approx((I_TOUCH - I_LIFT) * DT, rel=1e-12)  # 0.2 s
    assert m.takeoff_speed == TAKEOFF_SPEED
    assert m.pushoff_energy == pytest.approx(PUSHOFF_ENERGY, rel=1e-9)
    assert m.energy == pytest.approx(ENERGY, rel=1e-9)
    assert m.peak_knee_torque == 25.0
    assert m.max_torque_step == pytest.approx(23.0, rel=1e-12)  # N·m/ms, into the flight
    assert m.landing_torque_step == pytest.approx(33.0, rel=1e-12)
    assert m.landing_peak_force == pytest.approx(LANDING_FORCE, rel=1e-12)
    assert m.landed and not m.fell and m.failure is None
    assert m.desired_height == 0.25
    assert set(m.as_dict()) >= {"wheel_clearance", "energy", "flight_time", "failure"}


def test_torque_steps_are_per_millisecond():
    """The same commands sampled at 2 ms: every step counts half as much per ms."""
    tr = _trajectory()
    tr.timestep = 2 * DT
    m = metrics.jump_metrics(tr, 0.25)
    assert m.max_torque_step == pytest.approx(11.5, rel=1e-12)
    assert m.landing_torque_step == pytest.approx(16.5, rel=1e-12)


def test_landing_pitch_and_least_knee_angle():
    tr = _trajectory()
    assert metrics.landing_pitch(tr) == pytest.approx(np.max(np.abs(tr.pitch[I_TOUCH:])), abs=0)
    assert metrics.least_knee_angle(tr) == 0.4


def test_no_lift_off():
    tr = _trajectory(events={"push_start": I_PUSH * DT})
    tr.phase[I_LIFT:] = PUSH
    m = metrics.jump_metrics(tr, 0.25)
    assert m.failure == "no lift-off" and not m.landed
    assert m.wheel_clearance == 0.0 and m.flight_time == 0.0 and m.takeoff_speed == 0.0
    assert m.landing_peak_force == 0.0 and m.landing_torque_step == 0.0
    assert metrics.landing_pitch(tr) == float("inf")


def test_no_touchdown():
    tr = _trajectory(events={"push_start": I_PUSH * DT, "liftoff": I_LIFT * DT})
    tr.phase[I_TOUCH:] = FLIGHT
    m = metrics.jump_metrics(tr, 0.25)
    assert m.failure == "no touchdown" and not m.landed and m.flight_time == 0.0
    assert m.energy == pytest.approx(PUSHOFF_ENERGY + 0.2 + 2 * 30 * 0.5 * (N - I_TOUCH) * DT, rel=1e-9)


@pytest.mark.parametrize(
    ("flags", "failure"),
    [
        ({"fell": True}, "fell"),
        ({"fell": True, "diverged": "qacc is NaN"}, "qacc is NaN"),
    ],
)
def test_a_fall_or_divergence_is_the_failure(flags, failure):
    m = metrics.jump_metrics(_trajectory(**flags), 0.25)
    assert m.failure == failure and not m.landed and m.fell
    assert m.wheel_clearance == pytest.approx(CLEARANCE, abs=1e-12)  # still measured


def test_stand_metrics():
    from wheeljump import kinematics
    from wheeljump.robot import RobotSpec

    spec = RobotSpec()
    tr = _trajectory(events={"squat_end": 0.1})
    tr.knee_angle[:] = 1.2
    tr.knee_angle[:300, 0] = 0.8  # before squat_end + SETTLE_MARGIN: not counted
    tr.pitch[:] = 0.0
    tr.pitch[50] = -0.2
    tr.axle_x[:] = np.linspace(0.0, 0.03, N)[:, None]
    target = kinematics.leg_length(spec, 1.2) - 0.01
    s = metrics.stand_metrics(tr, target, spec)
    assert s.height_rms_error == pytest.approx(0.01, rel=1e-9)
    assert s.max_pitch == 0.2 and s.steady_pitch == 0.2  # this 0.7 s run is all "last second"
    assert s.drift == pytest.approx(0.03, rel=1e-12) and not s.fell
    assert metrics.stand_metrics(_trajectory(events={"squat_end": 0.1}, fell=True), target, spec).fell


def test_a_clean_jump_has_no_recontact():
    c = metrics.contacts(_trajectory())
    assert (c.liftoff, c.recontacts, c.recontact_peak_force) == (I_LIFT, 0, 0.0)
    assert c.landing == I_TOUCH  # the first contact after the apex
    m = metrics.jump_metrics(_trajectory(), 0.25)
    assert m.recontacts == 0 and m.recontact_peak_force == 0.0


def test_recontacts_after_lift_off_are_counted():
    """Two strikes after lift-off (the second on one wheel only), a chattering one (one spell
    each) and a contact before lift-off that must not count; the landing ends the count."""
    tr = _trajectory()
    gf, body = tr.ground_force, tr.body_height
    body[:] = 0.4
    body[APEX] = 0.8  # the body's apex
    gf[I_LIFT + 5 : I_LIFT + 9] = [120.0, 80.0]  # 200 N
    gf[I_LIFT + 15 : I_LIFT + 17, 1] = 350.0  # the peak, right wheel only
    gf[I_LIFT + 17, 1] = 0.5  # below CONTACT_FORCE: not touching
    gf[I_TOUCH - 30] = 0.9  # below CONTACT_FORCE: not a contact
    c = metrics.contacts(tr)
    assert c.liftoff == I_LIFT and c.apex == APEX and c.landing == I_TOUCH
    assert c.recontacts == 2 and c.recontact_peak_force == 350.0
    gf[I_LIFT + 25 : I_LIFT + 30 : 2] = 10.0  # chatter: three one-sample spells
    m = metrics.jump_metrics(tr, 0.25)
    assert m.recontacts == 5 and m.recontact_peak_force == 350.0
    assert m.as_dict()["recontacts"] == 5


def test_the_landing_is_the_first_contact_after_the_apex():
    """A wheel that touches after the apex but before the controller's touchdown is the
    landing contact, not a re-contact; and a contact before the apex still counts."""
    tr = _trajectory()
    tr.body_height[:] = 0.4
    tr.body_height[APEX] = 0.8
    tr.ground_force[APEX + 20 :] = 30.0
    tr.ground_force[APEX - 50] = 60.0
    c = metrics.contacts(tr)
    assert c.landing == APEX + 20 and c.recontacts == 1 and c.recontact_peak_force == 120.0


def test_no_push_or_no_lift_off_has_no_recontacts():
    tr = _trajectory()
    tr.ground_force[I_PUSH:] = 50.0  # never leaves the ground
    assert metrics.contacts(tr) == metrics.Contacts(None, None, None, 0, 0.0)
    tr.phase[:] = 0
    assert metrics.jump_metrics(tr, 0.25).recontacts == 0


def test_the_push_left_at_lift_off():
    tr = _trajectory()
    tr.knee_torque_cmd[I_LIFT] = [-3.0, -1.0]  # still pushing (negative) as the wheels leave
    assert metrics.liftoff_push_torque(tr) == 2.0
    assert metrics.jump_metrics(tr, 0.25).liftoff_push_torque == 2.0
    tr.knee_torque_cmd[I_LIFT] = [1.0, 1.0]  # already retracting
    assert metrics.liftoff_push_torque(tr) == 0.0


def test_landing_figures_count_bounces_and_the_stroke():
    n = 8
    cols = {k: np.zeros((n, c)) if c == 2 else np.zeros(n) for k, (_, c) in COLUMNS.items()}
    cols["ground_force"] = np.array(
        [[0, 0], [50, 40], [30, 30], [0, 20], [20, 20], [30, 30], [0, 0], [40, 40]], float
    )  # N per wheel
    cols["body_height"] = np.array([0.40, 0.38, 0.35, 0.33, 0.32, 0.33, 0.35, 0.36])  # m
    bounces, stroke = metrics.landing_figures(Trajectory(**cols), 1)
    assert bounces == 2  # both wheels down, then one up (step 3) and both up (step 6)
    assert stroke == pytest.approx(0.38 - 0.32)  # m of body-over-wheel compression


def test_the_estimates_errors_are_against_the_truths_contact_changes():
    """The truth's lift-off is read at I_LIFT's period start, one timestep before its time;
    events 2 ms after it and 1 ms before the landing contact's read, and a vertical-speed
    estimate 1 % low at the truth's lift-off, a weight measured 2 % heavy."""
    tr = _trajectory()
    tr.weight, tr.measured_weight = 76.5, 1.02 * 76.5  # N
    read = tr.time - tr.timestep
    tr.events["liftoff"], tr.events["touchdown"] = read[I_LIFT] + 2 * DT, read[I_TOUCH] - DT
    tr.body_vz_estimate[I_LIFT] = 0.99 * TAKEOFF_SPEED
    m = metrics.jump_metrics(tr, desired_height=0.25)
    assert m.liftoff_detection_delay == pytest.approx(2 * DT, abs=1e-12)
    assert m.touchdown_detection_delay == pytest.approx(-DT, abs=1e-12)
    assert m.takeoff_speed_estimate_error == pytest.approx(-0.01, abs=1e-12)
    worst = metrics.worst_estimates([m.as_dict(), {**m.as_dict(), "liftoff_detection_delay": -0.004}])
    assert worst == pytest.approx(
        {
            "jumps": 2,
            "liftoff_detection_delay": -0.004,
            "touchdown_detection_delay": -DT,
            "takeoff_speed_estimate_error": -0.01,
            "weighing_error": 0.02,
        }
    )
    assert metrics.describe_estimates(worst) == (
        "estimates, worst of 2 jumps: lift-off -4.0 ms and touchdown -1.0 ms after the truth, "
        "vertical speed at lift-off -1.00 %, weight measured standing +2.00 %"
    )
    del worst["weighing_error"]  # a bench's figures from before the weighing was reported
    assert metrics.describe_estimates(worst).endswith("vertical speed at lift-off -1.00 %")
    none = metrics.jump_metrics(_trajectory(events={}), desired_height=0.25)
    assert math.isnan(none.liftoff_detection_delay) and math.isnan(none.touchdown_detection_delay)
    assert math.isnan(none.weighing_error)  # no weight recorded
