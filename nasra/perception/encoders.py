"""Image encoders of the overhead RGB-D frame: the paper's frozen ResNet-50 (the latent I_t).

Depth enters ResNet-50 as a fourth input channel of its first convolution, initialised as the mean of
the pretrained RGB filters (the depth map is read like a grey image). A second ResNet-50 stream for
depth would double the dominant cost of a step (the encoder) for a frozen network that was never
trained on depth either way; the fourth channel keeps one 2048-d latent at the RGB cost.

Pretrained weights are never downloaded: `perception.weights=<file>` (a torchvision ResNet-50 state
dict), else torchvision's file names in the torch hub cache; `perception.pretrained=false` runs the
same frozen network from a seeded random init.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import torch
from torch import nn

LATENT_DIM = 2048
HUB_FILES = ("resnet50-11ad3fa6.pth", "resnet50-0676ba61.pth")  # torchvision's IMAGENET1K_V2, V1
RGB_MEAN, RGB_STD = (0.485, 0.456, 0.406), (0.229, 0.224, 0.225)  # ImageNet statistics
GREY_MEAN, GREY_STD = 0.449, 0.226
DEPTH_RANGE = (0.55, 1.25)  # overhead depth mapped to [1, 0]: the arm's top to just below the table, m


def rgbd_unit(rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 RGB + (H, W) depth in m -> (4, H, W) float32 in [0, 1]: RGB / 255 and depth over
    DEPTH_RANGE, near = 1 (a lost depth pixel, inf, reads as far: 0)."""
    near, far = DEPTH_RANGE
    d = np.clip((far - depth) / (far - near), 0.0, 1.0)
    return np.concatenate([rgb / 255.0, d[..., None]], axis=-1).astype(np.float32).transpose(2, 0, 1)


def import_torchvision():
    """torchvision beside the CPU build of torch.

    PyPI's torchvision wheel links its C++ ops (NMS, RoI pooling) against CUDA libraries that
    torch+cpu does not have; the ops then fail to load, and `import torchvision` itself fails while
    registering fake kernels for two of them (torchvision::nms, torchvision::qnms) that were never
    declared. The models need none of these ops: declare the two schemas, then import."""
    from nasra.cli import UserError

    spec = importlib.util.find_spec("torchvision")
    if spec is None or spec.origin is None:
        raise UserError("perception=resnet50 needs torchvision: pip install -e '.[vision]' (torchvision 0.28 for torch 2.13)")
    lib = next(Path(spec.origin).parent.glob("_C*.so"), None)
    try:
        if lib is not None:
            torch.ops.load_library(str(lib))
    except OSError:
        _declare_missing_ops()
    import torchvision

    return torchvision


_DECLARED: list = []  # the Library object must outlive the call, or its schemas go with it


def _declare_missing_ops() -> None:
    try:
        torch.ops.torchvision.nms  # noqa: B018  (declared already: by the extension or an earlier call)
        return
    except (AttributeError, RuntimeError):
        pass
    lib = torch.library.Library("torchvision", "FRAGMENT")
    for op in ("nms", "qnms"):
        lib.define(f"{op}(Tensor dets, Tensor scores, float iou_threshold) -> Tensor")
    _DECLARED.append(lib)


def find_weights(weights: str | None) -> Path | None:
    """The state dict to load: the given file, else torchvision's ResNet-50 files in the torch hub cache."""
    if weights:
        return Path(weights).expanduser()
    cache = Path(torch.hub.get_dir()) / "checkpoints"
    return next((cache / f for f in HUB_FILES if (cache / f).is_file()), None)


class ResNet50Encoder:
    """Frozen ResNet-50 on RGB-D: (H, W, 3) uint8 RGB + (H, W) depth in m -> a 2048-d latent (global
    average pool of the last stage), in inference mode, on the CPU."""

    def __init__(self, weights: str | None = None, pretrained: bool = True, seed: int = 0):
        from nasra.cli import UserError

        tv = import_torchvision()
        with torch.random.fork_rng():  # the seeded init must not reseed the caller's (training) stream
            torch.manual_seed(seed)
            net = tv.models.resnet50(weights=None)
        self.source = "random init (perception.pretrained=false)"
        if pretrained:
            path = find_weights(weights)
            if path is None or not path.is_file():
                where = f"perception.weights={weights}" if weights else f"the torch hub cache {Path(torch.hub.get_dir()) / 'checkpoints'}"
                raise UserError(
                    f"no pretrained ResNet-50 weights in {where} (nothing is downloaded); "
                    "give perception.weights=<torchvision resnet50 .pth> or perception.pretrained=false"
                )
            net.load_state_dict(torch.load(path, map_location="cpu", weights_only=True))
            self.source = str(path)
        w = net.conv1.weight.detach()
        net.conv1 = nn.Conv2d(4, w.shape[0], 7, 2, 3, bias=False)
        net.conv1.weight.data = torch.cat([w, w.mean(dim=1, keepdim=True)], dim=1)
        net.fc = nn.Identity()
        self.net = net.eval().requires_grad_(False)
        self.mean = torch.tensor([*RGB_MEAN, GREY_MEAN]).view(4, 1, 1)
        self.std = torch.tensor([*RGB_STD, GREY_STD]).view(4, 1, 1)

    def preprocess(self, rgb: np.ndarray, depth: np.ndarray) -> torch.Tensor:
        return (torch.from_numpy(rgbd_unit(rgb, depth)) - self.mean) / self.std

    def encode(self, rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
        with torch.inference_mode():
            return self.net(self.preprocess(rgb, depth)[None])[0].numpy()
