"""How a policy's grip forms from a reverse start, step by step: per control step of each trial, the regulator's α and
closure, the fingers on the part, held, the part's lateral distance from the seat axis and height above the table, and
the TCP's distance from the grasp point (a grip that slides grows it until the part falls):

    MUJOCO_GL=egl python scripts/grip_trace.py <policy checkpoint> <depth> <trial,trial,...> [--steps 70] [eval overrides ...]

Trials are eval.seed + k, as in scripts/seat_probe.py; depth past 1 starts with the hand open (reverse_end=pick), or with a
run's closing stage (controller.hparams.reverse_closing=C among the overrides) through (1, 1 + C] part closed.
Session 43 (reports/README.md) used it to see gears slide out of a grip that closed while the arm lifted.
"""

from __future__ import annotations

import sys
from typing import NoReturn

import numpy as np

from nasra.cli import UserError, compose_config
from nasra.control import make_controller
from nasra.rollout import run_episode
from nasra.task.assembly import AssemblyTask

COLUMNS = "step alpha closure fingers held lateral_cm height_cm tcp_to_grasp_cm"


def _bad_input(message: str) -> NoReturn:
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def trace(task: AssemblyTask, controller, seed: int, depth: float, closing: float) -> tuple[bool, list[tuple]]:
    rows: list[tuple] = []

    def record(t: AssemblyTask, info: dict) -> None:
        part = t.data.xpos[t.ids.part_body]
        lateral = np.linalg.norm(part[:2] - t.cell.seat_pos[:2])
        grip = (info["stiffness"], info["closure"], t.meter.fingers_on_part(), int(info["held"]))
        rows.append((*grip, 100 * lateral, 100 * part[2], 100 * t.grasp_distance()))

    rec = run_episode(task, controller, seed, record, start="reverse", depth=depth, closing=closing)
    return rec["success"], rows


def main(args: list[str]) -> None:
    if len(args) < 3:
        _bad_input("usage: python scripts/grip_trace.py <checkpoint> <depth> <trial,trial,...> [--steps N] [eval overrides ...]")
    ckpt, depth_s, trials_s, rest = args[0], args[1], args[2], args[3:]
    try:
        depth, trials = float(depth_s), [int(k) for k in trials_s.split(",")]
    except ValueError:
        _bad_input(f"depth must be a number and trials comma-separated integers, got '{depth_s}' and '{trials_s}'")
    if not 0.0 <= depth <= 2.0:
        _bad_input(f"depth: a number in [0, 2] (past 1: the hand open), got {depth}")
    steps = 70
    if rest[:1] == ["--steps"]:
        if len(rest) < 2 or not rest[1].isdigit():
            _bad_input("--steps: a whole number of control steps")
        steps, rest = int(rest[1]), rest[2:]
    try:
        cfg = compose_config("eval", ["controller=ppo", f"controller.checkpoint={ckpt}", *rest])
        task, controller = AssemblyTask(cfg), make_controller(cfg)
    except UserError as e:
        _bad_input(str(e))
    closing = float((cfg.controller or {}).get("hparams", {}).get("reverse_closing", 0.0))  # the run's closing stage past depth 1
    for k in trials:
        success, rows = trace(task, controller, cfg.eval.seed + k, depth, closing)
        print(f"== trial {k} ({task.cell.part.kind}), seated: {success}\n{COLUMNS}")
        for i, row in enumerate(rows[:steps]):
            print(i + 1, " ".join(f"{v:.2f}" for v in row))


if __name__ == "__main__":
    main(sys.argv[1:])
