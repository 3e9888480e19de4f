"""The estimators on a robot's own sensors: on synthetic readings, and against MuJoCo's truth
over whole jumps (the default robot at 0.3 m, Upkie at 0.12 m, W-JBD).

The estimators here watch the recorded :class:`State` sequence of a jump its controller
flew on the same estimators. Row ``k`` of a trajectory holds the truth of the sensors' read
``k`` (``body_vz``, ``ground_force``), so the estimate after read ``k`` is compared with row
``k``. The controller reads nothing else: its snapshot has no field of the truth, and a jump
flies the same whatever the truth says.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from wheeljump import kinematics, planning, robot, sim
from wheeljump import state_estimation as se
from wheeljump.mujoco_plant import MujocoPlant
from wheeljump.sensors import State
from wheeljump.sequencer import JumpSequencer, JumpTiming

SPEC = robot.DEFAULT_ROBOT
DT = SPEC.sim.timestep  # s
UPKIE = Path(__file__).parent / "data" / "upkie.toml"
JUMPS = {"default": (SPEC, 0.3), "upkie": (UPKIE, 0.12)}  # robot, jump height (m)
DETECTION_DELAY = 0.003  # s, the controller's lift-off and touchdown events within it of the truth's
LIFTOFF_SPEED_ERROR = 0.02  # of the true vertical speed at lift-off
FLIGHT_SPEED_ERROR = 0.03  # m/s, anywhere in the flight
EPISODE_SPEED_ERROR = 0.06  # m/s, anywhere after the first 0.05 s (the landing's impact included)


def record_jump(spec: robot.RobotSpec, height: float) -> tuple[sim.Trajectory, list[State]]:
    """A W-JBD jump on the MuJoCo plant and a copy of every State its controller read."""
    plan = planning.resolve(spec, height, "wjbd")
    plant = MujocoPlant(spec)
    states: list[State] = []
    read = plant.read

    def read_and_keep() -> State:
        st = read()
        states.append(replace(st))  # the plant reuses its State
        return st

    plant.read = read_and_keep
    tr = sim.episode_on(plant, spec, JumpSequencer(plan, plan.config, JumpTiming(), None))
    return tr, states[: len(tr.time)]


@pytest.fixture(scope="module", params=sorted(JUMPS))
def jump(request):
    spec, height = JUMPS[request.param]
    spec = robot.load(spec) if isinstance(spec, Path) else spec
    tr, states = record_jump(spec, height)
    contact, velocity = se.ContactEstimator(spec), se.VerticalVelocity(spec)
    flags, forces, speeds = [], [], []
    for st in states:
        forces.append(contact.update(st))
        flags.append(contact.loaded)
        speeds.append(velocity.update(st, contact.loaded))
    return spec, tr, states, np.array(flags), np.array(forces), np.array(speeds)


def truth_changes(tr) -> tuple[int, int]:
    """Rows of the truth's lift-off (both wheels' force zero) and touchdown (a force again)."""
    loaded = tr.ground_force.sum(axis=1) > 0.0
    after_push = tr.time >= tr.events["push_start"]
    liftoff = int(np.argmax(after_push & ~loaded))
    return liftoff, liftoff + int(np.argmax(loaded[liftoff:]))


# --------------------------------------------------------------------------- against the truth
def test_lift_off_and_touchdown_are_detected_within_a_few_ms(jump):
    """The load the estimate reads changes twice, one read after the truth (the force is one
    period late), and the controller's events are within 3 ms of the truth's."""
    from wheeljump import metrics

    spec, tr, states, flags, _, _ = jump
    liftoff, touchdown = truth_changes(tr)
    changes = np.flatnonzero(np.diff(flags.astype(int))) + 1
    # a robot set down on the floor reads no force for its first reads, before its contacts form
    changes = changes[[states[k].t > tr.events["push_start"] for k in changes]]
    assert len(changes) == 2, [states[k].t for k in changes]  # one flight, no chatter
    for truth_row, row in zip((liftoff, touchdown), changes, strict=True):
        assert row == truth_row + 1, (states[row].t, states[truth_row].t)
    assert not flags[changes[0]] and flags[changes[1]]
    errors = metrics.estimation_errors(tr)
    assert abs(errors.liftoff_delay) <= DETECTION_DELAY + 1e-9
    assert abs(errors.touchdown_delay) <= DETECTION_DELAY + 1e-9


def test_the_ground_force_estimate_follows_the_truth(jump):
    spec, tr, _, _, forces, _ = jump
    weight = spec.total_mass * spec.gravity
    err = np.abs(forces[1:] - tr.ground_force.sum(axis=1)[:-1])  # the estimate is one read late
    assert np.median(err) < 0.01 * weight
    liftoff, touchdown = truth_changes(tr)
    # The flight never reads as loaded (the estimate errs most, 0.15 W, as the legs start to
    # tuck: MuJoCo integrates the joints' damping implicitly, not as the accelerometer sees it)
    assert np.all(np.abs(forces[liftoff + 1 : touchdown]) < se.LIFTOFF_WEIGHT_SHARE * weight)


def test_the_vertical_velocity_follows_the_truth(jump):
    _, tr, _, _, _, speeds = jump
    liftoff, touchdown = truth_changes(tr)
    truth = tr.body_vz
    assert abs(speeds[liftoff] - truth[liftoff]) < LIFTOFF_SPEED_ERROR * abs(truth[liftoff])
    assert np.abs(speeds[liftoff:touchdown] - truth[liftoff:touchdown]).max() < FLIGHT_SPEED_ERROR
    settled = tr.time > 0.05
    assert np.abs(speeds[settled] - truth[settled]).max() < EPISODE_SPEED_ERROR


def test_the_plant_reads_the_accelerometer_and_the_drives_torques(jump):
    spec, tr, states, _, _, _ = jump
    # Over the stance and squat (at rest at both ends) the body's acceleration averages to 0:
    # the accelerometer to +g along the body's z (the pitch stays within 0.01 rad)
    stance = [st.imu_acceleration for st in states if 0.05 <= st.t < tr.events["push_start"]]
    assert np.allclose(np.mean(stance, axis=0), (0.0, 0.0, spec.gravity), atol=0.01 * spec.gravity)
    standing = states[int(round(tr.events["push_start"] / spec.sim.timestep)) - 1]
    # The torques a read reports are the ones the step before it applied (the truth's row)
    knee = np.array([st.knee_torque for st in states[1:]])
    hip = np.array([st.hip_torque for st in states[1:]])
    assert np.array_equal(knee, tr.knee_torque[:-1]) and np.array_equal(hip, tr.hip_torque[:-1])
    weight = spec.total_mass * spec.gravity
    assert se.legs_ground_force(spec, standing) == pytest.approx(weight, rel=0.03)  # the legs hold it


# --------------------------------------------------------------------------- synthetic readings
def test_in_free_fall_the_velocity_falls_at_g():
    est = se.VerticalVelocity(SPEC)
    st = State(imu_acceleration=(0.0, 0.0, 0.0))
    est.update(st, wheels_loaded=False)
    est.velocity = 1.0
    n = 100
    for k in range(1, n + 1):
        st.t = k * DT
        est.update(st, wheels_loaded=False)
    assert est.velocity == pytest.approx(1.0 - SPEC.gravity * n * DT, abs=1e-12)


def test_on_the_ground_the_filter_follows_the_kinematics_at_its_time_constant():
    tau = 0.05  # s
    est = se.VerticalVelocity(SPEC, time_constant=tau)
    post = kinematics.inverse(SPEC, 0.3)
    # Standing still on the IMU (specific force g), the knees extending: the legs say v_leg
    st = State(q_hip=(post.q_hip,) * 2, q_knee=(post.q_knee,) * 2, imu_acceleration=(0.0, 0.0, SPEC.gravity))
    est.update(st, wheels_loaded=True)
    est.velocity = 0.0
    st.dq_knee = (-1.0, -1.0)
    v_leg = se.legs_vertical_velocity(SPEC, st)
    assert v_leg > 0.0  # extending knees raise the body
    n = int(round(tau / DT))
    for k in range(1, n + 1):
        st.t = k * DT
        est.update(st, wheels_loaded=True)
    assert est.velocity / v_leg == pytest.approx(1.0 - math.exp(-1.0), abs=0.01)


@pytest.mark.parametrize("pitch", [0.0, 0.3, -0.2])
def test_the_legs_velocity_is_the_rate_of_the_body_height_above_the_axles(pitch):
    bx, bz = kinematics.body_com_offset(SPEC)
    q_hip, q_knee, rates = -0.6, 1.1, (0.7, -2.0, 0.4)  # rad, rad; (hip, knee, pitch) rad/s

    def height(h: float) -> float:  # body origin above the axle after h s at the rates
        qh, qk, th = q_hip + rates[0] * h, q_knee + rates[1] * h, pitch + rates[2] * h
        axle = kinematics.forward(SPEC, qh, qk, th).axle[1]
        return -axle - (math.sin(th) * bx - math.cos(th) * bz)

    h = 1e-6
    st = State(
        pitch=pitch, pitch_rate=rates[2], q_hip=(q_hip,) * 2, q_knee=(q_knee,) * 2,
        dq_hip=(rates[0],) * 2, dq_knee=(rates[1],) * 2,
    )  # fmt: skip
    numeric = (height(h) - height(-h)) / (2 * h)
    assert se.legs_vertical_velocity(SPEC, st) == pytest.approx(numeric, rel=1e-6)


def test_the_load_follows_the_force_one_read_late():
    """Standing, the accelerometer at g: the force is the weight and the wheels are loaded; in
    free fall both drop at the next read (the force is of the previous read), and come back
    with the weight."""
    post = kinematics.inverse(SPEC, 0.3)
    weight = SPEC.total_mass * SPEC.gravity
    contact = se.ContactEstimator(SPEC)
    st = State(q_hip=(post.q_hip,) * 2, q_knee=(post.q_knee,) * 2)

    def feed(share: float, n: int) -> list[bool]:
        """n reads, the robot still, the IMU reading ``share`` of g (ground force share * W)."""
        out = []
        for _ in range(n):
            st.imu_acceleration = (0.0, 0.0, share * SPEC.gravity)
            contact.update(st)
            out.append(contact.loaded)
            st.t += DT
        return out

    assert all(feed(1.0, 5)) and contact.ground_force == pytest.approx(weight)
    assert feed(0.0, 5) == [True, False, False, False, False]
    assert contact.ground_force == pytest.approx(0.0, abs=1e-9)
    assert feed(1.0, 3) == [False, True, True]
    assert feed(0.5 * se.LIFTOFF_WEIGHT_SHARE, 2) == [True, False]  # below the share: no load


def test_the_legs_static_force_tells_a_hand_from_the_ground():
    """A robot held up by a hand: the IMU reads +g (the hand's force looks like the ground's),
    but the drives hold only the legs' weight: their static ground force is nil. Standing on
    the ground the ground's force is shared between the wheels as the legs hold it."""
    post = kinematics.inverse(SPEC, 0.3)
    est = se.StateEstimator(SPEC)
    hip, knee = (-q for q in se.leg_weight_torques(SPEC, 0.0, post.q_hip, post.q_knee))  # N·m
    st = State(q_hip=(post.q_hip,) * 2, q_knee=(post.q_knee,) * 2, imu_acceleration=(0.0, 0.0, SPEC.gravity))
    for k in range(5):
        st.t, st.hip_torque, st.knee_torque = k * DT, (hip, hip), (knee, knee)
        estimate = est.update(st)
    weight = SPEC.total_mass * SPEC.gravity
    assert sum(estimate.wheel_force) == pytest.approx(weight)  # the momentum: as if standing
    assert estimate.leg_loads == pytest.approx((0.0, 0.0), abs=1e-9)
    st.knee_torque = (knee - 4.0, knee - 2.0)  # N·m: the left leg carries more
    estimate = est.update(st)
    assert sum(estimate.wheel_force) == pytest.approx(est.contact.ground_force)
    assert estimate.wheel_force[0] > estimate.wheel_force[1] > 0.0


# --------------------------------------------------------------------------- the controller's input
SENSORS = {
    "t", "pitch", "pitch_rate", "yaw", "yaw_rate", "q_hip", "dq_hip", "q_knee", "dq_knee",
    "q_wheel", "dq_wheel", "imu_acceleration", "hip_torque", "knee_torque",
}  # fmt: skip


def test_the_controller_sees_only_what_a_robot_measures():
    assert set(State.__dataclass_fields__) == SENSORS


def test_a_jump_flies_the_same_whatever_the_truth_says():
    """The MuJoCo plant's truth of the two signals a robot lacks replaced by nonsense at every
    read: every command of the jump is the same."""
    plan = planning.resolve(SPEC, 0.3, "wjbd")
    honest = sim.jump(SPEC, plan)
    plant = MujocoPlant(SPEC)
    read, sensors = plant.read, plant.sensors

    def lying_read() -> State:
        st = read()
        sensors.base_vz, sensors.wheel_force = -7.0, (1e4, 0.0)
        return st

    plant.read = lying_read
    lied_to = sim.episode_on(plant, SPEC, JumpSequencer(plan, plan.config, JumpTiming(), None))
    assert np.array_equal(lied_to.knee_torque_cmd, honest.knee_torque_cmd)
    assert np.array_equal(lied_to.hip_torque, honest.hip_torque)
    assert np.all(lied_to.ground_force[:, 0] == 1e4)  # the lie reached the truth's record


def test_an_imu_away_from_the_cog_is_read_as_if_at_it():
    """The IMU 6 cm ahead of and 10 cm above the body's CoM: its offset turning with the
    pitch (up to 0.3 m/s at the push's pitch rates) is taken out, so the library's BOTP jump
    at 0.3 m reads its take-off speed within 0.3 % and clears within 0.1 % of the jump with
    the IMU at the CoM; a controller told the IMU is at the CoM misreads it by over 1 %."""
    from wheeljump import library, metrics, plans

    offset = replace(SPEC, body=replace(SPEC.body, imu_position=(0.06, 0.1)))  # m
    params = library.load(Path(__file__).parent.parent / "docs/reproduction/library.json", SPEC)
    p = params.params_at(SPEC, 0.3)

    def fly(spec, plant=None):
        return metrics.jump_metrics(sim.jump(spec, plans.botp_plan(spec, p), plant=plant), 0.3)

    centred, known, unknown = fly(SPEC), fly(offset), fly(SPEC, plant=offset)
    assert known.landed and abs(known.takeoff_speed_estimate_error) < 0.003
    assert known.height_error == pytest.approx(centred.height_error, abs=0.001)
    assert abs(unknown.takeoff_speed_estimate_error) > 0.01
