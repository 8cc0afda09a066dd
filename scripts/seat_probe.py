"""How close does a policy bring the held part to its seat, and how? Replays eval trials and prints, per trial,
the closest approach of the held part (lateral distance from the seat axis and height above the seat), the share
of held steps on which the part was on the table (dragged, not carried), where the hand first let go of it (the control
step, and the part's lateral offset and height just after: a policy that drops the part from high up shows here),
the part's tilt from upright when it first came over its seat (the insert phase) and the most it tilted there (a part
pushed onto the pin off its axis pivots in the hand), and where the part ended; then medians by part kind:

    MUJOCO_GL=egl python scripts/seat_probe.py 24 [--start over_seat | --start reverse --depth D] controller=ppo controller.checkpoint=<policy> [eval.seed=1000000]

Trials are eval.seed + 0..n-1, run as `nasra eval` runs them; --start in_hand, over_seat or reverse begins each with a training
curriculum's start instead (AssemblyTask.reset; --depth: the reverse start's, default 0; past 1 with a run's closing stage,
pass its controller.hparams.reverse_closing too). Then successes by part kind.
"""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd

from nasra.cli import UserError, compose_config
from nasra.control import make_controller
from nasra.rollout import run_episode, split_start
from nasra.task.assembly import AssemblyTask, starts_held
from nasra.task.metrics import tilt_deg


def trial_row(task: AssemblyTask, controller, seed: int, start: str, depth: float, closing: float = 0.0) -> dict:
    steps = []  # held, on the table, lateral, height above the seat
    insert_tilts = []  # the part's tilt from upright on each step in the insert phase, deg

    def record(t: AssemblyTask, info: dict) -> None:
        offset = t.data.xpos[t.ids.part_body] - t.cell.seat_pos
        steps.append((bool(info["held"]), t.meter.part_on_table(), float(np.linalg.norm(offset[:2])), float(offset[2])))
        if info["phase"] == "insert":
            insert_tilts.append(tilt_deg(t.data.xquat[t.ids.part_body]))

    rec = run_episode(task, controller, seed, record, start=start, depth=depth, closing=closing)
    s = np.array(steps, dtype=float)
    held = s[:, 0] > 0
    row = {"seed": seed, "kind": task.cell.part.kind, "success": rec["success"], "held_steps": int(held.sum())}
    if held.any():
        closest = np.argmin(np.hypot(s[held, 2], s[held, 3]))
        row |= {"closest_lateral_cm": 100 * s[held][closest, 2], "closest_height_cm": 100 * s[held][closest, 3], "held_on_table": s[held, 1].mean()}
    if insert_tilts:
        row |= {"insert_entry_tilt_deg": insert_tilts[0], "insert_max_tilt_deg": max(insert_tilts)}
    let_go = np.flatnonzero(np.r_[starts_held(start, depth, closing), held[:-1]] & ~held)  # s[k]: after control step k + 1
    if let_go.size:
        k = let_go[0]
        row |= {"release_step": int(k + 1), "release_lateral_cm": 100 * s[k, 2], "release_height_cm": 100 * s[k, 3]}
    return row | {"final_lateral_cm": 100 * s[-1, 2], "final_height_cm": 100 * s[-1, 3]}


def _bad_input(message: str) -> None:
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def main(n: int, overrides: list[str]) -> None:
    try:
        start, depth, overrides = split_start(overrides)
    except ValueError as e:
        _bad_input(str(e))
    try:
        cfg = compose_config("eval", overrides)
        task, controller = AssemblyTask(cfg), make_controller(cfg)
    except UserError as e:
        _bad_input(str(e))
    closing = float((cfg.controller or {}).get("hparams", {}).get("reverse_closing", 0.0))  # the run's closing stage past depth 1
    rows = pd.DataFrame([trial_row(task, controller, cfg.eval.seed + i, start, depth, closing) for i in range(n)])
    pd.set_option("display.width", 200)
    print(rows.to_string(index=False, float_format=lambda x: f"{x:.2f}"))
    print("\nmedians by part kind (trials in which the part was held):")
    cols = ["closest_lateral_cm", "closest_height_cm", "held_on_table", "insert_entry_tilt_deg", "insert_max_tilt_deg", "release_step",
            "release_height_cm", "final_lateral_cm"]  # fmt: skip
    held = rows[rows.held_steps > 0].reindex(columns=["kind", *cols])  # a column no trial filled is NaN, not a KeyError
    print(held.groupby("kind")[cols].median().to_string(float_format=lambda x: f"{x:.2f}") if len(held) else "none held")
    seated = rows.groupby("kind")["success"].agg(["sum", "count"])
    print("\nseated: " + ", ".join(f"{k} {int(r['sum'])}/{int(r['count'])}" for k, r in seated.iterrows()))


if __name__ == "__main__":
    if len(sys.argv) < 2 or not sys.argv[1].isdigit():
        _bad_input("usage: python scripts/seat_probe.py <trials> [--start in_hand|over_seat|reverse [--depth D]] [eval overrides ...]")
    main(int(sys.argv[1]), sys.argv[2:])
