"""Eq. 1 of the paper, one small function per term:
R = w1 * R_task - w2 * ||F_col||^2 - w3 * ||delta a||^2 + w4 * I_success,
plus an optional potential-based shaping term (hold_potential, default 0: Eq. 1 exactly), an optional
linear collision charge (collision_linear, default 0), optional seat- and grasp-precision costs (seat_precision,
grasp_precision, default 0) and an optional cost of a stiff hand on the approach (approach_stiffness, default 0; not part
of distance_cost, so the absorbing failure does not charge it: it measures the hand, not where the part is)."""

from __future__ import annotations

import numpy as np

from nasra.config import RewardConfig


def task_term(
    grasp_distance: float, seat_distance: float, held: bool, tool_tilt: float = 0.0, tilt_length: float = 0.0, grasp_held: bool = False
) -> float:
    """R_task: negative staged distance. Before the part is held: tool-to-grasp-pose plus part-to-seat;
    once held only part-to-seat remains, so the term is continuous at the hand-over (tool at grasp pose).
    grasp_held keeps the tool-to-grasp-pose distance in the held stage too (reward.grasp_term=both_stages):
    an off-centre grasp then costs its offset on every step of the carry.
    tilt_length > 0 makes it a distance to the target *pose* (the paper's wording): the tool axis's angle
    from straight down (rad, yaw-free: a three-finger hand grasps from above at any yaw) counts as
    tilt_length metres per radian, in both stages, so it too is continuous at the hand-over."""
    return -(seat_distance + (grasp_distance if grasp_held or not held else 0.0) + tilt_length * tool_tilt)


def seat_path_distance(part: np.ndarray, seat: np.ndarray, approach_height: float, funnel_radius: float, path: str = "euclid") -> float:
    """Part base to seat, m. approach_height 0: the straight line (the paper). approach_height h > 0
    (reward.seat_approach_height): outside the funnel (farther than funnel_radius from the seat axis) the
    distance runs via the point h above the seat, then straight down: over the pin, sleeve or boss rather
    than through it, so closing on the seat sideways below that height earns less than lifting over it.
    path (reward.seat_path) is how the leg to that point is measured: euclid, the straight line to it; manhattan,
    the lateral distance to the axis plus the height from h, so 1 cm of centring earns 1 cm at any height (under
    euclid it earns 0.29 cm from 9 cm up and 2 cm off) and going below h off the axis costs what it descends."""
    lateral = float(np.linalg.norm(part[:2] - seat[:2]))
    if approach_height <= 0.0 or lateral <= funnel_radius:
        return float(np.linalg.norm(part - seat))
    rise = part[2] - (seat[2] + approach_height)
    leg = lateral + abs(rise) if path == "manhattan" else float(np.hypot(lateral, rise))
    return leg + approach_height


def precision_term(seat_distance: float, scale: float) -> float:
    """-tanh(d / scale) of R_task's seat distance d (reward.seat_precision, not in Eq. 1): about -1 (flat) farther than
    a few scales from the seat, steep within one. R_task is linear in d, so the last centimetres of the insertion earn
    as little per metre as the carry does; this cost, times its weight, is 1/scale per metre steep at the seat
    (robosuite's reaching reward 1 - tanh(10 d) has this shape)."""
    return -float(np.tanh(seat_distance / scale))


def approach_stiffness_term(alpha: float, grasp_distance: float, scale: float) -> float:
    """-alpha * tanh(d / scale) while the part is not held (alpha in action units, [0, 1]; d the tool-to-grasp-pose
    distance): the paper's "compliant on approach" as a cost. A hand that stiffens and closes short of the grasp pose pays
    about alpha per step; closing at the grasp pose costs almost nothing, and once the part is held nothing."""
    return -alpha * float(np.tanh(grasp_distance / scale))


def collision_term(collision_force: float) -> float:
    """||F_col||^2 of the (filtered) collision force over the control step, N^2."""
    return collision_force**2


def smoothness_term(action: np.ndarray, prev_action: np.ndarray) -> float:
    """||a_t - a_{t-1}||^2."""
    delta = action - prev_action
    return float(delta @ delta)


def success_term(success: bool) -> float:
    return 1.0 if success else 0.0


def hold_shaping(held_before: bool, held_after: bool, terminal: bool) -> float:
    """Phi(s') - Phi(s) with Phi = 1 while the part is held and Phi(terminal) = 0 (Ng et al. 1999):
    +1 on the step that grasps, -1 on the step that drops or releases. Potential-based shaping leaves
    the optimal policy of Eq. 1 unchanged, and over an episode from an unheld start it sums to zero
    (to -Phi(s_T) at a time-limit truncation), so returns stay comparable with Eq. 1's."""
    return (0.0 if terminal else float(held_after)) - float(held_before)


def absorbing_term(distance_cost: float, steps_left: int, failed: bool) -> float:
    """The failure step's distance cost (w1 * R_task, plus the seat-precision cost when it is on) once for each
    control step left to the horizon: the failure as an absorbing state whose distance stays what it was. That cost
    is negative at every step, so when an episode's rewards simply stop at a failure, knocking the part off the
    table early pays (reward.failure=end)."""
    return distance_cost * steps_left if failed else 0.0


def distance_cost(w: RewardConfig, terms: dict[str, float]) -> float:
    """w1 * R_task plus the seat- and grasp-precision costs: the part of a step's reward that measures where the part
    (and, before the grasp, the hand) is."""
    return w.w1 * terms["task"] + w.seat_precision * terms.get("precision", 0.0) + w.grasp_precision * terms.get("grasp_precision", 0.0)


def total(w: RewardConfig, terms: dict[str, float]) -> float:
    """Eq. 1 (its R_task term as distance_cost, with the seat-precision cost when on) plus the optional terms."""
    eq1 = distance_cost(w, terms) - w.w2 * terms["collision"] - w.w3 * terms["smoothness"] + w.w4 * terms["success"]
    absorbing = terms.get("absorbing", 0.0) if w.failure == "absorbing" else 0.0
    linear = w.collision_linear * terms.get("collision_linear", 0.0)
    stiff = w.approach_stiffness * terms.get("approach_stiffness", 0.0)
    return eq1 - linear + stiff + w.hold_potential * terms["hold_shaping"] + absorbing
