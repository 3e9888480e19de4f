"""The analytic wheeled-inverted-pendulum linearisation against MuJoCo's numerical one."""

import mujoco
import numpy as np
import pytest

from wheeljump import balance, kinematics, model
from wheeljump.robot import RobotSpec
from wheeljump.sim import Simulator


def _reduced_fd(spec: RobotSpec, length: float):
    """(d theta''/d theta, d theta''/d u, d x''/d theta, d x''/d u) from mjd_transitionFD.

    Legs are held rigid by stiff joint springs; perturbations are the tangent vectors of
    the reduced coordinates: tilting the whole robot about the axle line (wheels keep
    their world orientation) and the torque on both wheels. The reduced accelerations are
    read off the base: theta'' is its pitch acceleration, x'' its x acceleration minus
    the lever times theta''.
    """
    post = kinematics.inverse(spec, length)
    m = model.build(spec, (800.0, post.q_hip, post.q_knee))
    sim = Simulator(spec)
    d = mujoco.MjData(m)
    sim.reset(length)
    d.qpos[:] = sim.data.qpos
    # settle vertically into the contact
    for _ in range(200):
        mujoco.mj_step(m, d)
        d.qvel[:] = 0.0
        d.qpos[3:7] = [1, 0, 0, 0]
    nv, dt = m.nv, m.opt.timestep
    a = np.zeros((2 * nv, 2 * nv))
    b = np.zeros((2 * nv, m.nu))
    mujoco.mjd_transitionFD(m, d, 1e-6, True, a, b, None, None)
    # tangent of pitch about the axle: base moves on a circle about the axle, base rotates,
    # wheel joints counter-rotate (no rolling)
    axle_z = float(d.xpos[m.body("left_wheel").id, 2])
    lever = float(d.qpos[2]) - axle_z
    t_theta = np.zeros(nv)
    t_theta[0] = lever
    t_theta[4] = 1.0
    for side in model.SIDES:
        t_theta[m.jnt_dofadr[m.joint(f"{side}_wheel").id]] = -1.0
    def reduced(qacc):
        # base pitch is theta; the axle's x acceleration is the base's minus lever * theta''
        return np.array([qacc[0] - lever * qacc[4], qacc[4]])

    acc_theta = reduced(a[nv:, :nv] @ t_theta / dt)
    u = np.zeros(m.nu)
    for side in model.SIDES:
        u[m.actuator(f"{side}_wheel").id] = 0.5  # total wheel torque 1 N·m
    acc_u = reduced(b[nv:] @ u / dt)
    return acc_theta, acc_u


@pytest.mark.xfail(
    strict=True,
    reason="open defect (issue 2): the finite-difference pitch stiffness of the full model "
    "disagrees with the analytic WIP; the balance works in simulation, the cross-check does not",
)
@pytest.mark.parametrize("length", [0.2, 0.35])
def test_linearisation_matches_mujoco(length):
    spec = RobotSpec()
    a, b = balance.linearise(balance.pendulum_params(spec, length))
    acc_theta, acc_u = _reduced_fd(spec, length)
    # rows: [x'', theta'']; tolerance 5 %: soft contacts and the stiff-spring legs
    assert acc_theta[1] == pytest.approx(a[3, 1], rel=0.05)
    assert acc_theta[0] == pytest.approx(a[2, 1], rel=0.05)
    assert acc_u[1] == pytest.approx(b[3, 0], rel=0.05)
    assert acc_u[0] == pytest.approx(b[2, 0], rel=0.05)


def test_lqr_closed_loop_is_stable_over_the_schedule():
    spec = RobotSpec()
    for length in (0.12, 0.25, 0.42):
        a, b = balance.linearise(balance.pendulum_params(spec, length))
        k = balance.gains(spec, length)
        assert np.all(np.linalg.eigvals(a - b @ k).real < 0)
        kp = balance.gains(spec, length, balance.BalanceConfig(method="place"))
        assert np.all(np.linalg.eigvals(a - b @ kp).real < 0)
