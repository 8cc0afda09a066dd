"""nasra report: tables recomputed from a real MLflow store, paired-test and interval arithmetic, missing inputs."""

from __future__ import annotations

import math
from pathlib import Path

import mlflow
import numpy as np
import pandas as pd
import pytest
from mlflow.tracking import MlflowClient
from omegaconf import OmegaConf

from nasra.cli import compose_config, main
from nasra.config import LoggerConfig
from nasra.evaluate import COLUMNS, TRIALS_FILE
from nasra.stats import mcnemar_exact, mcnemar_midp, wilcoxon_paired, wilson

F_LIMIT = 140.0
TRIALS = 3


def uri_of(store: Path) -> str:
    return f"sqlite:///{store / 'mlflow.db'}"


def eval_cli(store: Path, name: str, *overrides: str) -> str:
    main(["eval", f"hydra.run.dir={store / name}", f"logger.tracking_uri={uri_of(store)}", f"eval.trials={TRIALS}", "eval.workers=1", *overrides])
    runs = mlflow.search_runs(experiment_names=["nasra"], order_by=["attributes.start_time DESC"], max_results=1)
    return runs.iloc[0]["run_id"]


def log_synthetic_eval(store: Path, controller: str, objects: str, trials: pd.DataFrame, terminate: bool = True, perception: str = "state",
                       train_run: str | None = None) -> str:  # fmt: skip
    """An eval run as nasra.evaluate.log_eval makes it (tags, trials.parquet, config.yaml), from a table we choose."""
    from nasra.tracking import experiment_id

    cfg = compose_config("eval", ["controller=random", "cell.horizon_s=0.8"] + (["+objects=unseen"] if objects == "unseen" else []))
    d = store / f"syn_{controller}_{objects}_{len(list(store.glob('syn_*')))}"
    d.mkdir()
    trials.to_parquet(d / TRIALS_FILE, index=False)
    (d / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    mlflow.set_tracking_uri(uri_of(store))
    tags = {"nasra.command": "eval", "nasra.controller": controller, "nasra.objects": objects, "nasra.git_commit": "test", "nasra.run_dir": str(d)}
    tags |= {"nasra.train_run": train_run} if train_run else {}
    client = MlflowClient(uri_of(store))
    run = client.create_run(experiment_id(LoggerConfig(tracking_uri=uri_of(store))), tags=tags)
    client.log_param(run.info.run_id, "trials", str(len(trials)))
    client.log_param(run.info.run_id, "perception", perception)
    client.log_artifact(run.info.run_id, str(d / TRIALS_FILE))
    client.log_artifact(run.info.run_id, str(d / "config.yaml"))
    if terminate:
        client.set_terminated(run.info.run_id)
    return run.info.run_id


def log_train(store: Path, seed: int, rewards: list[float]) -> str:
    from nasra.tracking import experiment_id

    client = MlflowClient(uri_of(store))
    tags = {"nasra.command": "train", "nasra.controller": "ppo", "nasra.seed": str(seed), "nasra.git_commit": "test"}
    run = client.create_run(experiment_id(LoggerConfig(tracking_uri=uri_of(store))), tags=tags)
    for i, r in enumerate(rewards):
        client.log_metric(run.info.run_id, "train/episode_reward", r, step=1000 * (i + 1))
        client.log_metric(run.info.run_id, "train/success_rate", min(1.0, 0.1 * i), step=1000 * (i + 1))
    client.set_terminated(run.info.run_id)
    return run.info.run_id


def nasra_like(base: pd.DataFrame, success: list[bool], cycle: list[float], force: list[float]) -> pd.DataFrame:
    """A 'ppo' trials table on the same seeds and parts as a real baseline run."""
    df = base.copy()
    df["controller"] = "ppo"
    df["success"] = success
    df["cycle_time_s"] = cycle
    df["peak_impact_force_n"] = force
    df["safety_index"] = np.maximum(0.0, 1.0 - np.asarray(force) / F_LIMIT)
    df["failure_reason"] = ["" if s else "timeout" for s in success]
    df["held"] = df["over_seat"] = success
    df["peak_impact_phase"] = ["approach" if f > 0 else "" for f in force]
    df["return"] = [10.0 * (i + 1) for i in range(len(df))]
    return df[COLUMNS]


def synthetic(controller: str, success: list[bool], cycle: list[float], force: list[float]) -> pd.DataFrame:
    n = len(success)
    base = pd.DataFrame({"trial": range(n), "seed": range(n), "objects": "seen", "part": (["gear", "shaft", "housing"] * n)[:n],
                         "assembly_force_n": 0.0, "steps": 10, "sim_time_s": 0.4,
                         **{c: np.nan for c in COLUMNS if c.startswith("alpha_")}})  # fmt: skip
    base["kind"] = base["part"]
    return nasra_like(base, success, cycle, force).assign(controller=controller)


def trials_of(store: Path, run_id: str) -> pd.DataFrame:
    path = MlflowClient(uri_of(store)).download_artifacts(run_id, TRIALS_FILE, str(store / f"dl_{run_id}"))
    return pd.read_parquet(path)


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """Real 3-trial evals of both baselines on seen and unseen parts, synthetic NASRA evals on the same seeds,
    two training runs listed in runs.txt and decoys the report must not pick."""
    s = tmp_path_factory.mktemp("store")
    runs: dict[str, str] = {}
    # an older, different pid_rigid/seen run: the latest by start time must win over it
    runs["old_pid"] = log_synthetic_eval(s, "pid_rigid", "seen", synthetic("pid_rigid", [False], [np.nan], [99.0]))
    for objects in ("seen", "unseen"):
        extra = ["+objects=unseen"] if objects == "unseen" else []
        for c in ("pid_rigid", "impedance_soft"):
            runs[f"{c}/{objects}"] = eval_cli(s, f"{c}_{objects}", f"controller={c}", *extra)
    base_seen = trials_of(s, runs["pid_rigid/seen"])
    base_unseen = trials_of(s, runs["pid_rigid/unseen"])
    runs["ppo/seen"] = log_synthetic_eval(s, "ppo", "seen", nasra_like(base_seen, [True, False, True], [5.0, np.nan, 5.5], [10.0, 150.0, 20.5]))
    runs["ppo/unseen"] = log_synthetic_eval(s, "ppo", "unseen", nasra_like(base_unseen, [False, True, True], [np.nan, 6.0, 6.5], [0.0, 3.0, 7.0]))
    # a newer ppo/seen run still RUNNING: not finished, so not an input
    runs["running"] = log_synthetic_eval(s, "ppo", "seen", nasra_like(base_seen, [False] * 3, [np.nan] * 3, [1.0] * 3), terminate=False)
    # a newer pid_rigid/seen eval with vision: Table 1 compares state perception, so not an input
    runs["pid_pointcloud"] = log_synthetic_eval(s, "pid_rigid", "seen", synthetic("pid_rigid", [False] * 3, [np.nan] * 3, [1.0] * 3), perception="pointcloud")
    # an extra row (report.extras) with a seen eval only: shown, labelled; its missing unseen eval is no error
    runs["sac/seen"] = log_synthetic_eval(s, "sac", "seen", nasra_like(base_seen, [True, True, False], [4.0, 4.5, np.nan], [3.0, 4.0, 5.0]).assign(controller="sac"))
    runs["train0"] = log_train(s, 0, [-50.0, -20.0, 5.0, 12.0])
    runs["train1"] = log_train(s, 1, [-60.0, -30.0, 0.0, 8.0, 9.0])
    # each training seed's own policy evals (tagged nasra.train_run): the seeds table, not Table 1's row
    runs["seed0/seen"] = log_synthetic_eval(s, "ppo_seed0", "seen", nasra_like(base_seen, [True, False, True], [5.0, np.nan, 5.5], [10.0, 150.0, 20.5]),
                                            train_run=runs["train0"])  # fmt: skip
    runs["seed0/unseen"] = log_synthetic_eval(s, "ppo_seed0", "unseen", nasra_like(base_unseen, [False, True, True], [np.nan, 6.0, 6.5], [0.0, 3.0, 7.0]),
                                              train_run=runs["train0"])  # fmt: skip
    runs["seed1/seen"] = log_synthetic_eval(s, "ppo_seed1", "seen", nasra_like(base_seen, [True] * 3, [4.0] * 3, [1.0, 2.0, 3.0]), train_run=runs["train1"])
    runs["seed1/unseen"] = log_synthetic_eval(s, "ppo_seed1", "unseen", nasra_like(base_unseen, [False] * 3, [np.nan] * 3, [0.0] * 3), train_run=runs["train1"])
    runs["train_decoy"] = log_train(s, 0, [1.0, 2.0])  # newer seed-0 run, not in runs.txt
    policy = s / "policy"
    policy.mkdir()
    (policy / "runs.txt").write_text(f"{runs['train0']}\n# comment\n{runs['train1']}\n")
    return s, runs


def report(store: Path, out: Path, *overrides: str) -> None:
    main(["report", f"hydra.run.dir={store / 'report_run' / out.name}", f"logger.tracking_uri={uri_of(store)}", f"report.out_dir={out}",
          f"report.policy_dir={store / 'policy'}", *overrides])  # fmt: skip


def test_mcnemar_exact_and_midp_against_the_binomial():
    # b=10, c=2: X ~ Bin(12, 1/2); P(X <= 2) = (1 + 12 + 66) / 4096
    assert mcnemar_exact(10, 2) == pytest.approx(2 * 79 / 4096, abs=1e-15)
    assert mcnemar_exact(2, 10) == mcnemar_exact(10, 2)
    assert mcnemar_midp(10, 2) == pytest.approx((2 * 79 - 66) / 4096, abs=1e-15)
    assert mcnemar_exact(3, 0) == 0.25 and mcnemar_midp(3, 0) == 0.125
    assert mcnemar_exact(5, 5) == 1.0 and mcnemar_midp(5, 5) == 1.0 and mcnemar_exact(0, 0) == 1.0
    # large n against a direct sum
    b, c = 40, 61
    n = b + c
    assert mcnemar_exact(b, c) == pytest.approx(2 * sum(math.comb(n, i) for i in range(b + 1)) / 2**n, rel=1e-12)


def test_wilson_known_values():
    # 8/10 and 0/10 at z = 1.96 (Newcombe 1998, Table I: 0.4902-0.9433, 0-0.2775)
    lo, hi = wilson(8, 10)
    assert (lo, hi) == pytest.approx((0.4902, 0.9433), abs=1e-4)
    assert wilson(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)


def test_wilcoxon_signed_rank_exact_small_sample():
    # five positive differences, no ties: the exact two-sided p is 2 / 2^5; a zero difference is dropped
    p, n = wilcoxon_paired(np.array([1.0, 2, 3, 4, 5, 7]), np.array([0.0, 0, 0, 0, 0, 7]))
    assert n == 5 and p == pytest.approx(2 / 32)
    assert math.isnan(wilcoxon_paired(np.ones(4), np.ones(4))[0])
    # differences within a measurement's resolution are zero: float residue does not make pairs
    p, n = wilcoxon_paired(np.array([1.0, 2, 3, 4, 5, 3e-15]), np.array([0.0, 0, 0, 0, 0, 1e-15]), zero_below=1e-6)
    assert n == 5 and p == pytest.approx(2 / 32)
    assert wilcoxon_paired(np.array([3e-15]), np.array([1e-15]))[1] == 1  # without it, the residue is a pair


def test_table1_and_unseen_equal_the_numbers_recomputed_from_the_trials(store, tmp_path):
    s, runs = store
    out = tmp_path / "reports"
    report(s, out)
    names = {p.name for p in out.iterdir()}
    assert {"table1.md", "table1.csv", "table1.tex", "unseen.md", "unseen.csv", "figure2.png", "table1_bars.png", "alpha_episode.png", "README.md"} <= names

    table = pd.read_csv(out / "table1.csv").set_index("controller")
    assert list(table.index) == ["pid_rigid", "impedance_soft", "ppo", "sac"] and table["complete"].all()
    assert table.loc["sac", "label"] == "SAC (extra)" and table.loc["sac", "success_rate"] == pytest.approx(2 / 3)
    for c in table.index:
        assert table.loc[c, "run_id"] == runs[f"{c}/seen"]  # latest FINISHED run, not the decoys
        df = trials_of(s, runs[f"{c}/seen"])
        ok = df["success"].astype(bool)
        assert table.loc[c, "trials"] == len(df) == TRIALS
        assert table.loc[c, "success_rate"] == pytest.approx(ok.sum() / len(df), rel=1e-12)
        assert (table.loc[c, "success_ci_low"], table.loc[c, "success_ci_high"]) == pytest.approx(wilson(int(ok.sum()), len(df)), rel=1e-12)
        assert table.loc[c, "cycle_time_s"] == pytest.approx(df.loc[ok, "cycle_time_s"].sum() / ok.sum(), rel=1e-12)
        assert table.loc[c, "peak_force_mean_n"] == pytest.approx(df["peak_impact_force_n"].sum() / len(df), rel=1e-12)
        safety = [max(0.0, 1.0 - f / F_LIMIT) for f in df["peak_impact_force_n"]]
        assert table.loc[c, "safety_index"] == pytest.approx(sum(safety) / len(safety), rel=1e-12)
        assert table.loc[c, "cycle_time_ci_low"] <= table.loc[c, "cycle_time_s"] <= table.loc[c, "cycle_time_ci_high"]
    # the synthetic NASRA table: 2 of 3 seated, cycle (5.0 + 5.5) / 2, one trial past F_limit (safety 0)
    assert table.loc["ppo", "success_rate"] == pytest.approx(2 / 3)
    assert table.loc["ppo", "cycle_time_s"] == pytest.approx(5.25)
    assert table.loc["ppo", "safety_index"] == pytest.approx((1 - 10 / 140 + 0 + 1 - 20.5 / 140) / 3)
    assert table.loc["ppo", "paper_success"] == 94.2 and table.loc["pid_rigid", "paper_peak_force"] == 45.6

    md = (out / "table1.md").read_text()
    assert "max(0, 1 − F_peak / F_limit)" in md and "F_limit = 140 N" in md and "| 94.2 |" in md
    # paired on seed: NASRA failed seed 1, the baselines seated all three -> discordant 0 / 1, exact p = 1
    pid = trials_of(s, runs["pid_rigid/seen"])
    assert pid["success"].all()
    pid_line = next(ln for ln in md.splitlines() if ln.startswith("| PID-Rigid | 3 |"))
    assert "| 0 / 1 | 1.000 | 0.500 |" in pid_line

    # the stiffness profile: each row's alpha by phase, recomputed from its trials; the rigid baseline stiffer than the soft one
    profile = md.split("## Stiffness α by task phase (seen parts)", 1)[1].split("\n## ", 1)[0]
    for c, lbl in (("pid_rigid", "PID-Rigid"), ("impedance_soft", "Impedance-Soft")):
        approach = trials_of(s, runs[f"{c}/seen"])["alpha_approach"]
        assert approach.notna().all() and f"| {lbl} | {approach.mean():.2f} |" in profile
    pid_a, soft_a = (trials_of(s, runs[f"{c}/seen"])["alpha_approach"].mean() for c in ("pid_rigid", "impedance_soft"))
    assert pid_a > soft_a + 0.5

    # NASRA across training seeds: each seed's own evals, then mean ± sample std over the seeds
    seeds = md.split("## NASRA across training seeds", 1)[1]
    assert f"| 0 | `{runs['train0']}` | 66.7 (3) | 60.2 | 66.7 (3) | 3.3 |" in seeds
    assert f"| 1 | `{runs['train1']}` | 100.0 (3) | 2.0 | 0.0 (3) | 0.0 |" in seeds
    ms = [f"{np.mean(x):.1f} ± {np.std(x, ddof=1):.1f}" for x in ([200 / 3, 100.0], [180.5 / 3, 2.0], [200 / 3, 0.0], [10 / 3, 0.0])]
    assert "| mean ± std (2 seeds) |  | " + " | ".join(ms) + " |" in seeds

    unseen = pd.read_csv(out / "unseen.csv")
    for c in ("pid_rigid", "impedance_soft", "ppo"):
        df = trials_of(s, runs[f"{c}/unseen"])
        for (kind, part), g in df.groupby(["kind", "part"]):
            row = unseen[(unseen["kind"] == kind) & (unseen["part"] == part)].iloc[0]
            assert (row[f"{c}_successes"], row[f"{c}_trials"]) == (int(g["success"].sum()), len(g))
        overall = unseen[unseen["kind"] == "all"].iloc[0]
        assert overall[f"{c}_rate"] == pytest.approx(df["success"].mean())
    assert set(unseen["kind"]) <= {"cylinder", "sphere", "all"}
    assert "88" in (out / "unseen.md").read_text()

    readme = (out / "README.md").read_text()
    for key in ("pid_rigid/seen", "impedance_soft/unseen", "ppo/seen", "ppo/unseen", "train0", "train1"):
        assert runs[key] in readme
    assert runs["train_decoy"] not in readme and runs["running"] not in readme
    assert f"eval.trials={TRIALS} eval.workers=1 controller=impedance_soft +objects=unseen`" in readme  # the eval's Hydra overrides

    rep = mlflow.search_runs(experiment_names=["nasra"], filter_string="tags.`nasra.command` = 'report'", order_by=["attributes.start_time DESC"])
    rid = rep.iloc[0]["run_id"]
    assert rid in readme
    logged = {a.path for a in MlflowClient(uri_of(s)).list_artifacts(rid)}
    assert {"table1.md", "table1.csv", "figure2.png", "README.md"} <= logged


def test_missing_inputs_are_named_and_nothing_is_written(tmp_path, capsys):
    s = tmp_path / "store"
    s.mkdir()
    pid = log_synthetic_eval(s, "pid_rigid", "seen", synthetic("pid_rigid", [True, True], [4.0, 4.1], [1.0, 2.0]))
    out = tmp_path / "reports"
    out.mkdir()
    (out / "table1.md").write_text("committed\n")
    with pytest.raises(SystemExit) as exc:
        report(s, out, "report.eval_runs.unseen.pid_rigid=0123456789abcdef0123456789abcdef")
    assert exc.value.code == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for what in ("Impedance-Soft (impedance_soft) on seen", "NASRA (ppo) on seen", "Impedance-Soft (impedance_soft) on unseen", "NASRA (ppo) on unseen"):
        assert f"eval of {what} parts" in err
    assert "run 0123456789abcdef0123456789abcdef (report.eval_runs.unseen.pid_rigid) is not in the store" in err
    assert "PID-Rigid (pid_rigid) on seen" not in err
    assert "training runs of the shipped policy" in err
    assert "nasra eval -m controller=impedance_soft,ppo " in err
    assert "nasra eval -m controller=pid_rigid,impedance_soft,ppo +objects=unseen" in err
    assert "nasra train -m controller=ppo" in err
    assert [p.name for p in out.iterdir()] == ["table1.md"] and (out / "table1.md").read_text() == "committed\n"

    # development mode: the rows present, marked
    report(s, out, "report.allow_missing=true", "report.log_mlflow=false")
    table = pd.read_csv(out / "table1.csv")
    assert not table["complete"].any()
    assert table.set_index("controller").loc["pid_rigid", "run_id"] == pid
    assert table.set_index("controller").loc["pid_rigid", "cycle_time_s"] == pytest.approx(4.05)
    assert "INCOMPLETE" in (out / "table1.md").read_text() and "INCOMPLETE" in (out / "README.md").read_text()
    assert not (out / "alpha_episode.png").exists()  # no NASRA run: skipped, with a note
    assert "alpha figure: skipped" in (out / "README.md").read_text()


def _open_store_at(args: tuple) -> str:
    barrier, uri = args
    from nasra.tracking import experiment_id

    barrier.wait()  # all processes touch the new store at the same moment
    return experiment_id(LoggerConfig(tracking_uri=uri))


def test_jobs_that_open_a_new_store_at_once_all_get_one_experiment(tmp_path):
    """Trainings started side by side on a fresh runs/ race to create the sqlite tables; each must get the store."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    n = 4
    (tmp_path / "store").mkdir()
    with ctx.Manager() as manager, ctx.Pool(n) as pool:
        barrier = manager.Barrier(n)
        ids = pool.map(_open_store_at, [(barrier, uri_of(tmp_path / "store"))] * n)
    assert len(set(ids)) == 1
    assert len(MlflowClient(uri_of(tmp_path / "store")).search_experiments()) == 2  # Default and nasra, once each
