"""PPO training: smoke run -> checkpoint -> eval, resume, action bounds, and learning an easy variant."""

import math
import runpy
import sys
from pathlib import Path

import mlflow
import numpy as np
import pandas as pd
import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import ExplorationType, set_exploration_type

from nasra.cli import main
from nasra.rl import checkpoint
from nasra.rl.models import log_std_parameter, make_actor, set_gripper_log_std, set_initial_alpha
from nasra.rl.ppo import LR_BOUNDS, adapted_lr
from nasra.rl.train import NONFINITE_BATCH, batch_metrics, non_finite_entries

# collector=local: no worker processes to start for each run (seconds each). The tests of the workers themselves, here and in
# test_scaleout.py, run the default collector=processes (WORKERS).
SMOKE = ["debug=smoke", "controller.hparams.env_threads=1", "collector=local"]
WORKERS = [*SMOKE[:-1], "collector=processes"]


def train(tmp: Path, run: str, *overrides: str, smoke: list[str] = SMOKE) -> Path:
    run_dir = tmp / run
    main(["train", "controller=ppo", f"hydra.run.dir={run_dir}", f"logger.tracking_uri=sqlite:///{tmp / 'mlflow.db'}", *smoke, *overrides])
    return run_dir


def test_smoke_run_checkpoint_loads_in_eval(tmp_path, capsys):
    run_dir = train(tmp_path, "t")
    final = run_dir / "checkpoints" / checkpoint.FINAL
    state = torch.load(final, weights_only=True)  # plain tensors and values only
    assert state["frames"] == 2048 and state["obs_dim"] == 61 and state["act_dim"] == 7
    eval_dir = tmp_path / "e"
    main(["eval", "controller=ppo", f"controller.checkpoint={run_dir}", "eval.trials=2", "eval.workers=1", "cell.horizon_s=1.0",
          f"hydra.run.dir={eval_dir}", f"logger.tracking_uri=sqlite:///{tmp_path / 'mlflow.db'}"])  # fmt: skip
    df = pd.read_parquet(eval_dir / "trials.parquet")
    assert list(df["controller"]) == ["ppo", "ppo"] and (df["steps"] == 25).all()
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path / 'mlflow.db'}")
    ev = mlflow.search_runs(experiment_names=["nasra"], filter_string="tags.`nasra.command` = 'eval'")
    assert list(ev["tags.nasra.train_run"]) == [state["mlflow_run_id"]]  # the eval names the training run of its policy
    with pytest.raises(SystemExit) as exc:  # a task setting the policy was not trained under: refused, one line
        main(["eval", "controller=ppo", f"controller.checkpoint={run_dir}", "eval.trials=1", "eval.workers=1", "cell.action_filter=0.5",
              f"hydra.run.dir={tmp_path / 'e2'}", f"logger.tracking_uri=sqlite:///{tmp_path / 'mlflow.db'}"])  # fmt: skip
    assert exc.value.code == 2 and "trained with cell.action_filter=0.2" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:  # ... and an action space it was not trained in
        main(["eval", "controller=ppo", f"controller.checkpoint={run_dir}", "eval.trials=1", "eval.workers=1", "cell.action_space=tool",
              f"hydra.run.dir={tmp_path / 'e3'}", f"logger.tracking_uri=sqlite:///{tmp_path / 'mlflow.db'}"])  # fmt: skip
    assert exc.value.code == 2 and "trained with cell.action_space=joint" in capsys.readouterr().err


def test_a_policy_saved_before_the_settings_were_recorded_counts_as_the_papers_mdp(tmp_path, capsys):
    """reports/policy/ppo_bc.pt has no action_filter / response_s keys: it was trained without filter or lag, so
    today's defaults are refused in one line that names both, and experiment=paper_mdp evaluates it."""
    args = ["eval", "controller=ppo_bc", "controller.checkpoint=reports/policy/ppo_bc.pt", "eval.trials=1", "eval.workers=1",
            "cell.horizon_s=0.4", f"logger.tracking_uri=sqlite:///{tmp_path / 'mlflow.db'}"]  # fmt: skip
    with pytest.raises(SystemExit) as exc:
        main([*args, f"hydra.run.dir={tmp_path / 'e1'}"])
    assert exc.value.code == 2 and "trained with cell.action_filter=1.0 gripper.response_s=0.0" in capsys.readouterr().err
    main([*args, "experiment=paper_mdp", f"hydra.run.dir={tmp_path / 'e2'}"])
    assert (pd.read_parquet(tmp_path / "e2" / "trials.parquet")["steps"] == 10).all()


def test_a_non_finite_loss_stops_the_run_before_it_reaches_the_weights_or_the_checkpoint(tmp_path, capsys, monkeypatch):
    """Session 48's run G8L: one update's NaN made the actor NaN and the next periodic checkpoint saved it over the last good
    one. Here every loss after the first checkpoint is NaN: the run stops in one line (exit 2) that names the frames, and the
    checkpoint on disk is the finite one from before."""
    from torchrl.objectives import ClipPPOLoss

    forward, saved = ClipPPOLoss.forward, []
    save = checkpoint.save
    monkeypatch.setattr(checkpoint, "save", lambda state, path: (saved.append(state["frames"]), save(state, path))[1])

    def nan_after_the_first_checkpoint(self, td):
        out = forward(self, td)
        return out.set("loss_objective", out["loss_objective"] * float("nan")) if saved else out

    monkeypatch.setattr(ClipPPOLoss, "forward", nan_after_the_first_checkpoint)
    with pytest.raises(SystemExit) as exc:
        train(tmp_path, "nan", "controller.hparams.checkpoint_every_frames=512")
    err = capsys.readouterr().err.strip().splitlines()[-1]  # after the progress bar
    assert exc.value.code == 2 and "non-finite PPO loss" in err and "at 1024 frames" in err and "Traceback" not in err
    assert "the batch is finite" in err  # the NaN came from the loss here, not from the env
    batch = torch.load(tmp_path / "nan" / NONFINITE_BATCH, weights_only=True)  # the smoke run's 512-frame batch, kept
    assert batch["next"]["reward"].numel() == 512 and torch.isfinite(batch["observation"]).all()
    state = checkpoint.load(tmp_path / "nan" / "checkpoints" / checkpoint.LAST)
    assert saved == [512] and state["frames"] == 512 and all(torch.isfinite(v).all() for v in state["actor"].values())
    assert mlflow.active_run() is None and mlflow.get_run(state["mlflow_run_id"]).info.status == "FAILED"


def test_the_non_finite_report_names_the_entries_and_counts_frames():
    data = TensorDict({"observation": torch.zeros(2, 3, 4), "next": {"reward": torch.zeros(2, 3, 1)}, "step": torch.zeros(2, 3, dtype=torch.long)}, [2, 3])
    assert non_finite_entries(data) == "the batch is finite"
    data["observation"][0, 1, 2] = float("nan")
    data["next", "reward"][1, :, 0] = float("inf")
    assert non_finite_entries(data) == "non-finite batch entries: observation in 1 frames, next/reward in 3 frames"


def test_resume_continues_frames_and_optimizer(tmp_path):
    run_dir = train(tmp_path, "r", "controller.hparams.total_frames=1024")
    first = checkpoint.load(run_dir / "checkpoints" / checkpoint.LAST)
    assert first["frames"] == 1024
    main(["train", "controller=ppo", f"resume={run_dir}", f"hydra.run.dir={tmp_path / 'r2'}", f"logger.tracking_uri=sqlite:///{tmp_path / 'mlflow.db'}",
          *SMOKE, "controller.hparams.total_frames=2048"])  # fmt: skip
    second = checkpoint.load(run_dir / "checkpoints" / checkpoint.LAST)
    assert second["frames"] == 2048
    step = lambda s: max(float(v["step"]) for v in s["optim"]["state"].values())  # noqa: E731
    assert step(second) == 2 * step(first)  # the same number of updates again, on the restored optimizer
    assert second["mlflow_run_id"] == first["mlflow_run_id"]  # one MLflow run across the resume
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path / 'mlflow.db'}")
    hist = mlflow.tracking.MlflowClient().get_metric_history(first["mlflow_run_id"], "frames_per_s")
    assert sorted(m.step for m in hist) == [512, 1024, 1536, 2048]
    steal = mlflow.tracking.MlflowClient().get_metric_history(first["mlflow_run_id"], "sys/cpu_steal")  # nasra.steal, Linux only
    assert all(0.0 <= m.value <= 1.0 for m in steal) and (len(steal) == 4 or not sys.platform.startswith("linux"))


def test_resume_in_another_mlflow_store_continues_in_a_new_run(tmp_path, capsys):
    """A checkpoint carried to another machine: its MLflow run is not in that store, so the metrics go to a new
    run that names the old one, and the frame count and optimizer carry on."""
    run_dir = train(tmp_path, "r", "controller.hparams.total_frames=1024")
    first = checkpoint.load(run_dir / "checkpoints" / checkpoint.LAST)
    other = f"sqlite:///{tmp_path / 'other.db'}"
    main(["train", "controller=ppo", f"resume={run_dir}", f"hydra.run.dir={tmp_path / 'r2'}", f"logger.tracking_uri={other}",
          *SMOKE, "controller.hparams.total_frames=2048"])  # fmt: skip
    assert f"MLflow run {first['mlflow_run_id']} is not in this store" in capsys.readouterr().out
    second = checkpoint.load(run_dir / "checkpoints" / checkpoint.LAST)
    assert second["frames"] == 2048 and second["mlflow_run_id"] != first["mlflow_run_id"]
    mlflow.set_tracking_uri(other)
    run = mlflow.tracking.MlflowClient().get_run(second["mlflow_run_id"])
    assert run.data.tags["nasra.resumed_from_mlflow_run"] == first["mlflow_run_id"] and run.data.tags["nasra.resumed_at_frames"] == "1024"
    hist = mlflow.tracking.MlflowClient().get_metric_history(second["mlflow_run_id"], "frames_per_s")
    assert sorted(m.step for m in hist) == [1536, 2048]  # only what this leg trained


def test_a_scheduled_log_std_follows_its_line_across_a_resume(tmp_path, capsys):
    """log_std_final: the log std is not learned but set after each update to the line from init_log_std (-1) at 512
    frames to -3 at 1536; a resume picks the line up where it stopped. Both settings at once are refused in one line."""
    line = ["controller.hparams.log_std_final=-3.0", "controller.hparams.log_std_decay_frames=[512,1536]"]
    run_dir = train(tmp_path, "s", *line, "controller.hparams.total_frames=1024")
    last = lambda: checkpoint.load(run_dir / "checkpoints" / checkpoint.LAST)  # noqa: E731
    scale = lambda state: state["actor"]["module.0.module.1.state_independent_scale"]  # noqa: E731
    assert torch.equal(scale(last()), torch.full((7,), -2.0))  # halfway along the line, on every dimension, after 2 updates
    main(["train", "controller=ppo", f"resume={run_dir}", f"hydra.run.dir={tmp_path / 's2'}", f"logger.tracking_uri=sqlite:///{tmp_path / 'mlflow.db'}",
          *SMOKE, *line, "controller.hparams.total_frames=2048"])  # fmt: skip
    state = last()
    assert torch.equal(scale(state), torch.full((7,), -3.0))
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path / 'mlflow.db'}")
    hist = mlflow.tracking.MlflowClient().get_metric_history(state["mlflow_run_id"], "train/log_std")
    assert [m.value for m in sorted(hist, key=lambda m: m.step)] == pytest.approx([-1.0, -2.0, -3.0, -3.0])
    with pytest.raises(SystemExit) as exc:
        train(tmp_path, "bad", *line, "controller.hparams.init=policy", "controller.hparams.init_policy=reports/policy/policy.pt",
              "controller.hparams.fixed_log_std=-4.0")  # fmt: skip
    assert exc.value.code == 2 and "exclude each other" in capsys.readouterr().err


def test_adaptive_lr_follows_the_kl_and_is_kept_by_the_checkpoint(tmp_path):
    assert adapted_lr(3e-4, kl=0.05, desired_kl=0.01) == pytest.approx(2e-4)  # overshoot: smaller steps
    assert adapted_lr(3e-4, kl=0.001, desired_kl=0.01) == pytest.approx(4.5e-4)  # undershoot: larger steps
    assert adapted_lr(3e-4, kl=0.01, desired_kl=0.01) == 3e-4
    assert adapted_lr(LR_BOUNDS[1], kl=0.0, desired_kl=0.01) == LR_BOUNDS[1]
    # a KL target no update reaches: the lr grows by 1.5 after each of the 4 iterations' single epoch
    run_dir = train(tmp_path, "kl", "controller.hparams.desired_kl=10.0", "controller.hparams.epochs=1")
    state = checkpoint.load(run_dir / "checkpoints" / checkpoint.FINAL)
    assert state["optim"]["param_groups"][0]["lr"] == pytest.approx(3e-4 * 1.5**4)
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path / 'mlflow.db'}")
    hist = mlflow.tracking.MlflowClient().get_metric_history(state["mlflow_run_id"], "loss/lr")
    assert [m.value for m in sorted(hist, key=lambda m: m.step)] == pytest.approx([3e-4 * 1.5**k for k in (1, 2, 3, 4)])


def test_in_training_eval_is_the_same_on_two_threads(cfg_factory):
    """The periodic deterministic evaluation splits its trial seeds over env_threads: the same episodes, the same figures."""
    from dataclasses import replace

    from nasra.config import train_hparams
    from nasra.rl.train import deterministic_eval, make_env

    cfg = cfg_factory("train", ["debug=smoke", "cell.horizon_s=0.6", "controller.hparams.eval_trials=3"])
    hp = train_hparams(cfg)
    env = make_env(cfg, replace(hp, env_threads=1), seed=0)
    env.rollout(4, break_when_any_done=False)  # random actions: the observation statistics the policy state copies
    actor = make_actor(env.observation_spec["observation"].shape[-1], 7, hp.hidden, hp.init_log_std)
    one, two = (deterministic_eval(cfg, replace(hp, env_threads=k), actor, env) for k in (1, 2))
    env.close()
    assert one["eval/return"] < 0 and one == pytest.approx(two, rel=1e-9)
    assert one["eval/held_rate"] == one["eval/over_seat_rate"] == 0.0  # an untrained policy grasps nothing in 0.6 s


def test_batched_env_steps_the_same_episodes_however_its_threads_share_the_tasks(cfg_factory):
    """Two threads taking small jobs from one pool (the default) or a fixed half each, or one thread: the same
    observations, rewards and ends, step for step, through resets."""
    from nasra.envs.torchrl_env import BatchedAssemblyEnv

    cfg = cfg_factory("train", ["cell.horizon_s=0.4"])  # 10 steps: resets within the rollout
    actions = torch.rand(14, 6, 7) * 2 - 1
    actions[..., 6] = actions[..., 6].abs()
    rollouts = []
    for threads, balanced in ((1, True), (2, False), (2, True)):
        env = BatchedAssemblyEnv(cfg, 6, threads=threads, seed=3, balanced=balanced)
        assert len(env.chunks) == (6 if threads == 2 and balanced else threads) and env.pinned == (threads == 2 and not balanced)
        td, steps = env.reset(), []
        for a in actions:
            out, td = env.step_and_maybe_reset(td.set("action", a))
            steps.append(torch.cat([out["next", "observation"], out["next", "reward"], out["next", "done"].float()], -1))
        env.close()
        rollouts.append(torch.stack(steps))
    assert rollouts[0][..., -1].sum() >= 6  # every env ended an episode and was reset
    assert torch.equal(rollouts[0], rollouts[1]) and torch.equal(rollouts[0], rollouts[2])


def test_env_workers_step_distinct_scenes_in_processes(tmp_path, cfg_factory):
    """controller.hparams.env_workers=2: a TorchRL ParallelEnv of two batched envs, batch [2, n / 2], whose
    workers draw different scenes; a smoke run on it trains to its frame budget."""
    from nasra.rl.train import batched_env

    env = batched_env(cfg_factory("train", []), 4, threads=1, workers=2, seed=0)
    try:
        env.set_seed(0)
        obs = env.reset()["observation"]
        assert obs.shape == (2, 2, 61)  # 60 + the regulator's actual alpha (gripper.response_s > 0)
        assert not torch.allclose(obs[0], obs[1])  # not the same episodes twice
    finally:
        env.close()
    run_dir = train(tmp_path, "w", "controller.hparams.env_workers=2")
    assert checkpoint.load(run_dir / "checkpoints" / checkpoint.FINAL)["frames"] == 2048


def test_env_workers_exchange_through_pipes_as_through_shared_buffers(cfg_factory):
    """A ParallelEnv exchanging through its pipes (the default where the parent has no spare core for spin-polling
    shared buffers) steps the same episodes as one with shared buffers: same seeds and actions, same observations,
    rewards and ends."""
    from nasra.rl.train import batched_env

    actions = 2 * torch.rand(6, 2, 2, 7, generator=torch.Generator().manual_seed(0)) - 1
    runs = []
    for buffers in (True, False):
        env = batched_env(cfg_factory("train", []), 4, threads=1, workers=2, seed=0, buffers=buffers)
        try:
            env.set_seed(0)
            td, rows = env.reset(), []
            for a in actions:
                out, td = env.step_and_maybe_reset(td.set("action", a))
                rows.append(torch.cat([out["next", "observation"], out["next", "reward"], out["next", "done"].float()], -1))
            runs.append(torch.stack(rows))
        finally:
            env.close()
    assert runs[0].abs().sum() > 0 and torch.equal(runs[0], runs[1])


def test_action_bounds_hold():
    actor = make_actor(60, 7, [64, 64], init_log_std=1.0)  # wide distribution: bounds are tested hard
    from tensordict import TensorDict

    td = actor(TensorDict(observation=torch.randn(4096, 60) * 10.0, batch_size=[4096]))
    a = td["action"]
    assert (a[:, :6] >= -1).all() and (a[:, :6] <= 1).all()
    assert (a[:, 6] >= 0).all() and (a[:, 6] <= 1).all()
    assert a[:, 6].std() > 0.1  # it does explore alpha


@pytest.mark.parametrize("state_scale", [False, True])  # PPO's head, SAC's (loc and scale)
def test_initial_alpha_sets_the_grip_mode_and_leaves_the_joints(state_scale):
    from tensordict import TensorDict
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    torch.manual_seed(0)
    actor = make_actor(60, 7, [64, 64], init_log_std=-1.0, state_scale=state_scale)
    obs = TensorDict(observation=torch.randn(512, 60), batch_size=[512])
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        before = actor(obs.clone())["action"]
        set_initial_alpha(actor, 7, 0.75)
        after = actor(obs.clone())["action"]
    assert abs(float(before[:, 6].mean()) - 0.5) < 0.1
    assert abs(float(after[:, 6].mean()) - 0.75) < 0.05
    torch.testing.assert_close(after[:, :6], before[:, :6])


@pytest.mark.slow
def test_ppo_learns_the_reach_variant(tmp_path):
    """A broken loss or a sign error leaves the episode reward flat or falling."""
    run_dir = train(
        tmp_path, "reach", "cell.task=reach", "cell.horizon_s=2.0", "noise=off", "perturbation=off", "randomization=off",
        "controller.hparams.total_frames=24576", "controller.hparams.num_envs=16", "controller.hparams.frames_per_batch=2048",
        "controller.hparams.epochs=8", "controller.hparams.eval_every_frames=1000000", "controller.hparams.eval_trials=4", smoke=WORKERS,
    )  # fmt: skip  # WORKERS: 24 k frames on both cores
    state = checkpoint.load(run_dir / "checkpoints" / checkpoint.FINAL)
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path / 'mlflow.db'}")
    hist = mlflow.tracking.MlflowClient().get_metric_history(state["mlflow_run_id"], "train/episode_reward")
    rewards = [m.value for m in sorted(hist, key=lambda m: m.step)]
    first, last = sum(rewards[:2]) / 2, sum(rewards[-2:]) / 2
    # measured: about -18 at the start and -6 to -8 after 24-30 k frames (distance to the target shrinks)
    assert last > first + 4.0, rewards


def test_batch_metrics_split_the_finished_episodes_by_their_start():
    """Success rates and episode counts per kind of start, over the episodes that ended in the batch only (a step that
    is not done says nothing about success); held and alpha statistics over every step."""
    done = torch.tensor([1, 0, 1, 1, 1, 0], dtype=torch.bool)  # six steps, four episode ends
    success = torch.tensor([1.0, 1.0, 0.0, 1.0, 0.0, 1.0])  # the env's info entries are floats
    start = torch.tensor([0.0, 0.0, 2.0, 2.0, 2.0, 1.0])  # START_KINDS: pick, in_hand, over_seat
    held = torch.tensor([0.0, 1.0, 1.0, 1.0, 0.0, 1.0])
    action = torch.zeros(6, 7)
    action[:, 6] = torch.tensor([0.1, 0.9, 0.7, 0.5, 0.3, 0.8])
    col = lambda t: t.unsqueeze(-1)  # noqa: E731
    nxt = {"done": col(done), "success": col(success), "start": col(start), "held": col(held), "collision_force": col(torch.ones(6)),
           "episode_reward": col(torch.arange(6.0)), "step_count": col(torch.full((6,), 10))}  # fmt: skip
    out = batch_metrics(TensorDict({"action": action, "next": TensorDict(nxt, [6])}, [6]))
    assert out["train/episodes"] == 4 and out["train/success_rate"] == pytest.approx(0.5)
    assert out["train/success_rate_pick"] == 1.0 and out["train/episodes_pick"] == 1
    assert out["train/success_rate_over_seat"] == pytest.approx(1 / 3) and out["train/episodes_over_seat"] == 3
    assert "train/success_rate_in_hand" not in out  # its one step did not end an episode
    assert out["train/episode_reward"] == pytest.approx((0 + 2 + 3 + 4) / 4)
    assert out["train/held_fraction"] == pytest.approx(4 / 6) and out["train/alpha_held"] == pytest.approx((0.9 + 0.7 + 0.5 + 0.8) / 4)


def test_gripper_log_std_widens_a_squashed_alpha_and_stays_learned(tmp_path, capsys):
    """A mode of alpha near its bound (about 0.02) with log std -1.2: tanh squashes every sample under 0.5 (no sample
    closes the hand); gripper_log_std=0 spreads alpha's samples past 0.5 again, as often as the Normal before the tanh
    says (P(z > 0) = Phi(loc / sigma)), and leaves the joints' scale as it was. In a run it is set at the start and then
    learned; with a scheduled log std (which sets every entry) it is refused in one line."""
    torch.manual_seed(0)
    actor = make_actor(10, 7, [16], init_log_std=-1.2)
    set_initial_alpha(actor, 7, 0.03)
    obs = TensorDict(observation=torch.zeros(4000, 10), batch_size=[4000])

    def sample() -> tuple[torch.Tensor, float]:
        with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
            td = actor(obs.clone())
        return td["action"][:, 6], 0.5 * (1 + math.erf(float(td["loc"][0, 6] / td["scale"][0, 6]) / math.sqrt(2)))

    alpha, share = sample()
    assert alpha.std() > 0.003 and (alpha > 0.5).float().mean() == 0.0 and share < 1e-6  # spread, but all of it under 0.5
    set_gripper_log_std(actor, 0.0)
    alpha, share = sample()
    assert share > 0.02 and float((alpha > 0.5).float().mean()) == pytest.approx(share, abs=0.012)
    scale = log_std_parameter(actor)
    assert torch.allclose(scale[:6], torch.full((6,), -1.2)) and scale.requires_grad  # the joints' untouched; still learned
    run_dir = train(tmp_path, "g", "controller.hparams.gripper_log_std=0.0", "controller.hparams.total_frames=1024")
    scale = checkpoint.load(run_dir / "checkpoints" / checkpoint.LAST)["actor"]["module.0.module.1.state_independent_scale"]
    assert torch.allclose(scale[:6], torch.full((6,), -1.0), atol=0.05) and abs(float(scale[6])) < 0.05
    assert not torch.equal(scale, torch.tensor([-1.0] * 6 + [0.0]))  # learned: the updates moved it
    # a resume keeps it; scripts/fork_checkpoint.py sets it in a copy of the checkpoint, all else as it was (run in this
    # process: a subprocess would import torch again, ~7 s each)
    fork = runpy.run_path("scripts/fork_checkpoint.py")["main"]
    source_path = str(run_dir / "checkpoints" / checkpoint.LAST)
    capsys.readouterr()
    assert fork([source_path, str(tmp_path / "f"), "--gripper-log-std", "-2.0"]) == 0
    assert "1024 frames" in capsys.readouterr().out
    forked, source = checkpoint.load(tmp_path / "f" / "checkpoints" / checkpoint.LAST), checkpoint.load(run_dir / "checkpoints" / checkpoint.LAST)
    assert torch.equal(forked["actor"]["module.0.module.1.state_independent_scale"], torch.cat([scale[:6], torch.tensor([-2.0])]))
    assert all(torch.equal(v, source["critic"][k]) for k, v in forked["critic"].items()) and forked["frames"] == source["frames"]
    assert fork([source_path, str(tmp_path / "arm"), "--arm-log-std", "-0.5"]) == 0
    arm = checkpoint.load(tmp_path / "arm" / "checkpoints" / checkpoint.LAST)["actor"]["module.0.module.1.state_independent_scale"]
    assert torch.equal(arm, torch.cat([torch.full((6,), -0.5), scale[6:]]))  # the arm's entries only
    with pytest.raises(SystemExit) as exc:
        fork([source_path, str(tmp_path / "n")])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "--arm-log-std" in err and len(err.splitlines()) == 1 and not (tmp_path / "n").exists()
    with pytest.raises(SystemExit) as exc:  # this run had no reverse starts: nothing to set, one line, nothing written
        fork([source_path, str(tmp_path / "n"), "--reverse-frontier", "0.25"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "no reverse curriculum" in err and len(err.splitlines()) == 1 and not (tmp_path / "n").exists()
    # --reverse-frontier moves a frontier back (a run never does) and empties the band's window; the replay tally stays
    curriculum = {"frontier": 1.175, "counts": {"gear": [40, 3]}, "replay_tally": [[5.0, 1.0]] * 40}
    checkpoint.save(source | {"reverse_curriculum": curriculum}, tmp_path / "rc.pt")
    assert fork([str(tmp_path / "rc.pt"), str(tmp_path / "back"), "--reverse-frontier", "0.25"]) == 0
    assert "1.175 -> 0.250" in capsys.readouterr().out
    moved = checkpoint.load(tmp_path / "back" / "checkpoints" / checkpoint.LAST)
    assert moved["reverse_curriculum"] == curriculum | {"frontier": 0.25, "counts": {}}
    assert torch.equal(moved["actor"]["module.0.module.1.state_independent_scale"], scale)  # no log std given: the actor as it was
    with pytest.raises(SystemExit) as exc:
        fork([str(tmp_path / "rc.pt"), str(tmp_path / "far"), "--reverse-frontier", "2.5"])
    assert exc.value.code == 2 and "outside [0, 2.0]" in capsys.readouterr().err and not (tmp_path / "far").exists()
    with pytest.raises(SystemExit) as exc:
        train(tmp_path, "bad", "controller.hparams.gripper_log_std=0.0", "controller.hparams.log_std_final=-3.0")
    assert exc.value.code == 2 and "gripper_log_std" in capsys.readouterr().err


def _episode_ends(start: list[float], depth: list[float], success: list[float], kind: list[str] | None = None) -> TensorDict:
    from nasra.envs.torchrl_env import PART_KINDS

    col = lambda v: torch.tensor(v, dtype=torch.float32).unsqueeze(-1)  # noqa: E731
    n = len(start)
    kinds = [PART_KINDS.index(k) for k in (kind or ["shaft"] * n)]
    nxt = {"done": torch.ones(n, 1, dtype=torch.bool), "start": col(start), "start_depth": col(depth), "success": col(success), "part_kind": col(kinds)}
    return TensorDict({"next": TensorDict(nxt, [n])}, [n])


def test_reverse_curriculum_moves_its_frontier_only_when_its_band_succeeds():
    """pooled: a window of 4 band episodes at >= 50 % moves the frontier on by its step; a failing window keeps it; episodes
    below the band, other starts, and windows not yet full do not decide. per_kind: the worst kind decides, and only once
    each kind seen has its share of the window."""
    from nasra.cli import compose_config
    from nasra.config import train_hparams
    from nasra.rl.curriculum import REVERSE, ReverseCurriculum

    cur = ReverseCurriculum(step=0.1, band=0.05, advance_at=0.5, window=4, gate="pooled")
    out = cur.update(_episode_ends([REVERSE] * 3 + [0.0] * 3, [0.0] * 6, [1.0] * 6))  # 3 band episodes: no decision yet
    assert cur.frontier == 0.0 and "train/reverse_band_success" not in out
    out = cur.update(_episode_ends([REVERSE] * 2, [0.0] * 2, [0.0, 0.0]))  # 3 of 5 succeeded
    assert cur.frontier == pytest.approx(0.1) and out["train/reverse_band_success"] == pytest.approx(0.6)
    cur.update(_episode_ends([REVERSE] * 8, [0.02] * 4 + [0.07] * 4, [1.0] * 4 + [0.0, 0.0, 0.0, 1.0]))  # below the band: not counted
    assert cur.frontier == pytest.approx(0.1) and cur.counts == {}
    again = ReverseCurriculum(step=0.1, band=0.05, advance_at=0.5, window=4, gate="pooled")
    again.load_state_dict(cur.state_dict())
    assert again == cur
    again.load_state_dict(cur.state_dict() | {"frontier": 1.5})  # a fork past this run's reverse_end (in_hand: 1) stops at it
    assert again.frontier == 1.0

    kinds = ["shaft"] * 12 + ["gear"] * 4
    per_kind = ReverseCurriculum(step=0.1, band=0.05, advance_at=0.5, window=16)  # the default gate
    out = per_kind.update(_episode_ends([REVERSE] * 12, [0.0] * 12, [1.0] * 12, kinds[:12]))  # no gear yet: one kind, not a full window
    assert per_kind.frontier == 0.0 and per_kind.counts == {"shaft": [12, 12]}
    out = per_kind.update(_episode_ends([REVERSE] * 4, [0.0] * 4, [1.0, 0.0, 0.0, 0.0], kinds[12:]))  # 13 of 16 pooled, gears 1 of 4
    assert per_kind.frontier == 0.0 and out["train/reverse_band_success"] == pytest.approx(0.25)
    assert out["train/reverse_band_success_shaft"] == 1.0 and per_kind.counts == {}
    for end, deepest in (("in_hand", 1.0), ("pick", 2.0)):  # the frontier stops at the path's end
        capped = ReverseCurriculum.of(train_hparams(compose_config("train", ["controller=ppo", f"controller.hparams.reverse_end={end}"])))
        capped.frontier, capped.window, capped.gate = deepest - 0.01, 1, "pooled"
        capped.update(_episode_ends([REVERSE], [deepest - 0.01], [1.0]))
        assert capped.frontier == deepest


def test_failing_replay_draws_the_replayed_starts_where_they_fail_and_keeps_its_tally(cfg_factory):
    """reverse_replay=failing: a bin whose replayed starts all seat gets REPLAY_FLOOR's weight, one whose starts all fail
    and one not yet seen get 1; the env then draws the replayed half by those weights (uniform would put 25 % of all the
    reverse starts below 0.25 here); the tally is checkpointed."""
    from nasra.envs.torchrl_env import BatchedAssemblyEnv
    from nasra.rl.curriculum import REPLAY_FLOOR, REVERSE, ReverseCurriculum

    cur = ReverseCurriculum(step=0.025, band=0.05, advance_at=0.5, window=10_000, replay="failing", frontier=0.5)
    assert ReverseCurriculum(step=0.025, band=0.05, advance_at=0.5, window=1).replay_weights() is None  # uniform
    cur.update(_episode_ends([REVERSE] * 40, [0.02] * 20 + [0.27] * 20, [1.0] * 20 + [0.0] * 20))
    weights = cur.replay_weights()
    assert len(weights) == 20 and weights[0] == REPLAY_FLOOR and weights[5] == 1.0 and weights[1] == 1.0  # depth 0.02, 0.27, unseen
    again = ReverseCurriculum(step=0.025, band=0.05, advance_at=0.5, window=10_000, replay="failing")
    again.load_state_dict(cur.state_dict())
    assert again.replay_weights() == weights and again.replay_tally == cur.replay_tally
    env = BatchedAssemblyEnv(cfg_factory("train", ["cell.horizon_s=0.4"]), 1, threads=1, seed=0, starts={"reverse": 1.0})
    env.set_reverse_frontier(0.5, 0.05, [REPLAY_FLOOR] * 5 + [1.0] * 15)  # [0, 0.25) mastered, [0.25, 0.5] failing
    depths = env._draw_depths(np.full(4000, "reverse"))
    env.close()
    assert depths.max() <= 0.5 and (depths >= 0.45).mean() > 0.55  # the band's half, and the replay's 1 / 5.5 of its half in the band's bin
    shallow = (depths < 0.25).mean()  # weighted: 0.5 * 0.1 * 5 / (0.1 * 5 + 5) = 4.5 %
    assert 0.02 < shallow < 0.08, shallow


def test_reverse_curriculum_reaches_the_workers_and_survives_a_resume(tmp_path):
    """collector=processes (the default): the frontier moves in the training process, the worker processes draw their reverse
    starts' depths under it (their mean depth rises above 0), and a resume continues from the checkpoint's frontier and
    reverse_replay=failing's tally (whose weights reach the workers every batch)."""
    from nasra.rl.curriculum import REPLAY_DECAY

    rev = ["controller.hparams.reverse_starts=1.0", "controller.hparams.reverse_window=4", "controller.hparams.reverse_advance_at=0.05",
           "controller.hparams.reverse_step=0.05", "controller.hparams.reverse_replay=failing"]  # fmt: skip
    run_dir = train(tmp_path, "rc", *rev, "controller.hparams.total_frames=1024", smoke=WORKERS)
    first = checkpoint.load(run_dir / "checkpoints" / checkpoint.LAST)["reverse_curriculum"]
    main(["train", "controller=ppo", f"resume={run_dir}", f"hydra.run.dir={tmp_path / 'rc2'}", f"logger.tracking_uri=sqlite:///{tmp_path / 'mlflow.db'}",
          *WORKERS, *rev, "controller.hparams.total_frames=2048"])  # fmt: skip
    state = checkpoint.load(run_dir / "checkpoints" / checkpoint.LAST)
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path / 'mlflow.db'}")
    history = lambda key: [m.value for m in sorted(mlflow.tracking.MlflowClient().get_metric_history(state["mlflow_run_id"], key), key=lambda m: m.step)]  # noqa: E731
    frontier = history("train/reverse_frontier")
    assert first["frontier"] > 0 and frontier[1] == pytest.approx(first["frontier"])
    assert frontier == sorted(frontier) and frontier[-1] == pytest.approx(state["reverse_curriculum"]["frontier"])
    assert max(history("train/reverse_depth_mean")) > 0
    # the resumed leg's 2 batches decay the restored tally twice and add their own episodes: no bin falls below that bound
    # (a tally restarted at the resume would hold only the new leg's episodes), and some bin grew
    before, after = first["replay_tally"], state["reverse_curriculum"]["replay_tally"]
    assert sum(n for n, _ in before) > 0 and len(after) == len(before)
    assert all(n2 >= REPLAY_DECAY**2 * n1 - 1e-9 for (n1, _), (n2, _) in zip(before, after, strict=True))
    assert any(n2 > REPLAY_DECAY**2 * n1 + 0.5 for (n1, _), (n2, _) in zip(before, after, strict=True))
