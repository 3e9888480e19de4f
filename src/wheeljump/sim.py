"""Runs one episode in MuJoCo: the controller drives the model, a Trajectory is recorded.

The control loop runs at the physics rate (one ``mj_step`` per control step).
:func:`jump` flies a plan with the plan's own controller config and the
:class:`~wheeljump.sequencer.JumpSequencer` (squat, push, landed, horizon).
Actuators, sensors and bodies are addressed by their model names; each
recorded row holds the columns of :data:`wheeljump.trajectory.COLUMNS`.
The drives run here, at the physics rate: the controller's drive commands
(:class:`~wheeljump.drive.DriveCommand`) go to the plant's
:class:`~wheeljump.drive.Drives`, which apply the plant spec's ``motor_delay``
(whole physics steps) and run each joint's PD loop on the joint's current state,
then the knee slew limit, the torque limits, each joint group's torque-speed curve
(``Actuators.torque_speed``: the peak torque, derated linearly from the derating
speed to zero at the no-load speed in the direction of motion; braking torque stays
available) and the ``torque_time_constant`` lag. The recorded ``knee_torque_cmd`` is the drives'
demanded torque (after the slew limit, within the torque limit). Faults are caught within the step they
happen: a non-finite or exploding state, or MuJoCo's bad-acceleration warning,
ends the episode with ``Trajectory.diverged`` set to the reason.

The simulated robot (the *plant*) may differ from the robot the controller was
made for: :func:`jump` takes an optional ``plant`` spec (the MuJoCo model and
the drives are built from it, with its delay and lag; the controller from the
nominal ``spec``) and a :class:`Disturbance` (seeded sensor noise, and extra
command delay steps), for robustness studies (:mod:`robustness`). Without them an
episode is exactly the nominal one.

MuJoCo's own warning printer (stdout and a ``MUJOCO_LOG.TXT`` in the working
directory) is replaced, unless the host set one, by :data:`MUJOCO_WARNINGS`: the
warnings are read from ``MjData.warning`` and reported as the episode's fault.
"""

from __future__ import annotations

import math
import operator
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np

from wheeljump import kinematics, model, motion, moving
from wheeljump.controller import ACTUATORS, Controller, ControllerConfig, JumpPlan, State
from wheeljump.drive import DriveCommand, for_robot
from wheeljump.errors import InputError
from wheeljump.robot import RobotSpec
from wheeljump.scene import FLAT, Scene
from wheeljump.sequencer import JumpSequencer, JumpTiming
from wheeljump.trajectory import COLUMNS, FLIGHT, Trajectory

FALL_PITCH = 0.8  # rad: beyond this the robot has fallen
MAX_SPEED = 500.0  # m/s or rad/s on any dof but the wheels: the simulation has diverged
MAX_WHEEL_SPEED = 5000.0  # rad/s: a wheel off the ground may spin up freely, not this fast
MAX_PENETRATION = 0.02  # m of wheel below the floor: runaway penetration
TOP_NORMAL = 0.9  # a scene contact whose normal is this close to vertical is on a top face

MUJOCO_WARNINGS: deque[str] = deque(maxlen=20)  # MuJoCo's last warning texts, newest last
if mujoco.get_mju_user_warning() is None:
    mujoco.set_mju_user_warning(MUJOCO_WARNINGS.append)


@dataclass(frozen=True)
class Disturbance:
    """What the plant adds between controller and physics (all zero: none).

    Args:
        motor_delay_steps: command delay steps (1 ms at 1 kHz) the plant's drives add to
            their spec's ``motor_delay`` (a FIFO; the first command fills it). Prefer the
            plant spec's ``[actuators] motor_delay``, which this adds to.
        pitch_rate_noise: std (rad/s) of white Gaussian noise on the measured pitch rate.
        base_vz_noise: std (m/s) of white Gaussian noise on the measured body vertical speed.
        seed: seed of the noise generator (the same seed, the same noise).
    """

    motor_delay_steps: int = 0
    pitch_rate_noise: float = 0.0
    base_vz_noise: float = 0.0
    seed: int = 0


class FaultCheck:
    """The checks after every physics step that the simulation can still be trusted."""

    def __init__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        self._badqacc = d.warning[mujoco.mjtWarning.mjWARN_BADQACC]
        self._qpos, self._qvel = d.qpos, d.qvel  # views into the data's buffers
        self._qvel_wheel = [int(m.jnt_dofadr[m.joint(f"{s}_wheel").id]) for s in model.SIDES]

    def check(self, wheel_bottoms: tuple[float, float]) -> str | None:
        """Why the simulation can no longer be trusted, or None (checked every step)."""
        if self._badqacc.number > 0:
            return "bad acceleration (MuJoCo warning)"
        # Plain-Python check of the usual, healthy case (a sum is finite only if every
        # term is; then max |v| <= MAX_SPEED is max and min within it); anything else gets
        # the full check with its reason.
        qvel = self._qvel.tolist()
        if not (
            math.isfinite(sum(qvel))
            and max(qvel) <= MAX_SPEED
            and min(qvel) >= -MAX_SPEED
            and math.isfinite(sum(self._qpos.tolist()))
        ):
            reason = self._state_fault()
            if reason is not None:
                return reason
        if min(wheel_bottoms) < -MAX_PENETRATION:
            return "runaway wheel penetration"
        return None

    def _state_fault(self) -> str | None:
        """A non-finite state or a speed beyond the limits, or None."""
        speeds = np.abs(self._qvel)
        vmax = float(speeds.max())
        if not math.isfinite(vmax) or not math.isfinite(float(self._qpos.sum())):
            return "non-finite state"
        if vmax > MAX_SPEED:
            wheels = float(speeds[self._qvel_wheel].max())
            body = float(np.delete(speeds, self._qvel_wheel).max())
            if body > MAX_SPEED:
                return f"exploding velocity ({body:.3g} > {MAX_SPEED:g})"
            if wheels > MAX_WHEEL_SPEED:
                return f"exploding wheel speed ({wheels:.3g} > {MAX_WHEEL_SPEED:g} rad/s)"
        return None


class Simulator:
    """One MuJoCo model and data for a spec, with named sensor access."""

    def __init__(
        self, spec: RobotSpec, disturbance: Disturbance = Disturbance(), scene: Scene = FLAT
    ) -> None:
        self.spec = spec
        self.disturbance = disturbance
        self.scene = scene
        noisy = disturbance.pitch_rate_noise > 0.0 or disturbance.base_vz_noise > 0.0
        self._noise = np.random.default_rng(disturbance.seed) if noisy else None
        self.base_vz = 0.0  # m/s, the true body vertical speed at the last read (no noise)
        self.model = model.build(spec, scene=scene)
        self.data = mujoco.MjData(self.model)
        m, d = self.model, self.data
        self._terrain = {m.geom(f"{model.TERRAIN_PREFIX}{i}").id for i in range(len(scene.features))}
        self._force6 = np.zeros(6)
        self._s = {m.sensor(i).name: int(m.sensor_adr[i]) for i in range(m.nsensor)}
        # (left, right) readers of the per-side sensors, for a sensordata list.
        self._hip_pos = _left_right(self._s, "hip_pos")
        self._hip_vel = _left_right(self._s, "hip_vel")
        self._knee_pos = _left_right(self._s, "knee_pos")
        self._knee_vel = _left_right(self._s, "knee_vel")
        self._wheel_pos = _left_right(self._s, "wheel_pos")
        self._wheel_vel = _left_right(self._s, "wheel_vel")
        self._wheel_force = _left_right(self._s, "wheel_force")
        self._wheel_body = [m.body(f"{side}_wheel").id for side in model.SIDES]
        self._base = m.body("base").id
        names = tuple(m.actuator(i).name for i in range(m.nu))
        if names != ACTUATORS:  # the controller's torques are written to ctrl in this order
            raise ValueError(f"model actuators {names} are not the controller's {ACTUATORS}")
        self.actuator = {name: i for i, name in enumerate(names)}  # name -> ctrl index
        self._act_joint_dof = [int(m.jnt_dofadr[m.actuator_trnid[i, 0]]) for i in range(m.nu)]
        # The joint sensors of each actuator's joint (actuator "left_knee": "left_knee_pos", ...)
        # as readers of a sensordata list: -> (q of each actuator's joint), (dq of each)
        self._act_pos = operator.itemgetter(*(self._s[f"{name}_pos"] for name in names))
        self._act_vel = operator.itemgetter(*(self._s[f"{name}_vel"] for name in names))
        self._act_dof = operator.itemgetter(*self._act_joint_dof)  # qvel list -> joint speeds
        # Each joint's drive with its group's torque-speed curve ("left_knee": the knee's)
        groups = [name.split("_", 1)[1] for name in names]
        self.drives = for_robot(spec, groups, disturbance.motor_delay_steps)
        self._no_envelope = not self.drives.derates  # drive() needs no joint speeds
        self.state = State()
        self.faults = FaultCheck(m, d)
        self.fault = self.faults.check  # wheel bottoms -> why the episode must end, or None
        # Views into the MjData buffers (they live as long as the data): read every step.
        self._sensordata, self._qpos, self._qvel = d.sensordata, d.qpos, d.qvel
        self._xpos, self._xmat = d.xpos, d.xmat
        self._actuator_force = d.actuator_force
        # Sensor addresses of read(): body orientation, pitch and yaw rate, vertical speed
        self._quat = self._s["base_quat"]
        self._gyro_pitch, self._gyro_yaw = self._s["base_gyro"] + 1, self._s["base_gyro"] + 2
        self._vz = self._s["base_linvel"] + 2
        # Wheel geometry of wheel_bottoms() (m): radius and half width
        self._wheel_radius, self._wheel_half_width = spec.wheel.radius, spec.wheel.width / 2

    def reset(self, length: float, held: RobotSpec | None = None) -> None:
        """Stand still in the posture ``held``'s controller holds at leg length ``length`` (m):
        its joint angles (by default this robot's own), wheels on the floor, body upright.

        A robot is switched on in the posture its controller holds. Started in its own
        balanced posture instead, a robot whose links or masses differ from the spec's by a
        few per cent meets a step in every joint's target at the first command: Upkie's
        knees (300 N·m/rad on a 5 kg robot) then chatter between their torque limits and it
        falls in the stance (15 of 20 robots with links 2 % off, 5 of 20 with masses 20 %)."""
        m, d, spec = self.model, self.data, self.spec
        mujoco.mj_resetData(m, d)
        post = kinematics.inverse(spec if held is None else held, length)
        pts = kinematics.forward(spec, post.q_hip, post.q_knee)  # this robot's links
        d.qpos[2] = spec.wheel.radius - pts.axle[1] - spec.hip_height_above_body_com
        d.qpos[0] = -pts.axle[0]  # axle at x = 0
        if spec.body.com_offset is not None:  # the base frame is the body's CoM, ahead of the hips
            d.qpos[0] += kinematics.body_com_offset(spec)[0]
        for side in model.SIDES:
            d.qpos[m.jnt_qposadr[m.joint(f"{side}_hip").id]] = post.q_hip
            d.qpos[m.jnt_qposadr[m.joint(f"{side}_knee").id]] = post.q_knee
        mujoco.mj_forward(m, d)

    def read(self) -> State:
        """The controller's view of the robot now."""
        st = self.state
        sd = self._sensordata.tolist()  # plain floats: cheaper than numpy scalars
        w, x, y, z = sd[self._quat : self._quat + 4]
        st.t = self.data.time
        st.pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
        st.yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        st.pitch_rate = sd[self._gyro_pitch]
        st.yaw_rate = sd[self._gyro_yaw]
        st.base_vz = self.base_vz = sd[self._vz]
        if self._noise is not None:
            dist, z = self.disturbance, self._noise.standard_normal(2).tolist()
            st.pitch_rate += dist.pitch_rate_noise * z[0]
            st.base_vz += dist.base_vz_noise * z[1]
        st.q_hip, st.dq_hip = self._hip_pos(sd), self._hip_vel(sd)
        st.q_knee, st.dq_knee = self._knee_pos(sd), self._knee_vel(sd)
        st.q_wheel, st.dq_wheel = self._wheel_pos(sd), self._wheel_vel(sd)
        st.wheel_force = self._wheel_force(sd)
        return st

    def drive(self, commands: Sequence[DriveCommand]) -> list[float]:
        """The drives' torques (N·m, actuator order) for this physics step, from the commands
        sent now and the joints' latest measured state (their encoders: the joint sensors,
        as the controller reads them); the torque-speed envelope sees the joint speeds now."""
        sd = self._sensordata.tolist()
        q, dq = self._act_pos(sd), self._act_vel(sd)
        if self._no_envelope:
            return self.drives.step(commands, q, dq)
        return self.drives.step(commands, q, dq, self._act_dof(self._qvel.tolist()))

    def scene_force(self) -> float:
        """Normal force (N) of the robot's contacts with a step's or obstacle's side or edge
        (any contact with a terrain geom whose normal is not near vertical)."""
        if not self._terrain:
            return 0.0
        m, d, total = self.model, self.data, 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            if (c.geom1 in self._terrain or c.geom2 in self._terrain) and abs(c.frame[2]) < TOP_NORMAL:
                mujoco.mj_contactForce(m, d, i, self._force6)
                total += abs(float(self._force6[0]))
        return total

    def wheel_bottoms(self) -> tuple[float, float]:
        """Height (m) of each wheel's lowest point: the cylinder's rim or edge, whichever is lower."""
        xpos, xmat = self._xpos, self._xmat
        r, hw = self._wheel_radius, self._wheel_half_width
        out = []
        for b in self._wheel_body:
            az = xmat.item(b, 7)  # z component of the wheel axis (its local y)
            out.append(xpos.item(b, 2) - r * math.sqrt(max(0.0, 1.0 - az * az)) - hw * abs(az))
        return out[0], out[1]


def _left_right(adr: dict[str, int], name: str) -> Callable[[list[float]], tuple[float, float]]:
    """Reader of sensor ``name`` on both sides: sensordata list -> (left, right)."""
    return operator.itemgetter(adr[f"left_{name}"], adr[f"right_{name}"])


# The recorder's row: trajectory.COLUMNS in order, each column's width in values
_ROW_WIDTH = sum(width for _, width in COLUMNS.values())


class _Recorder:
    """Collects one row per control step in Python lists (cheaper than numpy setitem).

    A row holds the values of :data:`trajectory.COLUMNS` in their order (pairs left,
    right); actuators and bodies are looked up by name once.
    """

    def __init__(self, sim: Simulator) -> None:
        self.sim = sim
        self.rows: list[tuple[float, ...]] = []
        act = sim.actuator
        self._knee = (act["left_knee"], act["right_knee"])
        self._hip = (act["left_hip"], act["right_hip"])
        self._wheel = (act["left_wheel"], act["right_wheel"])

    def add(self, st: State, phase: int, cmd: Sequence[float], bottoms: tuple[float, float]) -> None:
        sim = self.sim
        xpos, f = sim._xpos, sim._actuator_force.tolist()
        wl, wr = sim._wheel_body
        b = sim._base
        (kl, kr), (hl, hr), (wlt, wrt) = self._knee, self._hip, self._wheel
        self.rows.append(
            (
                sim.data.time,  # time
                phase,  # phase
                xpos[b, 2],
                sim.base_vz,
                xpos[b, 0],  # body_height, body_vz, body_x
                st.pitch,  # pitch
                bottoms[0],
                bottoms[1],  # wheel_bottom
                xpos[wl, 0],
                xpos[wr, 0],  # axle_x
                st.q_hip[0],
                st.q_hip[1],  # hip_angle
                st.q_knee[0],
                st.q_knee[1],  # knee_angle
                st.dq_knee[0],
                st.dq_knee[1],  # knee_speed
                cmd[kl],
                cmd[kr],  # knee_torque_cmd
                f[kl],
                f[kr],  # knee_torque
                f[hl],
                f[hr],  # hip_torque
                f[wlt],
                f[wrt],  # wheel_torque
                st.wheel_force[0],
                st.wheel_force[1],  # ground_force
                sim.scene_force(),  # scene_force
            )
        )

    def trajectory(self, timestep: float) -> Trajectory:
        a = np.array(self.rows, dtype=float).reshape(-1, _ROW_WIDTH)
        cols: dict[str, Any] = {}
        i = 0
        for name, (_, width) in COLUMNS.items():
            cols[name] = a[:, i].copy() if width == 1 else a[:, i : i + width].copy()
            i += width
        cols["phase"] = cols["phase"].astype(int)
        return Trajectory(**cols, timestep=timestep)


def run(
    sim: Simulator,
    ctrl: Controller,
    duration: float,
    hook: Callable[[Controller, State], bool] | None = None,
    push_impulse: tuple[float, float] | None = None,
    on_step: Callable[[mujoco.MjData], None] | None = None,
) -> Trajectory:
    """Run the loop for up to ``duration`` s of simulated time.

    Args:
        hook: called every step before the controller; returns True to end the episode.
        push_impulse: ``(time s, impulse N·s)``: a horizontal push on the body over 10 ms.
        on_step: called with the MjData after each ``mj_step`` (one call per trajectory row).
    """
    m, d = sim.model, sim.data
    ctrl_in = d.ctrl  # the actuator inputs, written every step
    dt = m.opt.timestep
    n = int(round(duration / dt)) + 1
    rec = _Recorder(sim)
    push_steps = max(1, int(round(0.01 / dt)))
    k_push, push_f = -(10**9), 0.0
    if push_impulse is not None:
        k_push = int(round(push_impulse[0] / dt))
        push_f = push_impulse[1] / (push_steps * dt)
    fell, diverged = False, None
    demand = sim.drives.commanded  # the drives' demanded torques of the step (recorded)
    # The methods called every step, looked up once
    read, control, drive, mj_step = sim.read, ctrl.step, sim.drive, mujoco.mj_step
    wheel_bottoms, fault, record = sim.wheel_bottoms, sim.fault, rec.add
    for k in range(n):
        st = read()
        if hook is not None and hook(ctrl, st):
            break
        ctrl_in[:] = drive(control(st))
        if k_push <= k < k_push + push_steps:
            d.xfrc_applied[sim._base, 0] = push_f
        elif k == k_push + push_steps:
            d.xfrc_applied[sim._base, 0] = 0.0
        mj_step(m, d)
        if on_step is not None:
            on_step(d)
        bottoms = wheel_bottoms()
        diverged = fault(bottoms)
        if diverged is not None and d.time <= st.t:  # MuJoCo reset the data (bad qacc):
            break  # this state is not the robot's, keep it out of the trajectory
        record(st, ctrl.phase, demand, bottoms)
        if diverged is not None:
            break
        if abs(st.pitch) > FALL_PITCH:
            fell = True
            break
    tr = rec.trajectory(dt)
    tr.fell, tr.diverged = fell, diverged
    tr.weight = sim.spec.total_mass * sim.spec.gravity  # N, the simulated robot's
    tr.measured_weight = ctrl.weight.measured()  # N, what its controller measured standing
    tr.events = dict(ctrl.events)
    tr.predicted_apex = ctrl.predicted_apex
    tr.cut_share = ctrl.cut_share
    tr.push_rate_ratio = ctrl.apex_estimate.push_ratio()
    tr.apex_track = tuple(ctrl.apex_track)
    tr.scene = sim.scene.as_dict() if not sim.scene.flat else {}
    return tr


def stand(
    spec: RobotSpec,
    height: float,
    duration: float,
    push: float = 0.0,
    cfg: ControllerConfig = ControllerConfig(),
    speed: float = 0.0,
) -> Trajectory:
    """Balance at the stance length, squat smoothly to leg length ``height`` (m) and hold.

    ``push`` (N·s) is a horizontal impulse on the body at mid-time. With ``speed`` (m/s)
    the robot rolls: from ``settle_time`` it speeds up to ``speed`` along
    :func:`motion.speed_change` (the event ``speed_reached`` marks the end) while it squats.
    """
    sim = Simulator(spec)
    sim.reset(cfg.stance_length)
    ctrl = Controller(spec, cfg)
    started = False
    ramp = motion.speed_change(spec, 0.0, speed, cfg.settle_time)

    def hook(c: Controller, st: State) -> bool:
        nonlocal started
        if not started and st.t >= cfg.settle_time:
            c.set_height(height, st.t)
            if speed:
                c.wheels.set_speed(ramp)
            started = True
        return False

    tr = run(sim, ctrl, duration, hook, (duration / 2, push) if push else None)
    tr.events["squat_start"] = cfg.settle_time
    tr.events["squat_end"] = cfg.settle_time + cfg.squat_time
    if speed:
        tr.events["speed_reached"] = ramp.t_end
    return tr


def jump(
    spec: RobotSpec,
    plan: JumpPlan,
    cfg: ControllerConfig | None = None,
    timing: JumpTiming = JumpTiming(),
    on_step: Callable[[mujoco.MjData], None] | None = None,
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
    scene: Scene = FLAT,
    run_up: moving.RunUp | None = None,
) -> Trajectory:
    """One whole jump: settle, squat to the take-off posture, push, fly, land, balance again.

    Args:
        spec: the robot the controller (and the plan) was made for.
        plan: the jump (its profile, laws and controller config).
        cfg: the controller config, if not the plan's own (``plan.config``).
        timing: the sequencer's timing and thresholds (:mod:`sequencer`).
        on_step: called with the MjData after each physics step (e.g. to render).
        plant: the robot simulated, if not ``spec`` (the controller does not know it).
        disturbance: motor delay and sensor noise of the plant.
        scene: the steps and obstacles on the floor (:mod:`scene`).
        run_up: roll up to a speed first and push at a take-off point (:mod:`moving`).
    """
    cfg = plan.config if cfg is None else cfg
    return episode(spec, JumpSequencer(plan, cfg, timing, run_up), on_step, plant, disturbance, scene)


def episode(
    spec: RobotSpec,
    seq: JumpSequencer,
    on_step: Callable[[mujoco.MjData], None] | None = None,
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
    scene: Scene = FLAT,
) -> Trajectory:
    """The episode :func:`jump` runs, sequenced by ``seq`` (its plan, config and run-up)."""
    sim = Simulator(plant if plant is not None else spec, disturbance, scene)
    sim.reset(seq.cfg.stance_length, held=spec)
    ctrl = Controller(spec, seq.cfg)
    return run(sim, ctrl, seq.horizon, seq, on_step=on_step)


ROLL_AFTER_LANDING = 1.2  # s a rolling jump's episode goes on after `landed` (its speed after)
CALIBRATION_ROLL = 0.2  # s the flat-ground run rolls at constant speed before its push
ROLLING_TIMING = JumpTiming(settle_after_landed=ROLL_AFTER_LANDING)  # a rolling jump's episode


def jump_run(tr: Trajectory, seq: JumpSequencer | None = None) -> moving.JumpRun:
    """The push-to-apex distance, times and wheel path of a rolling jump's trajectory
    (:mod:`moving`); with its sequencer ``seq``, the odometry's scale and zero (the axle's
    true travel per metre of odometry between the speed's end and the push: a compliant
    tyre rolls on a radius a little short of its own, and creeps while it speeds up).

    Raises:
        InputError: the jump did not leave the ground.
    """
    flying = np.flatnonzero(tr.phase == FLIGHT)
    if "push_start" not in tr.events or "liftoff" not in tr.events or not len(flying):
        raise InputError(
            "the rolling jump did not leave the ground on flat ground; "
            "try a higher --height or a slower --speed"
        )
    i_push = int(np.searchsorted(tr.time, tr.events["push_start"]))
    i_apex = int(flying[np.argmax(np.min(tr.wheel_bottom[flying], axis=1))])
    i_end = int(flying[-1]) + 1
    axle = tr.axle_x.mean(axis=1)
    t0 = tr.events["push_start"]
    return moving.JumpRun(
        apex_distance=float(axle[i_apex] - axle[i_push]),
        push_time=tr.events["liftoff"] - t0,
        apex_time=float(tr.time[i_apex] - t0),
        travel=axle[i_push:i_end] - axle[i_push],
        bottom=np.min(tr.wheel_bottom[i_push:i_end], axis=1),
        **_odometry(tr, axle, i_push, seq),
        predicted_apex=tr.predicted_apex,
    )


def _odometry(tr: Trajectory, axle: np.ndarray, i_push: int, seq: JumpSequencer | None) -> dict[str, Any]:
    if seq is None or seq.run_up is None or seq.push_travel is None or seq.ramp_end_travel is None:
        return {}
    i_end = int(np.searchsorted(tr.time, seq.run_up.speed.t_end))
    rolled = seq.push_travel - seq.ramp_end_travel
    scale = float((axle[i_push] - axle[i_end]) / rolled) if rolled > 1e-3 else 1.0
    return {
        "odometry_scale": scale,
        "ramp_end_x": float(axle[i_end]),
        "ramp_end_travel": seq.ramp_end_travel,
        "push_speed": seq.push_speed,
    }


def run_up_speed(spec: RobotSpec, plan: JumpPlan, speed: float) -> motion.SpeedTrajectory:
    """The speed change of a rolling jump's run-up to ``speed`` (m/s), from the plan's
    ``settle_time``."""
    return motion.speed_change(spec, 0.0, speed, plan.config.settle_time)


def flat_run(spec: RobotSpec, plan: JumpPlan, speed: float) -> tuple[Trajectory, moving.JumpRun]:
    """The plan's rolling jump on flat ground at ``speed`` (m/s; the episode goes on
    :data:`ROLL_AFTER_LANDING` s after ``landed``), and its :func:`jump_run`."""
    return _on_flat_ground(
        spec, plan, moving.RunUp(run_up_speed(spec, plan, speed), roll_after=CALIBRATION_ROLL)
    )


def _on_flat_ground(
    spec: RobotSpec,
    plan: JumpPlan,
    run_up: moving.RunUp,
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
) -> tuple[Trajectory, moving.JumpRun]:
    """The plan's rolling jump along ``run_up`` on flat ground (flown by ``plant``) and its
    :func:`jump_run` (InputError if it did not lift off)."""
    seq = JumpSequencer(plan, plan.config, ROLLING_TIMING, run_up)
    tr = episode(spec, seq, plant=plant, disturbance=disturbance)
    return tr, jump_run(tr, seq)


def pushed_at(
    plan: JumpPlan, ramp: motion.SpeedTrajectory, run: moving.JumpRun, push_x: float
) -> moving.RunUp:
    """The run-up along ``ramp`` that pushes when the axle reaches ``push_x`` (m) on the path
    ``run`` was measured on (its odometry, the lead its push speed and apex time give).

    Raises:
        InputError: the point is too close for the run-up (:func:`moving.check_run_up`).
    """
    cfg = plan.config
    return moving.check_run_up(
        moving.RunUp(ramp, run.odometry_at(push_x), speed_lead=run.apex_time, lead_speed=run.push_speed),
        cfg.settle_time,
        cfg.squat_time,
        cfg.hold_time,
    )


def flat_run_at(
    spec: RobotSpec,
    plan: JumpPlan,
    speed: float,
    run: moving.JumpRun,
    push_x: float,
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
) -> tuple[moving.JumpRun, float]:
    """The :func:`jump_run` of the plan's rolling jump on flat ground at ``speed`` (m/s) with
    the run-up a jump pushed at ``push_x`` (m, planned on ``run``) flies
    (:func:`pushed_at`): up to the feature, the same episode as that jump's; flown by
    ``plant`` (``spec`` by default) with ``disturbance``. Returns (that run, the axle's x m
    at its push start)."""
    run_up = pushed_at(plan, run_up_speed(spec, plan, speed), run, push_x)
    tr, flown = _on_flat_ground(spec, plan, run_up, plant, disturbance)
    i_push = int(np.searchsorted(tr.time, tr.events["push_start"]))
    return flown, float(tr.axle_x[i_push].mean())


def robot_paths(
    spec: RobotSpec,
    plan: JumpPlan,
    speed: float,
    run: moving.JumpRun,
    push_x: float,
    robots: Sequence[tuple[RobotSpec, Disturbance]],
) -> list[tuple[moving.JumpRun, float]]:
    """The flat-ground paths of ``robots`` (plants and disturbances) flying the jump that
    pushes at ``push_x`` (m, planned on the nominal ``run``), each with the offset (m) of its
    push start from that point (their drives and odometry trigger it elsewhere); a robot
    whose jump does not leave the ground is left out."""
    paths = []
    for plant, disturbance in robots:
        try:
            r, x = flat_run_at(spec, plan, speed, run, push_x, plant, disturbance)
        except InputError:
            continue
        paths.append((r, x - push_x))
    return paths


def rolling_jump(
    spec: RobotSpec,
    plan: JumpPlan,
    speed: float,
    scene: Scene = FLAT,
    crossing: moving.Crossing | None = None,
    timing: JumpTiming = JumpTiming(),
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
    on_step: Callable[[mujoco.MjData], None] | None = None,
    run: moving.JumpRun | None = None,
    roll_on: float | None = None,
) -> tuple[Trajectory, moving.JumpRun, moving.RunUp]:
    """A jump while rolling at ``speed`` (m/s), over ``crossing``'s feature of ``scene``;
    with ``roll_on`` (m/s), back to that speed from the touchdown (after a faster approach).

    The take-off point comes from the plan's own rolling jump on flat ground (the nominal
    robot ``spec``; ``run``, if given, e.g. a library's, instead of simulating it): its
    push-to-apex distance puts the apex at ``crossing.apex_x`` (:func:`moving.push_point`)
    unless the crossing names its take-off point. Without a crossing (and no ``run``),
    that flat-ground jump is the result. The episode goes on :data:`ROLL_AFTER_LANDING` s
    after ``landed``.

    Returns:
        (the trajectory, the flat-ground run it was planned on, the run-up used).

    Raises:
        InputError: the flat-ground jump did not lift off, or the edge is too close.
    """
    if crossing is not None and crossing.descent_delay:
        plan = replace(plan, descent_delay=crossing.descent_delay)
    timing = replace(timing, settle_after_landed=max(timing.settle_after_landed, ROLL_AFTER_LANDING))
    ramp = run_up_speed(spec, plan, speed)
    if run is None:
        flat, run_ = flat_run(spec, plan, speed)
        if crossing is None and plant is None and disturbance == Disturbance() and on_step is None:
            return flat, run_, moving.RunUp(ramp)
    else:
        run_ = run
    if crossing is None:
        run_up = moving.RunUp(ramp)
    else:
        run_up = pushed_at(plan, ramp, run_, moving.push_point(crossing, run_))
    if roll_on is not None and roll_on != speed:
        run_up = replace(run_up, roll_on=motion.speed_change(spec, speed, roll_on, 0.0))
    tr = jump(
        spec,
        plan,
        timing=timing,
        on_step=on_step,
        plant=plant,
        disturbance=disturbance,
        scene=scene,
        run_up=run_up,
    )
    return tr, run_, run_up
