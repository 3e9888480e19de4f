"""wheeljump: make a wheeled-bipedal robot jump to exactly the height asked.

The names a script needs, in the order of the pipeline::

    import wheeljump as wj

    robot = wj.load_robot("my_robot.toml")  # or wj.DEFAULT_ROBOT
    plan = wj.wjbd_plan(robot, 0.3)  # the analytic W-JBD plan for 0.3 m
    trajectory = wj.jump(robot, plan)  # one MuJoCo episode
    print(wj.jump_metrics(trajectory, 0.3).height_error)

The spec, plans, metrics and trajectories are pure Python and load at once. The names
that need MuJoCo (:func:`jump`, :func:`stand`, and :func:`check_height`,
:func:`reachable_max` and :func:`resolve_plan`, which check a height against what the
simulated robot reaches), Optuna (:func:`optimize`, the library) or matplotlib
(:func:`plot_trajectory`) load their module on first use, so ``import wheeljump`` stays
light.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from wheeljump.controller import ControllerConfig, JumpPlan
from wheeljump.errors import InputError
from wheeljump.metrics import JumpMetrics, StandMetrics, jump_metrics, stand_metrics
from wheeljump.plans import BotpParams, botp_plan, load_plan, save_plan, velocity_plan, wjbd_plan
from wheeljump.robot import DEFAULT_ROBOT, Actuators, Body, Ground, Leg, RobotSpec, Sim, Wheel
from wheeljump.robot import load as load_robot
from wheeljump.trajectory import PHASE_NAMES, Trajectory

if TYPE_CHECKING:
    from wheeljump.botp import Result as BotpResult
    from wheeljump.botp import Settings as BotpSettings
    from wheeljump.botp import optimize
    from wheeljump.library import Library
    from wheeljump.library import build as build_library
    from wheeljump.library import load as load_library
    from wheeljump.planning import resolve as resolve_plan
    from wheeljump.reach import check_height, reachable_max
    from wheeljump.report import plot_trajectory
    from wheeljump.robustness import Perturbation
    from wheeljump.robustness import evaluate as robustness_replay
    from wheeljump.sim import Disturbance, jump, stand

__version__ = "0.1.0"

# name -> (module, attribute): imported on first access (PEP 562)
_LAZY: dict[str, tuple[str, str]] = {
    "jump": ("wheeljump.sim", "jump"),
    "stand": ("wheeljump.sim", "stand"),
    "Disturbance": ("wheeljump.sim", "Disturbance"),
    "optimize": ("wheeljump.botp", "optimize"),
    "BotpSettings": ("wheeljump.botp", "Settings"),
    "BotpResult": ("wheeljump.botp", "Result"),
    "Library": ("wheeljump.library", "Library"),
    "build_library": ("wheeljump.library", "build"),
    "load_library": ("wheeljump.library", "load"),
    "resolve_plan": ("wheeljump.planning", "resolve"),
    "check_height": ("wheeljump.reach", "check_height"),
    "reachable_max": ("wheeljump.reach", "reachable_max"),
    "Perturbation": ("wheeljump.robustness", "Perturbation"),
    "robustness_replay": ("wheeljump.robustness", "evaluate"),
    "plot_trajectory": ("wheeljump.report", "plot_trajectory"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'wheeljump' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "DEFAULT_ROBOT",
    "PHASE_NAMES",
    "Actuators",
    "Body",
    "BotpParams",
    "BotpResult",
    "BotpSettings",
    "ControllerConfig",
    "Disturbance",
    "Ground",
    "InputError",
    "JumpMetrics",
    "JumpPlan",
    "Leg",
    "Library",
    "Perturbation",
    "RobotSpec",
    "Sim",
    "StandMetrics",
    "Trajectory",
    "Wheel",
    "botp_plan",
    "build_library",
    "check_height",
    "jump",
    "jump_metrics",
    "load_library",
    "load_plan",
    "load_robot",
    "optimize",
    "plot_trajectory",
    "reachable_max",
    "resolve_plan",
    "robustness_replay",
    "save_plan",
    "stand",
    "stand_metrics",
    "velocity_plan",
    "wjbd_plan",
]
