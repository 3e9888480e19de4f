"""The robot's reachable clearance range, as the simulated robot reaches it.

The W-JBD model's top (:func:`plans.reachable_max`: full knee torque from the deepest
squat until lift-off) leaves out what the highest pushes lose: the body pitches in a push
that long and that hard, and the flight loses height to it and to the wheels' swing. On
the paper's robot the model says 1.064 m and the simulated robot reaches 0.707 m with
that push; on Upkie 0.250 m against 0.187 m. So the range every command checks a
height against is capped by one simulation of that very push (the same controller, the
robot's own drives), cached per robot.
"""

from __future__ import annotations

import math

from wheeljump import metrics, plans, profiles, sim
from wheeljump.controller import ControllerConfig, JumpPlan
from wheeljump.robot import RobotSpec

_SIMULATED: dict[str, float] = {}


def top_push_plan(spec: RobotSpec, cfg: ControllerConfig = ControllerConfig()) -> JumpPlan:
    """The model's highest jump, the one :func:`wjbd.max_clearance` predicts: full knee
    torque from the deepest squat (``min_length``) until lift-off, tucked back to it in
    flight."""
    deepest = spec.leg.min_length
    return JumpPlan(
        deepest, deepest, deepest, profiles.Velocity(math.inf, spec.actuators.knee_torque_limit), config=cfg
    )


def simulated_max(spec: RobotSpec) -> float:
    """Wheel clearance (m) of :func:`top_push_plan` flown in simulation, rounded down to mm
    (0 when it does not lift off; ``inf`` when the simulation fails before the apex, so the
    model's range stands and the jump asked for reports that fault; a fault in the landing,
    which a push this hard can cause, leaves the clearance measured). One episode per robot,
    cached."""
    key = spec.hash()
    if key not in _SIMULATED:
        tr = sim.jump(spec, top_push_plan(spec))
        if tr.diverged is not None and "apex" not in tr.events:
            _SIMULATED[key] = math.inf
        else:
            clearance = metrics.jump_metrics(tr, plans.LEAST_CLEARANCE).wheel_clearance
            _SIMULATED[key] = math.floor(max(clearance, 0.0) * 1000) / 1000
    return _SIMULATED[key]


def reachable_max(spec: RobotSpec) -> float:
    """Highest clearance (m) a command accepts for ``spec``: the W-JBD model's top, or the
    simulated robot's where that is lower."""
    return min(plans.reachable_max(spec), simulated_max(spec))


def check_height(spec: RobotSpec, height: float) -> float:
    """Validate a desired wheel clearance (m) against :func:`reachable_max`'s range; a value
    outside the model's range is refused before any simulation."""
    plans.check_height(spec, height)
    return plans.check_height(spec, height, top=reachable_max(spec))
