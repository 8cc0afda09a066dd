"""Where does a policy let go of the part? Replays eval trials 0..n-1 and prints every drop (held -> not held):

    MUJOCO_GL=egl python scripts/drop_probe.py 20 [--stiff-when-held] controller=ppo controller.checkpoint=reports/policy/policy.pt

the part's height above its seat and its lateral distance from the seat axis on the last held step, the α
commanded on the drop step, and the lateral distance 25 control steps (1 s) later; then a summary that splits
the drops at 4 cm above the seat (a release in mid-air, not onto the table or into the seat). Under
reward.unheld_seat=at_release the part-to-seat term is frozen at its value on the last held step, so whatever
the part does after a mid-air release is not charged. --stiff-when-held overrides the policy's α (and so the
closure) with its maximum on every step on which the part is held: are the drops releases or slips out of the
grip? Each trial runs as `nasra eval` runs it.
"""

from __future__ import annotations

import sys

import numpy as np

from nasra.cli import compose_config
from nasra.control import make_controller
from nasra.rollout import run_episode
from nasra.task.assembly import AssemblyTask

MID_AIR_M = 0.04  # a drop with the part's base this far above its seat height is a release in mid-air
LATER_STEPS = 25  # where the part is this many control steps after the drop


def _state(task: AssemblyTask, info: dict) -> tuple[bool, float, float, float]:
    offset = task.data.xpos[task.ids.part_body] - task.cell.seat_pos
    return bool(info["held"]), float(np.linalg.norm(offset[:2])), float(offset[2]), float(info["stiffness"])


def stiff_when_held(controller, alpha_max: float) -> None:
    """Wrap the controller's act: α = closure = alpha_max whenever the part is held."""
    act = controller.act

    def act_stiff(obs, info):
        cmd = act(obs, info)
        if info.get("held"):
            cmd.alpha = cmd.closure = alpha_max
        return cmd

    controller.act = act_stiff


def main(n: int, overrides: list[str], stiff: bool = False) -> None:
    cfg = compose_config("eval", overrides)
    task, controller = AssemblyTask(cfg), make_controller(cfg)
    if stiff:
        stiff_when_held(controller, task.alpha_range[1])
    drops = []  # (height above seat, lateral, lateral LATER_STEPS later)
    for seed in range(n):
        steps: list[tuple[bool, float, float, float]] = []  # held, lateral, height above the seat, alpha
        rec = run_episode(task, controller, seed, lambda t, info, steps=steps: steps.append(_state(t, info)))
        held = np.array([s[0] for s in steps])
        for i in np.flatnonzero(held[:-1] & ~held[1:]) + 1:
            _, lateral, height, _ = steps[i - 1]
            later = steps[min(i + LATER_STEPS, len(steps) - 1)][1]
            drops.append((height, lateral, later))
            print(f"trial {seed:3d} {rec['part']:13s} step {i:3d}: {100 * height:+5.1f} cm above the seat, {100 * lateral:5.1f} cm off its axis, "
                  f"alpha {steps[i][3]:.2f}; 1 s later {100 * later:5.1f} cm off")  # fmt: skip
    if not drops:
        print(f"{n} trials: the part was never dropped")
        return
    d = np.array(drops)
    mid_air = d[:, 0] > MID_AIR_M
    print(f"{n} trials, {len(d)} drops, {mid_air.sum()} in mid-air (> {100 * MID_AIR_M:.0f} cm above the seat)")
    for name, sel in (("mid-air", mid_air), ("other", ~mid_air)):
        if sel.any():
            print(f"  {name}: median {100 * np.median(d[sel, 1]):.1f} cm off the seat axis at the drop, "
                  f"{100 * np.median(d[sel, 2] - d[sel, 1]):+.1f} cm 1 s later (median change)")  # fmt: skip


if __name__ == "__main__":
    if len(sys.argv) < 2 or not sys.argv[1].isdigit():
        print("usage: python scripts/drop_probe.py <n trials> [--stiff-when-held] [eval overrides]", file=sys.stderr)
        sys.exit(2)
    rest = sys.argv[2:]
    main(int(sys.argv[1]), [a for a in rest if a != "--stiff-when-held"], "--stiff-when-held" in rest)
