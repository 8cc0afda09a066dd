"""Where `nasra report` gets its inputs: eval and training runs from the MLflow store (latest FINISHED
by start time unless pinned), each eval's trials.parquet and config, and the list of what is missing."""

from __future__ import annotations

import datetime as dt
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from nasra.config import NasraConfig
from nasra.evaluate import TRIALS_FILE

OBJECT_SETS = ("seen", "unseen")
LABELS = {"pid_rigid": "PID-Rigid", "impedance_soft": "Impedance-Soft", "ppo": "NASRA", "ppo_in_hand": "PPO + in-hand starts (extra)", "bc_dagger": "BC + DAgger (extra)",
          "ppo_bc": "PPO + BC init (extra)", "ppo_bc_w2c": "PPO + BC init, w2 = 1e-3 (extra)",
          "ppo_bc_w2s_floor": "PPO + BC init, squeeze demos, TCP floor (extra)",
          "bc_dagger_mse": "BC + DAgger, mode-MSE clones, squeeze demos, TCP floor (extra)",
          "bc_w2t": "BC + DAgger, mode-MSE clones, gears released higher, TCP floor (extra)",
          "ppo_bc_w2t_fls4": "PPO + BC init, bc_w2t clones fine-tuned by PPO at a fixed exploration scale, TCP floor (extra)", "sac": "SAC (extra)"}  # fmt: skip
REWARD_METRIC, SUCCESS_METRIC = "train/episode_reward", "train/success_rate"


def label(controller: str) -> str:
    return LABELS.get(controller, controller)


@dataclass
class EvalRun:
    controller: str
    objects: str
    run_id: str
    start: dt.datetime
    tags: dict[str, str]
    params: dict[str, str]
    trials: pd.DataFrame
    config: dict[str, Any] = field(default_factory=dict)  # the eval's resolved config.yaml (empty when absent)


@dataclass
class TrainRun:
    run_id: str
    seed: str
    start: dt.datetime
    tags: dict[str, str]
    reward: tuple[np.ndarray, np.ndarray]
    success: tuple[np.ndarray, np.ndarray]


@dataclass
class Inputs:
    evals: dict[tuple[str, str], EvalRun] = field(default_factory=dict)  # (objects, controller) -> run
    train: list[TrainRun] = field(default_factory=list)
    train_source: str = ""
    missing: list[str] = field(default_factory=list)
    missing_evals: list[tuple[str, str]] = field(default_factory=list)
    missing_train: bool = False
    sweep: str | None = None  # report.sweep, resolved: only runs tagged nasra.sweep = this
    absent_extras: list[tuple[str, str]] = field(default_factory=list)  # (objects, controller) of report.extras with no eval
    curves: list[Any] = field(default_factory=list)  # Curve per training run (NASRA seeds, then extras)
    seed_evals: dict[tuple[str, str], EvalRun] = field(default_factory=dict)  # (objects, training run id) -> its latest eval


# ---------------------------------------------------------------------------------------------- inputs


def _start(run) -> dt.datetime:
    return dt.datetime.fromtimestamp(run.info.start_time / 1000, tz=dt.UTC)


def _download(client, run_id: str, name: str, dst: str) -> Path | None:
    try:
        return Path(client.download_artifacts(run_id, name, dst))
    except Exception:  # noqa: BLE001 - any store error means the artifact is not usable
        return None


def _eval_run(client, run, controller: str, objects: str, tmp: str) -> EvalRun | str:
    """MLflow run -> EvalRun, or the reason it cannot be used."""
    rid = run.info.run_id
    tags = run.data.tags
    if tags.get("nasra.command") != "eval" or tags.get("nasra.controller") != controller or tags.get("nasra.objects") != objects:
        got = f"command={tags.get('nasra.command')}, controller={tags.get('nasra.controller')}, objects={tags.get('nasra.objects')}"
        return f"run {rid} is not an eval of {controller} on {objects} parts ({got})"
    dst = tempfile.mkdtemp(dir=tmp)
    path = _download(client, rid, TRIALS_FILE, dst)
    if path is None or not path.exists():
        return f"run {rid} has no {TRIALS_FILE} artifact"
    trials = pd.read_parquet(path).sort_values("trial").reset_index(drop=True)
    config: dict[str, Any] = {}
    cpath = _download(client, rid, "config.yaml", dst)
    if cpath is not None and cpath.exists():
        config = OmegaConf.to_container(OmegaConf.load(cpath)) or {}  # type: ignore[assignment]
    return EvalRun(controller, objects, rid, _start(run), dict(tags), dict(run.data.params), trials, config)


def find_evals(client, exp_id: str | None, cfg: NasraConfig, inputs: Inputs, tmp: str) -> None:
    from mlflow.exceptions import MlflowException

    rc = cfg.report
    for objects in OBJECT_SETS:
        for controller in [*rc.controllers, *(c for c in rc.extras if c not in rc.controllers)]:
            pinned = (rc.eval_runs.get(objects) or {}).get(controller)
            what = f"eval of {label(controller)} ({controller}) on {objects} parts"
            if pinned:
                try:
                    run = client.get_run(pinned)
                except MlflowException:
                    inputs.missing.append(f"{what}: run {pinned} (report.eval_runs.{objects}.{controller}) is not in the store")
                    inputs.missing_evals.append((objects, controller))
                    continue
                got = _eval_run(client, run, controller, objects, tmp)
            else:
                runs = []
                if exp_id is not None:
                    query = (
                        f"tags.`nasra.command` = 'eval' and tags.`nasra.controller` = '{controller}' "
                        f"and tags.`nasra.objects` = '{objects}' and params.perception = 'state' and attributes.status = 'FINISHED'"
                    ) + _in_sweep(inputs)  # Table 1 is the state-perception comparison
                    runs = client.search_runs([exp_id], query, order_by=["attributes.start_time DESC"], max_results=200)
                runs = [r for r in runs if int(r.data.params.get("trials", "0") or 0) >= rc.min_trials]
                if not runs:
                    more = f" with at least {rc.min_trials} trials" if rc.min_trials > 1 else ""
                    more += f" in sweep {inputs.sweep}" if inputs.sweep else ""
                    got = f"no FINISHED run tagged nasra.command=eval, nasra.controller={controller}, nasra.objects={objects}{more}"
                else:
                    got = _eval_run(client, runs[0], controller, objects, tmp)
            if isinstance(got, str) and controller not in rc.controllers:
                inputs.absent_extras.append((objects, controller))  # an extra row is optional
            elif isinstance(got, str):
                inputs.missing.append(f"{what}: {got}")
                inputs.missing_evals.append((objects, controller))
            else:
                inputs.evals[(objects, controller)] = got


def _history(client, run_id: str, key: str) -> tuple[np.ndarray, np.ndarray]:
    hist = sorted(client.get_metric_history(run_id, key), key=lambda m: (m.step, m.timestamp))
    return np.array([m.step for m in hist], dtype=float), np.array([m.value for m in hist], dtype=float)


def find_train(client, exp_id: str | None, cfg: NasraConfig, inputs: Inputs) -> None:
    from mlflow.exceptions import MlflowException

    rc = cfg.report
    runs_txt = Path(rc.policy_dir) / "runs.txt"
    ids: list[str] = []
    # a sweep's own training runs (report.sweep) come before runs.txt; pinned report.train_runs before both
    in_sweep = _latest_per_seed(client, exp_id, _in_sweep(inputs)) if inputs.sweep and exp_id is not None and not rc.train_runs else []
    if rc.train_runs:
        ids, inputs.train_source = list(rc.train_runs), "report.train_runs"
    elif runs_txt.exists() and not in_sweep:
        lines = [ln.split("#")[0].strip() for ln in runs_txt.read_text().splitlines()]
        ids, inputs.train_source = [ln for ln in lines if ln], str(runs_txt)
    runs = []
    if in_sweep:
        runs, inputs.train_source = in_sweep, f"latest FINISHED PPO training run per seed of sweep {inputs.sweep}"
    elif ids:
        for rid in ids:
            try:
                runs.append(client.get_run(rid))
            except MlflowException:
                inputs.missing.append(f"training run {rid} (from {inputs.train_source}) is not in the store")
                inputs.missing_train = True
    elif exp_id is not None:
        runs = _latest_per_seed(client, exp_id)
        inputs.train_source = f"latest FINISHED PPO training run per seed ({runs_txt} absent)"
    if not runs and not inputs.missing_train:
        inputs.missing.append(
            f"training runs of the shipped policy: {runs_txt} absent and no FINISHED run tagged nasra.command=train, nasra.controller=ppo"
        )
        inputs.missing_train = True
    for r in runs:
        rid = r.info.run_id
        reward = _history(client, rid, REWARD_METRIC)
        if not len(reward[0]):
            inputs.missing.append(f"training run {rid} has no '{REWARD_METRIC}' metric")
            inputs.missing_train = True
            continue
        success = _history(client, rid, SUCCESS_METRIC)
        inputs.train.append(TrainRun(rid, r.data.tags.get("nasra.seed", "?"), _start(r), dict(r.data.tags), reward, success))


@dataclass
class Curve:
    """A training run's deterministic in-training evaluation (eval/success_rate, `eval_trials` fixed trials)
    against environment steps and wall time, both counted from the first demonstration step when the run
    was warm-started (params demos.env_steps and demos.wall_s)."""

    controller: str
    run_id: str
    steps: np.ndarray
    success: np.ndarray
    wall_s: np.ndarray
    final_steps: float
    final_wall_s: float
    demo_steps: float = 0.0  # environment steps of the demonstrations before the run (the curve's offset)


MAX_GAP_S = 600.0  # a pause longer than this between logged metrics is a kill and resume, not training time


def _curve(client, run, controller: str) -> Curve:
    rid = run.info.run_id
    hist = sorted(client.get_metric_history(rid, "eval/success_rate"), key=lambda m: m.step)
    elapsed = {m.step: m.value for m in client.get_metric_history(rid, "time/elapsed_s")}
    stamps = sorted((m.step, m.timestamp / 1000.0) for m in client.get_metric_history(rid, "frames_per_s"))
    wall_at: dict[int, float] = {}
    t, prev = 0.0, run.info.start_time / 1000.0
    for step, ts in stamps:  # runs from before time/elapsed_s: wall time from metric timestamps, pauses cut out
        gap, prev = ts - prev, ts
        t += gap if gap < MAX_GAP_S else 0.0
        wall_at[step] = t
    params = run.data.params
    steps0, wall0 = float(params.get("demos.env_steps", 0)), float(params.get("demos.wall_s", 0.0))
    steps = np.array([m.step for m in hist], dtype=float)
    wall = np.array([elapsed.get(m.step, wall_at.get(m.step, np.nan)) for m in hist], dtype=float)
    last = max(wall_at) if wall_at else 0
    final_wall = elapsed.get(last, wall_at.get(last, float(wall[-1]) if len(wall) else 0.0))
    return Curve(controller, rid, steps0 + steps, np.array([m.value for m in hist]), wall0 + wall, steps0 + last, wall0 + final_wall, steps0)


def find_curves(client, exp_id: str | None, cfg: NasraConfig, inputs: Inputs) -> None:
    """Sample-efficiency curves: every NASRA training run of Figure 2 and the latest FINISHED run of each extra."""
    if exp_id is None:
        return
    for t in inputs.train:
        inputs.curves.append(_curve(client, client.get_run(t.run_id), "ppo"))
    for c in cfg.report.extras:
        query = f"tags.`nasra.command` = 'train' and tags.`nasra.controller` = '{c}' and attributes.status = 'FINISHED'" + _in_sweep(inputs)
        runs = client.search_runs([exp_id], query, order_by=["attributes.start_time DESC"], max_results=20)
        runs = [r for r in runs if float(r.data.params.get("hp.total_frames", 0)) > 0]  # a cloning-only run has no curve
        if runs:
            inputs.curves.append(_curve(client, runs[0], c))


def _latest_per_seed(client, exp_id: str, extra: str = "") -> list[Any]:
    query = "tags.`nasra.command` = 'train' and tags.`nasra.controller` = 'ppo' and attributes.status = 'FINISHED'" + extra
    latest: dict[str, Any] = {}
    for r in client.search_runs([exp_id], query, order_by=["attributes.start_time DESC"], max_results=500):
        latest.setdefault(r.data.tags.get("nasra.seed", "?"), r)
    return sorted(latest.values(), key=lambda r: r.data.tags.get("nasra.seed", "?"))


def _in_sweep(inputs: Inputs) -> str:
    return f" and tags.`nasra.sweep` = '{inputs.sweep}'" if inputs.sweep else ""


def resolve_sweep(client, exp_id: str | None, sweep: str | None) -> str | None:
    """report.sweep -> the nasra.sweep tag value: `latest` is the sweep of the newest FINISHED eval or
    training run that has one (UserError when there is none)."""
    from nasra.cli import UserError
    from nasra.sweep import normalize_sweep

    if not sweep:
        return None
    if sweep != "latest":
        return normalize_sweep(sweep)
    if exp_id is not None:
        query = "tags.`nasra.sweep` != '' and attributes.status = 'FINISHED'"
        for r in client.search_runs([exp_id], query, order_by=["attributes.start_time DESC"], max_results=50):
            if r.data.tags.get("nasra.command") in ("eval", "train"):
                return r.data.tags["nasra.sweep"]
    raise UserError("report.sweep=latest: no FINISHED eval or training run of a sweep (tag nasra.sweep) in the store")


def find_seed_evals(client, exp_id: str | None, cfg: NasraConfig, inputs: Inputs, tmp: str) -> None:
    """The latest FINISHED eval (state perception, at least report.min_trials trials) of each NASRA
    training run's policy, on seen and unseen parts: evals tag the training run as nasra.train_run."""
    if exp_id is None:
        return
    for t in inputs.train:
        for objects in OBJECT_SETS:
            query = (f"tags.`nasra.command` = 'eval' and tags.`nasra.train_run` = '{t.run_id}' and tags.`nasra.objects` = '{objects}' "
                     "and params.perception = 'state' and attributes.status = 'FINISHED'")  # fmt: skip
            runs = client.search_runs([exp_id], query, order_by=["attributes.start_time DESC"], max_results=50)
            runs = [r for r in runs if int(r.data.params.get("trials", "0") or 0) >= cfg.report.min_trials]
            got = _eval_run(client, runs[0], runs[0].data.tags["nasra.controller"], objects, tmp) if runs else None
            if isinstance(got, EvalRun):
                inputs.seed_evals[(objects, t.run_id)] = got


def gather(cfg: NasraConfig, tmp: str) -> tuple[Inputs, Any, str]:
    from mlflow.tracking import MlflowClient

    from nasra.tracking import tracking_uri

    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")
    uri = tracking_uri(cfg.logger)
    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name(cfg.logger.experiment)
    exp_id = exp.experiment_id if exp is not None else None
    inputs = Inputs(sweep=resolve_sweep(client, exp_id, cfg.report.sweep))
    if inputs.sweep:
        print(f"nasra report: runs of sweep {inputs.sweep} (tag nasra.sweep)")
    find_evals(client, exp_id, cfg, inputs, tmp)
    find_train(client, exp_id, cfg, inputs)
    find_curves(client, exp_id, cfg, inputs)
    find_seed_evals(client, exp_id, cfg, inputs, tmp)
    return inputs, client, uri


def missing_message(cfg: NasraConfig, inputs: Inputs, uri: str) -> str:
    store = f" logger.tracking_uri={cfg.logger.tracking_uri}" if cfg.logger.tracking_uri else ""
    sweep = f", sweep {inputs.sweep}" if inputs.sweep else ""
    lines = [f"nasra report: missing inputs in experiment '{cfg.logger.experiment}' of {uri}{sweep} (nothing written to {cfg.report.out_dir}/):"]
    lines += [f"  - {m}" for m in inputs.missing]
    lines.append("make them with:")
    for objects in OBJECT_SETS:
        ctrls = [c for o, c in inputs.missing_evals if o == objects]
        if ctrls:
            sweep = f"-m controller={','.join(ctrls)}" if len(ctrls) > 1 else f"controller={ctrls[0]}"
            lines.append(f"  nasra eval {sweep}{' +objects=unseen' if objects == 'unseen' else ''}{store}")
    if inputs.missing_train:
        lines.append(f"  nasra train -m controller=ppo seed=0,1,2{store}   (then list the run ids in {Path(cfg.report.policy_dir) / 'runs.txt'})")
    lines.append(
        "or pin runs: report.eval_runs.<seen|unseen>.<controller>=<run id>, report.train_runs=[<run id>,...]; "
        "report.allow_missing=true makes a report from what is there, marked INCOMPLETE (for development)"
    )
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------- numbers
