"""A policy lineage's N-trial eval success against its training frames, from the evals' trials tables:

    python scripts/eval_curve.py OUT.png SET=FRAMES:TRIALS.parquet ... [--by-kind]

e.g. seen=16.54e6:reports/curriculum_s53/eval_g8O_16.54M_trials.parquet unseen=16.54e6:...unseen_trials.parquet.
Each point is one eval's success with its Wilson 95 % interval (nasra.stats.wilson); points of the same SET are joined.
--by-kind adds a line per part kind of each set. Prints the points as a table. A bad argument: one line, exit 2.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from nasra.stats import wilson  # noqa: E402


def parse(arg: str) -> tuple[str, float, Path]:
    try:
        label, rest = arg.split("=", 1)
        frames, path = rest.split(":", 1)
        return label, float(frames), Path(path)
    except ValueError:
        raise ValueError(f"'{arg}': expected SET=FRAMES:TRIALS.parquet") from None


def main(argv: list[str]) -> int:
    by_kind = "--by-kind" in argv
    args = [a for a in argv if a != "--by-kind"]
    if len(args) < 2:
        print("usage: python scripts/eval_curve.py OUT.png SET=FRAMES:TRIALS.parquet ... [--by-kind]", file=sys.stderr)
        return 2
    try:
        points = [parse(a) for a in args[1:]]
        missing = [str(p) for _, _, p in points if not p.exists()]
        if missing:
            raise ValueError(f"no such trials table: {missing[0]}")
    except ValueError as e:
        print(f"eval_curve: {e}", file=sys.stderr)
        return 2
    rows = []
    for label, frames, path in points:
        df = pd.read_parquet(path)
        groups = [(label, df)] + ([(f"{label} {k}", g) for k, g in df.groupby("kind")] if by_kind else [])
        for name, g in groups:
            k, n = int(g["success"].sum()), len(g)
            lo, hi = wilson(k, n)
            rows.append({"line": name, "frames": frames, "seated": k, "trials": n, "success": k / n, "low": lo, "high": hi})
    table = pd.DataFrame(rows).sort_values(["line", "frames"])
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, g in table.groupby("line", sort=False):
        width = 2.0 if " " not in name else 1.0
        ax.errorbar(g["frames"] / 1e6, 100 * g["success"], yerr=[100 * (g["success"] - g["low"]), 100 * (g["high"] - g["success"])],
                    marker="o", capsize=3, lw=width, label=name)  # fmt: skip
    ax.set_xlabel("training frames (M)")
    ax.set_ylabel("success % (Wilson 95 %)")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args[0], dpi=120)
    print(table.to_string(index=False, float_format=lambda x: f"{x:.3f}"))
    print(f"wrote {args[0]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
