"""Image observations: the observation carries an image latent instead of a part pose (the paper's
S_t = {I_t, q, q_dot, F_ext}, plus tactile and the previous action); its part-pose entries are zero.

- `perception=resnet50`: I_t is the frozen ResNet-50 latent of the overhead RGB-D frame (2048-d).
- `perception=cnn`: I_t is the low-resolution RGB-D frame itself, (4, H, W) in [0, 1] flattened, which
  the policy's own small CNN encodes and PPO trains end to end (nasra.rl.models.FusedInput).

Either way the policy's one fusion layer joins the latent with the rest of the observation vector (its
`latent` entry, nasra.task.assembly.obs_layout). Depth noise and occlusion (noise group) apply to the
cnn's pixels as to the point cloud's; the frozen ResNet-50 sees the clean frame."""

from __future__ import annotations

import functools

import mujoco
import numpy as np

from nasra import names
from nasra.config import NasraConfig
from nasra.perception.camera import RGBDCamera
from nasra.perception.encoders import ResNet50Encoder, rgbd_unit
from nasra.perception.segment import corrupt_depth
from nasra.sim.parts import PartGeometry


@functools.lru_cache(maxsize=2)
def shared_encoder(weights: str | None, pretrained: bool) -> ResNet50Encoder:
    """One frozen network per process, however many tasks (a batched env holds many)."""
    return ResNet50Encoder(weights, pretrained)


class ImagePerception:
    """The overhead RGB-D camera at the perception's resolution, one GL context per task; subclasses turn
    each frame into the latent. The part-pose entries of the observation are zero."""

    def __init__(self, cfg: NasraConfig):
        p = cfg.perception
        self.camera = RGBDCamera(names.OVERHEAD_CAMERA, p.width, p.height)
        self.latent: np.ndarray | None = None

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData, seed: int, geometry: PartGeometry) -> None:
        self.camera.bind(model)

    def close(self) -> None:
        self.camera.close()

    def observe(self, data: mujoco.MjData, tcp: np.ndarray, tactile: np.ndarray) -> tuple[np.ndarray, float]:
        self.latent = self.encode(*self.camera.render_rgbd(data))
        return np.zeros(3), 0.0

    def encode(self, rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class ResNet50Perception(ImagePerception):
    def __init__(self, cfg: NasraConfig):
        super().__init__(cfg)
        self.encoder = shared_encoder(cfg.perception.weights, cfg.perception.pretrained)

    def encode(self, rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
        return self.encoder.encode(rgb, depth)


class PixelPerception(ImagePerception):
    """`perception=cnn`: the RGB-D frame at the cnn's resolution, with depth noise and occlusion (a lost
    rectangle: no depth, grey colour), flattened into the observation."""

    def __init__(self, cfg: NasraConfig):
        super().__init__(cfg)
        nz = cfg.noise
        self.depth_std = nz.depth if cfg.noise_enabled else 0.0
        self.occlusion = nz.occlusion if cfg.noise_enabled else 0.0

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData, seed: int, geometry: PartGeometry) -> None:
        super().reset(model, data, seed, geometry)
        self.rng = np.random.default_rng([seed, 0x9E4D])  # own stream: the other sensor noise as with state

    def encode(self, rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
        rgb[corrupt_depth(self.rng, depth, self.depth_std, self.occlusion)] = 128  # a lost rectangle is grey
        return rgbd_unit(rgb, depth).ravel()
