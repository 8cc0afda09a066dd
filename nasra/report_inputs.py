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
LABELS = {"pid_rigid": "PID-Rigid", "impedance_soft": "Impedance-Soft", "ppo": "NASRA"}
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
        for controller in rc.controllers:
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
                        f"and tags.`nasra.objects` = '{objects}' and attributes.status = 'FINISHED'"
                    )
                    runs = client.search_runs([exp_id], query, order_by=["attributes.start_time DESC"], max_results=200)
                runs = [r for r in runs if int(r.data.params.get("trials", "0") or 0) >= rc.min_trials]
                if not runs:
                    more = f" with at least {rc.min_trials} trials" if rc.min_trials > 1 else ""
                    got = f"no FINISHED run tagged nasra.command=eval, nasra.controller={controller}, nasra.objects={objects}{more}"
                else:
                    got = _eval_run(client, runs[0], controller, objects, tmp)
            if isinstance(got, str):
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
    if rc.train_runs:
        ids, inputs.train_source = list(rc.train_runs), "report.train_runs"
    elif runs_txt.exists():
        lines = [ln.split("#")[0].strip() for ln in runs_txt.read_text().splitlines()]
        ids, inputs.train_source = [ln for ln in lines if ln], str(runs_txt)
    runs = []
    if ids:
        for rid in ids:
            try:
                runs.append(client.get_run(rid))
            except MlflowException:
                inputs.missing.append(f"training run {rid} (from {inputs.train_source}) is not in the store")
                inputs.missing_train = True
    elif exp_id is not None:
        query = "tags.`nasra.command` = 'train' and tags.`nasra.controller` = 'ppo' and attributes.status = 'FINISHED'"
        latest: dict[str, Any] = {}
        for r in client.search_runs([exp_id], query, order_by=["attributes.start_time DESC"], max_results=500):
            latest.setdefault(r.data.tags.get("nasra.seed", "?"), r)
        runs = sorted(latest.values(), key=lambda r: r.data.tags.get("nasra.seed", "?"))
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


def gather(cfg: NasraConfig, tmp: str) -> tuple[Inputs, Any, str]:
    from mlflow.tracking import MlflowClient

    from nasra.tracking import tracking_uri

    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")
    uri = tracking_uri(cfg.logger)
    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name(cfg.logger.experiment)
    exp_id = exp.experiment_id if exp is not None else None
    inputs = Inputs()
    find_evals(client, exp_id, cfg, inputs, tmp)
    find_train(client, exp_id, cfg, inputs)
    return inputs, client, uri


def missing_message(cfg: NasraConfig, inputs: Inputs, uri: str) -> str:
    store = f" logger.tracking_uri={cfg.logger.tracking_uri}" if cfg.logger.tracking_uri else ""
    lines = [f"nasra report: missing inputs in experiment '{cfg.logger.experiment}' of {uri} (nothing written to {cfg.report.out_dir}/):"]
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
