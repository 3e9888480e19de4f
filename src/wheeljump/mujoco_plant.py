"""The MuJoCo model of a robot spec as a :class:`~wheeljump.plant.Plant`.

One control period is one physics step (``mj_step``). Actuators, sensors and bodies are
addressed by their model names. The drives run here, at the physics rate: the
controller's drive commands (:class:`~wheeljump.drive.DriveCommand`) go to the plant's
:class:`~wheeljump.drive.Drives`, which apply the plant spec's ``motor_delay`` (whole
physics steps) and run each joint's PD loop on the joint's current state, then the knee
slew limit, the torque limits, each joint group's torque-speed curve
(``Actuators.torque_speed``: the peak torque, derated linearly from the derating speed to
zero at the no-load speed in the direction of motion; braking torque stays available) and
the ``torque_time_constant`` lag. The truth's ``knee_torque_cmd`` is the drives' demanded
torque (after the slew limit, within the torque limit).

The simulated robot may differ from the robot the controller was made for: the plant is
built from its own spec (its masses, links, drives, delay and lag) and may add a
:class:`~wheeljump.plant.Disturbance` (seeded sensor noise, extra command delay steps).

Each step's ground truth (the recorded columns the controller does not give) is read from the
data by :class:`TruthReader`: the true poses, torques and contact forces, and the sensors' last
read without noise.

Faults are caught within the step they happen (:class:`FaultCheck`): a non-finite or
exploding state, runaway wheel penetration, or MuJoCo's bad-acceleration warning.
MuJoCo's own warning printer (stdout and a ``MUJOCO_LOG.TXT`` in the working directory)
is replaced, unless the host set one, by :data:`MUJOCO_WARNINGS`: the warnings are read
from ``MjData.warning`` and reported as the episode's fault.
"""

from __future__ import annotations

import functools
import math
import operator
from collections import deque
from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from wheeljump import kinematics, model
from wheeljump.controller import ACTUATORS, State
from wheeljump.drive import DriveCommand, for_robot
from wheeljump.plant import Disturbance, Truth, new_truth
from wheeljump.robot import RobotSpec
from wheeljump.scene import FLAT, Scene

MAX_SPEED = 500.0  # m/s or rad/s on any dof but the wheels: the simulation has diverged
MAX_WHEEL_SPEED = 5000.0  # rad/s: a wheel off the ground may spin up freely, not this fast
MAX_PENETRATION = 0.02  # m of wheel below the floor: runaway penetration
TOP_NORMAL = 0.9  # a scene contact whose normal is this close to vertical is on a top face

MUJOCO_WARNINGS: deque[str] = deque(maxlen=20)  # MuJoCo's last warning texts, newest last
if mujoco.get_mju_user_warning() is None:
    mujoco.set_mju_user_warning(MUJOCO_WARNINGS.append)

OnStep = Callable[[mujoco.MjData], None]  # called with the data after each physics step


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


def _left_right(adr: dict[str, int], name: str) -> Callable[[list[float]], tuple[float, float]]:
    """Reader of sensor ``name`` on both sides: sensordata list -> (left, right)."""
    return operator.itemgetter(adr[f"left_{name}"], adr[f"right_{name}"])


class Sensors:
    """The robot's sensors in a MuJoCo model, read by name into the controller's
    :class:`~wheeljump.controller.State` (with the disturbance's noise), and the two truths a
    robot has no sensor for, kept apart for :class:`TruthReader`: the body's vertical speed
    (``framelinvel``) and the wheels' contact forces (``touch``).

    Every reading comes from the physics step's forward pass, before its integration: the
    IMU's accelerometer (``base_accel``) and the drives' torques (``actuatorfrc``, what the
    motors applied over that step) describe the same instant as the encoders and the gyro."""

    def __init__(self, m: mujoco.MjModel, d: mujoco.MjData, disturbance: Disturbance) -> None:
        self.disturbance = disturbance
        noisy = disturbance.pitch_rate_noise > 0.0 or disturbance.accelerometer_noise > 0.0
        self._noise = np.random.default_rng(disturbance.seed) if noisy else None
        self.state = State()  # the last read, reused (the noise is added to it)
        self.base_vz = 0.0  # m/s, the true body vertical speed at the last read
        self.wheel_force = (0.0, 0.0)  # N, the true normal contact force on each wheel then
        self._data, self._sensordata = d, d.sensordata  # a view into the data's buffer
        #: sensor name -> its address in ``sensordata``
        self.address = {m.sensor(i).name: int(m.sensor_adr[i]) for i in range(m.nsensor)}
        s = self.address
        # (left, right) readers of the per-side sensors, for a sensordata list.
        self._hip_pos, self._hip_vel = _left_right(s, "hip_pos"), _left_right(s, "hip_vel")
        self._knee_pos, self._knee_vel = _left_right(s, "knee_pos"), _left_right(s, "knee_vel")
        self._wheel_pos, self._wheel_vel = _left_right(s, "wheel_pos"), _left_right(s, "wheel_vel")
        self._wheel_force = _left_right(s, "wheel_force")
        self._hip_torque, self._knee_torque = _left_right(s, "hip_torque"), _left_right(s, "knee_torque")
        self._accel = s["base_accel"]
        # Body orientation, pitch and yaw rate, vertical speed
        self._quat = s["base_quat"]
        self._gyro_pitch, self._gyro_yaw = s["base_gyro"] + 1, s["base_gyro"] + 2
        self._vz = s["base_linvel"] + 2

    def read(self) -> State:
        """The controller's view of the robot now."""
        st = self.state
        sd = self._sensordata.tolist()  # plain floats: cheaper than numpy scalars
        w, x, y, z = sd[self._quat : self._quat + 4]
        st.t = self._data.time
        st.pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
        st.yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        st.pitch_rate = sd[self._gyro_pitch]
        st.yaw_rate = sd[self._gyro_yaw]
        self.base_vz, self.wheel_force = sd[self._vz], self._wheel_force(sd)
        accel = (sd[self._accel], sd[self._accel + 1], sd[self._accel + 2])
        if self._noise is not None:
            dist, z = self.disturbance, self._noise.standard_normal(4).tolist()
            st.pitch_rate += dist.pitch_rate_noise * z[0]
            sigma = dist.accelerometer_noise
            accel = (accel[0] + sigma * z[1], accel[1] + sigma * z[2], accel[2] + sigma * z[3])
        st.q_hip, st.dq_hip = self._hip_pos(sd), self._hip_vel(sd)
        st.q_knee, st.dq_knee = self._knee_pos(sd), self._knee_vel(sd)
        st.q_wheel, st.dq_wheel = self._wheel_pos(sd), self._wheel_vel(sd)
        st.imu_acceleration = accel
        st.hip_torque, st.knee_torque = self._hip_torque(sd), self._knee_torque(sd)
        return st


class TruthReader:
    """The ground truth of a MuJoCo model's step, read by name from its data: the body's and
    the wheels' poses, the joints' torques (the drives' demanded and the actuators' own), the
    sensors' last read without noise, and the contact forces of the scene's sides and edges."""

    def __init__(
        self, m: mujoco.MjModel, d: mujoco.MjData, spec: RobotSpec, scene: Scene, sensors: Sensors
    ) -> None:
        self.model, self.data, self.sensors = m, d, sensors
        self._terrain = {m.geom(f"{model.TERRAIN_PREFIX}{i}").id for i in range(len(scene.features))}
        self._force6 = np.zeros(6)
        # Readers of an actuator list (ctrl order) -> (left, right) of a joint group
        self._knees, self._hips, self._wheels = (
            operator.itemgetter(m.actuator(f"left_{j}").id, m.actuator(f"right_{j}").id)
            for j in ("knee", "hip", "wheel")
        )
        # Views into the MjData buffers (they live as long as the data)
        self._xpos, self._xmat, self._actuator_force = d.xpos, d.xmat, d.actuator_force
        self._wheel_body = [m.body(f"{side}_wheel").id for side in model.SIDES]
        self._base = m.body("base").id
        self._wheel_radius, self._wheel_half_width = spec.wheel.radius, spec.wheel.width / 2  # m

    def read(self, commanded: Sequence[float], wheel_bottoms: tuple[float, float]) -> Truth:
        """The ground truth now, with the drives' ``commanded`` torques (N·m, ctrl order) and
        ``wheel_bottoms`` (m, as the fault check saw them)."""
        xpos, st, f = self._xpos, self.sensors.state, self._actuator_force.tolist()
        b, (wl, wr) = self._base, self._wheel_body
        return new_truth(
            (
                self.data.time,
                xpos[b, 2],  # body_height
                self.sensors.base_vz,  # body_vz
                xpos[b, 0],  # body_x
                st.pitch,
                wheel_bottoms,  # wheel_bottom
                (xpos[wl, 0], xpos[wr, 0]),  # axle_x
                st.q_hip,  # hip_angle
                st.q_knee,  # knee_angle
                st.dq_knee,  # knee_speed
                self._knees(commanded),  # knee_torque_cmd
                self._knees(f),  # knee_torque
                self._hips(f),  # hip_torque
                self._wheels(f),  # wheel_torque
                self.sensors.wheel_force,  # ground_force
                self.scene_force() if self._terrain else 0.0,  # scene_force
            )
        )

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


class MujocoPlant:
    """One MuJoCo model and data for a spec: a :class:`~wheeljump.plant.Plant`.

    Args:
        spec: the robot simulated.
        disturbance: sensor noise and extra command delay (none by default).
        scene: the steps and obstacles on the floor.
        on_step: called with the ``MjData`` after each physics step (a renderer's, a test's).
    """

    def __init__(
        self,
        spec: RobotSpec,
        disturbance: Disturbance = Disturbance(),
        scene: Scene = FLAT,
        on_step: OnStep | None = None,
    ) -> None:
        self.spec, self.disturbance, self.scene = spec, disturbance, scene
        self.model = model.build(spec, scene=scene)
        self.data = mujoco.MjData(self.model)
        m, d = self.model, self.data
        self.timestep = float(m.opt.timestep)  # s, one control period: one physics step
        self.sensors = Sensors(m, d, disturbance)
        self.read: Callable[[], State] = self.sensors.read  # the controller's view now
        names = tuple(m.actuator(i).name for i in range(m.nu))
        if names != ACTUATORS:  # the controller's commands are applied in this order
            raise ValueError(f"model actuators {names} are not the controller's {ACTUATORS}")
        self.actuator = {name: i for i, name in enumerate(names)}  # name -> ctrl index
        # Each actuator's joint: its sensors as readers of a sensordata list (actuator
        # "left_knee": "left_knee_pos", ...) and its dof as a reader of a qvel list
        s = self.sensors.address
        self._act_pos = operator.itemgetter(*(s[f"{name}_pos"] for name in names))
        self._act_vel = operator.itemgetter(*(s[f"{name}_vel"] for name in names))
        self._act_dof = operator.itemgetter(*(int(m.jnt_dofadr[m.actuator_trnid[i, 0]]) for i in range(m.nu)))
        # Each joint's drive with its group's torque-speed curve ("left_knee": the knee's)
        groups = [name.split("_", 1)[1] for name in names]
        self.drives = for_robot(spec, groups, disturbance.motor_delay_steps)
        self._no_envelope = not self.drives.derates  # drive() needs no joint speeds
        self.faults = FaultCheck(m, d)
        self.truth_reader = TruthReader(m, d, spec, scene, self.sensors)
        # The truth's readings now: m, each wheel's lowest point; N, on the scene's sides and edges
        self.wheel_bottoms: Callable[[], tuple[float, float]] = self.truth_reader.wheel_bottoms
        self.scene_force: Callable[[], float] = self.truth_reader.scene_force
        self._bottoms = (0.0, 0.0)  # m, the wheel bottoms of the last fault check
        # Views into the MjData buffers (they live as long as the data): read every step.
        self._ctrl, self._xfrc, self._sensordata, self._qvel = d.ctrl, d.xfrc_applied, d.sensordata, d.qvel
        self._base = m.body("base").id
        self.step: Callable[[], None] = functools.partial(mujoco.mj_step, m, d)  # one physics step
        if on_step is not None:
            mj_step = self.step

            def step_and_tell() -> None:
                mj_step()
                on_step(d)

            self.step = step_and_tell

    @property
    def time(self) -> float:
        """s, the simulation's clock."""
        return float(self.data.time)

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

    def drive(self, commands: Sequence[DriveCommand]) -> None:
        """Apply the drives' torques (N·m) for this physics step, from the commands sent now
        and the joints' latest measured state (their encoders: the joint sensors, as the
        controller reads them); the torque-speed envelope sees the joint speeds now."""
        sd = self._sensordata.tolist()
        q, dq = self._act_pos(sd), self._act_vel(sd)
        if self._no_envelope:
            self._ctrl[:] = self.drives.step(commands, q, dq)
        else:
            self._ctrl[:] = self.drives.step(commands, q, dq, self._act_dof(self._qvel.tolist()))

    def push(self, force: float) -> None:
        """Push the body's CoM along +x with ``force`` (N) from now until changed."""
        self._xfrc[self._base, 0] = force

    def fault(self) -> str | None:
        """Why the simulation can no longer be trusted (:class:`FaultCheck`), or None."""
        self._bottoms = bottoms = self.truth_reader.wheel_bottoms()
        return self.faults.check(bottoms)

    def truth(self) -> Truth:
        """The ground truth of the step just taken (:class:`TruthReader`; after :meth:`fault`,
        whose wheel bottoms it reports; the sensors' columns are the last read's, without
        noise)."""
        return self.truth_reader.read(self.drives.commanded, self._bottoms)
