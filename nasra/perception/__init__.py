"""Perception: what the observation's part pose comes from (`perception` config group).

`state` reads the simulator's pose plus Gaussian noise (no object here); `pointcloud` estimates it from
the overhead depth camera (nasra.perception.pointcloud); `resnet50` puts the frozen ResNet-50 latent of
the RGB-D frame in the observation instead, `cnn` the low-resolution RGB-D pixels themselves, which the
policy's own small CNN encodes (nasra.perception.image, nasra.rl.models.FusedInput). A perception
object has reset(model, data, seed, geometry), observe(data, tcp, tactile) -> (part position, yaw) and
`latent` (None, or the vector appended to the observation)."""

from __future__ import annotations

from nasra.config import NasraConfig


def latent_shape(cfg: NasraConfig) -> tuple[int, ...] | None:
    """Shape of the image latent at the end of the observation: (2048,) for resnet50, the (C, H, W)
    pixels for cnn, None for kinds without one."""
    p = cfg.perception
    if p.kind == "resnet50":
        return (2048,)
    if p.kind == "cnn":
        return (4, p.height, p.width)
    return None


def make_perception(cfg: NasraConfig):
    """The task's perception object, made once per task (so one camera per worker), or None for state."""
    if cfg.perception.kind == "pointcloud":
        from nasra.perception.pointcloud import PointCloudPerception

        return PointCloudPerception(cfg)
    if cfg.perception.kind == "resnet50":
        from nasra.perception.image import ResNet50Perception

        return ResNet50Perception(cfg)
    if cfg.perception.kind == "cnn":
        from nasra.perception.image import PixelPerception

        return PixelPerception(cfg)
    return None
