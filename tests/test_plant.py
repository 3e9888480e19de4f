"""The plant seam: the MuJoCo plant is a Plant, its truth names every recorded column, and the
episode loop drives any plant (a pure-Python one here, with the real controller)."""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import pytest

from wheeljump import kinematics, recorder, robot, sim
from wheeljump.controller import Controller, ControllerConfig, State
from wheeljump.drive import DriveCommand
from wheeljump.jump_plan import stance_of
from wheeljump.mujoco_plant import MujocoPlant
from wheeljump.plant import Plant, Truth, new_truth
from wheeljump.scene import FLAT
from wheeljump.trajectory import COLUMNS

SPEC = robot.DEFAULT_ROBOT
ON_THE_FLOOR = 1e-9  # m: a reset wheel's lowest point is on the floor to within this


def test_the_mujoco_plant_is_a_plant():
    plant = MujocoPlant(SPEC)
    assert isinstance(plant, Plant)
    for name, member in vars(Plant).items():  # each method: callable, with the protocol's parameters
        if name.startswith("_") or not inspect.isfunction(member):
            continue
        assert callable(getattr(plant, name)), name
        if inspect.isfunction(getattr(MujocoPlant, name, None)):
            theirs = inspect.signature(getattr(MujocoPlant, name)).parameters
            assert list(theirs) == list(inspect.signature(member).parameters), name
    assert plant.timestep == SPEC.sim.timestep and plant.spec is SPEC and plant.scene is FLAT


@pytest.mark.parametrize("length", [0.2, 0.3, 0.4])
def test_a_reset_puts_the_wheels_on_the_floor_upright_at_rest(length):
    plant = MujocoPlant(SPEC)
    plant.reset(length)
    assert plant.time == 0.0
    assert max(abs(b) for b in plant.wheel_bottoms()) < ON_THE_FLOOR
    st = plant.read()
    assert st.pitch == pytest.approx(0.0, abs=1e-12) and plant.sensors.base_vz == 0.0
    assert kinematics.leg_length(SPEC, st.q_knee[0]) == pytest.approx(length, abs=1e-9)


def test_a_reset_in_another_robots_posture_still_stands_on_the_floor():
    longer = replace(SPEC, leg=replace(SPEC.leg, thigh_length=SPEC.leg.thigh_length * 1.02))
    plant = MujocoPlant(longer)
    plant.reset(0.3, held=SPEC)  # the nominal controller's posture on a robot with longer thighs
    assert max(abs(b) for b in plant.wheel_bottoms()) < ON_THE_FLOOR
    assert plant.read().q_knee[0] == pytest.approx(kinematics.inverse(SPEC, 0.3).q_knee, abs=1e-12)


def test_the_truth_names_every_column_the_recorder_takes_from_the_plant():
    from_plant = set(COLUMNS) - set(recorder.FROM_CONTROLLER)
    assert from_plant <= set(Truth._fields)
    assert set(recorder.TRUTH_FIELD) == from_plant
    plant = MujocoPlant(SPEC)
    plant.reset(0.3)
    plant.read()
    plant.drive([DriveCommand()] * 6)
    plant.step()
    assert plant.fault() is None
    truth = plant.truth()
    assert isinstance(truth, Truth) and truth.time == pytest.approx(SPEC.sim.timestep)
    for name in from_plant:
        value = getattr(truth, name)
        assert np.shape(value) == (() if COLUMNS[name][1] == 1 else (2,)), name


class PointMass:
    """A plant in a few lines of Python: a point mass on ideal joints and wheels.

    Every joint sits where its last drive command puts it; the body stays upright over the
    axles at the robot's weight on the wheels, and only a push moves it along x.
    """

    def __init__(self, spec: robot.RobotSpec) -> None:
        self.spec, self.scene, self.timestep = spec, FLAT, spec.sim.timestep
        self.time, self.x, self.vx, self.force = 0.0, 0.0, 0.0, 0.0  # s, m, m/s, N
        self.state = State()
        self.commands: Sequence[DriveCommand] = ()

    def reset(self, length: float, held: robot.RobotSpec | None = None) -> None:
        post = kinematics.inverse(held or self.spec, length)
        # the accelerometer of a body at rest on the floor: +g up
        standing = (0.0, 0.0, self.spec.gravity)
        self.state = State(q_hip=(post.q_hip,) * 2, q_knee=(post.q_knee,) * 2, imu_acceleration=standing)
        self.time, self.x, self.vx, self.force = 0.0, 0.0, 0.0, 0.0

    def read(self) -> State:
        self.state.t = self.time
        return self.state

    def drive(self, commands: Sequence[DriveCommand]) -> None:
        self.commands = commands

    def push(self, force: float) -> None:
        self.force = force

    def step(self) -> None:
        hip_l, knee_l, _, hip_r, knee_r, _ = (c.position for c in self.commands)
        self.state.q_hip, self.state.q_knee = (hip_l, hip_r), (knee_l, knee_r)
        ax = self.force / self.spec.total_mass  # m/s^2
        self.state.imu_acceleration = (ax, 0.0, self.spec.gravity)
        self.vx += ax * self.timestep
        self.x += self.vx * self.timestep
        self.time += self.timestep

    def fault(self) -> str | None:
        return None

    def truth(self) -> Truth:
        st, zeros = self.state, (0.0, 0.0)
        # time, body height, vz, x, pitch, wheel bottoms, axle x, hip, knee, knee speed,
        # knee command, knee, hip and wheel torques, ground force, scene force
        row = (self.time, 0.0, 0.0, self.x, 0.0, zeros, (self.x,) * 2, st.q_hip, st.q_knee, zeros)
        half_weight = 0.5 * self.spec.total_mass * self.spec.gravity  # N
        return new_truth((*row, zeros, zeros, zeros, zeros, (half_weight,) * 2, 0.0))


def test_the_loop_drives_any_plant_with_the_real_controller():
    plant = PointMass(SPEC)
    assert isinstance(plant, Plant)
    duration, impulse, cfg = 1.0, 2.0, ControllerConfig()  # s, N·s
    tr = sim.stand_on(plant, SPEC, 0.25, duration, push=impulse, cfg=cfg)
    assert not tr.fell and tr.diverged is None
    n = int(round(duration / SPEC.sim.timestep)) + 1
    assert len(tr.time) == n and tr.time[-1] == pytest.approx(duration + SPEC.sim.timestep)
    assert tr.timestep == SPEC.sim.timestep and tr.weight == pytest.approx(SPEC.total_mass * SPEC.gravity)
    # the controller squatted the joints from the stance to 0.25 m, the recorder kept them
    stance = stance_of(SPEC, cfg)
    assert tr.knee_angle[0, 0] == pytest.approx(kinematics.inverse(SPEC, stance).q_knee, abs=1e-3)
    assert tr.knee_angle[-1] == pytest.approx([kinematics.inverse(SPEC, 0.25).q_knee] * 2, abs=1e-3)
    # the push reached the plant: the body's speed after it is the impulse over the mass
    speed_after = (tr.body_x[-1] - tr.body_x[-2]) / SPEC.sim.timestep
    assert speed_after == pytest.approx(impulse / SPEC.total_mass, rel=1e-9)
    assert tr.axle_x[-1] == pytest.approx([tr.body_x[-1]] * 2)


def test_an_episode_ended_before_its_first_period_records_empty_columns():
    plant = PointMass(SPEC)
    plant.reset(0.3)
    tr = sim.run(plant, Controller(SPEC), 1.0, hook=lambda c, st: True)
    assert tr.time.shape == (0,) and tr.wheel_bottom.shape == (0, 2) and tr.phase.dtype.kind == "i"
