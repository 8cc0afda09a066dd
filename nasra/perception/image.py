"""`perception=resnet50`: the observation carries the frozen ResNet-50 latent I_t of the overhead RGB-D
frame instead of a part pose (the paper's S_t = {I_t, q, q_dot, F_ext}, plus tactile and the previous
action). The part-pose entries of the observation are zero; the policy's first layer fuses the latent
with the rest of the observation vector (its `latent` entry, nasra.task.assembly.obs_layout)."""

from __future__ import annotations

import functools

import mujoco
import numpy as np

from nasra import names
from nasra.config import NasraConfig
from nasra.perception.camera import RGBDCamera
from nasra.perception.encoders import ResNet50Encoder
from nasra.sim.parts import PartGeometry


@functools.lru_cache(maxsize=2)
def shared_encoder(weights: str | None, pretrained: bool) -> ResNet50Encoder:
    """One frozen network per process, however many tasks (a batched env holds many)."""
    return ResNet50Encoder(weights, pretrained)


class ResNet50Perception:
    def __init__(self, cfg: NasraConfig):
        p = cfg.perception
        self.camera = RGBDCamera(names.OVERHEAD_CAMERA, p.width, p.height)
        self.encoder = shared_encoder(p.weights, p.pretrained)
        self.latent: np.ndarray | None = None

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData, seed: int, geometry: PartGeometry) -> None:
        self.camera.bind(model)

    def observe(self, data: mujoco.MjData, tcp: np.ndarray, tactile: np.ndarray) -> tuple[np.ndarray, float]:
        rgb, depth = self.camera.render_rgbd(data)
        self.latent = self.encoder.encode(rgb, depth)
        return np.zeros(3), 0.0
