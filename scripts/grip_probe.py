"""How does a policy hold the part it carries? Replays eval trials 0..n-1 and, over the control steps on which the
part is lifted (its base more than 1 cm above where it started) and at least two fingers press on it, prints per
part kind:

    MUJOCO_GL=egl python scripts/grip_probe.py 12 controller=ppo controller.checkpoint=reports/policy/policy.pt

the share of those steps with only two fingers on the part (a pinch), the tool's offset from the part's grasp point
across the tool axis (an off-centre grasp) and along it, and the part's angular speed in the hand. Under the
default reward.grasp_term=first_stage R_task stops counting the grasp offset once the part is held; the
from-scratch policies grip off-centre and their parts turn in the hand (reports/README.md, Session 14). Each
trial runs as `nasra eval` runs it.
"""

from __future__ import annotations

import sys

import numpy as np

from nasra.cli import compose_config
from nasra.control import make_controller
from nasra.rollout import run_episode
from nasra.task.assembly import AssemblyTask

LIFTED_M = 0.01  # the part's base this far above its start height counts as lifted


def _grip(task: AssemblyTask) -> tuple[int, float, float, float]:
    """(fingers on the part, offset across the tool axis m, along it m, the part's angular speed rad/s)."""
    d = task.data
    offset = d.site_xpos[task.ids.tcp] - task.grasp_point()
    axis = d.site_xmat[task.ids.tcp].reshape(3, 3)[:, 2]
    along = float(offset @ axis)
    across = float(np.linalg.norm(offset - along * axis))
    return task.meter.fingers_on_part(), across, along, float(np.linalg.norm(d.cvel[task.ids.part_body][:3]))  # cvel: (rot, lin)


def main(n: int, overrides: list[str]) -> None:
    cfg = compose_config("eval", overrides)
    task, controller = AssemblyTask(cfg), make_controller(cfg)
    held: dict[str, list] = {}
    for seed in range(n):
        start_z: list[float] = []

        def on_step(t: AssemblyTask, info: dict, start_z: list[float] = start_z) -> None:
            z = float(t.data.xpos[t.ids.part_body][2])
            if not start_z:
                start_z.append(z)
            grip = _grip(t)
            if z > start_z[0] + LIFTED_M and grip[0] >= 2:
                held.setdefault(t.cell.part.kind, []).append(grip)

        run_episode(task, controller, seed, on_step)
    if not held:
        print(f"{n} trials: the part was never lifted in a grip")
    for kind, rows in sorted(held.items()):
        g = np.array(rows)
        print(f"{kind:8s} {len(g):4d} lifted held steps: two fingers {100 * np.mean(g[:, 0] == 2):4.1f} %, "
              f"offset across the tool axis {100 * np.median(g[:, 1]):.1f} cm, along {100 * np.median(g[:, 2]):+.1f} cm, "
              f"angular speed {np.median(g[:, 3]):.2f} rad/s (medians)")  # fmt: skip


if __name__ == "__main__":
    if len(sys.argv) < 2 or not sys.argv[1].isdigit():
        print("usage: python scripts/grip_probe.py <n trials> [eval overrides]", file=sys.stderr)
        sys.exit(2)
    main(int(sys.argv[1]), sys.argv[2:])
