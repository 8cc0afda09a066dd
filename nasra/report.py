"""`nasra report`: Table 1, the unseen-object table and Figure 2 from the MLflow store, the paper beside them.

Inputs: per object set (seen, unseen) and controller the latest FINISHED eval run (by start time) unless
pinned with report.eval_runs.<objects>.<controller>=<run id>; the training runs of the shipped policy
(report.train_runs, else <policy_dir>/runs.txt, else the latest PPO training run per seed). Every number
is recomputed from the runs' trials.parquet with nasra.evaluate.summarize (one definition). The files are
made in the Hydra run dir, logged as artifacts of a `report` MLflow run and copied into report.out_dir
only when all are made; with an input missing nothing is written there and the exit code is 1.
"""

from __future__ import annotations

import datetime as dt
import os
import platform
import re
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from nasra.config import NasraConfig, load
from nasra.evaluate import summarize
from nasra.report_inputs import LABELS, OBJECT_SETS, EvalRun, Inputs, gather, label, missing_message
from nasra.rollout import ALPHA_PHASES
from nasra.stats import discordant, mcnemar_exact, mcnemar_midp, wilcoxon_paired, wilson
from nasra.task.metrics import FORCE_RESOLUTION_N

# Table 1 and section 5.3 of the paper
PAPER = {
    "pid_rigid": {"success": 78.4, "cycle_time": 4.2, "peak_force": 45.6, "safety": 0.32},
    "impedance_soft": {"success": 89.1, "cycle_time": 6.8, "peak_force": 12.3, "safety": 0.85},
    "ppo": {"success": 94.2, "cycle_time": 5.1, "peak_force": 15.8, "safety": 0.81},
}
PAPER_UNSEEN = {"ppo": 88.0}
OURS = "ppo"  # the row the paired tests compare every other row with
OUTPUTS = ("table1.md", "table1.csv", "table1.tex", "unseen.md", "unseen.csv", "figure2.png", "alpha_episode.png", "table1_bars.png", "sample_efficiency.png")
README_BEGIN = "<!-- nasra report: begin (generated; edits between these markers are overwritten) -->"
README_END = "<!-- nasra report: end -->"


def row_controllers(inputs: Inputs, cfg: NasraConfig, objects: str = "seen") -> list[str]:
    """Table rows: the paper's controllers, then the extras (report.extras) that have an eval on this set."""
    extras = [c for c in cfg.report.extras if c not in cfg.report.controllers and (objects, c) in inputs.evals]
    return [*cfg.report.controllers, *extras]


def table1_rows(inputs: Inputs, cfg: NasraConfig) -> list[dict]:
    rows = []
    for c in row_controllers(inputs, cfg):
        run = inputs.evals.get(("seen", c))
        row: dict[str, Any] = {"controller": c, "label": label(c), "objects": "seen", "run_id": run.run_id if run else ""}
        if run is not None:
            row.update(summarize(run.trials, cfg.cell.f_limit_n))
        for k, v in PAPER.get(c, {}).items():
            row[f"paper_{k}"] = v
        rows.append(row)
    return rows


def paired(a: pd.DataFrame, b: pd.DataFrame) -> dict[str, Any]:
    """Paired tests of run a against run b over the trial seeds both have (joined on seed)."""
    m = a.merge(b, on="seed", suffixes=("_a", "_b"))
    n_a, n_b = discordant(m["success_a"].to_numpy(), m["success_b"].to_numpy())
    both = m["success_a"].astype(bool) & m["success_b"].astype(bool)
    fa, fb = m["peak_impact_force_n_a"].to_numpy(float), m["peak_impact_force_n_b"].to_numpy(float)
    ca, cb = m.loc[both, "cycle_time_s_a"].to_numpy(float), m.loc[both, "cycle_time_s_b"].to_numpy(float)
    p_f, nz_f = wilcoxon_paired(fa, fb, zero_below=FORCE_RESOLUTION_N)  # older evals hold ~1e-15 N of float residue
    p_c, nz_c = wilcoxon_paired(ca, cb)
    return {
        "pairs": len(m),
        "same_parts": bool((m["part_a"] == m["part_b"]).all()),
        "a_only": n_a,
        "b_only": n_b,
        "mcnemar_exact_p": mcnemar_exact(n_a, n_b),
        "mcnemar_midp": mcnemar_midp(n_a, n_b),
        "force_median_diff_n": float(np.median(fa - fb)) if len(m) else float("nan"),
        "force_wilcoxon_p": p_f,
        "force_nonzero": nz_f,
        "cycle_pairs": int(both.sum()),
        "cycle_median_diff_s": float(np.median(ca - cb)) if len(ca) else float("nan"),
        "cycle_wilcoxon_p": p_c,
        "cycle_nonzero": nz_c,
    }


def paired_tests(inputs: Inputs, cfg: NasraConfig, objects: str = "seen") -> list[dict]:
    ours = inputs.evals.get((objects, OURS))
    out = []
    for c in cfg.report.controllers:
        if c == OURS or ours is None or (objects, c) not in inputs.evals:
            continue
        out.append({"controller": c, **paired(ours.trials, inputs.evals[(objects, c)].trials)})
    return out


def _part_sizes(run: EvalRun) -> dict[str, str]:
    sizes = {}
    for p in (run.config.get("objects") or {}).get("parts") or []:
        dims = p.get("dims") or {}
        r = dims.get("radius")
        sizes[p.get("name")] = f"r = {1000 * r:.0f} mm" + (f", h = {1000 * dims['height']:.0f} mm" if "height" in dims else "") if r else ""
    return sizes


def unseen_rows(inputs: Inputs, cfg: NasraConfig) -> tuple[list[dict], list[str]]:
    """Success per (kind, part) and per kind and overall, one column per controller."""
    present = [c for c in row_controllers(inputs, cfg, "unseen") if ("unseen", c) in inputs.evals]
    frames = {c: inputs.evals[("unseen", c)].trials for c in present}
    sizes: dict[str, str] = {}
    for c in present:
        sizes.update({k: v for k, v in _part_sizes(inputs.evals[("unseen", c)]).items() if v})
    keys = sorted({(k, p) for df in frames.values() for k, p in zip(df["kind"], df["part"], strict=True)})
    groups: list[tuple[str, str, str, Any]] = [(k, p, sizes.get(p, ""), lambda df, k=k, p=p: (df["kind"] == k) & (df["part"] == p)) for k, p in keys]
    for k in sorted({k for k, _ in keys}):
        groups.append((k, "all", "", lambda df, k=k: df["kind"] == k))
    groups.append(("all", "all", "", lambda df: pd.Series(True, index=df.index)))
    rows = []
    for kind, part, size, sel in groups:
        row: dict[str, Any] = {"kind": kind, "part": part, "size": size}
        for c in present:
            if c not in frames:
                continue
            df = frames[c][sel(frames[c])]
            k, n = int(df["success"].sum()), len(df)
            lo, hi = wilson(k, n)
            row.update({f"{c}_successes": k, f"{c}_trials": n, f"{c}_rate": k / n if n else np.nan, f"{c}_ci_low": lo, f"{c}_ci_high": hi})
        rows.append(row)
    return rows, present


# ---------------------------------------------------------------------------------------------- files


def _ci(v: float, lo: float, hi: float, scale: float = 1.0, digits: int = 1) -> str:
    if not np.isfinite(v):
        return "n/a"
    return f"{scale * v:.{digits}f} [{scale * lo:.{digits}f}, {scale * hi:.{digits}f}]"


def _p(p: float) -> str:
    return "n/a" if not np.isfinite(p) else ("< 0.001" if p < 1e-3 else f"{p:.3f}")


def _md_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


METRIC_CELLS = [  # key in the row, ci keys, scale, digits, paper key, paper format
    ("success_rate", "success_ci_low", "success_ci_high", 100.0, 1, "success", "{:.1f}"),
    ("cycle_time_s", "cycle_time_ci_low", "cycle_time_ci_high", 1.0, 2, "cycle_time", "{:.1f}"),
    ("peak_force_mean_n", "peak_force_ci_low", "peak_force_ci_high", 1.0, 2, "peak_force", "{:.1f}"),  # 2: PID-Rigid's ~0.05 N
    ("safety_index", "safety_ci_low", "safety_ci_high", 1.0, 3, "safety", "{:.2f}"),
]


def _cells(row: dict) -> list[tuple[str, str]]:
    out = []
    for key, lo, hi, scale, digits, pkey, pfmt in METRIC_CELLS:
        ours = _ci(row[key], row[lo], row[hi], scale, digits) if key in row else "not run"
        paper = pfmt.format(row[f"paper_{pkey}"]) if f"paper_{pkey}" in row else "—"
        out.append((ours, paper))
    return out


def formula_note(f_limit: float) -> str:
    return (
        f"Safety index = mean over trials of max(0, 1 − F_peak / F_limit), F_peak the trial's peak impact force, "
        f"F_limit = {f_limit:g} N (ISO/TS 15066 quasi-static limit, hand/fingers; `cell.f_limit_n`). The paper calls it "
        "\"the inverse of the peak collision force\" (normalized) without a formula, so its column may be defined differently."
    )


def seeds_section(inputs: Inputs, cfg: NasraConfig) -> list[str]:
    """NASRA across its training seeds (Figure 2's runs): each seed's policy's own evals, then mean ± std
    (sample std, ddof 1) over the seeds that have both evals. Table 1's row is the shipped policy alone."""
    if not inputs.train:
        return []
    body: list[list] = []
    seen: list[tuple[str, float, float]] = []  # (training run, success %, peak force N)
    unseen: list[tuple[str, float, float]] = []
    for t in inputs.train:
        cells = []
        for objects, acc in (("seen", seen), ("unseen", unseen)):
            r = inputs.seed_evals.get((objects, t.run_id))
            if r is None:
                cells += ["no eval", ""]
                continue
            s = summarize(r.trials, cfg.cell.f_limit_n)
            acc.append((t.run_id, 100.0 * s["success_rate"], s["peak_force_mean_n"]))
            cells += [f"{100.0 * s['success_rate']:.1f} ({int(s['trials'])})", f"{s['peak_force_mean_n']:.1f}"]
        body.append([t.seed, f"`{t.run_id}`", *cells])
    both = [(a, b) for a in seen for b in unseen if a[0] == b[0]]
    if len(both) >= 2:
        def ms(x: list[float]) -> str:
            return f"{np.mean(x):.1f} ± {np.std(x, ddof=1):.1f}"

        body.append([f"mean ± std ({len(both)} seeds)", "", ms([a[1] for a, _ in both]), ms([a[2] for a, _ in both]),
                     ms([b[1] for _, b in both]), ms([b[2] for _, b in both])])  # fmt: skip
    header = ["Seed", "Training run", "Seen success % (trials)", "Seen peak N", "Unseen success % (trials)", "Unseen peak N"]
    return ["", f"## {label(OURS)} across training seeds", "", _md_table(header, body), "",
            "Each seed's policy evaluated on the same trial seeds (evals tagged `nasra.train_run`); the std is the sample std over seeds."]  # fmt: skip


def alpha_section(rows: list[dict]) -> list[str]:
    """The stiffness profile of each row (its eval's alpha_<phase> columns; evals recorded before them are left out):
    does a policy go compliant on approach and stiff in transport, as the paper's Fig. 3 claims?"""
    def cell(v: float | None) -> str:
        return f"{v:.2f}" if v is not None and np.isfinite(v) else "—"

    body = [[r["label"], *(cell(r.get(f"alpha_{ph}")) for ph in ALPHA_PHASES)] for r in rows if any(f"alpha_{ph}" in r for ph in ALPHA_PHASES)]
    if not body:
        return []
    return ["", "## Stiffness α by task phase (seen parts)", "", _md_table(["Controller", *ALPHA_PHASES], body), "",
            "Per trial, the mean α the controller chose in each phase (`AssemblyTask.phase()`: approach until the part is held, "
            "transport, insert within 3 cm of the seat, release after it is seated); then the mean over the trials that were in "
            "that phase (`nasra.rollout.run_episode`); — : no trial reached it."]  # fmt: skip


def write_table1(stage: Path, rows: list[dict], tests: list[dict], cfg: NasraConfig, banner: str, inputs: Inputs) -> None:
    f_limit = cfg.cell.f_limit_n
    header = ["Controller", "Success % [95 % CI]", "paper", "Cycle time s [95 % CI]", "paper", "Peak impact N [95 % CI]", "paper",
              "Safety index [95 % CI]", "paper", "N trials"]  # fmt: skip
    body = []
    for r in rows:
        cells = [x for pair in _cells(r) for x in pair]
        body.append([r["label"], *cells, str(int(r["trials"])) if "trials" in r else "0"])
    md = ["# Table 1: comparative analysis of control strategies (seen parts)\n"] + ([banner, ""] if banner else [])
    md += [
        _md_table(header, body),
        "",
        formula_note(f_limit),
        "",
        "Success: seated within tolerance, released and still for 0.2 s before the horizon (Wilson 95 % interval). "
        "Cycle time: mean over successful trials of the sim time to the success event. Peak impact force: mean over trials of "
        "the trial's peak filtered collision force between robot and anything but the grasped part. Cycle time, force and safety: "
        "percentile bootstrap 95 % (10 000 resamples). All recomputed from each run's trials.parquet (`nasra.evaluate.summarize`).",
        "",
        "Runs: " + ", ".join(f"{r['label']} `{r['run_id']}`" for r in rows if r["run_id"]),
    ]
    if tests:
        md += ["", f"## Paired tests: {label(OURS)} vs each baseline (same trial seeds, joined on seed)", ""]
        th = ["Baseline", "pairs", f"success: {label(OURS)} only / baseline only", "McNemar exact p", "mid-p",
              f"peak force: median ({label(OURS)} − baseline) N", "Wilcoxon p", f"cycle time (both seated, n): median ({label(OURS)} − baseline) s", "Wilcoxon p"]  # fmt: skip
        tb = [
            [label(t["controller"]), str(t["pairs"]), f"{t['a_only']} / {t['b_only']}", _p(t["mcnemar_exact_p"]), _p(t["mcnemar_midp"]),
             f"{t['force_median_diff_n']:+.1f}", _p(t["force_wilcoxon_p"]), f"({t['cycle_pairs']}) {t['cycle_median_diff_s']:+.2f}",
             _p(t["cycle_wilcoxon_p"])]
            for t in tests
        ]  # fmt: skip
        md += [
            _md_table(th, tb),
            "",
            "McNemar: exact two-sided binomial test on the discordant pairs, p = min(1, 2 P(X ≤ min(b, c))), X ~ Bin(b + c, 1/2); "
            "mid-p subtracts P(X = min(b, c)). Wilcoxon signed-rank (scipy.stats.wilcoxon, two-sided, zero differences dropped) on "
            f"the per-seed differences of peak impact force (all pairs; a difference of at most {FORCE_RESOLUTION_N:g} N counts as zero: "
            "nasra.task.metrics.FORCE_RESOLUTION_N) and cycle time (pairs where both seated the part).",
        ]
        if not all(t["same_parts"] for t in tests):
            md.append("\n**Warning**: some paired seeds drew different parts: the runs were not made with the same eval config.")
    md += alpha_section(rows)
    md += seeds_section(inputs, cfg)
    (stage / "table1.md").write_text("\n".join(md) + "\n")

    df = pd.DataFrame(rows)
    df.insert(0, "complete", not banner)
    if "trials" in df:
        df["trials"] = df["trials"].astype("Int64")
    df["f_limit_n"] = f_limit
    df.to_csv(stage / "table1.csv", index=False)

    tex = ["% nasra report: Table 1 (generated)" + (f" -- {banner}" if banner else ""), "\\begin{table}[t]", "\\centering",
           "\\caption{Comparative analysis of control strategies on seen parts: ours with 95\\,\\% intervals, the paper's value in parentheses. "
           f"Safety index $=\\max(0, 1 - F_\\mathrm{{peak}}/F_\\mathrm{{limit}})$, trial mean, $F_\\mathrm{{limit}} = {f_limit:g}$\\,N.}}",
           "\\label{tab:table1}", "\\begin{tabular}{lccccr}", "\\toprule",
           "Controller & Success (\\%) & Cycle time (s) & Peak impact force (N) & Safety index & $N$ \\\\", "\\midrule"]  # fmt: skip
    for r in rows:
        cells = []
        for ours, paper in _cells(r):
            ours_tex = ours.replace("[", "{\\scriptsize [").replace("]", "]}") if "[" in ours else ours
            cells.append(f"{ours_tex} ({paper})")
        tex.append(f"{r['label']} & " + " & ".join(cells) + f" & {int(r['trials']) if 'trials' in r else 0} \\\\")
    tex += ["\\bottomrule", "\\end{tabular}", "\\end{table}"]
    (stage / "table1.tex").write_text("\n".join(tex) + "\n")


def write_unseen(stage: Path, rows: list[dict], present: list[str], tests: list[dict], banner: str) -> None:
    title = "# Unseen objects: success per controller by shape and size\n"
    md = [title] + ([banner, ""] if banner else [])
    header = ["Kind", "Part", "Size", *[f"{label(c)} % [95 % CI] (k/n)" for c in present]]
    body = []
    for r in rows:
        cells = [f"{_ci(r[f'{c}_rate'], r[f'{c}_ci_low'], r[f'{c}_ci_high'], 100.0, 1)} ({r[f'{c}_successes']}/{r[f'{c}_trials']})" for c in present]
        name = r["part"] if r["part"] != "all" else ("**all**" if r["kind"] != "all" else "")
        kind = r["kind"] if r["kind"] != "all" else "**all unseen**"
        body.append([kind, name, r["size"], *cells])
    body.append(["paper", "", "", *[f"{PAPER_UNSEEN[c]:.0f}" if c in PAPER_UNSEEN else "—" for c in present]])
    md += [_md_table(header, body), "", "Success: Wilson 95 % intervals. The paper reports only NASRA's overall unseen success (88 %)."]
    if tests:
        md += ["", f"Paired McNemar (exact) of {label(OURS)} vs each baseline on unseen parts: "
               + "; ".join(f"{label(t['controller'])}: {t['a_only']} / {t['b_only']} discordant, p = {_p(t['mcnemar_exact_p'])}" for t in tests)]  # fmt: skip
    (stage / "unseen.md").write_text("\n".join(md) + "\n")
    pd.DataFrame(rows).to_csv(stage / "unseen.csv", index=False)


# ---------------------------------------------------------------------------------------------- figures


def _trace(run: EvalRun) -> dict:
    """Roll out trial 0 of the eval's own config, recording alpha, collision force and phase."""
    from nasra.control import make_controller
    from nasra.rollout import run_episode
    from nasra.task.assembly import AssemblyTask

    raw = {k: v for k, v in run.config.items() if k not in ("report", "train", "bench", "experiment", "debug")}
    ecfg = load(raw)
    task, controller = AssemblyTask(ecfg), make_controller(ecfg)
    tr: dict[str, list] = {"t": [], "alpha": [], "force": [], "phase": []}

    def on_step(_task, info: dict) -> None:
        tr["t"].append(info["sim_time"])
        tr["alpha"].append(info["stiffness"])
        tr["force"].append(info["collision_force"])
        tr["phase"].append(info["phase"])

    seed = int(ecfg.eval.seed)
    rec = run_episode(task, controller, seed, on_step=on_step)
    return {**tr, "part": rec["part"], "seed": seed, "success": rec["success"]}


def snapshot_frames(run: EvalRun) -> int | None:
    """The training frames of the evaluated policy when its checkpoint is a run's snapshot
    (policies/policy_<frames>.pt), else None (a final checkpoint or a shipped policy)."""
    m = re.search(r"policy_(\d+)\.pt$", str((run.config.get("controller") or {}).get("checkpoint") or ""))
    return int(m.group(1)) if m else None


def make_figures(stage: Path, inputs: Inputs, rows: list[dict], cfg: NasraConfig, note: str) -> list[str]:
    from nasra import figures

    notes = []
    baselines = {c: (label(c), float(inputs.evals[("seen", c)].trials["return"].mean()), float(inputs.evals[("seen", c)].trials["success"].mean()))
                 for c in cfg.report.controllers if ("seen", c) in inputs.evals}  # fmt: skip
    reward = {f"seed {t.seed}": t.reward for t in inputs.train}
    success = {f"seed {t.seed}": t.success for t in inputs.train if len(t.success[0])}
    figures.figure2(stage / "figure2.png", reward, success, baselines, note)

    bar_rows = []
    for r in rows:
        ours = {}
        for (key, lo, hi, scale, _, pkey, _) in METRIC_CELLS:
            if key in r:
                ours[pkey] = (scale * r[key], scale * r[lo], scale * r[hi])
        bar_rows.append({"label": r["label"], "controller": r["controller"], "ours": ours, "paper": {k: r[f"paper_{k}"] for k in PAPER.get(r["controller"], {})}})
    figures.table1_bars(stage / "table1_bars.png", bar_rows, note)

    if inputs.curves:
        finals = {c: (float(inputs.evals[("seen", c)].trials["success"].mean()), snapshot_frames(inputs.evals[("seen", c)]))
                  for c in {cv.controller for cv in inputs.curves} if ("seen", c) in inputs.evals}  # fmt: skip
        figures.sample_efficiency(stage / "sample_efficiency.png", inputs.curves, finals, LABELS, PAPER[OURS]["success"] / 100.0, note)
    else:
        notes.append("sample-efficiency figure: skipped, no training runs")
    if not cfg.report.alpha_figure:
        notes.append("alpha figure: switched off (report.alpha_figure=false)")
    elif ("seen", OURS) not in inputs.evals:
        notes.append(f"alpha figure: skipped, no {label(OURS)} eval run on seen parts")
    else:
        traces: dict[str, dict] = {}
        for c in row_controllers(inputs, cfg):
            run = inputs.evals.get(("seen", c))
            if run is None:
                continue
            if not run.config:
                notes.append(f"alpha figure: {label(c)} run {run.run_id} has no config.yaml, left out")
                continue
            try:
                traces[c] = _trace(run)
            except Exception as e:  # noqa: BLE001 - a controller that cannot be rebuilt here is left out, with the reason
                notes.append(f"alpha figure: could not roll out {label(c)} from run {run.run_id}'s config ({type(e).__name__}: {e})")
        if OURS in traces:
            figures.alpha_episode(stage / "alpha_episode.png", traces, LABELS, cfg.cell.f_limit_n, note, tuple(cfg.report.extras))
        else:
            notes.append(f"alpha figure: skipped, {label(OURS)} could not be rolled out")
    return notes


# ---------------------------------------------------------------------------------------------- README, MLflow, main


def _eval_command(run: EvalRun) -> str:
    """The command that made an eval: its Hydra overrides when the run dir is still there, else from its params."""
    rd = run.tags.get("nasra.run_dir", "")
    ov = Path(rd) / ".hydra" / "overrides.yaml" if rd else None
    if ov is not None and ov.exists():
        args = [str(a) for a in (OmegaConf.to_container(OmegaConf.load(ov)) or [])]
    else:
        args = [f"controller={run.controller}"] + (["+objects=unseen"] if run.objects == "unseen" else [])
        args += [f"eval.trials={run.params.get('trials', '?')}", f"eval.seed={run.params.get('seed', '?')}"]
    return "nasra eval " + " ".join(args)


def _report_command() -> str:
    try:
        from hydra.core.hydra_config import HydraConfig

        return " ".join(["nasra report", *HydraConfig.get().overrides.task])
    except Exception:  # noqa: BLE001 - called outside a Hydra app
        return "nasra report"


def _machine() -> str:
    import mujoco

    return (f"{platform.node()} ({platform.platform()}, {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs; "
            f"Python {platform.python_version()}, MuJoCo {mujoco.__version__})")  # fmt: skip


def readme_section(inputs: Inputs, cfg: NasraConfig, uri: str, report_run: str | None, commit: str, when: dt.datetime, banner: str, notes: list[str]) -> str:
    lines = [README_BEGIN, "## How the results in this folder were made", ""]
    if banner:
        lines += [banner, ""]
    lines += [
        f"- Generated {when:%Y-%m-%d %H:%M} UTC by `{_report_command()}` at git commit `{commit}`",
        f"- Machine: {_machine()}",
        f"- MLflow store `{uri}`, experiment `{cfg.logger.experiment}`"
        + (f", report run `{report_run}` (tag nasra.command=report; these files are its artifacts)" if report_run else " (report.log_mlflow=false: no report run)"),
        "- Files: table1.md / .csv / .tex (Table 1 and the paired tests), unseen.md / .csv, figure2.png (training curves), "
        "table1_bars.png, alpha_episode.png (α over one episode), sample_efficiency.png (success vs environment steps and wall time; extras included)",
        "",
        "### Eval runs",
        "",
    ]
    body = []
    for objects in OBJECT_SETS:
        for c in row_controllers(inputs, cfg, objects):
            r = inputs.evals.get((objects, c))
            if r is None:
                body.append([label(c), objects, "missing", "", "", "", ""])
                continue
            body.append([label(c), objects, f"`{r.run_id}`", str(len(r.trials)), f"{r.start:%Y-%m-%d %H:%M}", f"`{r.tags.get('nasra.git_commit', '?')}`", f"`{_eval_command(r)}`"])
    lines += [_md_table(["Controller", "Objects", "MLflow run", "Trials", "Started (UTC)", "Git commit", "Command"], body), ""]
    lines += ["### Training runs (Figure 2)", "", f"Source: {inputs.train_source or 'none'}", ""]
    if inputs.train:
        tb = [[f"`{t.run_id}`", t.seed, f"{int(t.reward[0][-1]):,}", f"{t.start:%Y-%m-%d %H:%M}", f"`{t.tags.get('nasra.git_commit', '?')}`"] for t in inputs.train]
        lines += [_md_table(["MLflow run", "Seed", "Last logged frame", "Started (UTC)", "Git commit"], tb), ""]
    else:
        lines += ["No training runs were found.", ""]
    store = f" logger.tracking_uri={cfg.logger.tracking_uri}" if cfg.logger.tracking_uri else ""
    lines += [
        "### Reproduce",
        "",
        "```",
        f"nasra train -m controller=ppo seed=0,1,2{store}     # then list the run ids in {cfg.report.policy_dir}/runs.txt",
        f"nasra eval -m controller=pid_rigid,impedance_soft,ppo{store}",
        f"nasra eval -m controller=pid_rigid,impedance_soft,ppo +objects=unseen{store}",
        f"nasra report{store}",
        "```",
        "",
        "Eval machines are not recorded by `nasra eval`; the machine above is the one that made the report. "
        "Trial i of every eval uses seed eval.seed + i, so the rows are paired.",
    ]
    if notes:
        lines += ["", "Notes:", *[f"- {n}" for n in notes]]
    lines.append(README_END)
    return "\n".join(lines) + "\n"


def merged_readme(existing: Path, section: str) -> str:
    """Replace the generated section of an existing README, keeping what others wrote around it."""
    if not existing.exists():
        return "# Results\n\n" + section
    text = existing.read_text()
    if README_BEGIN in text and README_END in text:
        head, rest = text.split(README_BEGIN, 1)
        tail = rest.split(README_END, 1)[1]
        return head + section.rstrip("\n") + tail
    return text.rstrip("\n") + "\n\n" + section


def publish(stage: Path, out_dir: Path, names: list[str]) -> None:
    """Copy the finished files into out_dir (each replaced atomically), dropping outputs of earlier reports not made now."""
    out_dir.mkdir(parents=True, exist_ok=True)
    for name in names:
        tmp = out_dir / f".{name}.tmp"
        shutil.copy2(stage / name, tmp)
        os.replace(tmp, out_dir / name)
    for name in OUTPUTS:
        if name not in names and (out_dir / name).exists():
            (out_dir / name).unlink()


def main(cfg: NasraConfig, run_dir: Path) -> int:
    import mlflow

    from nasra.tracking import experiment_id, git_commit

    rc = cfg.report
    out_dir = Path(rc.out_dir)
    with tempfile.TemporaryDirectory() as tmp:
        inputs, _client, uri = gather(cfg, tmp)
        if inputs.missing and not rc.allow_missing:
            print(missing_message(cfg, inputs, uri), file=sys.stderr)
            return 1
        banner = ""
        if inputs.missing:
            banner = "**INCOMPLETE (report.allow_missing=true, for development): missing " + "; ".join(inputs.missing) + "**"
            print(f"nasra report: {len(inputs.missing)} input(s) missing, making an INCOMPLETE report (report.allow_missing=true)", file=sys.stderr)
        note = "INCOMPLETE: inputs missing (report.allow_missing=true)" if inputs.missing else ""

        stage = run_dir / "report"
        if stage.exists():
            shutil.rmtree(stage)
        stage.mkdir(parents=True)
        rows = table1_rows(inputs, cfg)
        write_table1(stage, rows, paired_tests(inputs, cfg, "seen"), cfg, banner, inputs)
        urows, present = unseen_rows(inputs, cfg)
        write_unseen(stage, urows, present, paired_tests(inputs, cfg, "unseen"), banner)
        notes = make_figures(stage, inputs, rows, cfg, note)
        for n in notes:
            print(f"nasra report: {n}")

        commit, when = git_commit(), dt.datetime.now(dt.UTC)
        readme = out_dir / "README.md"
        if rc.log_mlflow:
            tags = {"nasra.command": "report", "nasra.git_commit": commit, "nasra.run_dir": str(run_dir.resolve()), "nasra.complete": str(not inputs.missing).lower()}
            with mlflow.start_run(experiment_id=experiment_id(cfg.logger), run_name="report", tags=tags) as run:
                (stage / "README.md").write_text(merged_readme(readme, readme_section(inputs, cfg, uri, run.info.run_id, commit, when, banner, notes)))
                params = {f"eval.{o}.{c}": r.run_id for (o, c), r in inputs.evals.items()}
                params["train_runs"] = ",".join(t.run_id for t in inputs.train) or "none"
                mlflow.log_params(params)
                mlflow.log_artifacts(str(stage))
                report_run = run.info.run_id
        else:
            (stage / "README.md").write_text(merged_readme(readme, readme_section(inputs, cfg, uri, None, commit, when, banner, notes)))
            report_run = None
    names = sorted(p.name for p in stage.iterdir() if p.is_file())
    publish(stage, out_dir, names)
    print((stage / "table1.md").read_text())
    print(f"wrote {', '.join(names)} to {out_dir}/" + (f" (MLflow report run {report_run})" if report_run else ""))
    return 0
