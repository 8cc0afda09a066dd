"""Validation success of one warm-started run's policy snapshots against environment steps and wall time
(demonstrations included), with the 500-trial test result of the first series' chosen snapshot as a star.
    python scripts/validation_curve.py <out.png> <run dir> <demo env steps> <demo wall s> <test success> <chosen frames> \
        <label>=<validation file> [<label>=<validation file> ...]
A validation file holds lines "policy_<frames> <success 0..1> <mean peak force N> ..." (runs/s19/validate.sh)."""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from nasra.rl import checkpoint  # noqa: E402

out, run, demo_steps, demo_s, test, chosen = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6])
fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True, constrained_layout=True)
for n, arg in enumerate(sys.argv[7:]):
    label, path = arg.split("=", 1)
    rows = [line.split() for line in Path(path).read_text().splitlines() if line.startswith("policy_")]
    frames = [int(r[0].removeprefix("policy_")) for r in rows]
    success = [100 * float(r[1]) for r in rows]
    wall = [(demo_s + checkpoint.load(run / "policies" / f"{r[0]}.pt")["elapsed_s"]) / 60 for r in rows]
    for ax, x in ((axes[0], [demo_steps + f for f in frames]), (axes[1], wall)):
        ax.plot(x, success, marker="o", ms=4, label=label)
    if n > 0:  # the star is the first series' (the shipped variant's) test result
        continue
    i = frames.index(chosen)
    for ax, x in ((axes[0], demo_steps + chosen), (axes[1], wall[i])):
        ax.plot([x], [100 * test], marker="*", ms=14, mec="k", color="gold", ls="none")
for ax in axes:
    ax.axhline(94.2, color="k", ls="--", lw=0.8)
    ax.grid(alpha=0.3)
axes[0].axvline(1e6, color="r", ls=":", lw=0.8)
axes[1].axvline(60, color="r", ls=":", lw=0.8)
axes[0].set_xlabel("environment steps (demonstrations included); dotted: 1 M")
axes[1].set_xlabel("wall-clock minutes, alone on the 2-core machine; dotted: 60")
axes[0].set_ylabel("success on 200 validation trials (%)")
axes[0].legend(fontsize=8, loc="lower right")
fig.suptitle(f"{run.name}: validation by snapshot (lines), 500-trial seen test of the chosen snapshot (star: {100 * test:.1f} %); dashed: the paper's 94.2 %", fontsize=9)
fig.savefig(out, dpi=130)
