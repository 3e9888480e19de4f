"""Episodes on any plant: the control loop and the episodes it runs (stand, jump).

:func:`run` drives a :class:`~wheeljump.plant.Plant` with a
:class:`~wheeljump.controller.Controller`, one control period at a time, and records
each period (:mod:`recorder`): the rows hold the columns of
:data:`wheeljump.trajectory.COLUMNS`. The plant's fault check ends the episode within the
period a fault happens, with ``Trajectory.diverged`` set to its reason; a body pitched
beyond :data:`FALL_PITCH` ends it as a fall.

:func:`jump` flies a plan with the plan's own controller config and the
:class:`~wheeljump.sequencer.JumpSequencer` (squat, push, landed, horizon); :func:`stand`
balances and squats. Both run on the MuJoCo plant
(:class:`~wheeljump.mujoco_plant.MujocoPlant`); :func:`episode_on` and :func:`stand_on`
run the same episodes on any plant.

The simulated robot (the *plant*) may differ from the robot the controller was made for:
:func:`jump` takes an optional ``plant`` spec (the MuJoCo model and the drives are built
from it, with its delay and lag; the controller from the nominal ``spec``) and a
:class:`~wheeljump.plant.Disturbance` (seeded sensor noise, and extra command delay
steps), for robustness studies (:mod:`robustness`). Without them an episode is exactly the
nominal one. The rolling jumps are :mod:`rolling`'s.
"""

from __future__ import annotations

from collections.abc import Callable

from wheeljump import motion, moving
from wheeljump.controller import Controller, ControllerConfig, JumpPlan, State
from wheeljump.mujoco_plant import MujocoPlant, OnStep
from wheeljump.plant import Disturbance, Plant
from wheeljump.recorder import Recorder
from wheeljump.robot import RobotSpec
from wheeljump.scene import FLAT, Scene
from wheeljump.sequencer import JumpSequencer, JumpTiming
from wheeljump.trajectory import Trajectory

FALL_PITCH = 0.8  # rad: beyond this the robot has fallen
PUSH_TIME = 0.01  # s an external push (run's push_impulse) acts over


def run(
    plant: Plant,
    ctrl: Controller,
    duration: float,
    hook: Callable[[Controller, State], bool] | None = None,
    push_impulse: tuple[float, float] | None = None,
) -> Trajectory:
    """Run the loop for up to ``duration`` s of the plant's time.

    Args:
        plant: the robot driven (reset to its start posture already).
        ctrl: its controller.
        hook: called every period before the controller; returns True to end the episode.
        push_impulse: ``(time s, impulse N·s)``: a horizontal push on the body over
            :data:`PUSH_TIME`.
    """
    dt = plant.timestep
    n = int(round(duration / dt)) + 1
    rec = Recorder(plant)
    push_steps = max(1, int(round(PUSH_TIME / dt)))
    k_push, push_f = -(10**9), 0.0
    if push_impulse is not None:
        k_push = int(round(push_impulse[0] / dt))
        push_f = push_impulse[1] / (push_steps * dt)
    fell, diverged = False, None
    # The methods called every period, looked up once
    read, control, drive, step, fault = plant.read, ctrl.step, plant.drive, plant.step, plant.fault
    record = rec.add
    for k in range(n):
        st = read()
        if hook is not None and hook(ctrl, st):
            break
        drive(control(st))
        if k_push <= k < k_push + push_steps:
            plant.push(push_f)
        elif k == k_push + push_steps:
            plant.push(0.0)
        step()
        diverged = fault()
        if diverged is not None and plant.time <= st.t:  # the plant reset itself (MuJoCo on a bad
            break  # qacc): this state is not the robot's, keep it out of the trajectory
        record(ctrl.phase, ctrl.estimate)
        if diverged is not None:
            break
        if abs(st.pitch) > FALL_PITCH:
            fell = True
            break
    tr = rec.trajectory()
    tr.fell, tr.diverged = fell, diverged
    tr.measured_weight = ctrl.weight.measured()  # N, what its controller measured standing
    tr.events = dict(ctrl.events)
    tr.predicted_apex = ctrl.predicted_apex
    tr.cut_share = ctrl.cut_share
    tr.push_rate_ratio = ctrl.apex_estimate.push_ratio()
    tr.apex_track = tuple(ctrl.apex_track)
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
    return stand_on(MujocoPlant(spec), spec, height, duration, push, cfg, speed)


def stand_on(
    plant: Plant,
    spec: RobotSpec,
    height: float,
    duration: float,
    push: float = 0.0,
    cfg: ControllerConfig = ControllerConfig(),
    speed: float = 0.0,
) -> Trajectory:
    """:func:`stand` on ``plant``, driven by the controller of ``spec``."""
    ctrl = Controller(spec, cfg)
    plant.reset(ctrl.stance_length, held=spec)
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

    tr = run(plant, ctrl, duration, hook, (duration / 2, push) if push else None)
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
    on_step: OnStep | None = None,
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
    on_step: OnStep | None = None,
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
    scene: Scene = FLAT,
) -> Trajectory:
    """The episode :func:`jump` runs, sequenced by ``seq`` (its plan, config and run-up), on
    the MuJoCo plant of ``plant`` (by default ``spec``) with ``disturbance`` in ``scene``."""
    simulated = MujocoPlant(plant if plant is not None else spec, disturbance, scene, on_step)
    return episode_on(simulated, spec, seq)


def episode_on(plant: Plant, spec: RobotSpec, seq: JumpSequencer) -> Trajectory:
    """The episode sequenced by ``seq`` on ``plant``, driven by the controller of ``spec``:
    started in the posture that controller holds at the stance length."""
    ctrl = Controller(spec, seq.cfg)
    plant.reset(ctrl.stance_length, held=spec)
    return run(plant, ctrl, seq.horizon, seq)
