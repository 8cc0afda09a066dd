"""One noisy depth frame, back-projected and segmented: table plane, fixture background, robot self-filter.

A pixel is a part candidate when it shows no robot geom (self-filter), lies more than `margin` above
the table plane (fitted by least squares once per episode), and, inside the fixture's calibrated
footprint, is nearer than the fixture's background depth (recorded at reset) by more than `margin`.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from scipy import ndimage

from nasra.perception.camera import DepthSegCamera, backproject


def fit_plane(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares plane through points (N, 3): unit normal (pointing up, +z) and offset d, n.p = d."""
    centre = points.mean(axis=0)
    normal = np.linalg.svd(points - centre, full_matrices=False)[2][-1]
    normal = normal if normal[2] >= 0 else -normal
    return normal, float(normal @ centre)


def largest_blob(mask: np.ndarray) -> np.ndarray:
    """The largest 4-connected component of a boolean image (depth-noise specks are single pixels)."""
    labels, n = ndimage.label(mask)
    if n <= 1:
        return mask
    return labels == 1 + int(np.argmax(np.bincount(labels.ravel())[1:]))


@dataclass
class Frame:
    """Per-pixel arrays of one frame (H, W): world points, height above the table, part candidates,
    robot pixels, lost pixels (occlusion); plus the camera pose to cast rays."""

    points: np.ndarray
    heights: np.ndarray
    part: np.ndarray
    robot: np.ndarray
    lost: np.ndarray
    world_rays: np.ndarray  # each pixel's ray in the world frame (H, W, 3), unit depth
    cam_pos: np.ndarray
    cam_mat: np.ndarray
    f: float

    def window(self, centre: np.ndarray, radius: float):
        """Flattened (ray origin, world rays, part, robot, lost) of the pixels around the image of a
        sphere (centre, radius); None when it is outside the image."""
        pc = self.cam_mat.T @ (centre - self.cam_pos)
        if pc[2] >= 0:
            return None
        h, w = self.part.shape
        col, row = w / 2 + self.f * pc[0] / -pc[2], h / 2 - self.f * pc[1] / -pc[2]
        half = int(np.ceil(radius * self.f / -pc[2])) + 1
        r0, r1, c0, c1 = max(0, int(row) - half), min(h, int(row) + half + 1), max(0, int(col) - half), min(w, int(col) + half + 1)
        if r0 >= r1 or c0 >= c1:
            return None
        sl = (slice(r0, r1), slice(c0, c1))
        return self.cam_pos, self.world_rays[sl].reshape(-1, 3), self.part[sl].ravel(), self.robot[sl].ravel(), self.lost[sl].ravel()


class FrameMaker:
    """Renders and segments frames; `reset` per episode (binds the model, fits the table plane,
    records the fixture's background depth)."""

    def __init__(self, camera: DepthSegCamera, depth_std: float, occlusion: float, fixture: tuple[np.ndarray, np.ndarray]):
        self.camera, self.depth_std, self.occlusion = camera, depth_std, occlusion
        self.margin = max(0.004, 4.0 * depth_std)  # above the plane / before the background by more: not it
        centre, half = fixture
        self.fixture_box = (centre - half - 0.01, centre + half + 0.01)

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData, rng: np.random.Generator) -> None:
        cam = self.camera
        cam.bind(model)
        arm = model.body_rootid[model.body("arm_base").id]
        self.robot_geom = np.append(model.body_rootid[model.geom_bodyid] == arm, False)  # index -1: no geom
        self.rng = rng
        # the camera is fixed in the cell: its pose, and so every pixel's world ray, holds for the episode
        self.cam_pos, self.cam_mat = data.cam_xpos[cam.cam_id].copy(), data.cam_xmat[cam.cam_id].reshape(3, 3).copy()
        self.world_rays = backproject(np.ones(cam.rays.shape[:2]).ravel(), cam.rays.reshape(-1, 3), np.zeros(3), self.cam_mat).reshape(cam.rays.shape)
        self._set_plane(np.array([0.0, 0.0, 1.0]), 0.0)
        self.background = np.full(cam.rays.shape[:2], np.inf)
        f = self.make(data, noisy=False)
        table = f.points[(np.abs(f.heights) < 0.01) & ~f.robot]  # near the nominal table top: refit the plane
        if len(table) > 100:
            self._set_plane(*fit_plane(table))
        self.background = np.where(f.robot, np.inf, self._depth)

    def _set_plane(self, normal: np.ndarray, offset: float) -> None:
        """Height above the plane of the point at depth t on a pixel's ray: t * k + h0 (per pixel k)."""
        self.plane = (normal, offset)
        self._k = self.world_rays @ normal
        self._h0 = float(self.cam_pos @ normal - offset)

    def make(self, data: mujoco.MjData, noisy: bool = True) -> Frame:
        cam = self.camera
        depth, geom = cam.render(data)
        robot = self.robot_geom[geom]
        lost = corrupt_depth(self.rng, depth, self.depth_std, self.occlusion) if noisy else np.zeros(depth.shape, bool)
        robot &= ~lost
        self._depth = depth
        valid = np.isfinite(depth)
        d = np.where(valid, depth, 0.0)
        points = self.cam_pos + d[..., None] * self.world_rays  # back-projection with the precomputed world rays
        heights = np.where(valid, d * self._k + self._h0, -np.inf)
        lo, hi = self.fixture_box
        x, y = points[..., 0], points[..., 1]
        on_fixture = (x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1])
        part = valid & ~robot & (heights > self.margin) & (~on_fixture | (depth < self.background - self.margin))
        return Frame(points, heights, part, robot, lost, self.world_rays, self.cam_pos, self.cam_mat, cam.intrinsics.f)


def corrupt_depth(rng: np.random.Generator, depth: np.ndarray, depth_std: float, occlusion: float) -> np.ndarray:
    """The noise group on a depth image, in place (the one definition for every rendering perception):
    with probability `occlusion` one lost rectangle (depth inf), then Gaussian noise of std depth_std
    on every pixel. Returns the lost-pixel mask."""
    lost = random_rectangle(rng, depth.shape) if occlusion > 0 and rng.random() < occlusion else np.zeros(depth.shape, bool)
    depth[lost] = np.inf
    if depth_std > 0:
        depth += depth_std * rng.standard_normal(depth.shape)
    return lost


def random_rectangle(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """A mask of one random rectangle, a quarter to a half of the image on each side (an occluder)."""
    h, w = shape
    rh, rw = (int(rng.uniform(0.25, 0.5) * s) for s in (h, w))
    i, j = rng.integers(0, h - rh + 1), rng.integers(0, w - rw + 1)
    m = np.zeros(shape, bool)
    m[i : i + rh, j : j + rw] = True
    return m
