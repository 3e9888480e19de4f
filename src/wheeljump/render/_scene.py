"""The render look of the model (sky, light floor, darker links) and one recorded episode."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import mujoco

    from wheeljump.controller import ControllerConfig, JumpPlan
    from wheeljump.robot import RobotSpec
    from wheeljump.trajectory import Trajectory

SKY_TOP = (1.0, 1.0, 1.0)  # rgb of the gradient sky, zenith
SKY_HORIZON = (0.90, 0.92, 0.95)  # rgb at and below the horizon
FLOOR_CHECKS = ((0.91, 0.91, 0.91), (0.87, 0.87, 0.87))  # rgb of the floor's two checks
FLOOR_CHECK_SIZE = 0.25  # m
FOVY = 25.0  # deg, vertical field of view of the framed side view: little perspective
LINK_RGBA = (0.42, 0.43, 0.48, 1.0)  # thigh and calf links: darker than the model's, to read
LINK_RADIUS = 0.011  # m, drawn thicker than the model's 8 mm (visual geoms, no mass)


def render_model(spec: RobotSpec, width: int, height: int) -> mujoco.MjModel:
    """The robot's model with the render look (sky, light floor) and a framebuffer of at least
    ``width`` x ``height`` pixels; same bodies, joints and ``qpos`` layout as :func:`model.build`."""
    import mujoco

    from wheeljump import model

    s = mujoco.MjSpec.from_string(model.mjcf(spec))
    s.visual.global_.offwidth = max(int(s.visual.global_.offwidth), width)
    s.visual.global_.offheight = max(int(s.visual.global_.offheight), height)
    s.add_texture(
        name="render_sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=list(SKY_TOP),
        rgb2=list(SKY_HORIZON),
        width=256,
        height=256,
    )
    grid = s.texture("grid")
    grid.rgb1, grid.rgb2 = list(FLOOR_CHECKS[0]), list(FLOOR_CHECKS[1])
    floor = s.geom("floor")
    mat = s.material("grid")
    mat.reflectance = 0.0
    mat.texrepeat = [2 * floor.size[0] / (2 * FLOOR_CHECK_SIZE)] * 2  # a texture holds 2x2 checks
    s.visual.global_.fovy = FOVY
    floor.group = 2  # apart from the robot's group-0 geoms: hideable on its own
    for side in model.SIDES:
        for link in ("thigh", "calf"):
            g = s.geom(f"{side}_{link}_link")
            g.rgba, g.size[0] = list(LINK_RGBA), LINK_RADIUS
    s.visual.headlight.ambient = [0.35, 0.35, 0.35]
    return s.compile()


@dataclass
class Recording:
    """One simulated jump: its Trajectory and the ``qpos`` after every physics step.

    ``qpos[k]`` is the state at ``trajectory.time[k]`` (one row per step).
    """

    trajectory: Trajectory
    qpos: np.ndarray  # (steps, nq)

    @property
    def time(self) -> np.ndarray:
        """s, one per row of ``qpos``."""
        return self.trajectory.time


def record(spec: RobotSpec, plan: JumpPlan, cfg: ControllerConfig | None = None) -> Recording:
    """Simulate one jump (:func:`sim.jump`) keeping the full state of every step."""
    from wheeljump import sim

    rows: list[np.ndarray] = []
    tr = sim.jump(spec, plan, cfg, on_step=lambda d: rows.append(d.qpos.copy()))
    return Recording(tr, np.array(rows).reshape(len(rows), -1))
