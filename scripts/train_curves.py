"""One training metric of several runs against frames, from the MLflow store, as a figure and a table:

    python scripts/train_curves.py reports/held_fraction.png 9546fa68=grasp_fingers=3 edd665d3=grasp_term=both_stages \
        [--metric train/held_fraction] [--bin 100000] [logger.tracking_uri=...]

Each RUN=LABEL names a training run by its MLflow id (a unique prefix will do), or by a metrics export of one (a .csv or
.csv.gz with columns key, step, value, as under reports/curriculum_s4*/); RUN@METRIC=LABEL plots another metric
of it (e.g. 28f2abdf@train/success_rate_over_seat=over-seat 28f2abdf@train/success_rate_pick=pick). Per run, the metric's iterations are
averaged over bins of --bin frames (the raw series is noisy: one value per 4 096-frame batch); the figure shows one
line per run, and the table printed to stdout has a column per run (the bin's upper edge in frames, then its mean).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from nasra.cli import UserError, compose_config
from nasra.report_inputs import _history  # noqa: PLC2701 - the report's one reader of a metric's history
from nasra.tracking import tracking_uri


def binned(steps: np.ndarray, values: np.ndarray, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Mean of the values in each ((k - 1) * width, k * width] frame bin that holds any: (the bins' upper edges,
    the means). A last bin less than half full (a run's end just past an edge) is merged into the one before."""
    k = np.ceil(steps / width).astype(int)
    last = k.max()
    if last > k.min() and steps.max() - (last - 1) * width < width / 2:
        k[k == last] = last - 1
    edges = np.unique(k)
    return edges * width, np.array([values[k == e].mean() for e in edges])


def _run_id(client, prefix: str) -> str:
    experiments = [e.experiment_id for e in client.search_experiments()]
    hits = [r.info.run_id for r in client.search_runs(experiments, max_results=5000) if r.info.run_id.startswith(prefix)]
    if len(hits) != 1:
        raise UserError(f"run id prefix {prefix!r}: {'no run' if not hits else f'{len(hits)} runs'} in the store")
    return hits[0]


def _exported(path: str, metric: str) -> tuple[np.ndarray, np.ndarray]:
    """A metric's history from a metrics export (reports/README.md: sqlite3 -csv of the store's metrics table)."""
    import pandas as pd

    try:
        rows = pd.read_csv(path, usecols=["key", "step", "value"])
    except (OSError, ValueError) as e:
        raise UserError(f"{path}: not a metrics export ({e})") from None
    rows = rows[rows.key == metric].sort_values("step")
    return rows.step.to_numpy(), rows.value.to_numpy()


def main(argv: list[str]) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="figure path (.png)")
    ap.add_argument("runs", nargs="+", help="RUN=LABEL pairs, then optional Hydra overrides (logger.tracking_uri=...)")
    ap.add_argument("--metric", default="train/held_fraction")
    ap.add_argument("--bin", type=int, default=100_000, help="frames per averaging bin")
    args = ap.parse_args(argv)
    if args.bin <= 0:
        raise UserError(f"--bin {args.bin}: must be a positive number of frames")
    pairs = [r for r in args.runs if not r.startswith("logger.")]
    bad = [p for p in pairs if not p.split("=", 1)[0] or "=" not in p]
    if not pairs or bad:
        raise UserError(f"{bad[0] if bad else 'no run'}: give RUN=LABEL pairs (RUN: an MLflow run id or a unique prefix of one)")
    cfg = compose_config("report", [r for r in args.runs if r.startswith("logger.")])
    from mlflow.tracking import MlflowClient

    client = MlflowClient(tracking_uri(cfg.logger))
    curves = {}
    metrics = set()
    for pair in pairs:
        prefix, name = pair.split("=", 1)
        prefix, _, metric = prefix.partition("@")
        metric = metric or args.metric
        metrics.add(metric)
        export = prefix.endswith((".csv", ".csv.gz"))
        steps, values = _exported(prefix, metric) if export else _history(client, _run_id(client, prefix), metric)
        if not len(steps):
            raise UserError(f"run {prefix}: no {metric} in the {'export' if export else 'store'}")
        curves[name] = binned(steps, values, args.bin)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    for name, (x, y) in curves.items():
        ax.plot(x, y, marker="o", ms=3, label=name)
    ax.set_xlabel("training frames")
    ax.set_ylabel(f"{metrics.pop() if len(metrics) == 1 else 'metric'} (mean per {args.bin:,} frames)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(args.out, dpi=130)
    plt.close(fig)

    grid = sorted({int(e) for x, _ in curves.values() for e in x})
    print("frames     " + "  ".join(f"{n[:22]:>22}" for n in curves))
    for g in grid:
        cells = [f"{y[x == g][0]:22.4f}" if (x == g).any() else " " * 22 for x, y in curves.values()]
        print(f"{g:>9,}  " + "  ".join(cells))
    print(f"figure: {args.out}")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except UserError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
