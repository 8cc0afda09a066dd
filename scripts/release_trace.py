"""What happens to the held part in the first control steps of over-seat starts (the training curriculum's):

    MUJOCO_GL=egl python scripts/release_trace.py <policy | alpha=A> <steps> <seed> [<seed> ...]

Per trial and step: the gripper's applied alpha and closure (after the regulator's lag), whether the part is held,
the tool's speed (m/s) and the part's height above its seat (cm); then the number of held steps. <policy> runs a PPO
checkpoint as `nasra eval` does; alpha=A holds the arm still with alpha = closure = A instead (controller=hold), which tells whether
a hand at that alpha keeps the part at all. Session 38: a still hand keeps every shaft at alpha >= 0.75 and loses
it within 8-12 steps at 0.6; fork H, whose alpha starts at 0.8 there, opens while it carries the shaft down and lets
go on step 3 or 4 (reports/README.md, session 38).
"""

from __future__ import annotations

import sys

import numpy as np

from nasra.cli import UserError, compose_config
from nasra.control import make_controller
from nasra.rollout import run_episode
from nasra.task.assembly import AssemblyTask

USAGE = "release_trace: usage: release_trace.py <policy | alpha=A> <steps> <seed> [<seed> ...]"


def trace(task: AssemblyTask, controller, seed: int, steps: int) -> tuple[list[str], int]:
    rows: list[str] = []
    held = 0
    last_tcp = None

    def record(t: AssemblyTask, info: dict) -> None:
        nonlocal held, last_tcp
        if len(rows) >= steps:
            return
        tcp = t.data.site_xpos[t.ids.tcp].copy()
        speed = np.nan if last_tcp is None else float(np.linalg.norm(tcp - last_tcp)) * t.cfg.cell.control_hz
        last_tcp = tcp
        height = 100 * (t.data.xpos[t.ids.part_body][2] - t.cell.seat_pos[2])
        held += bool(info["held"])
        rows.append(f"a={info['stiffness']:.2f} c={info['closure']:.2f} held={int(info['held'])} v={speed:.2f} z={height:.1f}")

    run_episode(task, controller, seed, record, start="over_seat")
    return rows, held


def main(argv: list[str]) -> int:
    if len(argv) < 3 or not all(a.isdigit() for a in argv[1:]) or int(argv[1]) < 1:
        print(USAGE, file=sys.stderr)
        return 2
    steps = int(argv[1])
    try:
        if argv[0].startswith("alpha="):
            alpha = float(argv[0].removeprefix("alpha="))
            if not 0.0 <= alpha <= 1.0:
                raise UserError(f"alpha={alpha:g}: must be in [0, 1]")
            cfg = compose_config("eval", ["controller=hold", f"controller.alpha={alpha}"])
            cfg.cell.horizon_s = steps / cfg.cell.control_hz  # the still hand: no more steps than traced
        else:
            cfg = compose_config("eval", ["controller=ppo", f"controller.checkpoint={argv[0]}"])
        task, controller = AssemblyTask(cfg), make_controller(cfg)
    except (UserError, ValueError) as e:
        print(f"release_trace: error: {e}", file=sys.stderr)
        return 2
    for seed in map(int, argv[2:]):
        rows, held = trace(task, controller, seed, steps)
        print(f"{seed} {task.cell.part.kind:7s} held {held}/{len(rows)} | " + " | ".join(rows), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
