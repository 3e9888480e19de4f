"""The phase machine on a mock plant (scripted sensor snapshots, no MuJoCo) through the
drives' model (:mod:`drive`, no delay): stance torques, the laws a plan picks, the knee
slew limit, the phase transitions and their events."""

import copy
import math
from dataclasses import dataclass, replace

import pytest

from tests.sensed import ScriptedEstimator, Sensed
from wheeljump import kinematics, laws, leg_range, plans, profiles, robot
from wheeljump.controller import Controller, ControllerConfig, JumpPlan, State
from wheeljump.drive import Drives
from wheeljump.trajectory import FLIGHT, LANDING, PUSH, STANCE

SPEC = robot.RobotSpec()
DT = SPEC.sim.timestep
G = SPEC.gravity
SMOOTH = plans.BotpParams("sigmoid", 1.01, 0.2, 0.18, 0.2, {"steepness": 8.0}, 0.08)


@dataclass
class Step:
    """A profile that pushes ``level`` N·m from the first step (a torque step), never cut."""

    level: float
    name: str = "step"

    def reset(self, holding_torque: float) -> None:
        pass

    def torque(self, t, vz, az, length, jac, dt) -> float:
        return self.level

    def cut_time(self) -> float | None:
        return None

    def release_end(self) -> float | None:
        return None


class MockPlant:
    """Sensor snapshots of a robot held on the squat posture at ``length`` (m), its body moving
    vertically at ``vz(t)`` (m/s), wheel forces ``force(t)`` (N); the legs' measured angles
    offset by ``knee_offset`` (rad)."""

    def __init__(self, length, vz=lambda t: 0.0, force=lambda t: 80.0, knee_offset=0.0):
        self.post = kinematics.inverse(SPEC, length)
        self.vz, self.force, self.knee_offset = vz, force, knee_offset

    def state(self, t: float) -> State:
        qh, qk = self.post.q_hip, self.post.q_knee + self.knee_offset
        f = self.force(t)
        return Sensed(t=t, body_vz=self.vz(t), q_hip=(qh, qh), q_knee=(qk, qk), wheel_force=(f, f))


def drives() -> Drives:
    """The six drives of SPEC (no delay, no lag)."""
    a = SPEC.actuators
    return Drives(
        DT, [a.hip_torque_limit, a.knee_torque_limit, a.wheel_torque_limit] * 2, [True, True, False] * 2
    )


def torques(ctrl: Controller, st: State, drv: Drives | None = None) -> list[float]:
    """The drives' torques (N·m) for ``ctrl``'s commands at ``st`` (``drv``: the drives,
    whose slew limit remembers the last step; None: fresh ones)."""
    drv = drives() if drv is None else drv
    q = [st.q_hip[0], st.q_knee[0], st.q_wheel[0], st.q_hip[1], st.q_knee[1], st.q_wheel[1]]
    dq = [st.dq_hip[0], st.dq_knee[0], st.dq_wheel[0], st.dq_hip[1], st.dq_knee[1], st.dq_wheel[1]]
    return drv.step(ctrl.step(st), q, dq)


def drive(ctrl: Controller, plant: MockPlant, t0: float, t1: float, drv: Drives | None = None):
    """Step ``ctrl`` on ``plant`` from ``t0`` to ``t1`` (s) through the drives ``drv`` (None:
    new ones); [(t, phase, torques)]."""
    drv = drives() if drv is None else drv
    out = []
    for k in range(int(round((t1 - t0) / DT))):
        t = t0 + k * DT
        out.append((t, ctrl.phase, torques(ctrl, plant.state(t), drv)))
    return out


def knee(torques) -> float:
    return torques[1]


# ---------------------------------------------------------------- the laws a plan picks
def test_plans_pick_their_laws_and_carry_their_config():
    w, v, b = plans.wjbd_plan(SPEC, 0.3), plans.velocity_plan(SPEC, 0.3), plans.botp_plan(SPEC, SMOOTH)
    for p in (w, v):
        assert isinstance(p.flight, laws.StiffTuckFlight) and not p.flight.slew_limited
        assert p.config == ControllerConfig() and p.config.knee_torque_rate_limit is None
    assert isinstance(b.flight, laws.SmoothTuckFlight) and b.flight.slew_limited
    assert b.config.knee_torque_rate_limit == plans.SMOOTH_TORQUE_RATE
    assert all(isinstance(p.landing, laws.CompliantLanding) for p in (w, v, b))


# ---------------------------------------------------------------- stance
def test_standing_still_on_the_posture_carries_the_weight_with_the_knees_only():
    ctrl = Controller(SPEC, estimator=ScriptedEstimator())
    plant = MockPlant(leg_range.stance_length(SPEC))
    tau = torques(ctrl, plant.state(0.0))
    qk = plant.post.q_knee
    weight_torque = ctrl.gravity_knee_torque(qk)  # N·m, negative: pushes the ground away
    # half the weight above the axles over the leg's lever |dL/dq|, on each knee
    lg, wh = SPEC.leg, SPEC.wheel
    load = (SPEC.total_mass - 2 * (wh.mass + wh.axle_mass + lg.calf_mass)) * G / 2
    assert weight_torque == pytest.approx(load * kinematics.dlength_dknee(SPEC, qk), rel=1e-12)
    assert weight_torque < 0
    assert tau[1] == pytest.approx(weight_torque, abs=0.05) and tau[4] == tau[1]  # table error
    assert abs(tau[0]) < 0.05 and abs(tau[3]) < 0.05
    assert tau[2] == 0.0 and tau[5] == 0.0  # upright, still, at the odometry reference


def test_a_forward_pitch_drives_both_wheels_the_same_way_and_a_backward_one_the_other():
    post = kinematics.inverse(SPEC, 0.3)
    out = []
    for pitch in (0.05, -0.05):
        ctrl = Controller(SPEC, estimator=ScriptedEstimator())
        st = State(pitch=pitch, q_hip=(post.q_hip,) * 2, q_knee=(post.q_knee,) * 2)
        out.append(torques(ctrl, st))
    fwd, back = out
    assert fwd[2] == fwd[5] != 0.0 and back[2] == pytest.approx(-fwd[2], rel=1e-9)
    assert abs(fwd[2]) <= SPEC.actuators.wheel_torque_limit


def test_knee_torques_are_clamped_to_the_limit():
    ctrl = Controller(SPEC, estimator=ScriptedEstimator())
    plant = MockPlant(0.3, knee_offset=-0.5)  # far off the posture: the PD asks for more
    tau = torques(ctrl, plant.state(0.0))
    assert abs(tau[1]) == SPEC.actuators.knee_torque_limit


# ---------------------------------------------------------------- the slew limit
@pytest.mark.parametrize("smooth", [False, True])
def test_smooth_plans_slew_limit_the_knee_command_and_baselines_step(smooth):
    lim = SPEC.actuators.knee_torque_limit
    flight = laws.SmoothTuckFlight() if smooth else laws.StiffTuckFlight()
    plan = JumpPlan(0.2, 0.2, 0.2, Step(lim), flight=flight, config=plans.smooth_config())
    ctrl = Controller(SPEC, plan.config, ScriptedEstimator())
    plant = MockPlant(leg_range.stance_length(SPEC))  # on the stance reference
    drv = drives()
    torques(ctrl, plant.state(0.0), drv)
    before = knee(torques(ctrl, plant.state(DT), drv))  # stance: about the weight
    ctrl.start_push(plan, plant.state(2 * DT))
    cmds = [knee(tau) for _, _, tau in drive(ctrl, plant, 2 * DT, 60 * DT, drv)]
    assert ctrl.phase == PUSH
    if not smooth:
        assert cmds[0] == -lim  # a torque step, as the baseline's spring gives
        return
    step = plans.SMOOTH_TORQUE_RATE * DT  # N·m per control step
    diffs = [b - a for a, b in zip([before, *cmds], cmds, strict=False)]
    assert max(abs(d) for d in diffs) <= step * (1 + 1e-12)
    assert diffs[1] == pytest.approx(-step, rel=1e-12)  # the limit binds while it ramps
    assert cmds[-1] == -lim  # and it gets there: (35 - weight) / 1.5 steps < 58
    assert before > -lim / 2


# ---------------------------------------------------------------- phases and events
def push_then_fly(plan: JumpPlan, v_cut: float, az: float = 20.0):
    """Push from t = 0.5 s with the body speeding up at ``az`` (m/s^2) until lift-off, then
    ballistic; the wheels touch down when the body is back at its lift-off height. The robot
    stands at the squat posture before (its stance length)."""
    ctrl = Controller(SPEC, replace(plan.config, stance_length=plan.squat_length), ScriptedEstimator())
    t_push = 0.5
    box = {}

    def vz(t):
        if "liftoff" not in ctrl.events:
            return az * max(0.0, t - t_push)
        t_lo = ctrl.events["liftoff"]
        return az * (t_lo - t_push) - G * (t - t_lo)

    def force(t):
        t_lo = ctrl.events.get("liftoff")
        return 80.0 if t_lo is None or t > t_lo + 2 * az * (t_lo - t_push) / G else 0.0

    plant = MockPlant(plan.squat_length, vz, force)
    drv = drives()
    drive(ctrl, plant, 0.0, t_push, drv)
    ctrl.start_push(plan, plant.state(t_push))
    box["steps"] = drive(ctrl, plant, t_push, t_push + 1.5, drv)
    return ctrl, box["steps"]


def phases(steps):
    return [p for _, p, _ in steps]


def test_velocity_plan_cuts_at_the_take_off_speed_and_lifts_off_when_released():
    plan = plans.velocity_plan(SPEC, 0.3)
    v = plan.profile.takeoff_speed
    ctrl, steps = push_then_fly(plan, v)
    ev = ctrl.events
    # the body speeds up at 20 m/s^2: the cut is predicted within the step at v / 20 s
    assert ev["speed_cut"] - ev["push_start"] == pytest.approx(v / 20.0, abs=1e-9)
    assert plan.profile.cut_time() == pytest.approx(v / 20.0, abs=1e-9)
    # baseline: flight starts at the first step after the torque is back to zero
    assert ev["speed_cut"] < ev["liftoff"] <= ev["speed_cut"] + 2 * DT
    assert ev["push_start"] < ev["liftoff"] < ev["apex"] < ev["touchdown"]
    # apex: the body stops rising, once the tuck time has passed
    assert ev["apex"] - ev["liftoff"] >= ControllerConfig().tuck_time
    v_liftoff = 20.0 * (ev["liftoff"] - ev["push_start"])
    assert ev["apex"] == pytest.approx(ev["liftoff"] + v_liftoff / G, abs=DT)
    seq = phases(steps)
    assert seq == sorted(seq) and seq[0] == PUSH and seq[-1] == LANDING  # in order, once each
    flight = [tau for _, p, tau in steps if p == FLIGHT]
    assert all(tau[2] == tau[5] == 0.0 for tau in flight)  # wheels free in the air


def test_smooth_plan_lifts_off_when_its_release_ramp_ends():
    plan = plans.botp_plan(SPEC, SMOOTH)
    ctrl, steps = push_then_fly(plan, SMOOTH.takeoff_speed)
    ev, prof = ctrl.events, plan.profile
    assert ev["speed_cut"] - ev["push_start"] == pytest.approx(SMOOTH.takeoff_speed / 20.0, abs=1e-9)
    # lift-off is the ramp's end, interpolated within the step (not a step boundary)
    assert ev["liftoff"] == ev["push_start"] + prof.release_end()
    assert not math.isclose((ev["liftoff"] - ev["push_start"]) / DT % 1.0, 0.0, abs_tol=1e-6)
    # the ramp takes at least the release time, longer if its slope would pass the slew limit
    assert prof.release_end() - prof.cut_time() >= 0.02
    assert ev["liftoff"] < ev["apex"] < ev["touchdown"]
    # push and flight commands (the touchdown step's is the landing law's, not limited)
    knees = [knee(tau) for t, p, tau in steps if p in (PUSH, FLIGHT) and t < ev["touchdown"]]
    step = plans.SMOOTH_TORQUE_RATE * DT
    assert max(abs(b - a) for a, b in zip(knees, knees[1:], strict=False)) <= step * (1 + 1e-12)


def test_landing_law_is_compliant_for_the_hold_time_then_stiff():
    cfg = ControllerConfig()
    plan = plans.velocity_plan(SPEC, 0.3)
    ctrl, _ = push_then_fly(plan, plan.profile.takeoff_speed)
    t_td = ctrl.events["touchdown"]
    assert ctrl.phase == LANDING

    def knee_stiffness(t):
        """-d(knee torque)/d(knee angle) (N·m/rad) at time t, by a finite difference."""
        c0, c1 = copy.deepcopy(ctrl), copy.deepcopy(ctrl)
        length, _ = ctrl.height.at(t)
        a = MockPlant(length).state(t)
        b = MockPlant(length, knee_offset=1e-4).state(t)
        return -(knee(torques(c1, b)) - knee(torques(c0, a))) / 1e-4

    assert knee_stiffness(t_td + 0.5 * cfg.landing_hold_time) == pytest.approx(cfg.landing_knee_kp, rel=1e-6)
    assert knee_stiffness(t_td + cfg.landing_hold_time + 0.05) == pytest.approx(cfg.knee_kp, rel=1e-6)


def test_flight_knees_carry_no_weight():
    """At the end of the tuck, on the reference posture and still: no knee torque (the
    baseline's gravity feed-forward is dropped; the smooth law's acceleration is zero)."""
    for plan in (plans.velocity_plan(SPEC, 0.3), plans.botp_plan(SPEC, SMOOTH)):
        ctrl = Controller(SPEC, plan.config, ScriptedEstimator())
        plant = MockPlant(plan.squat_length, vz=lambda t: 1.0, force=lambda t: 0.0)
        ctrl.start_push(plan, plant.state(0.0))
        ctrl.events["liftoff"] = 0.0
        ctrl.phase = FLIGHT
        plan.flight.start(ctrl, plant.state(0.0), plan.squat_length, 0.0, 0.0)
        tuck = MockPlant(plan.tuck_length, vz=lambda t: 1.0, force=lambda t: 0.0)
        tau = torques(ctrl, tuck.state(0.3))  # long after the tuck ended, still rising
        assert abs(knee(tau)) < 0.05 and ctrl.phase == FLIGHT


def test_a_controller_starts_in_stance_with_every_attribute_declared():
    ctrl = Controller(SPEC, estimator=ScriptedEstimator())
    assert ctrl.phase == STANCE and ctrl.plan is None and ctrl.events == {}
    before = set(vars(ctrl))
    plan = plans.botp_plan(SPEC, SMOOTH)
    ctrl2, _ = push_then_fly(plan, SMOOTH.takeoff_speed)
    assert set(vars(ctrl2)) == before  # no attribute appears on the way


def test_tuck_time_of_the_plan_wins_over_the_config():
    plan = replace(plans.velocity_plan(SPEC, 0.3), tuck_time=0.123)
    ctrl = Controller(SPEC, estimator=ScriptedEstimator())
    assert ctrl.tuck_time == ControllerConfig().tuck_time
    ctrl.start_push(plan, MockPlant(0.2).state(0.0))
    assert ctrl.tuck_time == 0.123
    assert profiles.cut_time(plan.profile) is None  # reset at push start


def test_a_stroke_stops_the_body_within_its_distance_with_bounded_deceleration():
    from wheeljump.laws import Stroke

    stroke = Stroke(speed=2.4, distance=0.15, ramp=0.01)  # m/s, m, s
    down, speed, a = stroke.at(stroke.duration)
    assert down == pytest.approx(0.15, abs=1e-9) and speed == pytest.approx(0.0, abs=1e-9)
    # the trapezoid's peak: a little above the constant deceleration v^2 / 2 D
    assert 2.4**2 / (2 * 0.15) < stroke.deceleration < 1.1 * 2.4**2 / (2 * 0.15)
    times = [i * 1e-4 for i in range(int(stroke.duration / 1e-4) + 1)]
    decels = [stroke.at(t)[2] for t in times]
    assert decels[0] == 0.0 and max(decels) == pytest.approx(stroke.deceleration)
    steps = [abs(b - a) for a, b in zip(decels, decels[1:], strict=False)]
    assert max(steps) <= stroke.deceleration / 0.01 * 1e-4 * 1.01  # ramps, no step
    speeds = [stroke.at(t)[1] for t in times]
    assert all(b <= a + 1e-12 for a, b in zip(speeds, speeds[1:], strict=False))  # slows only


def test_a_glide_meets_the_touchdown_length_and_rate_continuously():
    import numpy as np

    from wheeljump.laws import Glide

    g = Glide(start=0.15, end=0.30, rate=-1.2, end_time=1.25, duration=0.12, overrun=0.03)
    assert g.at(1.0) == pytest.approx((0.15, 0.0))  # holds the tuck before the move
    assert g.at(1.25) == pytest.approx((0.30, -1.2))  # the planned touchdown state
    assert g.accel(1.25 - 1e-9) == pytest.approx(0.0, abs=1e-3)  # arriving without acceleration
    assert g.at(1.27)[0] == pytest.approx(0.30 - 1.2 * 0.02)  # a late ground: keep retracting
    assert g.at(1.30) == pytest.approx((0.30 - 1.2 * 0.03, 0.0))  # then hold
    t = np.arange(1.10, 1.26, 1e-5)
    x, v, a = g.profile(t)
    assert np.max(np.abs(np.diff(x))) < 1e-4 and np.max(np.abs(np.diff(v))) < 1e-2  # continuous
    jerk = np.abs(np.diff(a)) / 1e-5
    # the least-jerk move: its steepest jerk below a quintic's with the same ends
    from wheeljump import kinematics

    xq = [kinematics.quintic(0.30, 1.2, 0.15, 0.12, 1.25 - ti) for ti in t]
    aq = np.gradient(np.gradient([q[0] for q in xq], t), t)
    assert jerk.max() < 0.8 * np.max(np.abs(np.gradient(aq, t)[50:-50]))


def test_the_controller_runs_the_gains_designed_for_its_robot_and_a_lighter_upkie_lands():
    """The controller's joint gains are :mod:`joint_gains`' (then :mod:`hip_design`'s): the
    default robot's as tuned, Upkie's from its own inertia. With them a 20 % lighter Upkie
    lands its W-JBD jump (with the default robot's knee damping its drives' PD chattered
    between the torque limits and it fell in the stance)."""
    from pathlib import Path

    from wheeljump import hip_design, joint_gains, metrics, sim
    from wheeljump.controller import Controller

    data = Path(__file__).parent / "data"
    cfg = ControllerConfig()
    assert Controller(robot.RobotSpec(), cfg).cfg == cfg
    upkie = robot.load(data / "upkie.toml")
    assert Controller(upkie, cfg).cfg == hip_design.stabilised(upkie, joint_gains.designed(upkie, cfg))
    assert Controller(upkie, cfg).cfg.knee_kd < cfg.knee_kd
    light = replace(
        upkie,
        body=replace(upkie.body, mass=0.8 * upkie.body.mass),
        leg=replace(
            upkie.leg,
            thigh_mass=0.8 * upkie.leg.thigh_mass,
            calf_mass=0.8 * upkie.leg.calf_mass,
            knee_motor_mass=0.8 * upkie.leg.knee_motor_mass,
        ),
        wheel=replace(upkie.wheel, mass=0.8 * upkie.wheel.mass, axle_mass=0.8 * upkie.wheel.axle_mass),
    )
    tr = sim.jump(upkie, plans.wjbd_plan(upkie, 0.119), plant=light)
    assert metrics.jump_metrics(tr, 0.119).landed
