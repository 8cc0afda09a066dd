"""`perception=pointcloud`: the part's pose from the overhead depth camera, without the simulator's pose.

Per control step (nasra.perception.segment does the per-frame work): render depth + geom ids in one
pass, add depth noise and occlusion (noise group), drop the robot's own pixels (a self-filter: the
robot knows its model and joints), back-project with the camera intrinsics, remove the table plane
(fitted once per episode) and the fixture (background depth of its calibrated footprint), keep the
largest blob and estimate the part's base centre (top-face centroid, base = top - CAD height),
principal axis and footprint yaw.

The part is hidden under the palm from the approach on and mostly hidden while carried, so
`PartTracker` decides what the observation holds: the measurement while the part is fully in view;
the last estimate while it is (partly) hidden and not held; once the tactile sensors say two fingers
hold it, the estimate carried rigidly with the measured tool (TCP) position, its horizontal offset
corrected every frame by fitting the part's CAD cylinder to the visible sliver of it
(`fit_held_xy`: the part slides a few millimetres in the closing hand, more than the seats allow), and
its height from the top face seen past the palm (`held_base_z`: a heavy part slips down a centimetre in
the compliant grip, and a tool that believes it higher never lets it go on the seat; parts narrower than
half the palm, whose top the palm hides, keep the carried height).
The seat pose stays the fixture's calibrated pose (the task's observation, with its own noise).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from nasra import names
from nasra.config import NasraConfig
from nasra.perception.camera import DepthSegCamera
from nasra.perception.segment import Frame, FrameMaker, largest_blob
from nasra.sim.parts import PartGeometry

TOUCH_N = 0.3  # a finger holds the part when its touch sensors sum above this, N


@dataclass(frozen=True)
class Estimate:
    pos: np.ndarray  # base centre of the part, world, m
    yaw: float  # footprint major-axis angle (mod pi); 0 for a round footprint (every part here is round)
    axis: np.ndarray  # the part's axis: normal of its top face (least principal axis of those points; unit, z >= 0)
    n_points: int


def estimate_pose(points: np.ndarray, heights: np.ndarray, part_height: float, top_band: float) -> Estimate:
    """Pose of one segmented part from its points (N, 3) and their heights above the table plane.

    The top face is the points within `top_band` of the 90th height percentile: its centroid is on the
    part axis for every upright part (disc, annulus, sphere cap) while side points seen in perspective
    are not; base height = top height - the CAD height; the axis is the top face's normal (its least
    principal axis), so a tipped-over part shows as a tilted axis."""
    top_sel = heights >= np.percentile(heights, 90) - top_band
    top = points[top_sel]
    centre = top[:, :2].mean(axis=0)
    base_z = float(np.median(top[:, 2])) - part_height
    yaw = 0.0
    if len(top) > 2:
        evals, evecs = np.linalg.eigh(np.cov(top[:, :2].T))
        if evals[1] > 1.3 * max(evals[0], 1e-12):
            yaw = float(np.arctan2(evecs[1, 1], evecs[0, 1])) % np.pi
    axis = np.linalg.svd(top - top.mean(axis=0), full_matrices=False)[2][-1] if len(top) > 2 else np.array([0.0, 0.0, 1.0])
    axis = axis if axis[2] >= 0 else -axis
    return Estimate(np.array([centre[0], centre[1], base_z]), yaw, axis, len(points))


def fit_held_xy(frame: Frame, prior: np.ndarray, radius: float, height: float, search: float = 0.012) -> np.ndarray | None:
    """Horizontal base centre of a held, upright part of CAD radius and height near `prior` (base centre):
    the centre whose cylinder, projected into the image and cut by the robot's own silhouette, best
    matches the part pixels seen (fewest disagreeing pixels; grid search at 2 mm, then 0.5 mm around the
    best; the mean of the tied best). None when too little of the part is in view."""
    win = frame.window(prior + [0.0, 0.0, height / 2], radius + search + 0.01)
    if win is None:
        return None
    o, rays, seen, robot, lost = win
    if seen.sum() < 4:
        return None
    keep = ~lost
    rays, seen, robot = rays[keep], seen[keep], robot[keep]
    # each pixel's ray crosses the part's top and bottom planes at a, b (xy): it sees the part where
    # the segment ab passes within the radius of the axis, unless the robot is in front
    t_top = (prior[2] + height - o[2]) / rays[:, 2]
    a = o[:2] + t_top[:, None] * rays[:, :2]
    ab = ((prior[2] - o[2]) / rays[:, 2] - t_top)[:, None] * rays[:, :2]
    ab2 = np.maximum((ab * ab).sum(1), 1e-18)[:, None]

    def best(centre: np.ndarray, half: float, step: float) -> np.ndarray:
        g = np.arange(-half, half + 1e-9, step)
        cand = centre + np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)  # (C, 2)
        ac = cand[None, :, :] - a[:, None, :]  # (P, C, 2)
        s = np.clip(np.einsum("pcj,pj->pc", ac, ab) / ab2, 0.0, 1.0)
        dist2 = ((ac - s[..., None] * ab[:, None, :]) ** 2).sum(-1)
        score = ((dist2 <= radius * radius) & ~robot[:, None] != seen[:, None]).sum(axis=0)
        return cand[score == score.min()].mean(axis=0)

    return best(best(prior[:2], search, 0.002), 0.002, 0.0005)


def held_base_z(frame: Frame, prior: np.ndarray, radius: float, height: float, top_band: float, min_points: int = 8) -> float | None:
    """Base height of a held part of CAD height from its pixels within its radius (+5 mm) of `prior`'s
    axis: their top band (as in estimate_pose) is the top face seen past the palm, base = top - height.
    None when fewer than min_points are seen (a top hidden under the palm)."""
    pts = frame.points[frame.part]
    z = pts[np.linalg.norm(pts[:, :2] - prior[:2], axis=1) <= radius + 0.005, 2]
    if len(z) < min_points:
        return None
    return float(np.median(z[z >= np.percentile(z, 90) - top_band])) - height


class PartTracker:
    """What to report when the part is hidden: see the module docstring."""

    def __init__(self, visible_frac: float = 0.8, gain: float = 0.5):
        self.visible_frac, self.gain = visible_frac, gain
        self.reset()

    def reset(self) -> None:
        self.pos: np.ndarray | None = None
        self.yaw = 0.0
        self.n_ref = 0  # most points seen of the part while not held: its unoccluded size
        self.offset: np.ndarray | None = None  # part minus TCP while held

    def update(self, est: Estimate | None, tcp: np.ndarray, held: bool) -> tuple[np.ndarray, float]:
        n = est.n_points if est is not None else 0
        if held:
            if self.offset is None:
                self.offset = (self.pos if self.pos is not None else tcp) - tcp
            self.pos = tcp + self.offset
        else:
            self.offset = None
            if est is not None and (self.pos is None or n >= self.visible_frac * self.n_ref):
                self.pos, self.yaw = est.pos, est.yaw
            self.n_ref = max(self.n_ref, n)
        if self.pos is None:  # nothing seen yet (the part hidden from the first frame): the tool's position
            self.pos = tcp.copy()
        return self.pos, self.yaw

    def correct(self, measured: np.ndarray, axes: slice, tcp: np.ndarray) -> np.ndarray:
        """Pull the held part's offset toward a measured position on these axes (low-passed)."""
        assert self.offset is not None and self.pos is not None
        self.offset[axes] += self.gain * (measured - self.pos[axes])
        self.pos = tcp + self.offset
        return self.pos


class PointCloudPerception:
    """Part pose from rendered depth; one camera (GL context) per task, re-bound per episode."""

    def __init__(self, cfg: NasraConfig):
        p, nz = cfg.perception, cfg.noise
        depth_std = nz.depth if cfg.noise_enabled else 0.0
        self.frames = FrameMaker(
            DepthSegCamera(names.OVERHEAD_CAMERA, p.width, p.height),
            depth_std=depth_std,
            occlusion=nz.occlusion if cfg.noise_enabled else 0.0,
            fixture=(np.asarray(cfg.cell.fixture_pos), np.asarray(cfg.cell.fixture_half_size)),
        )
        self.top_band = 0.004 + 3.0 * depth_std
        self.held_z, self.palm_radius = p.held_z, cfg.gripper.palm_radius
        self.tracker = PartTracker()
        self.last: Estimate | None = None
        self.latent = None  # no image latent in the observation

    def close(self) -> None:
        self.frames.camera.close()

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData, seed: int, geometry: PartGeometry) -> None:
        """Per episode: bind the new model, calibrate (table plane, fixture background); the part's CAD
        footprint radius and height come from its geometry (the baselines know it too)."""
        self.frames.reset(model, data, np.random.default_rng([seed, 0x9E4C]))  # own stream: other sensor noise as with state
        self.radius, self.height = geometry.radius, geometry.height
        # a part narrower than half the palm (the shaft) hides its top under it: what is seen of it held is
        # its side, whose top band is not its top face, so its carried height is not corrected
        self.fit_z = self.held_z and self.radius >= 0.5 * self.palm_radius
        self.tracker.reset()

    def measure(self, frame: Frame) -> Estimate | None:
        """Segment the part in one frame and estimate its pose; None when nothing is seen."""
        sel = largest_blob(frame.part)
        if sel.sum() < 3:
            return None
        return estimate_pose(frame.points[sel], frame.heights[sel], self.height, self.top_band)

    def observe(self, data: mujoco.MjData, tcp: np.ndarray, tactile: np.ndarray) -> tuple[np.ndarray, float]:
        """(part base position, yaw) for the observation; tactile: the noisy touch readings, finger-major."""
        frame = self.frames.make(data)
        self.last = self.measure(frame)
        held = int((tactile.reshape(names.N_FINGERS, -1).sum(axis=1) > TOUCH_N).sum()) >= 2
        pos, yaw = self.tracker.update(self.last, tcp, held)
        if held:
            xy = fit_held_xy(frame, pos, self.radius, self.height)
            if xy is not None:
                pos = self.tracker.correct(xy, slice(0, 2), tcp)
            if self.fit_z and (z := held_base_z(frame, pos, self.radius, self.height, self.top_band)) is not None:
                pos = self.tracker.correct(np.array([z]), slice(2, 3), tcp)  # the part slips down in the hand
        return pos.copy(), yaw
