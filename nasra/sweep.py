"""Sweeps: Hydra multiruns on a real launcher (joblib, the default; Ray; Submitit/SLURM), all logging to one
MLflow store.

- `preflight()` runs before Hydra starts: every value of every swept key (command line and
  `hydra.sweeper.params`) is composed and validated, the tracking store is checked and, for
  `hydra/launcher=ray`, the Ray cluster is connected to. Bad input ends with one line, exit 2, before a
  single job starts.
- `SweepCallback` (`hydra.callbacks.nasra_sweep` in conf/hydra/default.yaml): the MLflow store and
  experiment are made once by the launching process (jobs do not race to create them), each job runs in
  the directory the sweep was launched from (Ray workers start elsewhere), and the job's MLflow runs get
  the tags `nasra.sweep` (the sweep id: the sweep dir, relative to the launch dir) and `nasra.sweep_job`,
  which `nasra report report.sweep=<id>` selects on.
- `job_cpus()`: the cores one job of the running sweep may use (the default of `eval.workers`).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from nasra.config import LoggerConfig, default_workers

LOGGING_COMMANDS = ("eval", "train", "report")  # the commands that make MLflow runs
SWEEP_TAG, JOB_TAG = "nasra.sweep", "nasra.sweep_job"
JOBS_ENV = "NASRA_SWEEP_JOBS"  # jobs in the running sweep, set by preflight for the jobs' processes


# ---------------------------------------------------------------------------------------------- ids


def sweep_id(hydra_cfg: Any) -> str:
    """The sweep dir, relative to the directory the sweep was launched from when it lies below it."""
    d = Path(str(hydra_cfg.sweep.dir))
    try:
        return str(d.relative_to(Path(str(hydra_cfg.runtime.cwd))))
    except ValueError:
        return str(d)


def normalize_sweep(value: str) -> str:
    """A sweep as the user names it (relative, absolute, trailing slash) -> the tag value."""
    p = Path(value)
    if p.is_absolute():
        try:
            return str(p.relative_to(Path.cwd()))
        except ValueError:
            return str(p)
    return str(p)


def _is_multirun(hydra_cfg: Any) -> bool:
    """hydra_cfg: the `hydra` node (HydraConfig.get(), or config.hydra)."""
    mode = OmegaConf.select(hydra_cfg, "mode")
    return mode == RunMode.MULTIRUN or str(mode) in ("MULTIRUN", "RunMode.MULTIRUN")


def _logger(cfg: DictConfig) -> LoggerConfig:
    return LoggerConfig(tracking_uri=OmegaConf.select(cfg, "logger.tracking_uri"), experiment=OmegaConf.select(cfg, "logger.experiment") or "nasra")


# ---------------------------------------------------------------------------------------------- job size


def job_cpus() -> int | None:
    """Cores a job of the running multirun may use; None outside a sweep (then: every core).

    joblib runs n_jobs jobs at once on this machine (n_jobs=-1, the plugin's default: one per core, as
    joblib counts them, affinity and cgroup quota included), so each gets cores // min(n_jobs, jobs);
    a Ray task gets the CPUs it reserves (hydra.launcher.ray.remote.num_cpus, Ray's default 1); a
    Submitit job gets its cpus_per_task, else the cores SLURM gave it; the basic launcher runs one job
    at a time."""
    try:
        hc: Any = HydraConfig.get()
    except ValueError:
        return None
    if not _is_multirun(hc):
        return None
    target = str(OmegaConf.select(hc, "launcher._target_") or "")
    if target.endswith("JoblibLauncher"):
        from joblib import cpu_count, effective_n_jobs

        cores = cpu_count()
        n = effective_n_jobs(int(OmegaConf.select(hc, "launcher.n_jobs") or -1))
        jobs = int(os.environ.get(JOBS_ENV, "0") or 0)
        if jobs > 0:
            n = min(n, jobs)
        return max(1, cores // max(1, n))
    if target.endswith("RayLauncher"):
        return max(1, int(OmegaConf.select(hc, "launcher.ray.remote.num_cpus") or 1))
    if "submitit" in target:
        cpus = OmegaConf.select(hc, "launcher.cpus_per_task")
        return int(cpus) if cpus else default_workers()
    return None


# ---------------------------------------------------------------------------------------------- preflight


def _sweep_values(overrides: list[str]) -> tuple[list[str], list[tuple[str, list[str]]]]:
    """Plain overrides, and (key, values) of each sweep override (glob sweeps are left to Hydra)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parser = OverridesParser.create()
    plain: list[str] = []
    sweeps: list[tuple[str, list[str]]] = []
    for o in parser.parse_overrides(overrides):
        if o.is_sweep_override():
            try:
                sweeps.append((o.get_key_element(), list(o.sweep_string_iterator())))
            except Exception:  # noqa: BLE001 - glob() and friends need the config repository; Hydra checks them
                continue
        else:
            plain.append(str(o.input_line))
    return plain, sweeps


def _variants(plain: list[str], sweeps: list[tuple[str, list[str]]]) -> list[list[str]]:
    """The first value of every sweep, then each other value of each sweep once (a sum, not the product)."""
    first = [f"{k}={vs[0]}" for k, vs in sweeps if vs]
    out = [plain + first]
    for i, (k, vs) in enumerate(sweeps):
        for v in vs[1:]:
            out.append(plain + first[:i] + [f"{k}={v}"] + first[i + 1 :])
    return out


def _validate(raw: DictConfig):
    from nasra.config import load

    task = OmegaConf.masked_copy(raw, [str(k) for k in raw.keys() if k != "hydra"])
    return load(task)


def preflight(command: str, config_name: str, overrides: list[str]) -> None:
    """Compose and validate what `nasra <command> <overrides>` will run, every sweep value included, check
    the tracking store and the launcher. Raises HydraException, OmegaConfBaseException, ConfigError or
    UserError (the CLI prints one line, exit 2)."""
    from nasra.cli import UserError, compose_raw
    from nasra.tracking import check_store

    args = [a for a in overrides if a not in ("-m", "--multirun")]
    multirun = len(args) != len(overrides)
    plain, sweeps = _sweep_values(args)
    first = plain + [f"{k}={vs[0]}" for k, vs in sweeps if vs]
    raw = compose_raw(config_name, first, hydra_config=True)
    multirun = multirun or _is_multirun(raw.hydra)  # experiment=table1 sets hydra.mode=MULTIRUN
    if sweeps and not multirun:
        k, vs = sweeps[0]
        raise UserError(f"{k}={','.join(vs)}: several values make a sweep: add -m (a list value is written {k}=[...])")
    cfg = _validate(raw)
    if command in LOGGING_COMMANDS:
        check_store(cfg.logger)
    if not multirun:
        return
    params = OmegaConf.select(raw, "hydra.sweeper.params")
    if params:  # e.g. experiment=table1: the sweep lives in the config
        given = {k.lstrip("+~") for k, _ in sweeps}
        _, more = _sweep_values([f"{k}={v}" for k, v in params.items() if str(k).lstrip("+~") not in given])
        sweeps += [(k, vs) for k, vs in more]
    for v in _variants(plain, sweeps):
        if v != first:
            raw = compose_raw(config_name, v, hydra_config=True)
            _validate(raw)
    jobs = 1
    for _, vs in sweeps:
        jobs *= max(1, len(vs))
    os.environ[JOBS_ENV] = str(jobs)  # inherited by joblib's workers: job_cpus() splits the cores among them
    target = str(OmegaConf.select(raw, "hydra.launcher._target_") or "")
    if target.endswith("RayLauncher"):
        connect_ray(OmegaConf.to_container(raw.hydra.launcher.ray.init, resolve=True), "hydra/launcher=ray")  # type: ignore[arg-type]


def connect_ray(init: dict[str, Any], what: str) -> None:
    """ray.init from a launcher's or collector's settings; a cluster that cannot be reached is a UserError.

    An address (host:port, ray://host:10001, auto) or RAY_ADDRESS joins that cluster; without one Ray joins
    the latest `ray start` cluster of this machine, else starts a local one. hydra-ray-launcher 1.2.2 adds
    object_store_memory to its ray.init call, which Ray refuses when joining a cluster ("When connecting to
    an existing cluster, object_store_memory must not be provided"); connecting here first, without it,
    makes the launcher reuse this connection."""
    from nasra.cli import UserError

    try:
        import ray
    except ImportError:
        raise UserError(f"{what} needs Ray: pip install 'nasra[dist]'") from None
    if ray.is_initialized():
        return
    kwargs = {k: v for k, v in init.items() if v is not None}
    address = kwargs.get("address") or os.environ.get("RAY_ADDRESS")
    if address:
        kwargs.pop("object_store_memory", None)
        _check_port(str(address), what)  # Ray itself retries a dead address for minutes
    kwargs.setdefault("log_to_driver", True)
    try:
        ray.init(**kwargs)
    except Exception as e:  # noqa: BLE001 - ConnectionError, RuntimeError, ValueError: all mean "no cluster"
        lines = [ln.strip() for ln in str(e).splitlines() if ln.strip()]
        where = f"the Ray cluster at {address}" if address else "a local Ray instance"
        raise UserError(f"{what}: cannot reach {where}: {lines[-1] if lines else type(e).__name__}") from None


def _check_port(address: str, what: str, timeout_s: float = 5.0) -> None:
    import socket

    from nasra.cli import UserError

    hostport = address.split("://", 1)[-1].rsplit("/", 1)[0]
    if hostport in ("auto", "local") or ":" not in hostport:
        return
    host, port = hostport.rsplit(":", 1)
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s):
            pass
    except (OSError, ValueError) as e:
        raise UserError(f"{what}: cannot reach the Ray cluster at {address} ({getattr(e, 'strerror', None) or e})") from None


# ---------------------------------------------------------------------------------------------- callback


class SweepCallback(Callback):
    """Hydra callback of every nasra command (see the module doc); it acts in multiruns only."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        if config.hydra.job.name not in LOGGING_COMMANDS:
            return
        from nasra.tracking import experiment_id, tracking_uri

        logger = _logger(config)
        experiment_id(logger)  # the store (sqlite schema) and experiment exist before the jobs start
        launcher = str(OmegaConf.select(config, "hydra.launcher._target_") or "").rsplit(".", 1)[-1]
        print(f"nasra sweep {sweep_id(config.hydra)}: {launcher}, MLflow {tracking_uri(logger)} (tag {SWEEP_TAG})", flush=True)

    def on_job_start(self, config: DictConfig, **kwargs: Any) -> None:
        if not _is_multirun(config.hydra):
            return
        cwd = str(config.hydra.runtime.cwd)
        if os.getcwd() != cwd and os.path.isdir(cwd):  # a Ray worker starts where its raylet runs
            os.chdir(cwd)

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        if not _is_multirun(config.hydra) or config.hydra.job.name not in LOGGING_COMMANDS:
            return
        try:
            tag_job_runs(config)
        except Exception as e:  # noqa: BLE001 - a tagging failure must not fail a finished job
            print(f"nasra sweep: could not tag the job's MLflow runs: {str(e).splitlines()[0] if str(e) else type(e).__name__}", file=sys.stderr)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        if config.hydra.job.name not in LOGGING_COMMANDS:
            return
        from nasra.tracking import tracking_uri

        sid = sweep_id(config.hydra)
        try:
            runs = sweep_runs(_logger(config), sid)
        except Exception:  # noqa: BLE001 - only a summary line
            return
        print(f"nasra sweep {sid}: {len(runs)} MLflow run(s) in {tracking_uri(_logger(config))}; "
              f"select them with: nasra report report.sweep={sid}", flush=True)  # fmt: skip


def tag_job_runs(config: DictConfig) -> list[str]:
    """Tag the MLflow runs this job made (tag nasra.run_dir = its output or resume dir) with the sweep."""
    from mlflow.tracking import MlflowClient

    from nasra.tracking import tracking_uri

    logger = _logger(config)
    client = MlflowClient(tracking_uri=tracking_uri(logger))
    exp = client.get_experiment_by_name(logger.experiment)
    if exp is None:
        return []
    dirs = {str(Path(str(config.hydra.runtime.output_dir)).resolve())}
    resume = OmegaConf.select(config, "resume")
    if resume:
        dirs.add(str(Path(str(resume)).resolve()))
    sid, num = sweep_id(config.hydra), str(config.hydra.job.num)
    tagged = []
    for d in dirs:
        q = d.replace("'", "\\'")
        for run in client.search_runs([exp.experiment_id], f"tags.`nasra.run_dir` = '{q}'", max_results=1000):
            client.set_tag(run.info.run_id, SWEEP_TAG, sid)
            client.set_tag(run.info.run_id, JOB_TAG, num)
            tagged.append(run.info.run_id)
    return tagged


def sweep_runs(logger: LoggerConfig, sid: str) -> list[Any]:
    from mlflow.tracking import MlflowClient

    from nasra.tracking import tracking_uri

    client = MlflowClient(tracking_uri=tracking_uri(logger))
    exp = client.get_experiment_by_name(logger.experiment)
    if exp is None:
        return []
    return client.search_runs([exp.experiment_id], f"tags.`{SWEEP_TAG}` = '{sid}'", max_results=10000)
