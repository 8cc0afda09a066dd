"""A rendered camera of the cell: pinhole intrinsics, back-projection, and one headless GL context per
camera object that renders depth and segmentation in one pass.

The GL context is made once (the first `bind`) and kept for the object's life; the cell is recompiled
every episode (build_cell), so `bind(model)` remakes only the MuJoCo render context (meshes, textures of
that model: milliseconds) when the model changes. Nothing is allocated per frame beyond numpy's
outputs. Rendering is headless: MUJOCO_GL=egl (set by nasra/__init__.py) or osmesa.
"""

from __future__ import annotations

import ctypes.util
import os
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from nasra import GL_HELP


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of a MuJoCo camera at one resolution: square pixels, principal point at the
    image centre, f = (height / 2) / tan(fovy / 2) (MuJoCo's fovy is vertical)."""

    width: int
    height: int
    f: float

    @classmethod
    def of(cls, model: mujoco.MjModel, camera: int, width: int, height: int) -> Intrinsics:
        return cls(width, height, 0.5 * height / np.tan(np.deg2rad(model.cam_fovy[camera]) / 2))

    def rays(self) -> np.ndarray:
        """(H, W, 3) directions in the camera frame (x right, y up, looking along -z) through each pixel
        centre, scaled so that depth * ray is the point: depth is the distance along the optical axis."""
        j = (np.arange(self.width) + 0.5 - self.width / 2) / self.f
        i = (np.arange(self.height) + 0.5 - self.height / 2) / self.f
        u, v = np.meshgrid(j, -i)
        return np.stack([u, v, -np.ones_like(u)], axis=-1)


def backproject(depth: np.ndarray, rays: np.ndarray, cam_pos: np.ndarray, cam_mat: np.ndarray) -> np.ndarray:
    """World points of depth pixels: depth (N,) with their rays (N, 3); cam_mat is the camera's 3x3
    frame in world (data.cam_xmat reshaped), cam_pos its origin."""
    return (depth[:, None] * rays) @ cam_mat.T + cam_pos


GL_LIBRARIES = {"egl": "EGL", "osmesa": "OSMesa"}  # MUJOCO_GL backend -> the shared library it loads


def gl_context(width: int, height: int):
    """A headless GL context, or UserError naming the packages to install (instead of a crash inside GL)."""
    from nasra.cli import UserError

    backend = os.environ.get("MUJOCO_GL", "egl")
    library = GL_LIBRARIES.get(backend)
    if library is not None and ctypes.util.find_library(library) is None:  # PyOpenGL >= 4 loads it only when first called
        raise UserError(f"no headless GL context with MUJOCO_GL={backend}: lib{library} is not installed; {GL_HELP}")
    try:
        ctx = mujoco.GLContext(width, height)
        ctx.make_current()
    except Exception as e:  # the GL loaders raise ImportError, RuntimeError or their own errors
        raise UserError(f"no headless GL context with MUJOCO_GL={backend} ({type(e).__name__}: {e}); {GL_HELP}") from None
    return ctx


class DepthSegCamera:
    """Depth (metres along the optical axis) and the geom id of every pixel of one model camera.

    One render in segmentation mode (flat ID colours, no lighting) gives both buffers; pixels that show
    no geom get id -1 and depth inf."""

    FLAGS = {mujoco.mjtRndFlag.mjRND_SEGMENT: True, mujoco.mjtRndFlag.mjRND_IDCOLOR: True}

    def __init__(self, camera: str, width: int, height: int):
        self.camera, self.width, self.height = camera, width, height
        self.model: mujoco.MjModel | None = None
        self._gl: Any = None  # mujoco.GLContext of the MUJOCO_GL backend
        self._con: mujoco.MjrContext | None = None
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.empty((height, width, 3), np.uint8)
        self._z = np.empty((height, width), np.float32)

    def bind(self, model: mujoco.MjModel) -> None:
        """Attach to a (new) model: make its render context; the GL context is made only once."""
        if model is self.model:
            return
        if self._gl is None:
            self._gl = gl_context(self.width, self.height)
        self._gl.make_current()
        if self._con is not None:
            self._con.free()
        g = model.vis.global_
        if self.width > g.offwidth or self.height > g.offheight:
            raise ValueError(f"camera {self.width}x{self.height} exceeds the model's offscreen buffer {g.offwidth}x{g.offheight}")
        self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._con.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scene = mujoco.MjvScene(model, maxgeom=max(1000, 2 * model.ngeom))
        for flag, on in self.FLAGS.items():
            self._scene.flags[flag] = on
        self._opt = mujoco.MjvOption()
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._cam.fixedcamid = self.cam_id = model.camera(self.camera).id
        self.intrinsics = Intrinsics.of(model, self.cam_id, self.width, self.height)
        self.rays = self.intrinsics.rays()
        near, far = (np.float32(x * model.stat.extent) for x in (model.vis.map.znear, model.vis.map.zfar))
        # reversed-Z depth buffer -> metric depth, in float32 like glFrustum (as mujoco.Renderer does)
        c = -(far + near) / (far - near)
        self._c = np.float32(-0.5) * c - np.float32(0.5)
        self._d = np.float32(-0.5) * (-(np.float32(2) * far * near) / (far - near))
        self._far = float(far)
        self.model = model

    def _draw(self, data: mujoco.MjData) -> np.ndarray:
        """Render into the colour and depth buffers; returns metric depth (H, W), rows top-down."""
        assert self._con is not None and self.model is not None, "bind(model) first"
        self._gl.make_current()
        mujoco.mjv_updateScene(self.model, data, self._opt, None, self._cam, mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._con)
        mujoco.mjr_readPixels(self._rgb, self._z, self._rect, self._con)
        return self._d / (self._z[::-1].astype(np.float64) + self._c)

    def render(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(depth (H, W) float64 in m, inf where no geom; geom id (H, W) int32, -1 where no geom)."""
        depth = self._draw(data)
        rgb = self._rgb[::-1].astype(np.int32)
        segid = rgb[..., 0] + (rgb[..., 1] << 8) + (rgb[..., 2] << 16)  # a scene geom's segid + 1; 0: background
        n = self._scene.ngeom
        lut = np.full(n + 2, -1, np.int32)
        for g in self._scene.geoms[:n]:
            if g.segid >= 0 and g.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                lut[g.segid + 1] = g.objid
        geom = lut[np.minimum(segid, n + 1)]
        depth[(geom < 0) | (depth >= 0.99 * self._far)] = np.inf
        return depth, geom

    def close(self) -> None:
        if self._con is not None:
            self._con.free()
            self._con = None
        if self._gl is not None:
            self._gl.free()
            self._gl = None
        self.model = None


class RGBDCamera(DepthSegCamera):
    """Lit RGB and depth of one model camera in one pass (for the image encoders). Shadows, reflections
    and the skybox are off: software GL spends most of a lit frame on them (80 -> a few ms at 320x240)."""

    FLAGS = {mujoco.mjtRndFlag.mjRND_SHADOW: False, mujoco.mjtRndFlag.mjRND_REFLECTION: False, mujoco.mjtRndFlag.mjRND_SKYBOX: False}

    def render_rgbd(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(rgb (H, W, 3) uint8, depth (H, W) float64 in m; far-plane distance where no geom)."""
        depth = self._draw(data)
        return self._rgb[::-1].copy(), depth
