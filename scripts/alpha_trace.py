"""α over one episode of a policy, with when it holds the part: does it stiffen when it grips?

    MUJOCO_GL=egl python scripts/alpha_trace.py <out.png> <part> <max trials> [--start KIND [--depth D]] [eval overrides]
    e.g. ... runs/alpha_tilt.png housing 30 controller=ppo controller.checkpoint=runs/train/tilt_open_seed0_2m

Runs eval trials 0, 1, ... (seeds eval.seed + i, as `nasra eval` runs them) until the first trial of <part> in which the part is held
for at least 10 control steps, and plots that trial: α (top, with the held steps shaded), the TCP's distance to
the grasp pose and the part's distance to its seat, the tilts of the tool axis from straight down and of the part's
axis from vertical, and the filtered collision force (bottom). The trial is picked by that rule, so it shows the policy
when it grips, not its typical trial: the probe (scripts/approach_probe.py) gives how often that happens. --start and
--depth begin each trial at a training curriculum's start instead, as in scripts/seat_probe.py.
"""

from __future__ import annotations

import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from nasra.cli import UserError, compose_config
from nasra.control import make_controller
from nasra.rollout import run_episode, split_start
from nasra.task.assembly import AssemblyTask
from nasra.task.metrics import tilt_deg

MIN_HELD_STEPS = 10


def trace_episode(task: AssemblyTask, controller, seed: int, start: str = "pick", depth: float = 0.0, closing: float = 0.0) -> tuple[dict, dict[str, list]]:
    """One trial's trace; `alpha` is the regulator's actual α, `command` the α the controller asked for
    (the two differ only with gripper.response_s > 0)."""
    keys = ("t", "alpha", "command", "held", "grasp_cm", "seat_cm", "tool_tilt", "part_tilt", "force")
    tr: dict[str, list] = {k: [] for k in keys}
    lo, hi = task.alpha_range

    def on_step(t: AssemblyTask, info: dict) -> None:
        command = lo + float(np.clip(t.prev_action[6], 0.0, 1.0)) * (hi - lo)
        values = (info["sim_time"], info["stiffness"], command, bool(info["held"]), 100 * t.grasp_distance(), 100 * t.seat_distance(),
                  np.degrees(t.tool_tilt()), tilt_deg(t.data.xquat[t.ids.part_body]), info["collision_force"])  # fmt: skip
        for k, v in zip(keys, values, strict=True):
            tr[k].append(v)

    return run_episode(task, controller, seed, on_step=on_step, start=start, depth=depth, closing=closing), tr


def plot(path: str, rec: dict, tr: dict[str, list], what: str) -> None:
    t, held = np.asarray(tr["t"]), np.asarray(tr["held"])
    fig, axes = plt.subplots(4, 1, figsize=(9, 8.5), sharex=True, constrained_layout=True)
    dt = t[1] - t[0]
    for ax in axes:
        for i in np.flatnonzero(held):
            ax.axvspan(t[i] - dt, t[i], color="#cfe8cf", lw=0)
    if not np.allclose(tr["command"], tr["alpha"]):
        axes[0].step(t, tr["command"], where="post", color="0.6", lw=0.8, label="commanded α")
    axes[0].step(t, tr["alpha"], where="post", color="C0", lw=1.5, label="stiffness α (= closure)")
    axes[0].set_ylim(-0.05, 1.05)
    axes[0].set_ylabel("α")
    axes[1].plot(t, tr["grasp_cm"], color="C1", label="TCP to grasp pose")
    axes[1].plot(t, tr["seat_cm"], color="C2", label="part to seat")
    axes[1].set_ylabel("distance (cm)")
    axes[2].plot(t, tr["tool_tilt"], color="C4", label="tool axis from straight down")
    axes[2].plot(t, tr["part_tilt"], color="C5", label="part axis from vertical")
    axes[2].set_ylabel("tilt (deg)")
    axes[3].plot(t, tr["force"], color="C3", label="F_col (filtered)")
    axes[3].set_ylabel("force (N)")
    axes[3].set_xlabel("time (s)")
    for ax in axes:
        ax.legend(fontsize=8, loc="upper right")
    outcome = "seated" if rec["success"] else f"not seated ({rec['failure_reason']})"
    title = "\n".join(textwrap.wrap(what, 120))  # the overrides can be long (a parts list)
    fig.suptitle(f"{title}\nseed {rec['seed']}, {rec['part']}, {outcome}; green: part held ({int(held.sum())} of {len(t)} steps)", fontsize=9)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(out: str, part: str, n: int, overrides: list[str]) -> int:
    try:
        start, depth, overrides = split_start(overrides)
        cfg = compose_config("eval", overrides)
    except (ValueError, UserError) as e:
        print(f"alpha_trace.py: {e}", file=sys.stderr)
        return 2
    closing = float((cfg.controller or {}).get("hparams", {}).get("reverse_closing", 0.0))  # the run's closing stage past depth 1
    if part not in (known := [p.name for p in cfg.objects.parts]):
        print(f"alpha_trace.py: no part '{part}' in objects={cfg.objects.name} (parts: {', '.join(known)})", file=sys.stderr)
        return 2
    task, controller = AssemblyTask(cfg), make_controller(cfg)
    for seed in range(cfg.eval.seed, cfg.eval.seed + n):  # trial i: seed eval.seed + i, as in nasra eval
        rec, tr = trace_episode(task, controller, seed, start, depth, closing)
        if rec["part"] == part and sum(tr["held"]) >= MIN_HELD_STEPS:
            alpha, held = np.asarray(tr["alpha"]), np.asarray(tr["held"])
            print(f"seed {seed}: {part} held {int(held.sum())} steps; mean α held {alpha[held].mean():.2f}, not held {alpha[~held].mean():.2f}")
            plot(out, rec, tr, f"{controller.name}, {start} start{f' at depth {depth}' if start == 'reverse' else ''}: {' '.join(overrides)}")
            return 0
    print(f"no {part} trial among seeds {cfg.eval.seed}..{cfg.eval.seed + n - 1} held the part for {MIN_HELD_STEPS} steps", file=sys.stderr)
    return 1


if __name__ == "__main__":
    if len(sys.argv) < 4 or not sys.argv[3].isdigit():
        print("usage: python scripts/alpha_trace.py <out.png> <part> <max trials> [--start KIND [--depth D]] [eval overrides]", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]))
