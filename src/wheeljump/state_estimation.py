"""The body's vertical velocity and the wheels' contact from what a robot measures. No MuJoCo.

A robot has no sensor for the body's world vertical velocity or for the wheels' ground
force; it has an IMU (orientation, gyro, accelerometer), joint encoders and its drives'
torques. The two estimators here read only those fields of a
:class:`~wheeljump.sensors.State`, once per control period, in the sagittal plane (roll
taken as zero; the gyro's pitch rate as the pitch's rate).

**Contact** (:class:`ContactEstimator`). The vertical ground force on both wheels is the
rate of the whole robot's vertical momentum plus its weight. The momentum is the body's
(the IMU's) plus each link's relative to the body, which the encoders and the gyro give
(:func:`relative_momentum`); its rate is the accelerometer's specific force times the total
mass plus the finite difference of the relative momentum over one period::

    F_ground = M * f_z + d/dt sum_i m_i * vz_i,rel

with ``f_z`` the specific force turned to the world's vertical by the pitch. An IMU away from
the body's CoM (``[body] imu_position``) also reads its offset's turning: the IMU's velocity
relative to the CoM (:func:`imu_offset_rate`) joins the relative momentum with the whole mass,
negated, so that its rate takes the turning's tangential and centripetal terms out. The finite
difference needs the next period's encoders, so the force is known one period late. Neither
the body's own specific force nor the knee torques tell flight from stance: tucking the
legs in flight pulls on the body as hard as the push does (up to 9 g on the default robot),
and the legs' static ground force the hip and knee torques give through the leg Jacobian
(:func:`leg_ground_forces`) then reaches several times the weight, for it ignores the legs'
inertia; the momentum balance reads zero in flight whatever the legs do. The static force
is the reading of the load the legs carry standing (:class:`StateEstimator`). The controller
reads the lift-off, the touchdown and a hop from the estimated force (:mod:`wheeljump.contact`,
its thresholds and dwell); here the force above :data:`LIFTOFF_WEIGHT_SHARE` of the weight
only tells the velocity filter that the wheels carry load (:attr:`ContactEstimator.loaded`).

**Vertical velocity** (:class:`VerticalVelocity`). With a wheel on the floor the body's
height is the wheel radius plus the axle-to-body extent of the legs, whose rate the encoders
and the gyro give (:func:`legs_vertical_velocity`); the accelerometer's vertical specific
force minus gravity, integrated, gives the same velocity with no reference. A
complementary filter blends them on the ground: the integrated accelerometer at high
frequency, the kinematics at low frequency, with one tunable, the time constant
:data:`VELOCITY_TIME_CONSTANT` (a Kalman filter would need noise models the robot spec does
not give). The kinematics is trusted at low frequency only because it errs in transients:
the contact's compliance (the wheel rises out of the soft floor as the push's force falls,
up to 0.1 m/s on the default robot in MuJoCo's contact, 4 % of its take-off speed) and a
wheel leaving the floor before the contact estimator knows. The accelerometer errs slowly:
a bias ``b`` integrated becomes a steady velocity error ``b * time_constant`` (0.01 m/s for
0.05 m/s^2 at 0.2 s), while 0.2 s averages the push's compliance transient (0.1 s) down
to a few tenths of a per cent of the take-off speed. While the estimated ground force is below
the lift-off share the kinematics are not used at all, so the flight starts from the
velocity of the last loaded instant and integrates the accelerometer alone.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Protocol

from wheeljump import kinematics
from wheeljump.robot import RobotSpec
from wheeljump.sensors import State

LIFTOFF_WEIGHT_SHARE = 0.25  # of the weight: a ground force below it is the wheels off the ground
VELOCITY_TIME_CONSTANT = 0.2  # s, the complementary filter's crossover (1 / (2 pi 0.8 Hz))
# m/s: the legs extending or folding faster than this (a push, a landing's stroke; a squat's
# minimum-jerk peak is 1.9 times its depth over its time, 0.4 m/s on the default robot) leave
# the velocity to the accelerometer alone
LEG_MOVING_SPEED = 0.5


def imu_offset_rate(spec: RobotSpec, st: State) -> float:
    """m/s, the IMU's vertical velocity relative to the body's CoM: its offset
    (``[body] imu_position``, body frame) turning with the pitch; 0 for an IMU at the CoM."""
    if spec.body.imu_position is None:
        return 0.0
    x, z = spec.body.imu_position  # m
    return (-math.cos(st.pitch) * x - math.sin(st.pitch) * z) * st.pitch_rate


def vertical_specific_force(st: State) -> float:
    """m/s^2, the accelerometer's specific force along the world's vertical (roll taken as 0):
    +g standing still, 0 in free fall."""
    ax, _, az = st.imu_acceleration
    return -math.sin(st.pitch) * ax + math.cos(st.pitch) * az


@dataclass(frozen=True)
class LinkMasses:
    """The masses (kg) a leg moves relative to the body, lumped at points along the leg, per side.

    ``thigh`` sits ``thigh_share`` of the way from the hip to the knee, ``knee`` at the knee,
    ``calf`` ``calf_share`` of the way from the knee to the axle, ``axle`` (axle and wheel)
    at the axle; ``total`` is the whole robot's, body included.
    """

    thigh: float
    thigh_share: float
    knee: float
    calf: float
    calf_share: float
    axle: float
    total: float

    @classmethod
    def of(cls, spec: RobotSpec) -> LinkMasses:
        """The lumping of the MuJoCo model of ``spec`` (:mod:`wheeljump.model`)."""
        lg = spec.leg
        return cls(
            thigh=lg.thigh_mass,
            thigh_share=0.0 if lg.thigh_com is None else lg.thigh_com / lg.thigh_length,
            knee=lg.knee_motor_mass,
            calf=lg.calf_mass,
            calf_share=1.0 if lg.calf_com is None else lg.calf_com / lg.calf_length,
            axle=spec.wheel.mass + spec.wheel.axle_mass,
            total=spec.total_mass,
        )


@functools.lru_cache(maxsize=16)
def link_masses(spec: RobotSpec) -> LinkMasses:
    """:meth:`LinkMasses.of` ``spec``, made once per robot (read every control period)."""
    return LinkMasses.of(spec)


@dataclass(frozen=True)
class LegRates:
    """World vertical velocities (m/s) of one leg's points relative to the body's origin (the IMU)."""

    hip: float
    knee: float
    axle: float


def leg_rates(spec: RobotSpec, st: State, side: int) -> LegRates:
    """The vertical velocities of leg ``side`` (0 left, 1 right) relative to the body's origin,
    from the encoders and the gyro (:func:`kinematics.forward`'s conventions)."""
    l1, l2 = spec.leg.thigh_length, spec.leg.calf_length
    bx, bz = kinematics.body_com_offset(spec)  # body origin from the hip, body frame
    pitch, rate = st.pitch, st.pitch_rate
    phi1, phi1_rate = pitch + st.q_hip[side], rate + st.dq_hip[side]
    phi2, phi2_rate = phi1 + st.q_knee[side], phi1_rate + st.dq_knee[side]
    # The hip sits at (-bx, -bz) in the body frame: world z = sin(pitch) bx - cos(pitch) bz
    hip = (math.cos(pitch) * bx + math.sin(pitch) * bz) * rate
    knee = hip + l1 * math.sin(phi1) * phi1_rate  # d/dt of -l1 cos(phi1)
    return LegRates(hip, knee, knee + l2 * math.sin(phi2) * phi2_rate)


def legs_vertical_velocity(spec: RobotSpec, st: State) -> float:
    """m/s, the body's vertical velocity if both wheels roll on level ground: minus each
    axle's velocity relative to the body, averaged over the legs."""
    return -0.5 * (leg_rates(spec, st, 0).axle + leg_rates(spec, st, 1).axle)


def relative_momentum(masses: LinkMasses, spec: RobotSpec, st: State) -> float:
    """kg m/s, the legs' vertical momentum relative to the body's origin (both sides)."""
    total = 0.0
    for side in (0, 1):
        r = leg_rates(spec, st, side)
        total += (
            masses.thigh * (r.hip + masses.thigh_share * (r.knee - r.hip))
            + masses.knee * r.knee
            + masses.calf * (r.knee + masses.calf_share * (r.axle - r.knee))
            + masses.axle * r.axle
        )
    return total


def leg_weight_torques(spec: RobotSpec, pitch: float, q_hip: float, q_knee: float) -> tuple[float, float]:
    """N·m, the weight of one leg's lumped masses (:class:`LinkMasses`) as generalized forces
    on its (hip, knee) joints, ``-m g dz/dq`` of each point: what its drives hold with the leg
    hanging in the air."""
    m, g = link_masses(spec), spec.gravity
    s1 = spec.leg.thigh_length * math.sin(pitch + q_hip)  # m, d(height)/d(angle) of the thigh
    s2 = spec.leg.calf_length * math.sin(pitch + q_hip + q_knee)  # ... and of the calf
    below_knee = m.calf * m.calf_share + m.axle  # kg, as far down the calf as the axle
    return -g * (
        (m.thigh * m.thigh_share + m.knee + m.calf + m.axle) * s1 + below_knee * s2
    ), -g * below_knee * s2


def leg_ground_forces(spec: RobotSpec, st: State) -> tuple[float, float]:
    """N, the vertical ground force on each wheel (left, right) that the leg's drives and its
    masses' weight balance, standing: by virtual work through the leg's Jacobian ``J`` of the
    axle over (hip, knee), ``tau + Q + J^T G = 0`` with ``tau`` the drives' torques and ``Q`` the
    legs' weight (:func:`leg_weight_torques`: a knee motor's weight is the hip's to hold, not
    the knee's). A static reading: it ignores the legs' inertia."""
    l1, l2 = spec.leg.thigh_length, spec.leg.calf_length
    out = []
    for side in (0, 1):
        phi1 = st.pitch + st.q_hip[side]
        phi2 = phi1 + st.q_knee[side]
        # d(axle)/d(q_hip, q_knee) of kinematics.forward (x forward, z up, from the hip)
        dx_hip, dx_knee = -l1 * math.cos(phi1) - l2 * math.cos(phi2), -l2 * math.cos(phi2)
        dz_hip, dz_knee = l1 * math.sin(phi1) + l2 * math.sin(phi2), l2 * math.sin(phi2)
        weight_hip, weight_knee = leg_weight_torques(spec, st.pitch, st.q_hip[side], st.q_knee[side])
        tau_hip, tau_knee = st.hip_torque[side] + weight_hip, st.knee_torque[side] + weight_knee
        det = dx_hip * dz_knee - dx_knee * dz_hip  # = -l1 l2 sin(q_knee): singular straight
        out.append((dx_knee * tau_hip - dx_hip * tau_knee) / det if det else 0.0)
    return out[0], out[1]


def legs_ground_force(spec: RobotSpec, st: State) -> float:
    """N, :func:`leg_ground_forces` summed over both legs."""
    return sum(leg_ground_forces(spec, st))


class ContactEstimator:
    """Both wheels' vertical ground force from the whole robot's vertical momentum balance
    (module docstring), one period late, and whether it carries load.

    Args:
        spec: the robot (its masses, links and weight ``total_mass * gravity``).
        liftoff_share: of the weight, the force below which the wheels carry no load.
    """

    def __init__(self, spec: RobotSpec, liftoff_share: float = LIFTOFF_WEIGHT_SHARE) -> None:
        self.spec, self.masses = spec, link_masses(spec)
        self.total_mass = self.masses.total  # kg, the mass the accelerometer's body pushes on
        weight = spec.total_mass * spec.gravity  # N
        self.liftoff_force = liftoff_share * weight  # N
        self.loaded = True  # the last known ground force is above the lift-off share (standing at first)
        self.ground_force = weight  # N, the estimate, one period late
        self.force_time: float | None = None  # s, the instant the estimate is of
        # t, M f_z, relative momentum, the IMU's speed relative to the CoM
        self._last: tuple[float, float, float, float] | None = None

    def update(self, st: State) -> float:
        """Read one period's sensors; the ground force estimate (N, of the previous read)."""
        momentum, offset = relative_momentum(self.masses, self.spec, st), imu_offset_rate(self.spec, st)
        last = self._last
        self._last = (st.t, self.total_mass * vertical_specific_force(st), momentum, offset)
        if last is None or st.t <= last[0]:
            return self.ground_force
        t0, force_from_imu, momentum0, offset0 = last
        self.ground_force = force_from_imu + (momentum - momentum0) / (st.t - t0)
        if self.spec.body.imu_position is not None:  # the IMU's turning about the CoM taken out
            self.ground_force -= self.total_mass * (offset - offset0) / (st.t - t0)
        self.force_time = t0
        self.loaded = self.ground_force >= self.liftoff_force
        return self.ground_force


class VerticalVelocity:
    """The body's world vertical velocity (m/s): a complementary filter of the integrated
    accelerometer and the legs' kinematics on the ground, the accelerometer alone off it
    (module docstring).

    Args:
        spec: the robot (its links, gravity).
        time_constant: s, the filter's crossover: the kinematics' weight per second.
    """

    def __init__(self, spec: RobotSpec, time_constant: float = VELOCITY_TIME_CONSTANT) -> None:
        self.spec, self.time_constant = spec, time_constant
        self.velocity = 0.0  # m/s, the estimate
        # t, the IMU's vertical acceleration (m/s^2), its speed relative to the CoM (m/s)
        self._last: tuple[float, float, float] | None = None

    def update(self, st: State, wheels_loaded: bool) -> float:
        """The estimate after one period's sensors; ``wheels_loaded``: a wheel carries load
        (:attr:`ContactEstimator.loaded`), so the legs' kinematics hold."""
        acceleration = vertical_specific_force(st) - self.spec.gravity
        offset = imu_offset_rate(self.spec, st)
        last, self._last = self._last, (st.t, acceleration, offset)
        if last is None:  # the first reading: the legs', if they stand
            self.velocity = legs_vertical_velocity(self.spec, st) if wheels_loaded else 0.0
            return self.velocity
        dt = st.t - last[0]
        if dt <= 0.0:
            return self.velocity
        # The accelerometer's reading of the last period moved the velocity to this one's
        self.velocity += last[1] * dt
        if self.spec.body.imu_position is not None:  # the IMU's, less its turning about the CoM
            self.velocity -= offset - last[2]
        legs = legs_vertical_velocity(self.spec, st)
        if wheels_loaded and abs(legs) < LEG_MOVING_SPEED:
            gain = min(1.0, dt / self.time_constant)
            self.velocity += gain * (legs - self.velocity)
        return self.velocity


@dataclass(frozen=True, slots=True)
class Estimate:
    """The controller's estimates of what a robot has no sensor for, at one control step."""

    body_vz: float = 0.0  # m/s, the body's CoM's vertical velocity in the world
    wheel_force: tuple[float, float] = (0.0, 0.0)  # N, each wheel's vertical ground force
    force_age: float = 0.0  # s, how long before the sensors' instant the forces are of
    # N, each leg's static ground force (leg_ground_forces): what its wheel presses while the
    # leg's drives hold it stiff (the stance), not through a compliant landing's impact
    leg_loads: tuple[float, float] = (0.0, 0.0)

    @property
    def legs_load(self) -> float:
        """N, both legs' static ground force: the weight, standing."""
        return self.leg_loads[0] + self.leg_loads[1]


class Estimator(Protocol):
    """What the controller asks of its estimator (:class:`StateEstimator` is one)."""

    estimate: Estimate  # the last one

    def update(self, st: State) -> Estimate:
        """The estimate after one period's sensors ``st``."""
        ...

    def weigh(self, weight: float) -> None:
        """Take the robot's ``weight`` (N) as measured standing (the spec's masses otherwise)."""
        ...


class StateEstimator:
    """The body's vertical velocity and each wheel's ground force from one period's sensors.

    The ground force on both wheels is :class:`ContactEstimator`'s (one period late), shared
    between the wheels as the legs' static ground forces are (:func:`leg_ground_forces`, evenly
    while neither is positive). Those static forces are the estimate's too: while the legs'
    drives hold them stiff (the stance) they are what the wheels press, and they tell the
    ground's push from any other force on the robot (a hand lifting it, a tether), which the
    momentum balance cannot: hanging in the air the drives hold only the legs' weight. Through a
    compliant landing they miss the impact (the drive's torque answers it later). The velocity
    is :class:`VerticalVelocity`'s, the legs' kinematics trusted while the ground force is above
    the lift-off share of the weight.
    """

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        self.contact = ContactEstimator(spec)
        self.velocity = VerticalVelocity(spec)
        half = 0.5 * spec.total_mass * spec.gravity  # N
        self.estimate = Estimate(0.0, (half, half), 0.0, (half, half))  # the last one (standing at first)

    def update(self, st: State) -> Estimate:
        """The estimate after one period's sensors ``st``."""
        self.contact.update(st)
        loads = leg_ground_forces(self.spec, st)
        body_vz = self.velocity.update(st, self.contact.loaded)
        left, right = (max(f, 0.0) for f in loads)
        share = left / (left + right) if left + right > 0.0 else 0.5
        total = self.contact.ground_force
        age = 0.0 if self.contact.force_time is None else st.t - self.contact.force_time
        self.estimate = Estimate(body_vz, (share * total, (1.0 - share) * total), age, loads)
        return self.estimate

    def weigh(self, weight: float) -> None:
        """The momentum balance on the robot's mass as weighed standing: a body heavier or
        lighter than the spec's (a payload, a battery) pushes on the accelerometer with its own
        mass, which the spec's would misread as a ground force whenever the legs move it."""
        self.contact.total_mass = weight / self.spec.gravity


__all__ = [
    "LEG_MOVING_SPEED",
    "LIFTOFF_WEIGHT_SHARE",
    "VELOCITY_TIME_CONSTANT",
    "ContactEstimator",
    "Estimate",
    "Estimator",
    "LegRates",
    "LinkMasses",
    "VerticalVelocity",
    "StateEstimator",
    "legs_ground_force",
    "leg_ground_forces",
    "leg_rates",
    "leg_weight_torques",
    "imu_offset_rate",
    "link_masses",
    "legs_vertical_velocity",
    "relative_momentum",
    "vertical_specific_force",
]
