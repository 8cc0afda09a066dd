"""Figures of `nasra report` (matplotlib, Agg): Figure 2 (training curves), alpha over an episode, Table 1 bars."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = {"pid_rigid": "tab:red", "impedance_soft": "tab:green", "ppo": "tab:blue", "bc_dagger": "tab:brown", "ppo_bc": "tab:purple", "sac": "tab:orange"}  # Figure 2's, then the extras
PHASE_COLORS = {"approach": "#f2f2f2", "transport": "#dde8f5", "insert": "#f5e6d3", "release": "#e3f1df", "seated": "#ffffff"}


def color(controller: str) -> str:
    return COLORS.get(controller, "tab:gray")


def mean_curve(curves: list[tuple[np.ndarray, np.ndarray]], points: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-seed (steps, values) -> common step grid up to the shortest run, mean and s.d. across seeds."""
    end = min(float(s[-1]) for s, _ in curves)
    start = max(float(s[0]) for s, _ in curves)
    grid = np.linspace(start, end, points) if end > start else np.array([end])
    ys = np.stack([np.interp(grid, s, v) for s, v in curves])
    return grid, ys.mean(axis=0), ys.std(axis=0)


def figure2(
    path: Path,
    reward: dict[str, tuple[np.ndarray, np.ndarray]],
    success: dict[str, tuple[np.ndarray, np.ndarray]],
    baselines: dict[str, tuple[str, float, float]],
    note: str = "",
) -> None:
    """Mean episode reward (left) and success rate (right) against training frames; one thin line per seed,
    the mean across seeds and a +-1 s.d. band; eval means of each controller as horizontal lines.

    reward/success: run label -> (steps, values); baselines: controller -> (label, mean return, success rate)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    panels = [(axes[0], reward, 1, "mean episode reward"), (axes[1], success, 2, "success rate")]
    for ax, curves, idx, ylabel in panels:
        data = [(np.asarray(s, float), np.asarray(v, float)) for s, v in curves.values() if len(s)]
        for s, v in data:
            ax.plot(s, v, color=color("ppo"), alpha=0.25, lw=0.8)
        if data:
            grid, mean, sd = mean_curve(data)
            ax.plot(grid, mean, color=color("ppo"), lw=2, label=f"NASRA training (mean of {len(data)} seed{'s' * (len(data) != 1)})")
            if len(data) > 1:
                ax.fill_between(grid, mean - sd, mean + sd, color=color("ppo"), alpha=0.2, lw=0, label="±1 s.d. across seeds")
        else:
            ax.text(0.5, 0.5, "no training runs", transform=ax.transAxes, ha="center", va="center", color="gray")
        for ctrl, values in baselines.items():
            value = values[idx]
            if np.isfinite(value):
                style = ":" if ctrl == "ppo" else "--"
                ax.axhline(value, color=color(ctrl), ls=style, lw=1.5, label=f"{values[0]} (eval mean)")
        ax.set_xlabel("training timesteps (environment frames)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[1].set_ylim(-0.03, 1.03)
    fig.suptitle("Figure 2: training curves of NASRA (PPO) with the evaluated controllers as references" + (f"\n{note}" if note else ""), fontsize=10)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def alpha_episode(path: Path, traces: dict[str, dict], labels: dict[str, str], f_limit: float, note: str = "",
                  extras: tuple[str, ...] = ()) -> None:  # fmt: skip
    """Stiffness alpha (top: Table 1's controllers; middle, when present: the extra rows) and filtered
    collision force (bottom) over one episode per controller, NASRA's task phases shaded.
    traces: controller -> {"t", "alpha", "force", "phase", "part", "seed", "success"}."""
    has_extras = any(c in extras for c in traces)
    fig, axes = plt.subplots(3 if has_extras else 2, 1, figsize=(10, 7.5 if has_extras else 5.5), sharex=True, constrained_layout=True)
    ref = traces.get("ppo") or next(iter(traces.values()))
    t, phases = np.asarray(ref["t"]), list(ref["phase"])
    i = 0
    while i < len(phases):
        j = i
        while j + 1 < len(phases) and phases[j + 1] == phases[i]:
            j += 1
        for ax in axes:
            ax.axvspan(t[i] - (t[1] - t[0] if len(t) > 1 else 0), t[j], color=PHASE_COLORS.get(phases[i], "#ffffff"), lw=0)
        axes[0].text((t[i] + t[j]) / 2, 1.04, phases[i], ha="center", va="bottom", fontsize=7, color="dimgray")
        i = j + 1
    for ctrl, tr in traces.items():
        outcome = "seated" if tr["success"] else "not seated"
        lbl = f"{labels.get(ctrl, ctrl)} ({outcome})"
        ax = axes[1] if has_extras and ctrl in extras else axes[0]
        ax.step(tr["t"], tr["alpha"], where="post", color=color(ctrl), lw=2 if ctrl == "ppo" else 1.2, label=lbl)
        axes[-1].plot(tr["t"], tr["force"], color=color(ctrl), lw=1.2)
    for ax in axes[:-1]:
        ax.set_ylim(-0.05, 1.15)
        ax.set_ylabel("stiffness α")
    axes[-1].axhline(f_limit, color="k", ls="--", lw=0.8, label=f"F_limit = {f_limit:g} N")
    axes[-1].set_ylabel("collision force F_col (N)")
    axes[-1].set_xlabel("time (s)")
    for ax in axes:
        ax.legend(fontsize=8, loc="upper right")
    part, seed = ref["part"], ref["seed"]
    fig.suptitle(f"α over one episode (seed {seed}, part {part}; shading: {labels.get('ppo', 'reference')} task phase)" + (f"\n{note}" if note else ""), fontsize=10)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def table1_bars(path: Path, rows: list[dict], note: str = "") -> None:
    """Table 1 as bars: ours with 95 % intervals next to the paper's value, one panel per metric.
    rows: {"label", "controller", "ours": {metric: (value, lo, hi)}, "paper": {metric: value}}."""
    metrics = [("success", "task success (%)"), ("cycle_time", "cycle time (s)"), ("peak_force", "peak impact force (N)"), ("safety", "safety index")]
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.8), constrained_layout=True)
    x = np.arange(len(rows))
    w = 0.38
    for ax, (key, title) in zip(axes, metrics, strict=True):
        for i, row in enumerate(rows):
            v, lo, hi = row["ours"].get(key, (np.nan, np.nan, np.nan))
            if np.isfinite(v):
                err = [[max(v - lo, 0)], [max(hi - v, 0)]] if np.isfinite(lo) and np.isfinite(hi) else None
                ax.bar(x[i] - w / 2, v, w, color=color(row["controller"]), yerr=err, capsize=3, label="ours (95 % CI)" if i == 0 else None)
            else:
                ax.text(x[i] - w / 2, 0, "n/a", ha="center", va="bottom", fontsize=7, color="gray")
            p = row["paper"].get(key, np.nan)
            if np.isfinite(p):
                ax.bar(x[i] + w / 2, p, w, color="white", edgecolor=color(row["controller"]), hatch="//", label="paper" if i == 0 else None)
        ax.set_xticks(x, [r["label"] for r in rows], rotation=20, fontsize=8)
        ax.set_ylim(0, 1.25 * max([ax.get_ylim()[1], 1e-9]))  # headroom for the legend
        ax.set_title(title, fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper left", ncol=2)
    fig.suptitle("Table 1: ours (solid, 95 % intervals) vs the paper (hatched)" + (f" — {note}" if note else ""), fontsize=10)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def sample_efficiency(path: Path, curves: list, finals: dict[str, tuple[float, int | None]], labels: dict[str, str], target: float,
                      note: str = "") -> None:  # fmt: skip
    """Success against environment steps (left) and wall-clock minutes (right), per training run: the
    in-training deterministic eval (thin line, few trials) and the 500-trial eval of the evaluated policy
    (marker: at the run's end, or at its snapshot's point). curves: nasra.report_inputs.Curve; finals:
    controller -> (500-trial success of its eval run, the snapshot's training frames or None)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True, constrained_layout=True)
    seen: set[str] = set()
    for cv in curves:
        lbl = labels.get(cv.controller, cv.controller) if cv.controller not in seen else None
        seen.add(cv.controller)
        success, frames = finals.get(cv.controller, (None, None))
        at = np.flatnonzero(cv.steps == cv.demo_steps + frames) if frames is not None else np.zeros(0, int)
        xs, xw = (cv.steps[at[0]], cv.wall_s[at[0]]) if len(at) else (cv.final_steps, cv.final_wall_s)
        for ax, x, xf in ((axes[0], cv.steps, xs), (axes[1], cv.wall_s / 60.0, xw / 60.0)):
            ax.plot(x, 100 * cv.success, color=color(cv.controller), lw=1.2, alpha=0.8, marker=".", ms=4, label=lbl)
            if success is not None:
                ax.plot([xf], [100 * success], color=color(cv.controller), marker="*", ms=13, mec="k", ls="none")
    for ax in axes:
        ax.axhline(100 * target, color="k", ls="--", lw=0.8)
        ax.set_ylim(-3, 103)
        ax.grid(alpha=0.3)
    axes[0].text(0.01, 100 * target + 1.5, f"paper: {100 * target:.1f} %", transform=axes[0].get_yaxis_transform(), fontsize=8)
    axes[0].set_xlabel("environment steps (demonstrations included)")
    axes[1].set_xlabel("wall-clock minutes on this machine (demonstrations included)")
    axes[0].set_ylabel("success on seen parts (%)")
    axes[0].legend(fontsize=8, loc="center right")
    fig.suptitle("Sample efficiency: lines = in-training deterministic eval (20 fixed trials; a warm start's first point is the clone), stars = 500-trial eval of the evaluated policy"
                 + (f"\n{note}" if note else ""), fontsize=9)  # fmt: skip
    fig.savefig(path, dpi=130)
    plt.close(fig)
