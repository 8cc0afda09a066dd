"""Success of several training runs' policy snapshots against environment steps and wall time, in one figure,
with a CSV of every point drawn (the figure's data, to commit beside it).

    python scripts/sample_efficiency_runs.py <out.png> [ymin=<%>] <series> [<series> ...]
    series: "<label>;<run dir>;<validation file>[;demo=<env steps>:<wall s>][;star=<frames>:<eval run dir>]"
            or "csv=<file>[;<label>...]": series of an earlier figure's CSV (all, or those labels), drawn as they were
            measured, for runs whose dirs are gone (the CSV is that figure's committed data)

A validation file holds lines "policy_<frames> <success 0..1> <mean peak force N> [<trials>]" (scripts/validate_snapshots.sh;
200 trials where the count is missing, as in session 18-19 files);
the wall time of a snapshot is its checkpoint's elapsed_s (plus the demonstrations' time), as the run measured it,
so a run that shared the cores with other jobs is drawn slower than it would run alone: say so in its label.
A star is the seen-part test of the snapshot at <frames>: its success and mean peak force are read from
<eval run dir>/trials.parquet by nasra.evaluate.summarize (the metrics' one definition), not typed in."""

import csv
import sys
from pathlib import Path
from typing import NoReturn

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from nasra.config import CellConfig  # noqa: E402
from nasra.evaluate import read_trials, summarize  # noqa: E402
from nasra.rl import checkpoint  # noqa: E402


def fail(problem: str) -> NoReturn:
    print(f"sample_efficiency_runs: {problem}", file=sys.stderr)
    sys.exit(2)


def series_points(spec: str) -> tuple[str, list[dict], dict | None]:
    parts = spec.split(";")
    if len(parts) < 3:
        fail(f"series {parts[0]!r}: needs <label>;<run dir>;<validation file>")
    label, run, val, *opts = parts
    if not Path(val).is_file():
        fail(f"series {label!r}: no validation file {val!r}")
    if bad := [o for o in opts if "=" not in o]:
        fail(f"series {label!r}: options are demo=... or star=..., got {bad} (is there a ';' in the label?)")
    opt = dict(o.split("=", 1) for o in opts)
    demo_steps, demo_s = (float(v) for v in opt.get("demo", "0:0").split(":"))
    points = []
    for line in Path(val).read_text().splitlines():
        name, success, force, trials = (line.split() + ["200"])[:4]
        snap = checkpoint.load(Path(run) / "policies" / f"{name}.pt")
        points.append({"series": label, "kind": "validation", "trials": int(trials), "policy_frames": snap["frames"],
                       "env_steps": int(demo_steps + snap["frames"]), "minutes": round((demo_s + snap["elapsed_s"]) / 60, 2),
                       "success": float(success), "mean_peak_force_n": float(force)})  # fmt: skip
    star = None
    if "star" in opt:
        frames, eval_dir = opt["star"].split(":", 1)
        at = next((p for p in points if p["policy_frames"] == int(frames)), None)
        trials = Path(eval_dir) / "trials.parquet"
        if at is None or not trials.exists():
            problem = f"no validated snapshot at {frames} frames" if at is None else f"no {trials}"
            fail(f"{problem} for the star of {label!r}")
        test = summarize(read_trials(trials), CellConfig().f_limit_n)
        star = {**at, "kind": "test", "trials": test["trials"], "success": round(test["success_rate"], 4),
                "mean_peak_force_n": round(test["peak_force_mean_n"], 4)}  # fmt: skip
    return label, points, star


def csv_series(spec: str) -> list[tuple[str, list[dict], dict | None]]:
    """The series of an earlier CSV of this script, in its order: (label, validation points, test star or None)."""
    path, *labels = spec.removeprefix("csv=").split(";")
    if not Path(path).is_file():
        fail(f"no CSV {path}")
    with open(path, newline="") as f:
        kinds = {"series": str, "kind": str, "trials": int, "policy_frames": int, "env_steps": int}
        rows = [{k: kinds.get(k, float)(v) for k, v in r.items()} for r in csv.DictReader(f)]
    names = list(dict.fromkeys(r["series"] for r in rows))
    if missing := [x for x in labels if x not in names]:
        fail(f"{path} has no series {missing}")
    out = []
    for name in labels or names:
        mine = [r for r in rows if r["series"] == name]
        out.append((name, [r for r in mine if r["kind"] == "validation"], next((r for r in mine if r["kind"] == "test"), None)))
    return out


def main() -> None:
    out = Path(sys.argv[1])
    fig, axes = plt.subplots(1, 2, figsize=(11, 5), sharey=True, constrained_layout=True)
    rows = []
    specs = [a for a in sys.argv[2:] if not a.startswith("ymin=")]
    ymin = float(next((a[5:] for a in sys.argv[2:] if a.startswith("ymin=")), -2))  # ymin=<%>: zoom on the top of the axis
    series = [s for spec in specs for s in (csv_series(spec) if spec.startswith("csv=") else [series_points(spec)])]
    for i, (label, points, star) in enumerate(series):
        rows += points + ([star] if star else [])
        color, ls = f"C{i % 10}", ("-", "--", ":")[i // 10 % 3]  # past ten series the colours repeat with another line style
        for ax, key, scale in ((axes[0], "env_steps", 1e-6), (axes[1], "minutes", 1.0)):
            x, y = [scale * p[key] for p in points], [100 * p["success"] for p in points]
            ax.plot(x, y, marker="o", ms=3, color=color, ls=ls, label=label)
            if star:
                ax.plot([scale * star[key]], [100 * star["success"]], marker="*", ms=13, mec="k", color=color, ls="none")
    for ax in axes:
        ax.axhline(94.2, color="k", ls="--", lw=0.8)
        ax.grid(alpha=0.3)
        ax.set_ylim(ymin, 100)  # default below 0 so that runs at 0 % stay visible
    axes[0].axvline(1.0, color="r", ls=":", lw=0.8)
    axes[1].axvline(60, color="r", ls=":", lw=0.8)
    axes[0].set_xlabel("environment steps, millions (demonstrations included); dotted: 1 M")
    axes[1].set_xlabel("wall-clock minutes as measured (demonstrations included); dotted: 60")
    axes[0].set_ylabel("seen-part success (%)")
    fig.legend(*axes[0].get_legend_handles_labels(), fontsize=7, loc="outside lower center", ncol=2, handlelength=4)
    counts = {kind: "/".join(str(n) for n in sorted({r["trials"] for r in rows if r["kind"] == kind})) for kind in ("validation", "test")}
    fig.suptitle(f"lines: {counts['validation']} validation trials (seeds 1 000 000..) per policy snapshot; stars: {counts['test']} seen test trials of the chosen "
                 "snapshot; thin black dashes: the paper's 94.2 %", fontsize=9)  # fmt: skip
    fig.savefig(out, dpi=130, bbox_inches="tight")  # a long legend row is not clipped
    with open(out.with_suffix(".csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {out} and {out.with_suffix('.csv')} ({len(rows)} points)")


if __name__ == "__main__":
    main()
