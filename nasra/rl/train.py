"""`nasra train controller=ppo`: TorchRL PPO on the batched assembly env (ppo_mujoco's order:
models -> env -> Collector -> GAE -> ClipPPOLoss -> optimizer -> logger -> loop)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.collectors import Collector
from torchrl.envs import Compose, RewardScaling, RewardSum, StepCounter, TransformedEnv
from torchrl.envs.transforms import VecNormV2
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE
from tqdm import tqdm

from nasra.config import NasraConfig, PPOConfig, ppo_hparams
from nasra.envs.torchrl_env import BatchedAssemblyEnv
from nasra.rl import checkpoint
from nasra.rl.models import make_actor, make_critic
from nasra.task.assembly import action_dim, obs_layout

DONE_MARKER = "finished"


def make_env(cfg: NasraConfig, hp: PPOConfig, seed: int) -> TransformedEnv:
    base = BatchedAssemblyEnv(cfg, hp.num_envs, threads=hp.env_threads, seed=seed, joint_speed_scale=hp.joint_speed_scale)
    # RewardSum first: the logged episode reward is Eq. 1's, before the learner's constant scaling
    transforms = Compose(
        RewardSum(),
        StepCounter(),
        RewardScaling(loc=0.0, scale=hp.reward_scale),
        VecNormV2(in_keys=["observation"], decay=0.99999, reduce_batch_dims=True),
    )
    return TransformedEnv(base, transforms)


def vecnorm_of(env: TransformedEnv) -> VecNormV2:
    return env.transform[-1]


def policy_state(actor, env: TransformedEnv, cfg: NasraConfig, hp: PPOConfig) -> dict[str, Any]:
    """What evaluation needs: actor weights, the observation normalization, the architecture."""
    vn = vecnorm_of(env)
    return {
        "actor": actor.state_dict(),
        "obs_loc": vn.loc["observation"].clone(),
        "obs_scale": vn.scale["observation"].clone(),
        "obs_dim": obs_layout(cfg).dim,
        "act_dim": action_dim(cfg),
        "hidden": list(hp.hidden),
        "init_log_std": hp.init_log_std,
        "joint_speed_scale": hp.joint_speed_scale,
        "coupling": cfg.gripper.coupling,
    }


def _rng_state() -> dict[str, Any]:
    name, key, pos, has_gauss, cached = np.random.get_state(legacy=True)  # type: ignore[misc]
    return {"torch": torch.get_rng_state(), "numpy": [name, torch.from_numpy(np.asarray(key, dtype=np.int64)), pos, has_gauss, cached]}


def _set_rng_state(state: dict[str, Any]) -> None:
    torch.set_rng_state(state["torch"])
    name, key, pos, has_gauss, cached = state["numpy"]
    np.random.set_state((name, key.numpy().astype(np.uint32), pos, has_gauss, cached))


def main(cfg: NasraConfig, run_dir: Path) -> int:
    import mlflow
    from omegaconf import OmegaConf

    from nasra.cli import UserError
    from nasra.tracking import experiment_id, git_commit

    hp = ppo_hparams(cfg)
    resume_state = None
    if cfg.resume:
        run_dir = Path(cfg.resume)
        path = run_dir / "checkpoints" / checkpoint.LAST
        if not path.exists():
            raise UserError(f"resume={cfg.resume}: no checkpoint at {path}")
        resume_state = checkpoint.load(path)
        print(f"resuming {run_dir} from {resume_state['frames']} frames")
    torch.manual_seed(cfg.seed)
    np.random.seed(cfg.seed)
    torch.set_num_threads(1)  # the physics threads take the cores; the MLP is small

    frames = 0
    env_seed = cfg.seed if resume_state is None else cfg.seed * 1_000_003 + resume_state["frames"]
    env = make_env(cfg, hp, env_seed)
    obs_dim, act_dim = obs_layout(cfg).dim, action_dim(cfg)
    actor = make_actor(obs_dim, act_dim, hp.hidden, hp.init_log_std)
    critic = make_critic(obs_dim, hp.hidden)
    with torch.no_grad():  # materialize lazy pieces and the normalizer's keys
        td = env.reset()
        actor(td)
        critic(td)
    advantage = GAE(gamma=hp.gamma, lmbda=hp.lmbda, value_network=critic, average_gae=False)
    loss_fn = ClipPPOLoss(actor, critic, clip_epsilon=hp.clip_epsilon, entropy_coeff=hp.entropy_coeff,
                          critic_coeff=hp.critic_coeff, loss_critic_type="smooth_l1", normalize_advantage=True)  # fmt: skip
    optim = torch.optim.Adam(loss_fn.parameters(), lr=hp.lr)
    mlflow_run_id = None
    if resume_state is not None:
        actor.load_state_dict(resume_state["actor"])
        critic.load_state_dict(resume_state["critic"])
        optim.load_state_dict(resume_state["optim"])
        vecnorm_of(env).set_extra_state(resume_state["vecnorm"])
        frames = int(resume_state["frames"])
        _set_rng_state(resume_state["rng"])
        mlflow_run_id = resume_state.get("mlflow_run_id")

    collector = Collector(env, actor, frames_per_batch=hp.frames_per_batch, total_frames=max(hp.total_frames - frames, hp.frames_per_batch))
    ckpt_dir = run_dir / "checkpoints"
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))

    def save_checkpoint(name: str) -> Path:
        state = {
            **policy_state(actor, env, cfg, hp),
            "critic": critic.state_dict(),
            "optim": optim.state_dict(),
            "vecnorm": vecnorm_of(env).get_extra_state(),
            "frames": frames,
            "rng": _rng_state(),
            "mlflow_run_id": run.info.run_id,
            "seed": cfg.seed,
        }
        path = ckpt_dir / name
        checkpoint.save(state, path)
        return path

    tags = {"nasra.command": "train", "nasra.controller": "ppo", "nasra.seed": str(cfg.seed), "nasra.objects": cfg.objects.name,
            "nasra.git_commit": git_commit(), "nasra.run_dir": str(run_dir.resolve())}  # fmt: skip
    exp = experiment_id(cfg.logger)
    run = mlflow.start_run(run_id=mlflow_run_id) if mlflow_run_id else mlflow.start_run(experiment_id=exp, run_name=f"train-ppo-seed{cfg.seed}", tags=tags)
    if mlflow_run_id is None:
        mlflow.log_params({f"hp.{k}": v for k, v in vars(hp).items()} | {"seed": cfg.seed, "objects": cfg.objects.name})
        mlflow.log_artifact(str(run_dir / "config.yaml"))
    print(f"nasra train: PPO, {hp.total_frames} frames, {hp.num_envs} envs, run dir {run_dir}, MLflow run {run.info.run_id}")

    next_ckpt = frames + hp.checkpoint_every_frames
    next_eval = frames + hp.eval_every_frames
    bar = tqdm(total=hp.total_frames, initial=frames, unit="frame", unit_scale=True, dynamic_ncols=True, desc="train ppo")
    t_last = time.perf_counter()
    try:
        for data in collector:
            t_collect = time.perf_counter() - t_last
            n = data.numel()
            frames += n
            metrics = batch_metrics(data)
            t0 = time.perf_counter()
            metrics |= ppo_update(data, advantage, loss_fn, optim, hp)
            t_update = time.perf_counter() - t0
            t_last = time.perf_counter()
            metrics["frames_per_s"] = n / (t_collect + t_update)
            metrics["collect_frames_per_s"] = n / t_collect
            if frames >= next_eval or frames >= hp.total_frames:
                metrics |= deterministic_eval(cfg, hp, actor, env)
                next_eval += hp.eval_every_frames
            mlflow.log_metrics({k: float(v) for k, v in metrics.items() if np.isfinite(v)}, step=frames)
            bar.update(n)
            bar.set_postfix(reward=f"{metrics.get('train/episode_reward', float('nan')):.1f}",
                            success=f"{metrics.get('train/success_rate', float('nan')):.0%}", fps=f"{metrics['frames_per_s']:.0f}")  # fmt: skip
            if frames >= next_ckpt:
                mlflow.log_artifact(str(save_checkpoint(checkpoint.LAST)), artifact_path="checkpoints")
                next_ckpt += hp.checkpoint_every_frames
            if frames >= hp.total_frames:
                break
    finally:
        bar.close()
        collector.shutdown()
    final = save_checkpoint(checkpoint.FINAL)
    save_checkpoint(checkpoint.LAST)
    checkpoint.export_policy(final, run_dir / "policy.pt")
    mlflow.log_artifact(str(final), artifact_path="checkpoints")
    (run_dir / DONE_MARKER).write_text(f"{frames}\n")
    mlflow.end_run()
    print(f"done: {frames} frames, final checkpoint {final}")
    return 0


def batch_metrics(data: TensorDict) -> dict[str, float]:
    nxt = data["next"]
    done = nxt["done"].squeeze(-1)
    alpha = data["action"][..., 6]
    held = nxt["held"].squeeze(-1) > 0.5
    out = {
        "train/collision_force": float(nxt["collision_force"].mean()),
        "train/alpha_mean": float(alpha.mean()),
        "train/alpha_std": float(alpha.std()),
        "train/alpha_held": float(alpha[held].mean()) if held.any() else float("nan"),
        "train/alpha_not_held": float(alpha[~held].mean()) if (~held).any() else float("nan"),
        "train/held_fraction": float(held.float().mean()),
    }
    if done.any():
        out["train/episode_reward"] = float(nxt["episode_reward"][done].mean())
        out["train/success_rate"] = float(nxt["success"][done].mean())
        out["train/episode_length"] = float(nxt["step_count"][done].float().mean())
        out["train/episodes"] = float(done.sum())
    return out


def ppo_update(data: TensorDict, advantage: GAE, loss_fn: ClipPPOLoss, optim: torch.optim.Optimizer, hp: PPOConfig) -> dict[str, float]:
    with torch.no_grad():
        advantage(data)
    flat = data.reshape(-1)
    sums: dict[str, float] = {}
    count = 0
    for _ in range(hp.epochs):
        for idx in torch.randperm(flat.numel()).split(hp.minibatch_size):
            out = loss_fn(flat[idx])
            loss = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
            optim.zero_grad()
            loss.backward()
            grad_norm = torch.nn.utils.clip_grad_norm_(loss_fn.parameters(), hp.max_grad_norm)
            optim.step()
            count += 1
            for k in ("loss_objective", "loss_critic", "loss_entropy", "entropy", "kl_approx", "clip_fraction", "ESS"):
                if k in out.keys():
                    sums[k] = sums.get(k, 0.0) + float(out[k].detach().mean())
            sums["grad_norm"] = sums.get("grad_norm", 0.0) + float(grad_norm)
    return {f"loss/{k}": v / count for k, v in sums.items()}


def deterministic_eval(cfg: NasraConfig, hp: PPOConfig, actor, env: TransformedEnv) -> dict[str, float]:
    """Mean-action episodes on fixed trial seeds, through the same controller class `nasra eval` uses."""
    from nasra.rl.policy import PPOController
    from nasra.rollout import run_episode
    from nasra.task.assembly import AssemblyTask

    controller = PPOController.from_state(policy_state(actor, env, cfg, hp), deterministic=True)
    task = AssemblyTask(cfg)
    recs = [run_episode(task, controller, hp.eval_seed + i) for i in range(hp.eval_trials)]
    return {
        "eval/success_rate": float(np.mean([r["success"] for r in recs])),
        "eval/return": float(np.mean([r["return"] for r in recs])),
        "eval/peak_impact_force_n": float(np.mean([r["peak_impact_force_n"] for r in recs])),
    }
