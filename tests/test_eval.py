"""nasra eval: records, resume, determinism across worker counts, statistics, MLflow contents."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import psutil
import pytest
from scipy import stats as sps

from nasra.cli import main
from nasra.evaluate import TRIALS_FILE, format_summary, summarize
from nasra.stats import bootstrap_mean, wilson

SHORT = ["cell.horizon_s=0.8"]


def run_eval(tmp: Path, run: str, *overrides: str) -> pd.DataFrame:
    run_dir = tmp / run
    main(["eval", f"hydra.run.dir={run_dir}", f"logger.tracking_uri=sqlite:///{tmp / 'mlflow.db'}", *SHORT, *overrides])
    return pd.read_parquet(run_dir / TRIALS_FILE)


def test_records_of_a_few_trials(tmp_path):
    df = run_eval(tmp_path, "a", "controller=random", "eval.trials=3", "eval.workers=1", "eval.seed=100")
    assert list(df["trial"]) == [0, 1, 2]
    assert list(df["seed"]) == [100, 101, 102]
    assert set(df["part"]) <= {"gear", "shaft", "housing"}
    assert (df["steps"] == 20).all()  # 0.8 s at 25 Hz, nobody succeeds at random
    assert (~df["success"]).all() and (df["failure_reason"] == "timeout").all()
    assert (df["peak_impact_force_n"] >= 0).all() and df["cycle_time_s"].isna().all()
    assert np.allclose(df["safety_index"], np.maximum(0, 1 - df["peak_impact_force_n"] / 140.0))
    assert not df["held"].any() and not df["over_seat"].any()  # nothing grasped in 0.8 s of random motion
    touched = df["peak_impact_force_n"] > 0
    assert ((df["peak_impact_phase"] != "") == touched).all() and set(df.loc[touched, "peak_impact_phase"]) <= {"approach"}


def test_same_table_whatever_the_worker_count(tmp_path):
    one = run_eval(tmp_path, "w1", "controller=random", "eval.trials=4", "eval.workers=1")
    two = run_eval(tmp_path, "w2", "controller=random", "eval.trials=4", "eval.workers=2")
    pd.testing.assert_frame_equal(one, two)


def test_resume_after_interruption_loses_and_duplicates_nothing(tmp_path):
    full = run_eval(tmp_path, "full", "controller=random", "eval.trials=5", "eval.workers=1")
    # an eval stopped midway: only trials 0, 1 and 3 made it to disk
    run_dir = tmp_path / "cut"
    run_dir.mkdir()
    full[full["trial"].isin([0, 1, 3])].to_parquet(run_dir / TRIALS_FILE, index=False)
    resumed = run_eval(tmp_path, "cut", "controller=random", "eval.trials=5", "eval.workers=2")
    assert list(resumed["trial"]) == [0, 1, 2, 3, 4]
    pd.testing.assert_frame_equal(resumed.reset_index(drop=True), full.reset_index(drop=True))


def _spawned_workers(parent: int) -> list[int]:
    """The multiprocessing spawn workers among parent's children (not its resource tracker)."""
    return [c.pid for c in psutil.Process(parent).children() if "spawn_main" in " ".join(c.cmdline())]


def test_a_worker_killed_from_outside_ends_in_one_line_and_keeps_the_finished_trials(tmp_path):
    run_dir, store = tmp_path / "killed", f"sqlite:///{tmp_path / 'mlflow.db'}"
    args = [sys.executable, "-m", "nasra.cli", "eval", f"hydra.run.dir={run_dir}", f"logger.tracking_uri={store}", *SHORT]
    args += ["controller=random", "eval.trials=400", "eval.workers=2"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:  # the eval is killed whatever check fails
        deadline = time.monotonic() + 120
        while not (run_dir / TRIALS_FILE).exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        workers = _spawned_workers(proc.pid)
        assert workers, "the eval finished or failed before a worker could be killed"
        os.kill(workers[0], signal.SIGKILL)
        _, err = proc.communicate(timeout=120)  # a pool that hangs on its dead worker fails here
    finally:
        proc.kill()
    assert proc.returncode == 2
    assert "Traceback" not in err and "worker process died" in err.strip().splitlines()[-1]
    kept = pd.read_parquet(run_dir / TRIALS_FILE)
    assert 1 <= len(kept) < 400 and f"after {len(kept)} of 400 trials" in err
    # the rerun resumes (up to two trials past the last kept one, to keep the test short): the kept trials stay
    # as they were and the missing ones are run
    n = int(kept["trial"].max()) + 2
    resumed = run_eval(tmp_path, "killed", "controller=random", f"eval.trials={n}", "eval.workers=2")
    assert list(resumed["trial"]) == list(range(n))
    pd.testing.assert_frame_equal(resumed[resumed["trial"].isin(kept["trial"])].reset_index(drop=True), kept.sort_values("trial").reset_index(drop=True))


def test_resume_refuses_another_evals_table(tmp_path, capsys):
    run_eval(tmp_path, "x", "controller=random", "eval.trials=2", "eval.workers=1")
    with pytest.raises(SystemExit) as exc:
        run_eval(tmp_path, "x", "controller=hold", "eval.trials=2", "eval.workers=1")
    assert exc.value.code == 2 and "another eval" in capsys.readouterr().err


def test_an_eval_keeps_the_weights_it_ran_and_refuses_to_resume_with_other_weights(tmp_path, capsys, cfg_factory):
    """The workers act with the weights the main process loaded, kept in the eval dir (policy.pt, with the file they came
    from): rewriting the checkpoint file afterwards (a run still training rewrites its last.pt) changes neither that copy
    nor, on a rerun in the same dir, the trials; the rerun is one line, exit 2, and the two finished trials stay."""
    import torch

    from nasra.control import make_controller
    from nasra.evaluate import POLICY_FILE, freeze_policy
    from nasra.rl import checkpoint

    ckpt = tmp_path / "last.pt"
    shipped = checkpoint.load(Path("reports/policy/policy.pt"))
    checkpoint.save(shipped, ckpt)
    first = run_eval(tmp_path, "p", "controller=ppo", f"controller.checkpoint={ckpt}", "eval.trials=2", "eval.workers=2")
    assert capsys.readouterr().out.count("nasra: ppo checkpoint") == 1  # not again in each worker
    run_eval(tmp_path, "p1", "controller=ppo", f"controller.checkpoint={ckpt}", "eval.trials=1", "eval.workers=1")
    assert capsys.readouterr().out.count("nasra: ppo checkpoint") == 1  # one worker: the main process's controller acts
    frozen = checkpoint.load(tmp_path / "p" / POLICY_FILE)
    assert frozen["evaluated_from"] == str(ckpt) and all(torch.equal(frozen["actor"][k], v) for k, v in shipped["actor"].items())
    moved = {k: v + 0.01 for k, v in shipped["actor"].items()}
    checkpoint.save({**shipped, "actor": moved}, ckpt)
    with pytest.raises(SystemExit) as exc:
        run_eval(tmp_path, "p", "controller=ppo", f"controller.checkpoint={ckpt}", "eval.trials=3", "eval.workers=2")
    assert exc.value.code == 2 and "holds trials of another policy" in capsys.readouterr().err
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "p" / TRIALS_FILE), first)
    assert torch.equal(checkpoint.load(tmp_path / "p" / POLICY_FILE)["actor"]["module.0.module.0.0.weight"], shipped["actor"]["module.0.module.0.0.weight"])
    cfg = cfg_factory("eval", ["controller=ppo", f"controller.checkpoint={ckpt}"])
    (tmp_path / "q").mkdir()
    workers_cfg = freeze_policy(cfg, make_controller(cfg), tmp_path / "q")  # what the workers build from: the copy
    assert workers_cfg.controller["checkpoint"] == str(tmp_path / "q" / POLICY_FILE) and cfg.controller["checkpoint"] == str(ckpt)


def test_wilson_matches_scipy():
    for k, n in [(0, 10), (8, 10), (392, 500), (500, 500), (471, 500)]:
        ci = sps.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson(k, n) == pytest.approx((ci.low, ci.high), abs=1e-9)
    for k, n in [(0, 200), (0, 7), (200, 200), (7, 7)]:  # the interval contains k / n, exactly at the ends (eval_curve's error bars)
        low, high = wilson(k, n)
        assert low <= k / n <= high and (low == 0.0 if k == 0 else high == 1.0)


def test_bootstrap_interval_of_a_normal_mean():
    x = np.random.default_rng(1).normal(5.0, 2.0, size=400)
    lo, hi = bootstrap_mean(x)
    se = x.std(ddof=1) / np.sqrt(x.size)
    assert lo == pytest.approx(x.mean() - 1.96 * se, abs=0.15 * se * 1.96)
    assert hi == pytest.approx(x.mean() + 1.96 * se, abs=0.15 * se * 1.96)
    assert bootstrap_mean(x) == (lo, hi)  # fixed seed: reproducible


def test_summary_arithmetic():
    df = pd.DataFrame({"success": [True, False, True, True], "cycle_time_s": [4.0, np.nan, 5.0, 6.0],
                       "peak_impact_force_n": [14.0, 70.0, 0.0, 28.0], "return": [1.0, 2.0, 3.0, 4.0]})  # fmt: skip
    s = summarize(df, f_limit=140.0)
    assert s["success_rate"] == 0.75 and s["cycle_time_s"] == 5.0
    assert s["peak_force_mean_n"] == 28.0
    assert s["safety_index"] == pytest.approx(np.mean([0.9, 0.5, 1.0, 0.8]))
    assert "cycle time   5.00 s" in format_summary("x", "seen", s)
    assert "held_rate" not in s and "reached" not in format_summary("x", "seen", s)  # a table from before the funnel


def test_funnel_counts_how_far_trials_got_and_where_their_impacts_peaked():
    df = pd.DataFrame({"success": [True, False, False, False], "cycle_time_s": [4.0, np.nan, np.nan, np.nan],
                       "peak_impact_force_n": [100.0, 20.0, 0.0, 60.0], "return": [0.0] * 4,
                       "held": [True, True, False, True], "over_seat": [True, False, False, True],
                       "peak_impact_phase": ["approach", "transport", "", "approach"]})  # fmt: skip
    s = summarize(df, f_limit=140.0)
    assert (s["held_rate"], s["over_seat_rate"]) == (0.75, 0.5)
    assert (s["peak_in_approach_rate"], s["peak_in_approach_mean_n"]) == (0.5, 80.0)
    assert (s["peak_in_transport_rate"], s["peak_in_transport_mean_n"]) == (0.25, 20.0)
    assert s["peak_in_insert_rate"] == 0.0 and np.isnan(s["peak_in_insert_mean_n"])
    text = format_summary("x", "seen", s)
    assert "held 75.0 % | over seat 50.0 % | seated 25.0 %" in text
    assert "approach 50.0 % (80.0 N) | transport 25.0 % (20.0 N) | insert 0.0 % | release 0.0 %" in text
    mixed = pd.concat([df.drop(columns=["held", "over_seat", "peak_impact_phase"]), df])  # resumed from an older table
    assert "held_rate" not in summarize(mixed, f_limit=140.0)


def test_summary_without_a_success_prints_no_cycle_time():
    df = pd.DataFrame({"success": [False, False], "cycle_time_s": [np.nan, np.nan], "peak_impact_force_n": [3.0, 0.0], "return": [1.0, 2.0]})
    text = format_summary("x", "seen", summarize(df, f_limit=140.0))
    assert "cycle time    n/a    (no successful trial)" in text and "nan" not in text


def test_mlflow_run_holds_what_report_needs(tmp_path):
    import mlflow

    df = run_eval(tmp_path, "m", "controller=random", "eval.trials=3", "eval.workers=1")
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path / 'mlflow.db'}")
    runs = mlflow.search_runs(experiment_names=["nasra"], filter_string="tags.`nasra.controller` = 'random' and tags.`nasra.objects` = 'seen'")
    assert len(runs) == 1
    run = runs.iloc[0]
    assert run["metrics.success_rate"] == df["success"].mean()
    assert run["metrics.peak_force_mean_n"] == pytest.approx(df["peak_impact_force_n"].mean())
    assert run["params.trials"] == "3" and run["tags.nasra.git_commit"]
    local = mlflow.artifacts.download_artifacts(run_id=run["run_id"], artifact_path=TRIALS_FILE, dst_path=str(tmp_path / "dl"))
    pd.testing.assert_frame_equal(pd.read_parquet(local), df)


def test_videos_of_the_first_trials(tmp_path):
    import imageio.v3 as iio

    run_eval(tmp_path, "v", "controller=random", "eval.trials=2", "eval.workers=1", "eval.videos=1")
    videos = sorted((tmp_path / "v" / "videos").glob("*.mp4"))
    assert [v.name for v in videos] == ["trial_0000.mp4"]
    frames = np.stack(list(iio.imiter(videos[0])))
    assert frames.shape[0] == 20 and frames.shape[2] == 640  # one frame a control step, two views side by side
    assert frames.std() > 5  # a real picture, not a blank frame


def test_scripted_baselines_seat_parts_and_differ_as_the_physics_says(tmp_path):
    """Three paired trials per baseline with noise and pushes on (the full 10 s horizon)."""
    pid = run_eval(tmp_path, "pid", "controller=pid_rigid", "eval.trials=3", "eval.workers=1", "cell.horizon_s=10.0")
    imp = run_eval(tmp_path, "imp", "controller=impedance_soft", "eval.trials=3", "eval.workers=1", "cell.horizon_s=10.0")
    assert list(pid["part"]) == list(imp["part"])  # paired: the same situations
    for df in (pid, imp):
        assert df["success"].all(), df[["part", "failure_reason"]]
        # the success event: seated and released for 0.2 s, within the horizon, on a control step
        assert np.allclose(df["cycle_time_s"], df["steps"] * 0.04)
        assert (df["cycle_time_s"] < 10.0).all() and (df["peak_impact_force_n"] < 140.0).all()
        assert df["held"].all() and df["over_seat"].all()  # each seated part was carried to its seat
    # compliant Cartesian impedance at moderate speed is slower than the rigid PID (paper: 6.8 vs 4.2 s)
    assert imp["cycle_time_s"].mean() > pid["cycle_time_s"].mean()


def test_multirun_over_controllers(tmp_path):
    """The documented Table 1 input command form: one Hydra multirun, one MLflow eval run per controller."""
    import mlflow

    db = tmp_path / "sweep.db"
    main(["eval", "-m", "controller=hold,random", "eval.trials=2", "eval.workers=1", *SHORT, f"hydra.sweep.dir={tmp_path / 'sweep'}",
          f"logger.tracking_uri=sqlite:///{db}"])  # fmt: skip
    mlflow.set_tracking_uri(f"sqlite:///{db}")
    runs = mlflow.search_runs(experiment_names=["nasra"])
    assert sorted(runs["tags.nasra.controller"]) == ["hold", "random"]
    assert len(list((tmp_path / "sweep").glob("*/trials.parquet"))) == 2


def test_probe_scripts_read_a_start_and_its_depth_and_name_a_bad_one():
    """nasra.rollout.split_start (seat_probe.py, alpha_trace.py): --start KIND [--depth D] in front of the overrides."""
    from nasra.rollout import split_start

    assert split_start(["controller=ppo"]) == ("pick", 0.0, ["controller=ppo"])
    assert split_start(["--start", "reverse", "--depth", "1.15", "a=1"]) == ("reverse", 1.15, ["a=1"])
    assert split_start(["--start", "over_seat", "a=1"]) == ("over_seat", 0.0, ["a=1"])
    for bad, says in [(["--start", "home"], "--start"), (["--start", "reverse", "--depth", "2.5"], "--depth"),
                      (["--start", "reverse", "--depth", "deep"], "--depth"), (["--start", "in_hand", "--depth", "0.5"], "--depth")]:  # fmt: skip
        with pytest.raises(ValueError, match=says):
            split_start(bad)


def test_depth_profile_reads_each_depths_seated_counts_and_names_bad_input(tmp_path, capsys):
    """scripts/depth_profile.py: the seated counts of each <prefix>_<depth>.txt (seat_probe's last line), summed over the
    kinds per depth, and a figure; an unfinished probe file or no file at all is one line, exit 2, and no figure."""
    import runpy

    profile = runpy.run_path("scripts/depth_profile.py")["main"]
    (tmp_path / "p_0.25.txt").write_text("table ...\n\nseated: gear 4/11, housing 2/9, shaft 0/4\n")
    (tmp_path / "p_0.5.txt").write_text("table ...\n\nseated: gear 6/11, housing 3/9, shaft 1/4\n")
    (tmp_path / "p_notes.txt").write_text("not a depth: skipped\n")
    assert profile([str(tmp_path / "fig.png"), f"A={tmp_path / 'p'}"]) == 0
    assert "A: 0.25 6/24 (gear 4/11, housing 2/9, shaft 0/4); 0.5 10/24" in capsys.readouterr().out
    assert (tmp_path / "fig.png").stat().st_size > 10_000
    (tmp_path / "q_0.25.txt").write_text("a probe still running\n")
    for prefix, named in (("q", "no 'seated:' line"), ("none", "no ")):
        assert profile([str(tmp_path / "bad.png"), f"B={tmp_path / prefix}"]) == 2
        err = capsys.readouterr().err
        assert named in err and len(err.splitlines()) == 1 and not (tmp_path / "bad.png").exists()


def test_eval_curve_plots_each_evals_success_with_its_interval_and_names_bad_input(tmp_path, capsys):
    """scripts/eval_curve.py: one point per trials table (success, Wilson 95 %), per kind with --by-kind; a bad argument
    or a missing table is one line, exit 2, and no figure."""
    import runpy

    curve = runpy.run_path("scripts/eval_curve.py")["main"]
    for name, seated in (("a", [False, False, False, False]), ("b", [True, True, True, False])):  # a: none seated, the interval at 0
        peaks = [10.0, 20.0, 30.0, 100.0] if name == "b" else [0.0, 0.0, 5.0, 5.0]
        pd.DataFrame({"success": seated, "kind": ["gear", "gear", "shaft", "shaft"], "peak_impact_force_n": peaks}).to_parquet(tmp_path / f"{name}.parquet")
    out = tmp_path / "curve.png"
    assert curve([str(out), f"seen=1e6:{tmp_path / 'a.parquet'}", f"seen=2e6:{tmp_path / 'b.parquet'}", "--by-kind"]) == 0
    lines = capsys.readouterr().out.splitlines()
    lo, hi = wilson(3, 4)
    assert ["seen", "2000000.000", "3", "4", "0.750", f"{lo:.3f}", f"{hi:.3f}"] in [line.split() for line in lines]
    assert any(line.split()[:4] == ["seen", "shaft", "2000000.000", "1"] for line in lines)
    assert ["seen", "1000000.000", "0", "4", "0.000", "0.000"] == next(ln.split()[:6] for ln in lines if ln.split()[:2] == ["seen", "1000000.000"])
    assert out.stat().st_size > 10_000
    # --peak: each eval's mean peak force beside its success, and its bootstrap interval around it
    assert curve([str(tmp_path / "peak.png"), f"seen=1e6:{tmp_path / 'a.parquet'}", f"seen=2e6:{tmp_path / 'b.parquet'}", "--peak"]) == 0
    row = next(line.split() for line in capsys.readouterr().out.splitlines() if line.split()[:2] == ["seen", "2000000.000"])
    peak_n, peak_low, peak_high = map(float, row[-3:])
    assert peak_n == 40.0 and 10.0 <= peak_low < 40.0 < peak_high <= 100.0
    assert (tmp_path / "peak.png").stat().st_size > 10_000
    pd.DataFrame({"success": [True], "kind": ["gear"]}).to_parquet(tmp_path / "old.parquet")  # a table from before the column
    assert curve([str(tmp_path / "bad.png"), f"seen=1e6:{tmp_path / 'old.parquet'}", "--peak"]) == 2
    err = capsys.readouterr().err
    assert "no peak_impact_force_n column" in err and len(err.splitlines()) == 1 and not (tmp_path / "bad.png").exists()
    for bad, says in (("seen=1e6", "expected SET=FRAMES"), (f"seen=x:{tmp_path / 'a.parquet'}", "expected SET=FRAMES"),
                      (f"seen=1e6:{tmp_path / 'none.parquet'}", "no such trials table")):  # fmt: skip
        assert curve([str(tmp_path / "bad.png"), bad]) == 2
        err = capsys.readouterr().err
        assert says in err and len(err.splitlines()) == 1 and not (tmp_path / "bad.png").exists()


def test_average_policies_folds_each_normalizer_so_one_function_averages_to_itself(tmp_path, capsys):
    """scripts/average_policies.py: a snapshot's normalizer folded into its first layer gives the same actions; two snapshots
    that are one function under different normalizers (a refit of the statistics) average to that function, which a
    raw average of their weights would not; snapshots of different shapes are one line, exit 2, and no file."""
    import runpy

    import torch

    from nasra.rl.models import make_actor
    from nasra.rl.policy import PPOController

    script = runpy.run_path("scripts/average_policies.py")
    torch.manual_seed(0)
    obs_dim, hidden = 9, [16, 16]
    actor = make_actor(obs_dim, 7, hidden, -1.0)
    base = {"obs_dim": obs_dim, "act_dim": 7, "hidden": hidden, "init_log_std": -1.0, "joint_speed_scale": 0.5, "frames": 100}
    loc1, scale1 = torch.randn(obs_dim), torch.rand(obs_dim) + 0.5
    s1 = {**base, "actor": {k: v.clone() for k, v in actor.state_dict().items()}, "obs_loc": loc1, "obs_scale": scale1}
    # the same function for a normalizer refit to loc2, scale2: W2 = W1 scale2 / scale1, b2 = b1 + W1 (loc2 - loc1) / scale1
    loc2, scale2 = torch.randn(obs_dim), torch.rand(obs_dim) + 0.5
    first = script["FIRST_LAYER"]
    w1, b1 = s1["actor"][f"{first}.weight"], s1["actor"][f"{first}.bias"]
    a2 = {k: v.clone() for k, v in s1["actor"].items()} | {f"{first}.weight": w1 * scale2 / scale1, f"{first}.bias": b1 + w1 @ ((loc2 - loc1) / scale1)}
    s2 = {**base, "actor": a2, "obs_loc": loc2, "obs_scale": scale2, "frames": 200}
    obs = 3 * torch.randn(32, obs_dim).numpy()

    def actions(state):
        ctrl = PPOController.from_state(state)
        return np.stack([ctrl.action(o) for o in obs])

    reference = actions(s1)
    assert np.allclose(actions(s2), reference, atol=1e-4)  # the construction: one function, two normalizers
    paths = []
    for i, s in enumerate((s1, s2)):
        paths.append(str(tmp_path / f"p{i}.pt"))
        torch.save(s, paths[-1])
    out = tmp_path / "avg.pt"
    assert script["main"]([str(out), *paths]) == 0
    avg = torch.load(out, weights_only=True)
    assert avg["averaged_frames"] == [100, 200] and avg["frames"] == 200
    assert np.allclose(actions(avg), reference, atol=1e-4)
    raw = {**s1, "actor": {k: (s1["actor"][k] + a2[k]) / 2 for k in a2}}  # no folding: the normalizers mixed
    assert not np.allclose(actions(raw), reference, atol=1e-2)
    capsys.readouterr()
    wide = make_actor(obs_dim, 7, [32, 32], -1.0)
    torch.save({**s1, "hidden": [32, 32], "actor": wide.state_dict()}, tmp_path / "wide.pt")
    for bad, says in (([paths[0], str(tmp_path / "wide.pt")], "differ in hidden"), ([paths[0], str(tmp_path / "none.pt")], "none.pt: FileNotFoundError")):
        assert script["main"]([str(tmp_path / "bad.pt"), *bad]) == 2
        err = capsys.readouterr().err
        assert says in err and len(err.splitlines()) == 1 and not (tmp_path / "bad.pt").exists()


def test_the_shipped_curriculum_policy_seats_each_kind_compliant_on_the_approach_and_stiff_in_the_carry(cfg_factory):
    """reports/policy/ppo_curriculum.pt (an average of 17 snapshots, trained with the tool action and a level tool) on
    seen test trials 19 (a gear), 8 (a housing) and 9 (a shaft): it seats each with the paper's stiffness pattern, a
    compliant hand on the approach (mean alpha < 0.2) and a jammed one while carrying (> 0.9). The gear and the shaft
    go in touching nothing but the part (session 56's eval: 0 N)."""
    from nasra.rl.policy import PPOController
    from nasra.rollout import run_episode
    from nasra.task.assembly import AssemblyTask

    task = AssemblyTask(cfg_factory("eval", ["cell.action_space=tool", "cell.tool_tilt=level"]))
    policy = PPOController(checkpoint="reports/policy/ppo_curriculum.pt")
    for seed, part in ((19, "gear"), (8, "housing"), (9, "shaft")):
        rec = run_episode(task, policy, seed)
        assert rec["part"] == part and rec["success"], (seed, rec["part"], rec["failure_reason"])
        assert rec["alpha_approach"] < 0.2 and rec["alpha_transport"] > 0.9, (seed, rec["alpha_approach"], rec["alpha_transport"])
        assert part == "housing" or rec["peak_impact_force_n"] == 0.0, (seed, rec["peak_impact_force_n"])
