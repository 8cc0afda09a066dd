"""Eq. 1 of the paper, one small function per term:
R = w1 * R_task - w2 * ||F_col||^2 - w3 * ||delta a||^2 + w4 * I_success."""

from __future__ import annotations

import numpy as np

from nasra.config import RewardConfig


def task_term(grasp_distance: float, seat_distance: float, held: bool) -> float:
    """R_task: negative staged distance. Before the part is held: tool-to-grasp-pose plus part-to-seat;
    once held only part-to-seat remains, so the term is continuous at the hand-over (tool at grasp pose)."""
    return -(seat_distance + (0.0 if held else grasp_distance))


def collision_term(collision_force: float) -> float:
    """||F_col||^2 of the (filtered) collision force over the control step, N^2."""
    return collision_force**2


def smoothness_term(action: np.ndarray, prev_action: np.ndarray) -> float:
    """||a_t - a_{t-1}||^2."""
    delta = action - prev_action
    return float(delta @ delta)


def success_term(success: bool) -> float:
    return 1.0 if success else 0.0


def total(w: RewardConfig, terms: dict[str, float]) -> float:
    return w.w1 * terms["task"] - w.w2 * terms["collision"] - w.w3 * terms["smoothness"] + w.w4 * terms["success"]
