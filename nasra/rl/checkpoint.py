"""Checkpoints: one dict of tensors and plain values (loads with torch.load(weights_only=True)),
written atomically (tmp file + os.replace), so a crash never leaves a half-written checkpoint."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import torch

LAST = "last.pt"
FINAL = "final.pt"


def save(state: dict[str, Any], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    torch.save(state, tmp)
    os.replace(tmp, path)


def load(path: Path) -> dict[str, Any]:
    return torch.load(path, map_location="cpu", weights_only=True)


POLICY_KEYS = ("actor", "obs_loc", "obs_scale", "obs_dim", "latent_shape", "act_dim", "hidden", "init_log_std", "joint_speed_scale", "coupling",
               "action_filter", "response_s", "state_scale", "algorithm", "frames", "seed", "mlflow_run_id")  # fmt: skip


def export_policy(src: Path, dst: Path) -> Path:
    """The part of a training checkpoint that acting needs (no critic, optimizer or RNG): what ships."""
    state = load(src)
    save({k: state[k] for k in POLICY_KEYS if k in state}, dst)
    return dst
