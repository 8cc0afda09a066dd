"""Where does a policy stall on its way to the grasp? Replays eval trials 0..n-1 and prints, per part:

    MUJOCO_GL=egl python scripts/approach_probe.py 60 controller=ppo controller.checkpoint=reports/policy/policy.pt

the median closest approach of the TCP to the grasp pose (and the share of trials within 2 cm), the α and the
tool's tilt from straight down (AssemblyTask.tool_tilt) at that closest step, the share of trials in which the
part was held for at least 10 control steps, and the median final part-to-seat distance (compare its start:
pushing the part along the table shrinks it without a grasp). Each trial runs as `nasra eval` runs it.
"""

from __future__ import annotations

import sys

import numpy as np

from nasra.cli import compose_config
from nasra.control import make_controller
from nasra.rollout import run_episode
from nasra.task.assembly import AssemblyTask


class Closest:
    """Per step: keeps the closest TCP-to-grasp-pose distance, with α and tilt there, and counts held steps."""

    def __init__(self) -> None:
        self.distance, self.alpha, self.tilt, self.held = np.inf, np.nan, np.nan, 0

    def __call__(self, task: AssemblyTask, info: dict) -> None:
        distance = task.grasp_distance()
        if distance < self.distance:
            self.distance, self.alpha, self.tilt = distance, info["stiffness"], np.degrees(task.tool_tilt())
        self.held += bool(info["held"])


def main(n: int, overrides: list[str]) -> None:
    cfg = compose_config("eval", overrides)
    task, controller = AssemblyTask(cfg), make_controller(cfg)
    rows: dict[str, list[tuple[float, ...]]] = {}
    for seed in range(n):
        probe = Closest()
        record = run_episode(task, controller, seed, on_step=probe)
        rows.setdefault(record["part"], []).append((probe.distance, probe.alpha, probe.tilt, probe.held, task.seat_distance()))
    for part, values in sorted(rows.items()):
        x = np.array(values)
        print(
            f"{part:8s} n={len(x):3d}  closest to grasp pose {np.median(x[:, 0]) * 100:5.1f} cm (within 2 cm: {np.mean(x[:, 0] < 0.02):4.0%})"
            f"  alpha there {np.median(x[:, 1]):.2f}  tilt there {np.median(x[:, 2]):5.1f} deg"
            f"  held >= 10 steps {np.mean(x[:, 3] >= 10):4.0%}  final seat distance {np.median(x[:, 4]) * 100:5.1f} cm"
        )


if __name__ == "__main__":
    if len(sys.argv) < 2 or not sys.argv[1].isdigit():
        print("usage: python scripts/approach_probe.py <n trials> [eval overrides]", file=sys.stderr)
        sys.exit(2)
    main(int(sys.argv[1]), sys.argv[2:])
