"""Scale-out on real engines, loopback only: joblib, Ray and submitit_local multiruns into one MLflow store,
sweep tags read back by `nasra report`, an MLflow tracking server (`nasra server`), the experiment=table1
preset, TorchRL's Ray collector for training, and one-line errors for bad sweeps."""

from __future__ import annotations

import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import pandas as pd
import pytest
from mlflow.tracking import MlflowClient
from omegaconf import OmegaConf

from nasra.cli import main
from nasra.sweep import JOBS_ENV

TINY = ["cell.horizon_s=0.8", "eval.trials=2", "eval.workers=1"]  # 20 control steps a trial (debug=smoke adds PPO hparams)
NASRA = str(Path(sys.executable).parent / "nasra")
RAY = Path(sys.executable).parent / "ray"


@pytest.fixture(autouse=True)
def _sweep_env(monkeypatch):
    monkeypatch.setenv(JOBS_ENV, "")  # preflight sets it for the launcher's workers; restore it after each test


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def runs_in(uri: str) -> pd.DataFrame:
    client = MlflowClient(uri)
    exp = client.get_experiment_by_name("nasra")
    rows = []
    for r in client.search_runs([exp.experiment_id], "", max_results=1000) if exp else []:
        rows.append({"run_id": r.info.run_id, "status": r.info.status, **{f"tag:{k}": v for k, v in r.data.tags.items()}})
    return pd.DataFrame(rows)


def nasra(*args: str, timeout: float = 300, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([NASRA, *args], capture_output=True, text=True, timeout=timeout, cwd=cwd)


def report(tmp: Path, uri: str, name: str, *overrides: str) -> pd.DataFrame:
    """`nasra report` for the controllers hold and random (present: the tables from what is there)."""
    out = tmp / name
    main(["report", f"hydra.run.dir={tmp / ('report_run_' + name)}", f"logger.tracking_uri={uri}", f"report.out_dir={out}",
          f"report.policy_dir={tmp / 'no_policy'}", "report.controllers=[hold,random]", "report.allow_missing=true",
          "report.alpha_figure=false", *overrides])  # fmt: skip
    return pd.read_csv(out / "table1.csv").set_index("controller")


# ---------------------------------------------------------------------------------------------- joblib


def test_joblib_multirun_logs_two_tagged_runs_that_report_selects(tmp_path, capsys):
    db = f"sqlite:///{tmp_path / 'mlflow.db'}"
    sweep = tmp_path / "sweep"
    main(["eval", "-m", "controller=hold,random", *TINY, f"hydra.sweep.dir={sweep}", f"logger.tracking_uri={db}"])
    assert "JoblibLauncher" in capsys.readouterr().out  # the default launcher of a multirun
    launcher = OmegaConf.load(sweep / "multirun.yaml").hydra.launcher
    assert launcher._target_.endswith("JoblibLauncher") and launcher.n_jobs == -1

    runs = runs_in(db)
    assert len(runs) == 2 and set(runs["status"]) == {"FINISHED"}
    assert sorted(runs["tag:nasra.controller"]) == ["hold", "random"]
    assert set(runs["tag:nasra.sweep"]) == {str(sweep)}  # one sweep id for every run of the sweep
    assert sorted(runs["tag:nasra.sweep_job"]) == ["0", "1"]
    assert sorted(runs["tag:nasra.run_dir"]) == [str((sweep / "0").resolve()), str((sweep / "1").resolve())]
    for d in ("0", "1"):
        assert len(pd.read_parquet(sweep / d / "trials.parquet")) == 2

    # a newer eval of hold outside the sweep: the default report takes it, report.sweep the sweep's run
    main(["eval", "controller=hold", *TINY, f"hydra.run.dir={tmp_path / 'later'}", f"logger.tracking_uri={db}"])
    now = runs_in(db)
    later = now.loc[now["tag:nasra.run_dir"] == str((tmp_path / "later").resolve()), "run_id"].item()
    by_id = runs.set_index("tag:nasra.controller")["run_id"]
    assert report(tmp_path, db, "latest").loc["hold", "run_id"] == later
    picked = report(tmp_path, db, "sweep", f"report.sweep={sweep}")
    assert picked.loc["hold", "run_id"] == by_id["hold"] and picked.loc["random", "run_id"] == by_id["random"]
    assert report(tmp_path, db, "sweep_latest", "report.sweep=latest").loc["hold", "run_id"] == by_id["hold"]


def test_bad_sweeps_fail_in_one_line_before_any_job(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    dead = f"http://127.0.0.1:{free_port()}"
    cases = {
        ("controller=hold,bogus",): "Could not find 'controller/bogus'",
        ("controller=hold", "eval.trials=2,0"): "eval.trials: must be > 0",  # the second value of a sweep is checked too
        ("controller=hold", "hydra/launcher=nope"): "Could not find 'hydra/launcher/nope'",
        ("controller=hold", f"logger.tracking_uri={dead}"): "no MLflow tracking server answers",
    }
    for args, why in cases.items():
        store = [] if any(a.startswith("logger.") for a in args) else [f"logger.tracking_uri=sqlite:///{tmp_path / 'db'}"]
        with pytest.raises(SystemExit) as exc:
            main(["eval", "-m", *args, *TINY, f"hydra.sweep.dir={sweep}", *store])
        err = capsys.readouterr().err
        assert exc.value.code == 2 and why in err, (args, err)
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert not sweep.exists()  # nothing was launched


# ---------------------------------------------------------------------------------------------- submitit


def test_submitit_local_runs_one_eval(tmp_path):
    db = f"sqlite:///{tmp_path / 'mlflow.db'}"
    sweep = tmp_path / "sweep"
    main(["eval", "-m", "hydra/launcher=submitit_local", "controller=random", *TINY, f"hydra.sweep.dir={sweep}", f"logger.tracking_uri={db}"])
    results = list((sweep / ".submitit").glob("*/*_result.pkl"))
    assert len(results) == 1  # it went through submitit's executor (a separate process)
    assert "random on seen parts, 2 trials" in next((sweep / ".submitit").glob("*/*_log.out")).read_text()
    runs = runs_in(db)
    assert len(runs) == 1 and runs["tag:nasra.controller"].item() == "random" and runs["tag:nasra.sweep"].item() == str(sweep)


# ---------------------------------------------------------------------------------------------- MLflow server


@pytest.fixture
def server(tmp_path):
    """`nasra server` on a free loopback port, with its store under tmp_path; stopped after the test."""
    port = free_port()
    store = tmp_path / "server_store"
    log = open(tmp_path / "server.log", "w")  # noqa: SIM115
    proc = subprocess.Popen([NASRA, "server", f"server.port={port}", f"server.backend_store_uri=sqlite:///{store / 'mlflow.db'}",
                             f"server.artifacts_destination={store / 'artifacts'}", f"hydra.run.dir={tmp_path / 'server_run'}"],
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)  # fmt: skip
    uri = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                with urllib.request.urlopen(f"{uri}/health", timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"nasra server did not come up: {(tmp_path / 'server.log').read_text()[-2000:]}")
            time.sleep(1)
        yield uri, store, tmp_path / "server_run"
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        log.close()


def test_mlflow_server_collects_a_sweep_and_report_reads_it_back(tmp_path, server):
    uri, store, run_dir = server
    assert "--host 127.0.0.1" in (run_dir / "server.txt").read_text()  # loopback by default
    sweep = tmp_path / "sweep"
    main(["eval", "-m", "controller=hold,random", *TINY, f"hydra.sweep.dir={sweep}", f"logger.tracking_uri={uri}"])
    runs = runs_in(uri)
    assert len(runs) == 2 and set(runs["tag:nasra.sweep"]) == {str(sweep)}
    assert len(list((store / "artifacts").rglob("trials.parquet"))) == 2  # artifacts went through the server to its root
    table = report(tmp_path, uri, "out", "report.sweep=latest")
    by_id = runs.set_index("tag:nasra.controller")["run_id"]
    assert table.loc["hold", "run_id"] == by_id["hold"] and table.loc["random", "run_id"] == by_id["random"]
    assert table.loc["random", "trials"] == 2
    assert (runs_in(uri)["tag:nasra.command"] == "report").sum() == 1  # the report run is logged to the server too


# ---------------------------------------------------------------------------------------------- experiment=table1


@pytest.mark.slow
def test_table1_preset_makes_every_run_the_tables_need(tmp_path):
    db = f"sqlite:///{tmp_path / 'mlflow.db'}"
    sweep = tmp_path / "sweep"
    main(["eval", "experiment=table1", "eval.trials=1", "eval.workers=1", "cell.horizon_s=0.8", f"hydra.sweep.dir={sweep}", f"logger.tracking_uri={db}"])
    runs = runs_in(db)
    got = sorted(zip(runs["tag:nasra.controller"], runs["tag:nasra.objects"], strict=True))
    assert got == sorted((c, o) for c in ("pid_rigid", "impedance_soft", "ppo") for o in ("seen", "unseen"))
    assert set(runs["tag:nasra.sweep"]) == {str(sweep)}
    out = tmp_path / "reports"
    main(["report", f"hydra.run.dir={tmp_path / 'report_run'}", f"logger.tracking_uri={db}", f"report.out_dir={out}", f"report.sweep={sweep}",
          f"report.policy_dir={tmp_path / 'no_policy'}", "report.allow_missing=true", "report.alpha_figure=false"])  # fmt: skip
    table = pd.read_csv(out / "table1.csv").set_index("controller")
    unseen = pd.read_csv(out / "unseen.csv")
    assert set(table["run_id"]) == set(runs.query("`tag:nasra.objects` == 'seen'")["run_id"])  # all three rows, from the sweep
    assert {"pid_rigid_trials", "impedance_soft_trials", "ppo_trials"} <= set(unseen.columns)


# ---------------------------------------------------------------------------------------------- Ray


@pytest.fixture(scope="module")
def ray_cluster():
    """`ray start --head` on 127.0.0.1, a free port, 2 CPUs, its own temp dir; torn down (its process group) after."""
    if not RAY.exists():
        pytest.skip("Ray cannot start: the ray CLI is not installed (pip install 'nasra[dist]')")
    port = free_port()
    # Ray >= 2.59 refuses an unauthenticated cluster: this one gets its own token, which the launcher's and the
    # collector's clients (this process and its children) read from the environment; older Ray ignores both
    env = pytest.MonkeyPatch()
    env.setenv("RAY_AUTH_MODE", "token")
    env.setenv("RAY_AUTH_TOKEN", secrets.token_hex(16))
    tmp = Path(tempfile.mkdtemp(prefix="nray", dir="/tmp"))  # short: Ray's socket paths must fit 107 bytes
    log_path = tmp / "ray_start.log"
    log = open(log_path, "w")  # noqa: SIM115
    proc = subprocess.Popen([str(RAY), "start", "--head", "--node-ip-address=127.0.0.1", f"--port={port}", "--num-cpus=2",
                             "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={tmp}", "--block"],
                            stdout=log, stderr=subprocess.STDOUT, cwd=tmp, start_new_session=True)  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while "Ray runtime started" not in log_path.read_text():
            if proc.poll() is not None or time.monotonic() > deadline:
                tail = [ln for ln in log_path.read_text().splitlines() if ln.strip()][-3:]
                pytest.skip(f"Ray cannot start on this machine (ray start --head: {' | '.join(tail) or 'no output'})")
            time.sleep(1)
        yield f"127.0.0.1:{port}", tmp
    finally:
        env.undo()
        try:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        except ProcessLookupError:
            pass
        for _ in range(50):  # the raylet's workers leave a moment after it
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                break
            time.sleep(0.2)
        log.close()
        shutil.rmtree(tmp, ignore_errors=True)


def test_ray_multirun_on_a_local_cluster(tmp_path, ray_cluster):
    address, ray_cwd = ray_cluster
    db = f"sqlite:///{tmp_path / 'mlflow.db'}"
    sweep = tmp_path / "sweep"
    p = nasra("eval", "-m", "hydra/launcher=ray", f"hydra.launcher.ray.init.address={address}", "controller=hold,random", *TINY,
              f"hydra.sweep.dir={sweep}", f"logger.tracking_uri={db}")  # fmt: skip
    assert p.returncode == 0, p.stderr[-3000:]
    out = p.stdout + p.stderr
    assert "Connecting to existing Ray cluster" in out and "RayLauncher" in out
    assert out.count("(_run_job pid=") >= 2  # the evals printed from Ray worker processes
    runs = runs_in(db)
    assert sorted(runs["tag:nasra.controller"]) == ["hold", "random"] and set(runs["tag:nasra.sweep"]) == {str(sweep)}
    assert len(list(sweep.glob("*/trials.parquet"))) == 2 and not (ray_cwd / "runs").exists()


def test_ray_launcher_without_a_cluster_is_one_line(tmp_path):
    if not RAY.exists():
        pytest.skip("Ray is not installed (pip install 'nasra[dist]')")
    p = nasra("eval", "-m", "hydra/launcher=ray", f"hydra.launcher.ray.init.address=127.0.0.1:{free_port()}", "controller=hold", *TINY,
              f"hydra.sweep.dir={tmp_path / 'sweep'}", f"logger.tracking_uri=sqlite:///{tmp_path / 'db'}", timeout=120)  # fmt: skip
    assert p.returncode == 2, p.stderr[-2000:]
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith("nasra eval: error: hydra/launcher=ray: cannot reach the Ray cluster at 127.0.0.1:") and "Traceback" not in p.stderr


CHECK_SYNC = """
import json, sys, torch
from nasra.cli import compose_config
from nasra.collectors import make_collector
from nasra.config import train_hparams
from nasra.rl.models import make_actor
from nasra.rl.train import make_env, vecnorm_of
from nasra.task.assembly import action_dim, obs_layout

cfg = compose_config("train", ["debug=smoke", *sys.argv[1:]])  # the collector's overrides
hp = train_hparams(cfg)
env = make_env(cfg, hp, 0)
actor = make_actor(obs_layout(cfg).dim, action_dim(cfg), hp.hidden, hp.init_log_std)
with torch.no_grad():
    actor(env.reset())
count = lambda: float(next(v for k, v in vecnorm_of(env).get_extra_state().items() if k.startswith("count")).float().mean())
c0 = count()
col = make_collector(cfg, hp, env, actor, 0, frames_per_batch=hp.frames_per_batch, total_frames=4 * hp.frames_per_batch)
last = [m for m in actor.modules() if isinstance(m, torch.nn.Linear)][-1]
means, shapes = [], []
for i, data in enumerate(col):
    means.append(float(data["action"][..., 0].mean()))
    shapes.append(tuple(data.shape))
    with torch.no_grad():  # an "update" of the local actor: joint 0's mean action to the top
        last.weight.zero_()
        last.bias.zero_()
        last.bias[0] = 5.0
    if i == 1:
        break
col.shutdown()
print("RESULT", json.dumps({"means": means, "shapes": shapes, "c0": c0, "c1": count()}))
"""


def test_ray_collector_trains_end_to_end_and_syncs_weights_and_normalizer(tmp_path, ray_cluster):
    address, _ = ray_cluster
    db = f"sqlite:///{tmp_path / 'mlflow.db'}"
    run_dir = tmp_path / "train"
    p = nasra("train", "controller=ppo", "debug=smoke", "collector=ray", f"controller.hparams.collector.address={address}",
              f"hydra.run.dir={run_dir}", f"logger.tracking_uri={db}")  # fmt: skip
    assert p.returncode == 0, p.stderr[-3000:]
    assert "collector=ray: 2 remote collectors x 8 envs" in p.stdout
    assert (run_dir / "finished").read_text().strip() == "2048" and (run_dir / "policy.pt").exists()
    run = runs_in(db).query("`tag:nasra.command` == 'train'")["run_id"].item()
    assert [m.step for m in MlflowClient(db).get_metric_history(run, "frames_per_s")] == [512, 1024, 1536, 2048]

    got = check_sync("collector=ray", f"controller.hparams.collector.address={address}")
    assert got["shapes"] == [[16, 32], [16, 32]]  # 2 collectors x 8 envs, 32 steps: frames_per_batch 512 a batch


def check_sync(*overrides: str) -> dict:
    """CHECK_SYNC with these collector overrides; asserts what every multi-collector must do, returns what it saw."""
    q = subprocess.run([sys.executable, "-c", CHECK_SYNC, *overrides], capture_output=True, text=True, timeout=300)
    line = next((ln for ln in q.stdout.splitlines() if ln.startswith("RESULT")), None)
    assert line is not None, q.stderr[-3000:]
    got = json.loads(line[len("RESULT") :])
    means, c0, c1 = got["means"], got["c0"], got["c1"]
    assert abs(means[0]) < 0.5 and means[1] > 0.8  # the second batch was collected with the updated weights
    assert c1 > c0 + 256  # the local normalizer follows the remote ones
    return got


def test_process_collector_trains_end_to_end_and_syncs_weights_and_normalizer(tmp_path):
    """collector=processes (TorchRL's multi-process collector): the smoke run's 8 envs in 2 processes of 4, on-policy
    (each batch with the latest weights), the local normalizer their merge, the batch in the local layout."""
    db = f"sqlite:///{tmp_path / 'mlflow.db'}"
    run_dir = tmp_path / "train"
    p = nasra("train", "controller=ppo", "debug=smoke", "collector=processes", f"hydra.run.dir={run_dir}", f"logger.tracking_uri={db}")
    assert p.returncode == 0, p.stderr[-3000:]
    assert "collector=processes: 2 processes x 4 envs x 1 env thread(s)" in p.stdout
    assert (run_dir / "finished").read_text().strip() == "2048" and (run_dir / "policy.pt").exists()
    got = check_sync("collector=processes")
    assert got["shapes"] == [[8, 64], [8, 64]]  # 2 processes x 4 envs, 64 steps: frames_per_batch 512 a batch

