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


def load_or_explain(path: Path) -> dict[str, Any]:
    """load(), with any failure (missing, unreadable or foreign file) as one ValueError line: "<path>: <error>: <first line>"."""
    try:
        return load(path)
    except Exception as e:  # noqa: BLE001 - torch and pickle raise many kinds; the user needs one line
        raise ValueError(f"{path}: {type(e).__name__}: {str(e).splitlines()[0][:200]}") from None


# task settings a policy records and an eval must repeat: checkpoint key -> (config group, field)
TRAINED_WITH = {"action_filter": ("cell", "action_filter"), "response_s": ("gripper", "response_s"), "action_space": ("cell", "action_space"),
                "tool_speed": ("cell", "tool_speed"), "tool_rate": ("cell", "tool_rate"), "tool_tilt": ("cell", "tool_tilt")}
# what a checkpoint without those keys was trained with (they were recorded from the first run that changed them)
BEFORE_RECORDED = {"action_filter": 1.0, "response_s": 0.0, "action_space": "joint", "tool_speed": 0.5, "tool_rate": 2.0, "tool_tilt": "free"}


def trained_with(cfg) -> dict[str, Any]:
    """This config's values of the TRAINED_WITH settings, by checkpoint key."""
    return {k: getattr(getattr(cfg, group), field) for k, (group, field) in TRAINED_WITH.items()}


POLICY_KEYS = ("actor", "obs_loc", "obs_scale", "obs_dim", "latent_shape", "act_dim", "hidden", "init_log_std", "joint_speed_scale", "coupling",
               *TRAINED_WITH, "state_scale", "algorithm", "frames", "seed", "mlflow_run_id", "averaged_frames")  # fmt: skip


def policy_part(state: dict[str, Any]) -> dict[str, Any]:
    """The part of a checkpoint that acting needs (no critic, optimizer or RNG)."""
    return {k: state[k] for k in POLICY_KEYS if k in state}


def export_policy(src: Path, dst: Path) -> Path:
    """The policy part of a training checkpoint, as a file: what ships."""
    save(policy_part(load(src)), dst)
    return dst
