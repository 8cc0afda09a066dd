"""`nasra eval`: paired N-trial evaluations. Trial i uses seed eval.seed + i for everything random in it,
so every controller faces the same situations. One record per trial goes to <run dir>/trials.parquet
as it finishes (atomic rewrite), so an interrupted eval rerun with the same run dir resumes. A learned policy's
weights, as evaluated, are kept beside them (<run dir>/policy.pt, freeze_policy)."""

from __future__ import annotations

import dataclasses
import multiprocessing as mp
import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import OmegaConf
from tqdm import tqdm

from nasra.config import NasraConfig, default_workers
from nasra.control import make_controller
from nasra.rollout import ALPHA_PHASES, run_episode
from nasra.stats import bootstrap_mean, wilson
from nasra.sweep import job_cpus
from nasra.task.assembly import AssemblyTask

TRIALS_FILE = "trials.parquet"
POLICY_FILE = "policy.pt"  # a learned controller's weights as evaluated (freeze_policy)
COLUMNS = [
    "trial", "seed", "controller", "objects", "part", "kind", "success", "cycle_time_s", "peak_impact_force_n",
    "assembly_force_n", "safety_index", "failure_reason", "held", "over_seat", "peak_impact_phase", "return", "steps", "sim_time_s",
    *(f"alpha_{ph}" for ph in ALPHA_PHASES),
]  # fmt: skip

_worker: dict[str, Any] = {}


def _init_worker(cfg: NasraConfig, run_dir: str | None, controller: Any = None) -> None:
    """A trial process's task and controller (in one-worker evals, the main process's own controller, not built again)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass
    _worker.update(cfg=cfg, task=AssemblyTask(cfg), controller=controller or make_controller(cfg), run_dir=run_dir)


def _run_trial(trial: int) -> dict:
    cfg: NasraConfig = _worker["cfg"]
    task, controller = _worker["task"], _worker["controller"]
    seed = cfg.eval.seed + trial
    recorder = None
    if trial < cfg.eval.videos and _worker["run_dir"]:
        from nasra.video import EpisodeRecorder

        recorder = EpisodeRecorder(Path(_worker["run_dir"]) / "videos" / f"trial_{trial:04d}.mp4")
    rec = run_episode(task, controller, seed, on_step=recorder)
    if recorder is not None:
        recorder.close()
    return {"trial": trial, "controller": controller.name, "objects": cfg.objects.name, **rec}


def read_trials(path: Path) -> pd.DataFrame:
    return pd.read_parquet(path) if path.exists() else pd.DataFrame(columns=COLUMNS)


def _write_atomic(df: pd.DataFrame, path: Path) -> None:
    tmp = path.with_suffix(".parquet.tmp")
    df.sort_values("trial").to_parquet(tmp, index=False)
    os.replace(tmp, path)


def summarize(df: pd.DataFrame, f_limit: float) -> dict[str, float]:
    """The eval's metrics (design.md): success with Wilson 95 %, mean cycle time over successes and mean
    peak impact force with bootstrap 95 %, p95 peak force, safety index max(0, 1 - F_peak/F_limit) averaged
    over trials (each trial's own peak)."""
    n = len(df)
    k = int(df["success"].sum())
    lo, hi = wilson(k, n)
    cyc = df.loc[df["success"].astype(bool), "cycle_time_s"].to_numpy(dtype=float)
    force = df["peak_impact_force_n"].to_numpy(dtype=float)
    safety = np.maximum(0.0, 1.0 - force / f_limit)
    c_lo, c_hi = bootstrap_mean(cyc)
    f_lo, f_hi = bootstrap_mean(force)
    s_lo, s_hi = bootstrap_mean(safety)
    return {
        "trials": n,
        "success_rate": k / n if n else float("nan"),
        "success_ci_low": lo,
        "success_ci_high": hi,
        "cycle_time_s": float(cyc.mean()) if cyc.size else float("nan"),
        "cycle_time_ci_low": c_lo,
        "cycle_time_ci_high": c_hi,
        "peak_force_mean_n": float(force.mean()) if n else float("nan"),
        "peak_force_ci_low": f_lo,
        "peak_force_ci_high": f_hi,
        "peak_force_p95_n": float(np.percentile(force, 95)) if n else float("nan"),
        "safety_index": float(safety.mean()) if n else float("nan"),
        "safety_ci_low": s_lo,
        "safety_ci_high": s_hi,
        "mean_return": float(df["return"].mean()) if n else float("nan"),
        # the stiffness profile: per phase, the mean over the trials that were in it of their mean alpha there
        **{c: float(df[c].mean()) for c in (f"alpha_{ph}" for ph in ALPHA_PHASES) if c in df},
        **funnel(df),
    }


def funnel(df: pd.DataFrame) -> dict[str, float]:
    """How far the trials got, and where their impacts peaked: the share held, held over the seat (the insert phase)
    and seated; per phase, the share of trials whose peak impact force came in it and those trials' mean peak.
    Empty for a table with trials recorded before these columns (a mixed table would count a subset)."""
    cols = ("held", "over_seat", "peak_impact_phase")
    if len(df) == 0 or any(c not in df or df[c].isna().any() for c in cols):
        return {}
    out = {"held_rate": float(df["held"].astype(bool).mean()), "over_seat_rate": float(df["over_seat"].astype(bool).mean())}
    for ph in ALPHA_PHASES:
        at = df["peak_impact_phase"] == ph
        out[f"peak_in_{ph}_rate"] = float(at.mean())
        out[f"peak_in_{ph}_mean_n"] = float(df.loc[at, "peak_impact_force_n"].mean()) if at.any() else float("nan")
    return out


def _newtons(f: float) -> str:
    """A force for the summary: tenths of a newton, thousandths below 1 N (PID-Rigid's mean is ~0.05 N)."""
    return f"{f:.1f}" if f >= 1.0 else f"{f:.3f}"


def format_summary(name: str, objects: str, s: dict[str, float]) -> str:
    pct = 100.0
    return (
        f"{name} on {objects} parts, {s['trials']} trials\n"
        f"  success     {pct * s['success_rate']:5.1f} %  (Wilson 95 %: {pct * s['success_ci_low']:.1f}-{pct * s['success_ci_high']:.1f})\n"
        + cycle_line(s)
        + f"  peak impact {_newtons(s['peak_force_mean_n']):>5} N  mean (95 %: {_newtons(s['peak_force_ci_low'])}-{_newtons(s['peak_force_ci_high'])}),"
        f" p95 {_newtons(s['peak_force_p95_n'])} N\n"
        f"  safety idx  {s['safety_index']:5.3f}    max(0, 1 - F_peak / F_limit), trial mean"
        + alpha_line(s)
        + funnel_lines(s)
    )


def cycle_line(s: dict[str, float]) -> str:
    """The summary's cycle time line: a mean over the successful trials, so n/a when there were none."""
    if not np.isfinite(s["cycle_time_s"]):
        return "  cycle time    n/a    (no successful trial)\n"
    return f"  cycle time  {s['cycle_time_s']:5.2f} s  (successes; bootstrap 95 %: {s['cycle_time_ci_low']:.2f}-{s['cycle_time_ci_high']:.2f})\n"


def alpha_line(s: dict[str, float]) -> str:
    """The summary's stiffness profile line (empty for trials tables from before it was recorded)."""
    cells = [f"{ph} {s[f'alpha_{ph}']:.2f}" for ph in ALPHA_PHASES if f"alpha_{ph}" in s]
    return "\n  alpha       " + " | ".join(cells) + "  (mean stiffness by task phase)" if cells else ""


def funnel_lines(s: dict[str, float]) -> str:
    """The summary's funnel and peak-phase lines (empty without funnel())."""
    if "held_rate" not in s:
        return ""
    pct = 100.0
    funnel_cells = f"held {pct * s['held_rate']:.1f} % | over seat {pct * s['over_seat_rate']:.1f} % | seated {pct * s['success_rate']:.1f} %"
    peaks = [f"{ph} {pct * s[f'peak_in_{ph}_rate']:.1f} %" + (f" ({_newtons(s[f'peak_in_{ph}_mean_n'])} N)" if s[f"peak_in_{ph}_rate"] else "")
             for ph in ALPHA_PHASES]  # fmt: skip
    return (f"\n  reached     {funnel_cells}  (share of trials)"
            f"\n  peak in     {' | '.join(peaks)}  (share of trials, their mean peak)")


def _check_resume(df: pd.DataFrame, cfg: NasraConfig, controller_name: str, path: Path) -> None:
    from nasra.cli import UserError

    if df.empty:
        return
    wrong = df[(df["seed"] != cfg.eval.seed + df["trial"]) | (df["controller"] != controller_name) | (df["objects"] != cfg.objects.name)]
    if len(wrong):
        row = wrong.iloc[0]
        raise UserError(
            f"{path} holds trials of another eval (controller={row['controller']}, objects={row['objects']}, seed={row['seed']} "
            f"for trial {row['trial']}); pick a new hydra.run.dir"
        )


def _acting_tensors(state: dict[str, Any]) -> dict[str, Any]:
    """What decides a policy's actions: its actor's tensors and its observation normalizer."""
    return {**state["actor"], "obs_loc": state["obs_loc"], "obs_scale": state["obs_scale"]}


def freeze_policy(cfg: NasraConfig, controller: Any, run_dir: Path) -> NasraConfig:
    """The config the trial workers build their controller from. A learned policy's weights, as this process loaded
    them, go to run_dir/POLICY_FILE (with the file they came from) and the workers load that copy: a checkpoint
    rewritten during the eval (the last.pt of a run still training, a newer finished run) cannot change what is
    evaluated, and the eval dir keeps what it evaluated. An eval dir whose copy holds other weights is refused."""
    import torch

    from nasra.cli import UserError
    from nasra.rl import checkpoint

    state = getattr(controller, "policy_state", None)
    if state is None:  # a baseline, or an ensemble of files
        return cfg
    frozen = run_dir / POLICY_FILE
    if frozen.is_file():
        kept = checkpoint.load(frozen)
        old, new = _acting_tensors(kept), _acting_tensors(state)
        if old.keys() != new.keys() or not all(torch.equal(old[k], v) for k, v in new.items()):
            raise UserError(f"{run_dir} holds trials of another policy ({kept.get('evaluated_from')}); pick a new hydra.run.dir")
    else:
        checkpoint.save({**state, "evaluated_from": str(controller.source)}, frozen)
    return dataclasses.replace(cfg, controller={**cfg.controller, "checkpoint": str(frozen)})


def run_trials(cfg: NasraConfig, run_dir: Path, progress: bool = True) -> tuple[pd.DataFrame, Any]:
    """Run the trials not yet in run_dir/trials.parquet; return the whole table and the controller."""
    run_dir.mkdir(parents=True, exist_ok=True)
    path = run_dir / TRIALS_FILE
    controller = make_controller(cfg)  # fail fast (bad checkpoint, bad kwargs) before starting workers
    df = read_trials(path)
    _check_resume(df, cfg, controller.name, path)
    cfg = freeze_policy(cfg, controller, run_dir)
    df = df[df["trial"] < cfg.eval.trials]
    have = set(int(t) for t in df["trial"])
    todo = [i for i in range(cfg.eval.trials) if i not in have]
    if have:
        print(f"resuming {path}: {len(have)} trials done, {len(todo)} to run")
    rows = df.to_dict("records")
    workers = max(1, min(cfg.eval.workers or job_cpus() or default_workers(), len(todo) or 1))  # in a sweep: its share of the cores
    bar = tqdm(total=cfg.eval.trials, initial=len(have), desc=f"eval {controller.name}", unit="trial", disable=not progress, dynamic_ncols=True)

    def collect(rec: dict) -> None:
        rows.append(rec)
        _write_atomic(pd.DataFrame(rows, columns=COLUMNS), path)
        bar.update(1)
        bar.set_postfix(success=f"{np.mean([r['success'] for r in rows]):.1%}")

    try:
        if workers == 1:
            _init_worker(cfg, str(run_dir), controller)
            for i in todo:
                collect(_run_trial(i))
        else:
            with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=_init_worker, initargs=(cfg, str(run_dir))) as pool:
                pending = {pool.submit(_run_trial, i) for i in todo}
                try:
                    while pending:
                        finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                        for fut in finished:
                            collect(fut.result())
                except BrokenProcessPool:  # a worker killed from outside (or by the OOM killer); the finished trials are
                    # on disk. The pool fails the pending futures itself: cancelling them too races its manager thread,
                    # which then dies on InvalidStateError and can hang the shutdown (CPython gh-107219)
                    from nasra.cli import UserError

                    raise UserError(
                        f"an eval worker process died (killed from outside, or out of memory) after {len(rows)} of "
                        f"{cfg.eval.trials} trials; those are kept in {path}: rerun the same command to resume"
                    ) from None
                except BaseException:
                    for fut in pending:
                        fut.cancel()
                    raise
    finally:
        bar.close()
    return pd.DataFrame(rows, columns=COLUMNS).sort_values("trial").reset_index(drop=True), controller


def main(cfg: NasraConfig, run_dir: Path) -> int:
    df, controller = run_trials(cfg, run_dir)
    summary = summarize(df, cfg.cell.f_limit_n)
    name = df["controller"].iloc[0] if len(df) else "?"
    print(format_summary(name, cfg.objects.name, summary))
    log_eval(cfg, run_dir, name, summary, getattr(controller, "train_run", None))
    return 0


def log_eval(cfg: NasraConfig, run_dir: Path, controller: str, summary: dict[str, float], train_run: str | None = None) -> str:
    """One MLflow run per eval: params, summary metrics, trials table + resolved config, query tags
    (a learned policy's training run as nasra.train_run, when its checkpoint records one)."""
    import mlflow

    from nasra.tracking import experiment_id, git_commit

    config_path = run_dir / "config.yaml"
    config_path.write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    commit = git_commit()
    tags = {
        "nasra.command": "eval",
        "nasra.controller": controller,
        "nasra.objects": cfg.objects.name,
        "nasra.git_commit": commit,
        "nasra.run_dir": str(run_dir.resolve()),
    } | ({"nasra.train_run": train_run} if train_run else {})
    with mlflow.start_run(experiment_id=experiment_id(cfg.logger), run_name=f"eval-{controller}-{cfg.objects.name}", tags=tags) as run:
        mlflow.log_params(
            {
                "controller": controller,
                "objects": cfg.objects.name,
                "trials": summary["trials"],
                "seed": cfg.eval.seed,
                "perception": cfg.perception.kind,
                "noise": cfg.noise_enabled,
                "perturbation": cfg.perturbation_enabled,
                "randomization": cfg.randomization_enabled,
                "deterministic": cfg.eval.deterministic,
            }
        )
        mlflow.log_metrics({k: float(v) for k, v in summary.items() if np.isfinite(v)})
        mlflow.log_artifact(str(run_dir / TRIALS_FILE))
        mlflow.log_artifact(str(config_path))
        if (run_dir / POLICY_FILE).is_file():
            mlflow.log_artifact(str(run_dir / POLICY_FILE))
        videos = run_dir / "videos"
        if videos.is_dir():
            mlflow.log_artifacts(str(videos), artifact_path="videos")
        print(f"logged MLflow run {run.info.run_id} ({mlflow.get_tracking_uri()})")
        return run.info.run_id
