"""The OpenGL backend (EGL, else OSMesa, or ``MUJOCO_GL``) and the offscreen context
that renders one model with it.
"""

from __future__ import annotations

import functools
import importlib
import os
import subprocess
import sys
from typing import TYPE_CHECKING

import numpy as np

from wheeljump.errors import InputError

if TYPE_CHECKING:
    import mujoco


GL_BACKENDS = ("egl", "osmesa", "glfw")


class BackendError(InputError):
    """No OpenGL backend can render offscreen on this machine."""


def _probe(backend: str) -> bool:
    """True if a ``backend`` GL context can be made current (tried in a child process).

    A child, because PyOpenGL binds its platform once per process: a failed EGL
    attempt here would leave no way to fall back to OSMesa.
    """
    code = f"from mujoco.{backend} import GLContext as C\nc = C(16, 16)\nc.make_current()\nc.free()\n"
    env = {**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
    try:
        res = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, timeout=120, check=False
        )
    except (OSError, subprocess.TimeoutExpired):
        return False
    return res.returncode == 0


@functools.cache
def gl_backend() -> str:
    """The OpenGL backend used for rendering: ``MUJOCO_GL`` if set, else EGL, else OSMesa.

    Sets ``MUJOCO_GL`` to the choice when it was unset (so a later first import of
    ``mujoco`` agrees).

    Raises:
        BackendError: neither EGL nor OSMesa works (the message says what to install).
    """
    import ctypes.util

    name = os.environ.get("MUJOCO_GL", "").strip().lower()
    if name:
        if name not in GL_BACKENDS:
            raise BackendError(
                f"MUJOCO_GL={name!r} cannot render offscreen; use one of "
                f"{', '.join(GL_BACKENDS)} or leave it unset"
            )
        return name
    libs = {"egl": "EGL", "osmesa": "OSMesa"}
    for backend in ("egl", "osmesa"):
        if ctypes.util.find_library(libs[backend]) and _probe(backend):
            os.environ["MUJOCO_GL"] = backend
            return backend
    raise BackendError(
        "no headless OpenGL for rendering: install libegl1 and libgl1-mesa-dri "
        "(EGL) or libosmesa6 (OSMesa), e.g. with apt-get"
    )


class Offscreen:
    """A headless GL context with MuJoCo's render context and scene for one model.

    Use as a context manager (``close`` frees the GL resources).
    """

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        import mujoco

        backend = gl_backend()
        try:
            ctx_cls = importlib.import_module(f"mujoco.{backend}").GLContext
            self._gl = ctx_cls(width, height)
            self._gl.make_current()
        except Exception as e:  # a broken driver: say which backend, in one line
            raise BackendError(
                f"cannot start the {backend} OpenGL backend "
                f"({type(e).__name__}: {e}); try MUJOCO_GL=osmesa or egl"
            ) from None
        self.model = model
        self._mjr = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100.value)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._mjr)
        self.scene = mujoco.MjvScene(model, maxgeom=1000)
        self.option = mujoco.MjvOption()
        self.option.sitegroup[:] = 0  # sites (imu, touch) are not part of the look
        self.rect = mujoco.MjrRect(0, 0, width, height)
        self._buf = np.empty((height, width, 3), dtype=np.uint8)
        self._robot_geom = np.asarray(model.geom_bodyid) != 0  # geoms not on the world body

    def __enter__(self) -> Offscreen:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._mjr is not None:
            self._gl.make_current()
            self._mjr.free()
            self._mjr = None
            self._gl.free()

    def update(self, data: mujoco.MjData, camera: mujoco.MjvCamera) -> None:
        import mujoco

        mujoco.mjv_updateScene(
            self.model, data, self.option, None, camera, mujoco.mjtCatBit.mjCAT_ALL.value, self.scene
        )

    def _read(self) -> np.ndarray:
        import mujoco

        mujoco.mjr_render(self.rect, self.scene, self._mjr)
        mujoco.mjr_readPixels(self._buf, None, self.rect, self._mjr)
        return np.flipud(self._buf).copy()  # GL's rows run bottom-up

    def rgb(self) -> np.ndarray:
        """The updated scene as an (height, width, 3) uint8 image."""
        return self._read()

    def robot_mask(self) -> np.ndarray:
        """(height, width) bool: pixels showing a geom of the robot (segmentation pass)."""
        import mujoco

        flags = self.scene.flags
        seg, idc = mujoco.mjtRndFlag.mjRND_SEGMENT, mujoco.mjtRndFlag.mjRND_IDCOLOR
        flags[seg] = flags[idc] = 1
        try:
            img = self._read().astype(np.int64)
        finally:
            flags[seg] = flags[idc] = 0
        segid = img[..., 0] + (img[..., 1] << 8) + (img[..., 2] << 16) - 1  # -1: background
        n = self.scene.ngeom
        is_robot = np.zeros(n + 1, dtype=bool)  # last entry: background and anything unknown
        geom_obj = int(mujoco.mjtObj.mjOBJ_GEOM)
        for i in range(n):
            g = self.scene.geoms[i]
            if g.objtype == geom_obj and 0 <= g.objid < len(self._robot_geom):
                is_robot[g.segid if g.segid >= 0 else n] = self._robot_geom[g.objid]
        segid[(segid < 0) | (segid >= n)] = n
        return is_robot[segid]
