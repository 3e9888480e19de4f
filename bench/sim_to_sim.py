"""Sim to sim: wheeljump's controller on Upkie's own simulator (upkie 13.1.0, PyBullet), beside MuJoCo.

    python bench/sim_to_sim.py      (needs the extra: pip install 'wheeljump[upkie]')
    python bench/sim_to_sim.py --robot tests/data/upkie.toml
    python bench/sim_to_sim.py --edge   (diagnostic: the stroke down to the floor itself)

The robot is ``tests/data/upkie_envelope.toml`` (``tests/data/upkie.toml`` with Upkie's hip
stops and its ankles' collision envelope; the spec imported from upkie_description's URDF
with ``wheeljump robot import`` stands as well, but its reachable range is 0: the importer's
knees lose all torque at the URDF's 28.8 rad/s, so there is no jump to plan for it). The same
controller runs on our MuJoCo model of the spec (:class:`~wheeljump.mujoco_plant.MujocoPlant`)
and on Upkie's env (:class:`~wheeljump.upkie_plant.UpkiePlant`, Upkie's URDF in PyBullet, at
:data:`FREQUENCY`):

- ``stand``: :data:`STAND_TIME` s at a leg length with a :data:`PUSH` N·s push at mid-time;
- ``jump``: one W-JBD jump planned by wheeljump at :data:`SHARE` of Upkie's reachable range
  (``reach.reachable_max``): clearance error (PyBullet's wheel bottoms on the Upkie plant),
  landed, max |pitch|, the failure;

each from the robot's own stance (``wheeljump robot show``'s), and for a robot without an
envelope from :data:`CLEAR_STANCE`, where the ankles' collision boxes clear the floor; a robot
whose reach is refused (``wheeljump robot check``'s line) stands only. On the Upkie plant
also ``non_wheel_contacts`` (periods at which a link but a tyre touched the floor),
``joint_stop_steps`` (periods with a hip or knee within 0.01 rad of its URDF stop) and
``clamped_commands`` (periods with a command beyond the env's bounds). ``floor_clearance``
is how far the lowest link but the tyres is above the tyres' bottom in the posture of each
stance and of the jump's squat (negative: the robot stands on it), on PyBullet and, for a
robot with an envelope, by :func:`wheeljump.envelope.floor_clearance`. A last, diagnostic jump
switches the ankles' floor collisions off in PyBullet (not Upkie's model: it separates the
ankles' part of a failure from the hips' stops), and a second one also moves the hips' stops
to :data:`WIDE_HIPS`; a third pairs the controller's momentum balance with the timing of the
env's accelerometer (:func:`imu_paired_with_its_period`). ``joint_stop_steps`` counts against
the URDF's stops throughout. Writes ``bench/results/sim_to_sim.json``.

``--edge`` (a diagnostic, not the robot's stroke): the stroke ends where the envelope touches
the floor with the body upright (``leg_range.FLOOR_CLEARANCE`` and ``STROKE_PITCH`` set to 0
in this process, the disk cache off so no result is kept under the spec's hash); writes
``bench/results/sim_to_sim_edge.json``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from wheeljump import (
    disk_cache,
    envelope,
    kinematics,
    leg_range,
    metrics,
    plans,
    reach,
    robot,
    sim,
    state_estimation,
    trajectory,
)
from wheeljump.commands import ACTUATORS
from wheeljump.controller import ControllerConfig
from wheeljump.files import write_json_atomic
from wheeljump.jump_plan import stance_of
from wheeljump.mujoco_plant import MujocoPlant
from wheeljump.plant import Plant
from wheeljump.sequencer import JumpSequencer
from wheeljump.upkie_plant import UpkiePlant

ROOT = Path(__file__).resolve().parents[1]
SPEC_FILE = ROOT / "tests" / "data" / "upkie_envelope.toml"
FREQUENCY = 1000.0  # Hz, the control and physics rate of both plants
STAND_TIME = 10.0  # s
PUSH = 0.7  # N·s, at mid-stand (1 N·s per 7.8 kg, as bench/real_robots.py, on 5.3 kg)
SHARE = 0.5  # of the reachable clearance range
CLEAR_STANCE = 0.30  # m: at this leg the ankle boxes clear the floor by 4 mm
DIAGNOSTIC = "upkie, ankle collisions off (diagnostic)"
WIDE_HIPS = 1.6  # rad, the hips' stops of the second diagnostic (the URDF's: 1.26)
DIAGNOSTIC_HIPS = f"upkie, ankle collisions off, hip stops at +-{WIDE_HIPS} rad (diagnostic)"
DIAGNOSTIC_IMU = "upkie, ankle collisions off, the IMU paired with its own period (diagnostic)"
ANKLE_LINKS = ("ankle_base", "ankle_plate", "ankle_mj5208_stator")  # each side's, URDF names


def where_it_failed(tr: trajectory.Trajectory) -> str | None:
    """The phase and time (s) of a fall or a fault."""
    if not (tr.fell or tr.diverged):
        return None
    phase = trajectory.PHASE_NAMES[int(tr.phase[-1])]
    return f"{'fell' if tr.fell else tr.diverged} in {phase} at t = {float(tr.time[-1]):.3f} s"


def counters(plant: Plant) -> dict[str, int]:
    if not isinstance(plant, UpkiePlant):
        return {}
    return {
        "non_wheel_contacts": plant.non_wheel_contacts,
        "joint_stop_steps": plant.joint_stop_steps,
        "clamped_commands": plant.clamped_commands,
    }


def stand_row(plant: Plant, spec: robot.RobotSpec, length: float) -> dict[str, Any]:
    t0 = time.perf_counter()
    cfg = ControllerConfig(stance_length=length)
    tr = sim.stand_on(plant, spec, length, STAND_TIME, PUSH, cfg)
    m = metrics.stand_metrics(tr, length, spec) if tr.time[-1] >= cfg.settle_time + cfg.squat_time else None
    return {
        "leg_length": length,
        "push": PUSH,
        "duration": float(tr.time[-1]),
        "fell": bool(tr.fell or tr.diverged is not None),
        "max_pitch": float(np.max(np.abs(tr.pitch))),
        "drift": None if m is None else m.drift,
        "failure": where_it_failed(tr),
        **counters(plant),
        "wall_time": time.perf_counter() - t0,
    }


def jump_row(plant: Plant, spec: robot.RobotSpec, height: float, stance: float) -> dict[str, Any]:
    t0 = time.perf_counter()
    plan = plans.wjbd_plan(spec, height, cfg=ControllerConfig(stance_length=stance))
    tr = sim.episode_on(plant, spec, JumpSequencer(plan, plan.config))
    m = metrics.jump_metrics(tr, height)
    return {
        "stance_length": stance,
        "height": height,
        "height_error": m.height_error,
        "wheel_clearance": m.wheel_clearance,
        "landed": m.landed,
        "max_pitch": float(np.max(np.abs(tr.pitch))),
        "events": dict(tr.events),
        "failure": m.failure or where_it_failed(tr),
        "min_hip_angle": float(tr.hip_angle.min()),
        "max_knee_angle": float(tr.knee_angle.max()),
        **counters(plant),
        "wall_time": time.perf_counter() - t0,
    }


def squat_length(spec: robot.RobotSpec, height: float, stance: float) -> float:
    """m, the leg at push start of the jump on MuJoCo (the W-JBD plan's squat)."""
    plan = plans.wjbd_plan(spec, height, cfg=ControllerConfig(stance_length=stance))
    tr = sim.jump(spec, plan)
    i = int(np.searchsorted(tr.time, tr.events["push_start"]))
    return kinematics.leg_length(spec, float(tr.knee_angle[i].mean()))


def ankles_off(plant: UpkiePlant) -> None:
    """Switch the floor collisions of the ankles' links off (a diagnostic, not Upkie's model)."""
    m = plant.model
    assert m is not None
    for side in ("left", "right"):
        for name in ANKLE_LINKS:
            plant._pybullet.setCollisionFilterPair(
                m.robot, m.floor, m.link[f"{side}_{name}"], -1, 0, physicsClientId=m.client
            )


def hips_widened(plant: UpkiePlant, limit: float) -> None:
    """Move the hips' stops to +-``limit`` (rad) in PyBullet and in the commands' bounds (the
    plant's and the env's own): a diagnostic, not Upkie's robot."""
    m = plant.model
    assert m is not None
    for i, name in enumerate(ACTUATORS):
        if name.endswith("_hip"):
            plant._pybullet.changeDynamics(
                m.robot,
                m.joint[name],
                jointLowerLimit=-limit,
                jointUpperLimit=limit,
                physicsClientId=m.client,
            )
            _, speed, torque = plant.servos.bounds[i]
            plant.servos.bounds[i] = ((-limit, limit), speed, torque)
            plant.env._min_action[name]["position"], plant.env._max_action[name]["position"] = -limit, limit


#: The plants each stance runs on, and what runs on each; every episode on a fresh plant
PLANTS = {
    "mujoco": ("stand", "jump"),
    "upkie": ("stand", "jump"),
    DIAGNOSTIC: ("jump",),
    DIAGNOSTIC_HIPS: ("jump",),
    DIAGNOSTIC_IMU: ("jump",),
}


@contextmanager
def imu_paired_with_its_period(active: bool) -> Iterator[None]:
    """A diagnostic of the controller's contact estimate, not Upkie's robot: while ``active``,
    the momentum balance (``state_estimation.ContactEstimator``) pairs the accelerometer read
    now with the momentum change into now. Upkie's PyBullet backend gives the IMU's
    acceleration as the backward difference of its velocity over the period just stepped, the
    same period as the encoders' velocity change; the estimator, made on MuJoCo's sensors (the
    acceleration at the period's start), pairs the last read's with it: at the push's first
    period the estimate drops below the lift-off threshold and the push and the flight
    alternate every period."""
    if not active:
        yield
        return
    est = state_estimation.ContactEstimator
    original = est.update

    def paired(self: Any, st: Any) -> bool:
        momentum = state_estimation.relative_momentum(self.masses, self.spec, st)
        last = self._last
        self._last = (st.t, self.total_mass * state_estimation.vertical_specific_force(st), momentum)
        if last is None or st.t <= last[0]:
            return self.on_ground
        self.ground_force = self._last[1] + (momentum - last[2]) / (st.t - last[0])
        self.force_time = st.t
        if self.loaded and self.ground_force < self.liftoff_force:
            self.loaded = False
        elif not self.loaded and self.ground_force > self.liftoff_force:
            self.loaded = True
        self._dwell(st.t)
        return self.on_ground

    est.update = paired
    try:
        yield
    finally:
        est.update = original


def make_plant(name: str, spec: robot.RobotSpec) -> Plant:
    """A fresh plant of :data:`PLANTS` (a new PyBullet client: no state from an earlier episode)."""
    if name == "mujoco":
        return MujocoPlant(spec)
    plant = UpkiePlant(spec, FREQUENCY)
    if name in (DIAGNOSTIC, DIAGNOSTIC_HIPS, DIAGNOSTIC_IMU):
        ankles_off(plant)
    if name == DIAGNOSTIC_HIPS:
        hips_widened(plant, WIDE_HIPS)
    return plant


def _cell(row: dict[str, Any]) -> str:
    if "height_error" in row:
        text = f"error {100 * row['height_error']:+.1f} %, {'landed' if row['landed'] else 'not landed'}"
    else:
        text = "fell" if row["fell"] else f"no fall, drift {row['drift']:.3f} m"
    text += f", max |pitch| {row['max_pitch']:.3f} rad"
    if "non_wheel_contacts" in row:
        text += (
            f", non-wheel contacts {row['non_wheel_contacts']}, stop steps {row['joint_stop_steps']}, "
            f"clamped {row['clamped_commands']}"
        )
    return text + (f" ({row['failure']})" if row["failure"] else "")


def edge_stroke() -> None:
    """The diagnostic of ``--edge``: the stroke down to where the envelope touches the floor,
    body upright; nothing computed under it is kept on disk."""
    os.environ[disk_cache.CACHE_DIR_ENV] = ""
    leg_range.FLOOR_CLEARANCE, leg_range.STROKE_PITCH = 0.0, 0.0
    leg_range.stroke.cache_clear()
    leg_range.cuts.cache_clear()


def floor_clearances(spec: robot.RobotSpec, stances: dict[str, float], height: float | None) -> dict:
    """Each stance's and its jump's squat's floor clearance (m), on PyBullet and by the model."""
    upkie = UpkiePlant(spec, FREQUENCY)
    out = {}
    for name, length in stances.items():
        legs = {"stance": length}
        if height is not None:
            legs["squat"] = squat_length(spec, height, length)
        row: dict[str, Any] = {"leg_length": length}
        for what, leg in legs.items():
            c, link = upkie.floor_clearance(leg)
            row[what] = c
            row[f"{what}_link"] = link
            if what == "squat":
                row["squat_length"] = leg
            if envelope.has_envelope(spec):
                model = envelope.floor_clearance(spec, leg)
                row[f"{what}_model"] = model.height
            print(
                f"{name}, {what} {leg:.3f} m: the lowest link but the tyres ({link}) is {1000 * c:+.1f} mm "
                "above the tyres on PyBullet"
                + (
                    f", {1000 * row[f'{what}_model']:+.1f} mm by the envelope"
                    if envelope.has_envelope(spec)
                    else ""
                ),
                flush=True,
            )
        out[name] = row
    upkie.close()
    return out


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    ap.add_argument("--robot", type=Path, default=SPEC_FILE, help="robot TOML (Upkie's masses and links)")
    ap.add_argument("--edge", action="store_true", help="diagnostic: the stroke down to the floor itself")
    args = ap.parse_args(argv)
    if args.edge:
        edge_stroke()
    t_start = time.perf_counter()
    spec_file = args.robot.resolve()
    spec = robot.load(spec_file)
    assert spec.sim.timestep * FREQUENCY == 1.0
    refused = reach.refusal(spec)
    top = None if refused else reach.reachable_max(spec)
    height = None if top is None else round(reach.LEAST_CLEARANCE + SHARE * (top - reach.LEAST_CLEARANCE), 3)
    own = stance_of(spec, ControllerConfig())
    stances = (
        {"own stance": own}
        if envelope.has_envelope(spec)
        else {"own stance": own, "clear stance": CLEAR_STANCE}
    )
    lo, hi = leg_range.stroke(spec)
    print(f"Upkie ({spec_file.name}): stroke {lo:.3f}-{hi:.3f} m, stance {own:.3f} m", flush=True)
    if leg_range.stroke_note(spec):
        print(f"  {leg_range.stroke_note(spec)}", flush=True)
    clearance = floor_clearances(spec, stances, height)
    if refused:
        print(f"no jump: {refused}", flush=True)
    else:
        print(f"reachable {reach.LEAST_CLEARANCE:.2f}-{top:.3f} m, jump {height:.3f} m", flush=True)
    rows = []
    for name, length in stances.items():
        for plant_name, tests in PLANTS.items():
            for test in tests:
                if test == "jump" and height is None:
                    continue
                plant = make_plant(plant_name, spec)
                try:
                    with imu_paired_with_its_period(plant_name == DIAGNOSTIC_IMU):
                        if test == "stand":
                            row = stand_row(plant, spec, length)
                            what = f"stand {STAND_TIME:g} s, push {PUSH} N·s"
                        else:
                            row = jump_row(plant, spec, height, length)
                            what = f"W-JBD {height:.3f} m"
                finally:
                    if isinstance(plant, UpkiePlant):
                        plant.close()
                rows.append({"stance": name, "plant": plant_name, "test": test, **row})
                print(f"  {name}, {plant_name}: {what}: {_cell(row)}", flush=True)
    out = {
        "command": "python bench/sim_to_sim.py"
        + (" --edge" if args.edge else "")
        + ("" if spec_file == SPEC_FILE else f" --robot {args.robot}"),
        "machine": f"{platform.node()}, Python {platform.python_version()}",
        "versions": {"upkie": _version("upkie"), "pybullet": _version("pybullet")},
        "spec": str(spec_file.relative_to(ROOT)) if spec_file.is_relative_to(ROOT) else str(spec_file),
        "frequency": FREQUENCY,
        "stroke": [lo, hi],
        "stroke_cut": leg_range.stroke_note(spec),
        "stroke_floor": {
            "floor_clearance": leg_range.FLOOR_CLEARANCE,
            "stroke_pitch": leg_range.STROKE_PITCH,
        },
        "jump_refused": refused,
        "reachable_max": top,
        "height": height,
        "floor_clearance": clearance,
        "rows": rows,
        "wall_time": time.perf_counter() - t_start,
    }
    path = args.out / ("sim_to_sim_edge.json" if args.edge else "sim_to_sim.json")
    write_json_atomic(path, out)
    print(f"\n{time.perf_counter() - t_start:.0f} s -> {path}")
    return out


def _version(package: str) -> str:
    from importlib.metadata import version

    return version(package)


if __name__ == "__main__":
    main()
