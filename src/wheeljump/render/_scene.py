"""The render look of the model (sky, light floor, darker links) and one recorded episode."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from wheeljump.scene import FLAT, Obstacle, Scene

if TYPE_CHECKING:
    import mujoco

    from wheeljump.controller import ControllerConfig, JumpPlan
    from wheeljump.robot import RobotSpec
    from wheeljump.trajectory import Trajectory

# Runs one episode, calling its argument with the MjData after every physics step
Episode = Callable[[Callable[["mujoco.MjData"], None]], "Trajectory"]

SKY_TOP = (1.0, 1.0, 1.0)  # rgb of the gradient sky, zenith
SKY_HORIZON = (0.90, 0.92, 0.95)  # rgb at and below the horizon
FLOOR_CHECKS = ((0.91, 0.91, 0.91), (0.87, 0.87, 0.87))  # rgb of the floor's two checks
FLOOR_CHECK_SIZE = 0.25  # m
FOVY = 25.0  # deg, vertical field of view of the framed side view: little perspective
LINK_RGBA = (0.42, 0.43, 0.48, 1.0)  # thigh and calf links: darker than the model's, to read
LINK_RADIUS = 0.011  # m, drawn thicker than the model's 8 mm (visual geoms, no mass)
STEP_RGBA = (0.50, 0.64, 0.44, 1.0)  # a step: sage green, apart from the floor, robot and path
OBSTACLE_RGBA = (0.66, 0.56, 0.46, 1.0)  # an obstacle: tan, duller than the orange wheel path
TERRAIN_SIDE_MARGIN = 0.1  # m a step or obstacle is drawn beyond the wheels' outer faces


def render_model(spec: RobotSpec, width: int, height: int, scene: Scene = FLAT) -> mujoco.MjModel:
    """The robot's model with the render look (sky, light floor) and a framebuffer of at least
    ``width`` x ``height`` pixels; same bodies, joints and ``qpos`` layout as :func:`model.build`.

    ``scene``'s steps and obstacles are its geoms ``terrain_<i>`` (:mod:`model`), drawn with
    the floor (group 2), in :data:`STEP_RGBA` or :data:`OBSTACLE_RGBA`, and only as wide as
    the robot's track plus :data:`TERRAIN_SIDE_MARGIN` (m) on each side, so that the side
    camera, however close, is never inside one.
    """
    import mujoco

    from wheeljump import model

    s = mujoco.MjSpec.from_string(model.mjcf(spec, scene=scene))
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
    half_width = spec.leg.hip_spacing / 2 + spec.wheel.width + TERRAIN_SIDE_MARGIN  # m
    for i, f in enumerate(scene.features):
        g = s.geom(f"{model.TERRAIN_PREFIX}{i}")
        g.group, g.size[1] = 2, half_width
        g.rgba = list(OBSTACLE_RGBA if isinstance(f, Obstacle) else STEP_RGBA)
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

    @property
    def scene(self) -> Scene:
        """The steps and obstacles the episode ran on (its trajectory's)."""
        from wheeljump import scene

        return scene.from_dict(self.trajectory.scene)


def record(
    spec: RobotSpec,
    plan: JumpPlan,
    cfg: ControllerConfig | None = None,
    episode: Episode | None = None,
) -> Recording:
    """Simulate one jump keeping the full state of every step.

    Args:
        spec, plan, cfg: the jump, as for :func:`sim.jump` (``cfg`` None: the plan's own).
        episode: runs the episode instead, calling its argument with the MjData after
            every physics step of the episode it returns (one call per trajectory row,
            none in a calibration run before it), e.g. a rolling jump onto a step:
            ``lambda on_step: crossing.jump_over(..., on_step=on_step)[0]``. Its trajectory's
            ``scene`` is the ground the recording is rendered on.
    """
    from wheeljump import sim

    rows: list[np.ndarray] = []

    def keep(d: mujoco.MjData) -> None:
        rows.append(d.qpos.copy())

    tr = sim.jump(spec, plan, cfg, on_step=keep) if episode is None else episode(keep)
    if len(rows) < len(tr.time):
        raise ValueError(f"the episode called on_step {len(rows)} times for {len(tr.time)} trajectory rows")
    n = len(tr.time)  # a diverged step's state (stepped, not recorded) is left out
    return Recording(tr, np.array(rows[:n]).reshape(n, -1))
