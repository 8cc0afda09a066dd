"""A policy lineage's N-trial eval success against its training frames, from the evals' trials tables:

    python scripts/eval_curve.py OUT.png SET=FRAMES:TRIALS.parquet ... [--by-kind] [--peak]

e.g. seen=16.54e6:reports/curriculum_s53/eval_g8O_16.54M_trials.parquet unseen=16.54e6:...unseen_trials.parquet.
Each point is one eval's success with its Wilson 95 % interval (nasra.stats.wilson); points of the same SET are joined.
--by-kind adds a line per part kind of each set. --peak adds a panel below: each eval's mean peak impact force (N) with its
bootstrap 95 % interval (nasra.stats.bootstrap_mean, the one `nasra eval` prints), so success and impact can be read
off the same frames. Prints the points as a table. A bad argument: one line, exit 2.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from nasra.stats import bootstrap_mean, wilson  # noqa: E402

PEAK = "peak_impact_force_n"


def parse(arg: str) -> tuple[str, float, Path]:
    try:
        label, rest = arg.split("=", 1)
        frames, path = rest.split(":", 1)
        return label, float(frames), Path(path)
    except ValueError:
        raise ValueError(f"'{arg}': expected SET=FRAMES:TRIALS.parquet") from None


def main(argv: list[str]) -> int:
    flags = {"--by-kind", "--peak"}
    by_kind, peak = "--by-kind" in argv, "--peak" in argv
    args = [a for a in argv if a not in flags]
    if len(args) < 2:
        print("usage: python scripts/eval_curve.py OUT.png SET=FRAMES:TRIALS.parquet ... [--by-kind] [--peak]", file=sys.stderr)
        return 2
    try:
        points = [parse(a) for a in args[1:]]
        missing = [str(p) for _, _, p in points if not p.exists()]
        if missing:
            raise ValueError(f"no such trials table: {missing[0]}")
        tables = [pd.read_parquet(p) for _, _, p in points]
        if peak and (lacking := [str(p) for (_, _, p), df in zip(points, tables, strict=True) if PEAK not in df]):
            raise ValueError(f"--peak: no {PEAK} column in {lacking[0]}")
    except ValueError as e:
        print(f"eval_curve: {e}", file=sys.stderr)
        return 2
    rows = []
    for (label, frames, _), df in zip(points, tables, strict=True):
        groups = [(label, df)] + ([(f"{label} {k}", g) for k, g in df.groupby("kind")] if by_kind else [])
        for name, g in groups:
            k, n = int(g["success"].sum()), len(g)
            lo, hi = wilson(k, n)
            row = {"line": name, "frames": frames, "seated": k, "trials": n, "success": k / n, "low": lo, "high": hi}
            if peak:
                peak_low, peak_high = bootstrap_mean(g[PEAK].to_numpy())
                row |= {"peak_n": g[PEAK].mean(), "peak_low": peak_low, "peak_high": peak_high}
            rows.append(row)
    table = pd.DataFrame(rows).sort_values(["line", "frames"])
    fig, axes = plt.subplots(2 if peak else 1, 1, figsize=(7, 6.5 if peak else 4), sharex=True, squeeze=False)
    ax = axes[0, 0]
    for name, g in table.groupby("line", sort=False):
        width = 2.0 if " " not in name else 1.0
        ax.errorbar(g["frames"] / 1e6, 100 * g["success"], yerr=[100 * (g["success"] - g["low"]), 100 * (g["high"] - g["success"])],
                    marker="o", capsize=3, lw=width, label=name)  # fmt: skip
        if peak:
            axes[1, 0].errorbar(g["frames"] / 1e6, g["peak_n"], yerr=[(g["peak_n"] - g["peak_low"]).clip(lower=0), (g["peak_high"] - g["peak_n"]).clip(lower=0)],
                                marker="o", capsize=3, lw=width, label=name)  # fmt: skip
    ax.set_ylabel("success % (Wilson 95 %)")
    ax.set_ylim(0, 100)
    if peak:
        axes[1, 0].set_ylabel("mean peak impact, N (bootstrap 95 %)")
        axes[1, 0].set_ylim(bottom=0)
    axes[-1, 0].set_xlabel("training frames (M)")
    for a in axes[:, 0]:
        a.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args[0], dpi=120)
    print(table.to_string(index=False, float_format=lambda x: f"{x:.3f}"))
    print(f"wrote {args[0]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
