"""The analytic wheeled-inverted-pendulum linearisation against MuJoCo's numerical one.

``mujoco.mjd_transitionFD`` linearises one 1 ms step of the full model. Read as
"next-instant accelerations" it says nothing about the WIP when the legs are
held by joint springs (or the stance PD): a spring transmits no torque until it
deflects, so in that instant the light legs swing freely under the wheel torque
and the body's pitch is not yet coupled to the axle (that reading gave a pitch
stiffness of 1.8 1/s^2 against 66.6 at 0.2 m, and the wrong sign for the wheel
torque). Two readings that are sound, and the tests below use both:

- the full model, legs held by stiff joint springs: the unstable eigenvalue of the
  transition matrix, its mode shape and the input gain onto that mode. The slow
  mode is the WIP's; the springs only add fast leg modes.
- the same model with the legs welded at the posture (the WIP's own assumption):
  the one-step accelerations along the planar tangents (tilt about the axle line;
  torque on both wheels) are the rows of the analytic (A, B).

The WIP assumes a rigid point contact, so these checks build the model with
``model.RIGID_CONTACT`` (5 ms); the jumps use a tyre-like compliant contact, with
which the eigenvalue is about 15 % lower (the tyre adds a soft vertical mode).
Tolerance 5 %. Measured: with a 15 ms hard-onset contact (solref 0.015 1, solimp
0.9 0.95 0.001) about 1.5 % on the eigenvalue, 2.5 % on the input gain and within
2 % on the welded rows; with the 5 ms rigid one the eigenvalue agrees to 0.02 %.
"""

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from wheeljump import balance, kinematics, model, robot
from wheeljump.robot import RobotSpec

DATA = Path(__file__).parent / "data"

TOL = 0.05  # relative
LEG_STIFFNESS = 3200.0  # N·m/rad: the eigenvalue is converged (800 lowers it by 5 %)
PITCH_DOF = 4  # free joint: dofs 3..5 turn about the body axes; upright base -> 4 is pitch
LENGTHS = [0.2, 0.3, 0.4]  # m


def _welded_model(spec: RobotSpec, length: float) -> mujoco.MjModel:
    """The full model with hips and knees removed: the legs are rigid at the posture."""
    post = kinematics.inverse(spec, length)
    ms = mujoco.MjSpec.from_string(model.mjcf(spec, contact=model.RIGID_CONTACT))
    for side in model.SIDES:
        for joint, body, q in (("hip", "thigh", post.q_hip), ("knee", "calf", post.q_knee)):
            name = f"{side}_{joint}"
            ms.delete(ms.actuator(name))
            ms.delete(ms.sensor(f"{name}_pos"))
            ms.delete(ms.sensor(f"{name}_vel"))
            ms.delete(ms.sensor(f"{name}_torque"))
            ms.delete(ms.joint(name))
            ms.body(f"{side}_{body}").quat = [math.cos(q / 2), 0.0, math.sin(q / 2), 0.0]
    return ms.compile()


def _equilibrium(m: mujoco.MjModel, spec: RobotSpec, length: float) -> mujoco.MjData:
    """Standing at ``length``, axle at x = 0, base upright, settled into the contact.

    Settling zeroes the velocities every step and keeps the base upright (the pitch
    equilibrium is unstable); the contact and any leg springs relax.
    """
    post = kinematics.inverse(spec, length)
    axle_x, axle_z = kinematics.forward(spec, post.q_hip, post.q_knee).axle
    d = mujoco.MjData(m)
    d.qpos[:3] = (-axle_x, 0.0, spec.wheel.radius - axle_z + spec.body.size[2] / 2)
    d.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
    for side in model.SIDES:
        for joint, q in (("hip", post.q_hip), ("knee", post.q_knee)):
            if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{side}_{joint}") >= 0:
                d.joint(f"{side}_{joint}").qpos = q
    for _ in range(300):
        mujoco.mj_step(m, d)
        d.qvel[:] = 0.0
        d.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
    mujoco.mj_forward(m, d)
    return d


def _transition(m: mujoco.MjModel, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """Discrete (A, B) of one step, state ``[dq (tangent, nv), qvel (nv)]``."""
    a = np.zeros((2 * m.nv, 2 * m.nv))
    b = np.zeros((2 * m.nv, m.nu))
    mujoco.mjd_transitionFD(m, d, 1e-6, True, a, b, None, None)
    return a, b


def _wheel_torque(m: mujoco.MjModel) -> np.ndarray:
    """Control vector of 1 N·m in total, shared by the two wheels."""
    u = np.zeros(m.nu)
    for side in model.SIDES:
        u[m.actuator(f"{side}_wheel").id] = 0.5
    return u


def _axle_jacobian(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    """d(axle position)/d(qvel) (3 x nv); both axles move alike in planar motion."""
    jac = np.zeros((3, m.nv))
    mujoco.mj_jacBody(m, d, jac, None, m.body("left_wheel").id)
    return jac


@pytest.mark.parametrize("length", LENGTHS)
def test_unstable_mode_of_the_full_model_matches(length):
    spec = RobotSpec()
    a, b = balance.linearise(balance.pendulum_params(spec, length))
    rate = math.sqrt(a[3, 1])  # analytic unstable eigenvalue, 1/s
    post = kinematics.inverse(spec, length)
    m = model.build(spec, (LEG_STIFFNESS, post.q_hip, post.q_knee), model.RIGID_CONTACT)
    d = _equilibrium(m, spec, length)
    ad, bd = _transition(m, d)
    dt = m.opt.timestep
    mu, right = np.linalg.eig(ad)
    lam = np.log(mu.astype(complex)) / dt
    i = int(np.argmax(np.where(np.abs(lam.imag) < 1e-6, lam.real, -np.inf)))
    v = right[:, i].real / right[PITCH_DOF, i].real  # mode with 1 rad of pitch
    mu_left, left = np.linalg.eig(ad.T)
    w = left[:, int(np.argmin(np.abs(mu_left - mu[i])))].real
    # Modal amplitude z = w.x / w.v (rad of pitch) obeys z' = lam z + g u; the WIP's
    # left eigenvector reads lam theta + theta', so its g is b[3] / (2 lam).
    g = w @ bd @ _wheel_torque(m) / (dt * (w @ v))
    assert lam[i].real == pytest.approx(rate, rel=TOL)
    assert _axle_jacobian(m, d)[0] @ v[: m.nv] == pytest.approx(a[2, 1] / a[3, 1], rel=TOL)
    assert g == pytest.approx(b[3, 0] / (2 * rate), rel=TOL)


@pytest.mark.parametrize("length", LENGTHS)
def test_linearisation_matches_mujoco_with_legs_welded(length):
    spec = RobotSpec()
    a, b = balance.linearise(balance.pendulum_params(spec, length))
    m = _welded_model(spec, length)
    d = _equilibrium(m, spec, length)
    ad, bd = _transition(m, d)
    nv, dt = m.nv, m.opt.timestep
    # tilt about the axle line: the base turns about +y and its origin moves on a
    # circle about the axle (y x (base - axle)); the wheels keep their world angle
    lever = d.body("base").xpos - d.body("left_wheel").xpos
    tilt = np.zeros(nv)
    tilt[:3] = np.cross((0.0, 1.0, 0.0), lever)
    tilt[PITCH_DOF] = 1.0
    for side in model.SIDES:
        tilt[m.jnt_dofadr[m.joint(f"{side}_wheel").id]] = -1.0
    axle = _axle_jacobian(m, d)
    assert axle @ tilt == pytest.approx(np.zeros(3), abs=1e-12)  # the tangent keeps the axle put
    acc_tilt = ad[nv:, :nv] @ tilt / dt  # qacc per rad of tilt
    acc_u = bd[nv:] @ _wheel_torque(m) / dt  # qacc per N·m
    # rows of the analytic A, B: [x'', theta'']
    assert axle[0] @ acc_tilt == pytest.approx(a[2, 1], rel=TOL)
    assert acc_tilt[PITCH_DOF] == pytest.approx(a[3, 1], rel=TOL)
    assert axle[0] @ acc_u == pytest.approx(b[2, 0], rel=TOL)
    assert acc_u[PITCH_DOF] == pytest.approx(b[3, 0], rel=TOL)


def test_lqr_closed_loop_is_stable_over_the_schedule():
    spec = RobotSpec()
    for length in (0.12, 0.25, 0.42):
        a, b = balance.linearise(balance.pendulum_params(spec, length))
        k = balance.gains(spec, length)
        assert np.all(np.linalg.eigvals(a - b @ k).real < 0)
        kp = balance.gains(spec, length, balance.BalanceConfig(method="place"))
        assert np.all(np.linalg.eigvals(a - b @ kp).real < 0)


# ---------------------------------------------------------------- known drive delay
@pytest.mark.parametrize("d", [0, 1, 3, 10])
@pytest.mark.parametrize("lag", [0.0, 0.004])
def test_delay_aware_gains_stabilise_the_delayed_model(d, lag):
    """The discrete LQR on the delay-augmented model: closed loop inside the unit circle."""
    from wheeljump.drive import lag_factor

    spec = RobotSpec()
    dt = spec.sim.timestep
    a, b = balance.linearise(balance.pendulum_params(spec, 0.3))
    alpha = lag_factor(dt, lag)
    aa, ba = balance.delay_model(a, b, dt, d, alpha)
    assert aa.shape == (4 + (lag > 0) + d,) * 2
    k = balance.delay_gains(spec, 0.3, d, alpha)
    assert np.abs(np.linalg.eigvals(aa - ba @ k)).max() < 1.0
    if d == 0 and lag == 0.0:  # no delay, no lag: the plain zero-order-hold model
        ad, bd = balance.discretise(a, b, dt)
        assert np.array_equal(aa, ad) and np.array_equal(ba, bd)


def test_the_delayed_model_applies_a_command_exactly_d_steps_later():
    spec = RobotSpec()
    dt, d = spec.sim.timestep, 3
    a, b = balance.linearise(balance.pendulum_params(spec, 0.3))
    aa, ba = balance.delay_model(a, b, dt, d, 1.0)
    ad, bd = balance.discretise(a, b, dt)
    z = np.zeros((4 + d, 1))
    for k in range(d + 2):
        z = aa @ z + ba * (1.0 if k == 0 else 0.0)  # one unit command at step 0
        if k < d:
            assert np.all(z[:4] == 0.0)  # still queued
    assert np.allclose(z[:4], ad @ bd, rtol=1e-12, atol=0)  # acted over step d, then one free step


def test_the_flat_output_feedforward_moves_the_linear_model_exactly():
    """Along y(t) with the feedforward's lean, wheel path and torque, the linear pendulum's
    equations hold with no feedback: both rows' residuals vanish."""
    from wheeljump import motion

    p = balance.pendulum_params(robot.DEFAULT_ROBOT, 0.3)
    ff = balance.acceleration_feedforward(p)
    a, b = balance.linearise(p)
    ramp = motion.SpeedTrajectory(0.0, 1.0, 0.0, 0.9)
    for t in (0.1, 0.3, 0.45, 0.7):
        v, acc, jerk, snap = ramp.at(t)
        h = 1e-4  # theta'' and x'' of the reference by differences of its analytic parts
        th = ff.lean * acc
        th_dd = ff.lean * (ramp.at(t + h)[2] - ramp.at(t - h)[2]) / (2 * h)
        x_dd = acc - ff.offset * th_dd
        u = ff.accel_torque * acc + ff.snap_torque * snap
        state = np.array([0.0, th, 0.0, 0.0])  # x and the speeds do not enter the accelerations
        rhs = a @ state + b[:, 0] * u
        assert x_dd == pytest.approx(rhs[2], abs=1e-3)
        assert th_dd == pytest.approx(rhs[3], abs=1e-3 * max(1.0, abs(th_dd)))


def test_lqr_weights_are_the_default_robots_on_it_and_scaled_on_another():
    q, r = balance.lqr_weights(RobotSpec())
    cfg = balance.BalanceConfig()
    assert tuple(q) == cfg.q_weights and r == cfg.r_weight  # exactly: the default robot's gains


def _slowest_dimensionless_pole(spec: RobotSpec, length: float) -> complex:
    a, b = balance.linearise(balance.pendulum_params(spec, length))
    k = balance.gains(spec, length)
    poles = np.linalg.eigvals(a - b @ k) * math.sqrt(spec.max_length / spec.gravity)
    return complex(max(poles, key=lambda p: p.real))


def test_scaled_weights_give_a_heavy_robot_the_default_robots_balance_speed():
    # TITA (27.7 kg, 3.5 times the default robot): with the default robot's weights its slowest
    # poles were -0.19 +- 0.15j in units of sqrt(g / L) (-0.94 1/s), the default robot's -0.32.
    tita = robot.load(DATA / "tita.toml")
    ref = _slowest_dimensionless_pole(RobotSpec(), 0.3)
    heavy = _slowest_dimensionless_pole(tita, 0.3)
    assert heavy.real == pytest.approx(ref.real, rel=0.15)
    assert abs(heavy.imag) == pytest.approx(abs(ref.imag), rel=0.15)
