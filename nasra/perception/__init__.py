"""Perception: what the observation's part pose comes from (`perception` config group).

`state` reads the simulator's pose plus Gaussian noise (no object here); `pointcloud` estimates it from
the overhead depth camera (nasra.perception.pointcloud); `resnet50` puts the frozen ResNet-50 latent of
the RGB-D frame in the observation instead (nasra.perception.image). A perception object has
reset(model, data, seed, geometry), observe(data, tcp, tactile) -> (part position, yaw) and `latent`
(None, or the vector appended to the observation)."""

from __future__ import annotations

from nasra.config import NasraConfig

LATENT_DIMS = {"resnet50": 2048}  # kinds whose observation ends with an image latent of this size


def make_perception(cfg: NasraConfig):
    """The task's perception object, made once per task (so one camera per worker), or None for state."""
    if cfg.perception.kind == "pointcloud":
        from nasra.perception.pointcloud import PointCloudPerception

        return PointCloudPerception(cfg)
    if cfg.perception.kind == "resnet50":
        from nasra.perception.image import ResNet50Perception

        return ResNet50Perception(cfg)
    return None
