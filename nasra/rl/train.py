"""`nasra train controller=<ppo|ppo_bc|bc_dagger|sac>`: the loop every algorithm shares (TorchRL's example
order: models -> env -> Collector -> learner -> logger -> loop), with checkpoints, resume, MLflow and the
periodic deterministic evaluation. The algorithm-specific updates are nasra.rl.ppo and nasra.rl.sac;
init=bc clones the actor on `nasra demos` first (nasra.rl.bc), init=policy starts from a trained policy."""

from __future__ import annotations

import functools
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.envs import Compose, ObservationNorm, RewardScaling, RewardSum, StepCounter, TransformedEnv
from torchrl.envs.transforms import VecNormV2
from tqdm import tqdm

from nasra.collectors import make_collector
from nasra.config import NasraConfig, PPOConfig, SACConfig, TrainConfig, start_fractions, train_hparams
from nasra.envs.torchrl_env import BatchedAssemblyEnv
from nasra.perception import latent_shape
from nasra.rl import checkpoint
from nasra.rl.curriculum import ReverseCurriculum, share_frontier
from nasra.rl.models import fix_log_std, make_actor, mean_log_std, set_gripper_log_std, set_initial_alpha
from nasra.rl.normalization import Float64VecNorm
from nasra.rl.ppo import PPOLearner
from nasra.rl.sac import SACLearner
from nasra.steal import StealMeter
from nasra.task.assembly import START_KINDS, action_dim, obs_layout

DONE_MARKER = "finished"
SNAPSHOTS = "policies"  # run_dir/policies/policy_<frames>.pt at every deterministic evaluation
NONFINITE_BATCH = "nonfinite_batch.pt"  # the batch whose update was not finite (a dict of tensors), kept to find the cause


def make_env(cfg: NasraConfig, hp: TrainConfig, seed: int) -> TransformedEnv:
    base = batched_env(cfg, hp.num_envs, hp.env_threads, hp.env_workers, seed, hp.joint_speed_scale, start_fractions(hp), reverse_closing=hp.reverse_closing)
    # RewardSum first: the logged episode reward is Eq. 1's, before the learner's constant scaling
    transforms = Compose(
        RewardSum(),
        StepCounter(),
        RewardScaling(loc=0.0, scale=hp.reward_scale),
        observation_norm(cfg, hp),
    )
    return TransformedEnv(base, transforms)


def observation_norm(cfg: NasraConfig, hp: TrainConfig) -> VecNormV2 | ObservationNorm:
    """Running statistics (VecNormV2; init=bc freezes them on the demonstrations), or, for a start from a
    trained policy (init_policy), a fixed ObservationNorm with that policy's loc and scale: exactly what it was
    trained and is evaluated with (nasra.rl.policy); built from the file each time, so a resume and Ray's remote
    envs agree. The running moments are float64 (nasra.rl.normalization: in float32, var = m2 - m1^2 cancels where the
    mean is large against the spread, and turned NaN in session 49)."""
    if hp.init != "scratch" and hp.init_policy:
        state = init_policy_state(cfg, hp)
        return ObservationNorm(loc=state["obs_loc"], scale=state["obs_scale"], in_keys=["observation"], standard_normal=True)
    return Float64VecNorm(in_keys=["observation"], decay=0.99999, reduce_batch_dims=True)


def batched_env(cfg: NasraConfig, num_envs: int, threads: int, workers: int, seed: int, joint_speed_scale: float = 1.0,
                starts: dict[str, float] | None = None, buffers: bool | None = None, reverse_closing: float = 0.0):  # fmt: skip
    """One BatchedAssemblyEnv, or with workers > 1 a TorchRL ParallelEnv of `workers` processes each
    stepping num_envs / workers tasks (batch [workers, num_envs / workers]): processes escape the GIL that
    the threads share for the Python part of a step, but pay ParallelEnv's exchange; `nasra bench` measured
    them slower than 2 threads for state perception (499 vs 920 frames/s, 32 envs, idle machine, shared buffers), so they
    serve the rendering perceptions, which must render from one thread per process.

    The exchange: with shared-memory buffers (TorchRL's default) the parent waits for the workers by spin-polling
    their done flags in Python, which takes a whole core; where the machine has no core to spare for it (cores <=
    workers) the data goes through the pipes instead and the parent blocks in select. On the 2-core host, 2 x 16
    envs: 319-331 frames/s with buffers (parent at 83 % of a core), 471-488 through the pipes (parent at 9 %),
    session 34 (`nasra bench` measures both; scripts/parallel_env_probe.py)."""
    if workers == 1:
        return BatchedAssemblyEnv(cfg, num_envs, threads=threads, seed=seed, joint_speed_scale=joint_speed_scale, starts=starts,
                                  reverse_closing=reverse_closing)  # fmt: skip
    from torchrl.envs import ParallelEnv

    make = [functools.partial(BatchedAssemblyEnv, cfg, num_envs // workers, threads=threads, seed=seed + 7919 * w,
                              joint_speed_scale=joint_speed_scale, starts=starts, reverse_closing=reverse_closing)
            for w in range(workers)]  # fmt: skip
    return ParallelEnv(workers, make, mp_start_method="spawn", use_buffers=len(os.sched_getaffinity(0)) > workers if buffers is None else buffers)


def vecnorm_of(env: TransformedEnv) -> VecNormV2 | None:
    """The env's running observation statistics; None where the normalization is fixed (observation_norm)."""
    t = env.transform[-1]
    return t if isinstance(t, VecNormV2) else None


def norm_state(env: TransformedEnv) -> dict:
    """The running moments a checkpoint keeps ({} for a fixed normalization: the policy file's loc and scale)."""
    vn = vecnorm_of(env)
    return vn.get_extra_state() if vn is not None else {}


def obs_loc_scale(env: TransformedEnv) -> tuple[torch.Tensor, torch.Tensor]:
    """The env's observation normalization, (observation - loc) / scale, as the policy file stores it."""
    t = env.transform[-1]
    if isinstance(t, VecNormV2):  # float64 moments; the policy file keeps float32, as the observations are
        return t.loc["observation"].float(), t.scale["observation"].float()
    return t.loc, t.scale


def policy_state(actor, env: TransformedEnv, cfg: NasraConfig, hp: TrainConfig) -> dict[str, Any]:
    """What evaluation needs: actor weights, the observation normalization, the architecture."""
    loc, scale = obs_loc_scale(env)
    return {
        "actor": actor.state_dict(),
        "obs_loc": loc.clone(),
        "obs_scale": scale.clone(),
        "obs_dim": obs_layout(cfg).dim,
        "latent_shape": list(latent_shape(cfg) or []),
        "act_dim": action_dim(cfg),
        "hidden": list(hp.hidden),
        "init_log_std": hp.init_log_std,
        "joint_speed_scale": hp.joint_speed_scale,
        "coupling": cfg.gripper.coupling,
        **checkpoint.trained_with(cfg),
        "state_scale": hp.algorithm == "sac",
        "algorithm": hp.algorithm,
    }


def _rng_state() -> dict[str, Any]:
    name, key, pos, has_gauss, cached = np.random.get_state(legacy=True)  # type: ignore[misc]
    return {"torch": torch.get_rng_state(), "numpy": [name, torch.from_numpy(np.asarray(key, dtype=np.int64)), pos, has_gauss, cached]}


def _set_rng_state(state: dict[str, Any]) -> None:
    torch.set_rng_state(state["torch"])
    name, key, pos, has_gauss, cached = state["numpy"]
    np.random.set_state((name, key.numpy().astype(np.uint32), pos, has_gauss, cached))


def run_in_store(run_id: str) -> bool:
    from mlflow.exceptions import MlflowException
    from mlflow.tracking import MlflowClient

    try:
        MlflowClient().get_run(run_id)
    except MlflowException:
        return False
    return True


def make_learner(hp: PPOConfig | SACConfig, actor, env: TransformedEnv, example: TensorDict, obs_dim: int, act_dim: int,
                 latent: tuple[int, ...] | None):  # fmt: skip
    if isinstance(hp, SACConfig):
        return SACLearner(hp, actor, obs_dim, act_dim, example, vecnorm_of(env), latent)
    return PPOLearner(hp, actor, obs_dim, example, latent)


def main(cfg: NasraConfig, run_dir: Path) -> int:
    import mlflow
    from omegaconf import OmegaConf

    from nasra.cli import UserError
    from nasra.tracking import experiment_id, git_commit

    hp = train_hparams(cfg)
    name = cfg.controller["name"]
    resume_state = None
    if cfg.resume:
        run_dir = Path(cfg.resume)
        path = run_dir / "checkpoints" / checkpoint.LAST
        if not path.exists():
            raise UserError(f"resume={cfg.resume}: no checkpoint at {path}")
        resume_state = checkpoint.load(path)
        print(f"resuming {run_dir} from {resume_state['frames']} frames")
    t_start = time.perf_counter()
    elapsed_before = float(resume_state.get("elapsed_s", 0.0)) if resume_state is not None else 0.0
    torch.manual_seed(cfg.seed)
    np.random.seed(cfg.seed)
    torch.set_num_threads(1)  # the physics threads take the cores; the MLPs are small

    frames = 0
    env_seed = cfg.seed if resume_state is None else cfg.seed * 1_000_003 + resume_state["frames"]
    env = make_env(cfg, hp, env_seed)
    obs_dim, act_dim, latent = obs_layout(cfg).dim, action_dim(cfg), latent_shape(cfg)
    actor = make_actor(obs_dim, act_dim, hp.hidden, hp.init_log_std, state_scale=hp.algorithm == "sac", latent=latent)
    if hp.init_alpha is not None:
        set_initial_alpha(actor, act_dim, hp.init_alpha)
    with torch.no_grad():  # materialize lazy pieces and the normalizer's keys
        example = env.reset()
        actor(example)
    learner = make_learner(hp, actor, env, example, obs_dim, act_dim, latent)
    mlflow_run_id = None
    if resume_state is not None:
        actor.load_state_dict(resume_state["actor"])
        learner.load_state_dict(resume_state)
        if (vn := vecnorm_of(env)) is not None:
            vn.set_extra_state(resume_state["vecnorm"])
        frames = int(resume_state["frames"])
        _set_rng_state(resume_state["rng"])
        mlflow_run_id = resume_state.get("mlflow_run_id")

    bc_log, demo_metas = warm_start(actor, env, cfg, hp) if hp.init == "bc" and resume_state is None else ([], [])
    if hp.init == "policy" and resume_state is None:
        start_from_policy(actor, env, cfg, hp)
    warm = hp.init != "scratch"
    if isinstance(hp, PPOConfig) and hp.gripper_log_std is not None and resume_state is None:
        set_gripper_log_std(actor, hp.gripper_log_std)  # after the warm start; a resume keeps the learned value
    if isinstance(hp, PPOConfig) and hp.fixed_log_std is not None:
        fix_log_std(actor, hp.fixed_log_std)  # after the warm start and after a resume (requires_grad is not saved)
    follow_log_std_schedule(actor, hp, frames)  # after a resume too
    if warm and (vn := vecnorm_of(env)) is not None:
        vn.freeze()  # the warm-started actor's input scaling stays fixed (also after a resume)
    if isinstance(hp, PPOConfig) and hp.bc_anchor > 0:
        learner.anchor_to(*normalized_demos(env, hp))  # after a resume too: the demonstrations are re-read
    collector_kwargs = dict(learner.collector_kwargs)
    if warm or frames > 0:
        collector_kwargs.pop("init_random_frames", None)  # a cloned or resumed actor acts from the start
    collector = make_collector(cfg, hp, env, actor, env_seed, frames_per_batch=hp.frames_per_batch,  # collector=processes|local|ray
                               total_frames=max(hp.total_frames - frames, hp.frames_per_batch), **collector_kwargs)  # fmt: skip
    curriculum = ReverseCurriculum.of(hp) if hp.reverse_starts > 0 else None
    if curriculum is not None:
        if resume_state is not None and "reverse_curriculum" in resume_state:
            curriculum.load_state_dict(resume_state["reverse_curriculum"])
        share_frontier(curriculum, collector, env)
    ckpt_dir = run_dir / "checkpoints"
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))

    def elapsed() -> float:
        """Training wall time so far, across resumes (for success-vs-wall-clock curves)."""
        return elapsed_before + time.perf_counter() - t_start

    def save_snapshot() -> None:
        """The policy at this point (small: what acting needs), kept for learning curves of later evals."""
        state = {**policy_state(actor, env, cfg, hp), "frames": frames, "elapsed_s": elapsed(), "seed": cfg.seed, "mlflow_run_id": run.info.run_id}
        checkpoint.save(state, run_dir / SNAPSHOTS / f"policy_{frames:08d}.pt")

    def save_checkpoint(ckpt_name: str) -> Path:
        state = {
            **policy_state(actor, env, cfg, hp),
            **learner.state_dict(),
            "vecnorm": norm_state(env),
            "frames": frames,
            "elapsed_s": elapsed(),
            "rng": _rng_state(),
            "mlflow_run_id": run.info.run_id,
            "seed": cfg.seed,
            **({"reverse_curriculum": curriculum.state_dict()} if curriculum is not None else {}),
        }
        path = ckpt_dir / ckpt_name
        checkpoint.save(state, path)
        return path

    tags = {"nasra.command": "train", "nasra.controller": name, "nasra.algorithm": hp.algorithm, "nasra.init": hp.init,
            "nasra.seed": str(cfg.seed), "nasra.objects": cfg.objects.name, "nasra.git_commit": git_commit(),
            "nasra.run_dir": str(run_dir.resolve())}  # fmt: skip
    exp = experiment_id(cfg.logger)
    if mlflow_run_id and not run_in_store(mlflow_run_id):  # a checkpoint carried to another machine (or store)
        print(f"resume: MLflow run {mlflow_run_id} is not in this store; its metrics continue in a new run")
        tags |= {"nasra.resumed_from_mlflow_run": mlflow_run_id, "nasra.resumed_at_frames": str(frames)}
        mlflow_run_id = None
    run = mlflow.start_run(run_id=mlflow_run_id) if mlflow_run_id else mlflow.start_run(experiment_id=exp, run_name=f"train-{name}-seed{cfg.seed}", tags=tags)
    if mlflow_run_id is None:
        mlflow.log_params({f"hp.{k}": v for k, v in vars(hp).items()} | {"seed": cfg.seed, "objects": cfg.objects.name})
        mlflow.log_artifact(str(run_dir / "config.yaml"))
    for epoch, nll, err in bc_log:
        mlflow.log_metrics({"bc/nll": nll, "bc/abs_error": err}, step=epoch)
    if demo_metas:  # what the demonstrations cost, for sample-efficiency curves (env steps and wall time before training)
        mlflow.log_params({"demos.dirs": ",".join(m["dir"] for m in demo_metas),
                           "demos.env_steps": sum(int(m.get("env_steps", m["samples"])) for m in demo_metas),
                           "demos.wall_s": round(sum(float(m.get("wall_s", 0.0)) for m in demo_metas), 1)})  # fmt: skip
    print(f"nasra train: {name} ({hp.algorithm.upper()}, init {hp.init}), {hp.total_frames} frames, {hp.num_envs} envs, run dir {run_dir}, MLflow run {run.info.run_id}")

    if warm and resume_state is None:
        save_snapshot()  # the cloned or loaded policy, before any fine-tuning: the curve's first point
        if hp.total_frames > 0:
            mlflow.log_metrics(deterministic_eval(cfg, hp, actor, env) | {"time/elapsed_s": elapsed()}, step=0)
    next_ckpt = frames + hp.checkpoint_every_frames
    next_eval = frames + hp.eval_every_frames
    bar = tqdm(total=hp.total_frames, initial=frames, unit="frame", unit_scale=True, dynamic_ncols=True, desc=f"train {name}")
    t_last = time.perf_counter()
    steal = StealMeter()
    iteration = 0
    try:
        for data in collector if frames < hp.total_frames else []:
            t_collect = time.perf_counter() - t_last
            n = data.numel()
            frames += n
            metrics = batch_metrics(data)
            if curriculum is not None:
                before = curriculum.frontier
                metrics |= curriculum.update(data)
                if curriculum.frontier != before or curriculum.replay != "uniform":  # failing: new weights each batch
                    share_frontier(curriculum, collector, env)  # before the next batch is collected
            t0 = time.perf_counter()
            torch.set_num_threads(hp.update_threads)  # the env threads wait for the update: its cores are free
            try:
                metrics |= learner.update(data, critic_only=iteration < hp.critic_warmup_iters)
            except FloatingPointError as e:  # the update stopped before its optimizer step: the weights in memory and on disk are finite
                from nasra.cli import UserError

                mlflow.end_run(status="FAILED")  # the store says so (and a caller in this process can start the next run)
                torch.save(data.cpu().to_dict(), run_dir / NONFINITE_BATCH)  # the batch, to find the cause
                raise UserError(f"{e} in the update at {frames} frames ({non_finite_entries(data)}; saved as {run_dir / NONFINITE_BATCH}): stopped; "
                                f"the last checkpoint in {ckpt_dir} is as it was (resume from it, e.g. with a lower controller.hparams.lr)") from e  # fmt: skip
            torch.set_num_threads(1)
            follow_log_std_schedule(actor, hp, frames)
            if (log_std := mean_log_std(actor)) is not None:  # learned or scheduled: how widely the policy explores
                metrics["train/log_std"] = log_std
            iteration += 1
            t_update = time.perf_counter() - t0
            t_last = time.perf_counter()
            metrics["frames_per_s"] = n / (t_collect + t_update)
            metrics["collect_frames_per_s"] = n / t_collect
            metrics["sys/cpu_steal"] = steal.share()  # the hypervisor's share of this iteration's CPU time (nasra.steal)
            if frames >= next_eval or frames >= hp.total_frames:
                metrics |= deterministic_eval(cfg, hp, actor, env)
                save_snapshot()
                next_eval += hp.eval_every_frames
            metrics["time/elapsed_s"] = elapsed()
            mlflow.log_metrics({k: float(v) for k, v in metrics.items() if np.isfinite(v)}, step=frames)
            bar.update(n)
            reverse = {"frontier": f"{curriculum.frontier:.3f}"} if curriculum is not None else {}
            bar.set_postfix(reward=f"{metrics.get('train/episode_reward', float('nan')):.1f}",
                            success=f"{metrics.get('train/success_rate', float('nan')):.0%}", fps=f"{metrics['frames_per_s']:.0f}",
                            steal=f"{metrics['sys/cpu_steal']:.0%}", **reverse)  # fmt: skip
            if frames >= next_ckpt:
                mlflow.log_artifact(str(save_checkpoint(checkpoint.LAST)), artifact_path="checkpoints")
                next_ckpt += hp.checkpoint_every_frames
            if frames >= hp.total_frames:
                break
    finally:
        bar.close()
        collector.shutdown()
    if hp.total_frames == 0:  # cloning alone: evaluate what was cloned
        mlflow.log_metrics(deterministic_eval(cfg, hp, actor, env) | {"time/elapsed_s": elapsed()}, step=0)
    final = save_checkpoint(checkpoint.FINAL)
    save_checkpoint(checkpoint.LAST)
    checkpoint.export_policy(final, run_dir / "policy.pt")
    mlflow.log_artifact(str(final), artifact_path="checkpoints")
    (run_dir / DONE_MARKER).write_text(f"{frames}\n")
    mlflow.end_run()
    print(f"done: {frames} frames, final checkpoint {final}")
    return 0


def follow_log_std_schedule(actor, hp: PPOConfig | SACConfig, frames: int) -> None:
    """With log_std_final set, put the actor's (frozen) log std where its schedule has it at `frames`: init_log_std
    up to the first of log_std_decay_frames, then a line to log_std_final at the second, log_std_final after it
    (the collectors' weight sync carries it to their copies)."""
    if isinstance(hp, PPOConfig) and hp.log_std_final is not None:
        start, end = hp.log_std_decay_frames
        share = min(max((frames - start) / (end - start), 0.0), 1.0)
        fix_log_std(actor, hp.init_log_std + share * (hp.log_std_final - hp.init_log_std))


def non_finite_entries(data: TensorDict) -> str:
    """Which float entries of a batch hold NaN or inf, and in how many frames: a bad observation or reward from the env,
    or a finite batch (then the loss itself overflowed)."""
    bad = []
    for k, v in data.items(include_nested=True, leaves_only=True):
        if isinstance(v, torch.Tensor) and v.is_floating_point() and not (ok := torch.isfinite(v)).all():
            bad.append(f"{'/'.join(k) if isinstance(k, tuple) else k} in {int((~ok).reshape(*data.batch_size, -1).any(-1).sum())} frames")
    return "non-finite batch entries: " + ", ".join(bad) if bad else "the batch is finite"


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
        success = nxt["success"].squeeze(-1)[done]
        out["train/success_rate"] = float(success.mean())
        out["train/episode_length"] = float(nxt["step_count"][done].float().mean())
        out["train/episodes"] = float(done.sum())
        start = nxt["start"].squeeze(-1)[done]
        for k, kind in enumerate(START_KINDS):  # a curriculum's starts apart: pick is what the evaluations see
            if (start == k).any():
                out[f"train/success_rate_{kind}"] = float(success[start == k].mean())
                out[f"train/episodes_{kind}"] = float((start == k).sum())
    return out


def warm_start(actor, env: TransformedEnv, cfg: NasraConfig, hp: TrainConfig) -> tuple[list[tuple[int, float, float]], list[dict]]:
    """init=bc: the demonstrations set (and freeze) the observation normalization, then the actor is cloned.
    With init_policy, the clone starts from that policy's actor and keeps its normalization (a student
    distilled from a teacher's labels starts as the teacher: demos.expert=teacher)."""
    from nasra.cli import UserError
    from nasra.rl.bc import clone, set_obs_stats
    from nasra.rl.demos import load_demos

    obs, action, metas = load_demos(hp.demos)
    for m in metas:
        if m["joint_speed_scale"] != hp.joint_speed_scale:
            raise UserError(f"demos in {m['dir']} were recorded at joint_speed_scale={m['joint_speed_scale']}, the policy uses {hp.joint_speed_scale}")
    if obs.shape[1] != obs_layout(cfg).dim or action.shape[1] != action_dim(cfg):
        raise UserError(f"demos have {obs.shape[1]}-D observations and {action.shape[1]}-D actions; this task needs other sizes")
    if hp.init_policy:
        start_from_policy(actor, env, cfg, hp)
    else:
        vn = vecnorm_of(env)
        assert vn is not None  # observation_norm: running statistics unless init_policy
        set_obs_stats(vn, obs)
    obs_norm = normalized(env, obs)
    print(f"behaviour cloning: {len(obs)} samples from {', '.join(m['dir'] for m in metas)}, {hp.bc_epochs} epochs")
    log = []
    for epoch, nll, err in tqdm(clone(actor, obs_norm, action, hp.bc_epochs, hp.bc_lr, hp.bc_batch, cfg.seed, schedule=hp.bc_lr_schedule, loss=hp.bc_loss), total=hp.bc_epochs, desc="bc", unit="epoch"):
        log.append((epoch, nll, err))
    print(f"behaviour cloning: NLL {log[0][1]:.3f} -> {log[-1][1]:.3f}, mean |mode - demo| {log[0][2]:.3f} -> {log[-1][2]:.3f}")
    return log, metas


def normalized_demos(env: TransformedEnv, hp: TrainConfig) -> tuple[torch.Tensor, torch.Tensor]:
    """The demonstrations as the actor sees them: observations under the env's (frozen) normalization, actions
    as likelihood targets."""
    from nasra.rl.bc import labels
    from nasra.rl.demos import load_demos

    obs, action, _ = load_demos(hp.demos)
    return normalized(env, obs), labels(action)


def normalized(env: TransformedEnv, obs: np.ndarray) -> torch.Tensor:
    loc, scale = obs_loc_scale(env)
    return (torch.as_tensor(obs) - loc) / scale


def start_from_policy(actor, env: TransformedEnv, cfg: NasraConfig, hp: TrainConfig) -> None:
    """init=policy: the actor of a trained policy (e.g. one trained on perception=state, fine-tuned here under
    perception=pointcloud; the architecture must match); make_env gave the env that policy's normalization."""
    state = init_policy_state(cfg, hp)
    actor.load_state_dict(state["actor"])
    print(f"init=policy: actor and observation normalization from {hp.init_policy} ({state.get('frames', '?')} frames)")


def init_policy_state(cfg: NasraConfig, hp: TrainConfig) -> dict[str, Any]:
    """The policy file of init_policy, checked against this run's network (a one-line error if it differs)."""
    from nasra.cli import UserError

    assert hp.init_policy is not None  # config.validate: init=policy needs the file (init=bc: optional)
    state = checkpoint.load(Path(hp.init_policy))
    ours = {"obs_dim": obs_layout(cfg).dim, "act_dim": action_dim(cfg), "hidden": list(hp.hidden), "latent_shape": list(latent_shape(cfg) or [])}
    theirs = {k: list(state.get(k) or []) if k == "latent_shape" else state.get(k) for k in ours}
    if theirs != ours or bool(state.get("state_scale", False)) != (hp.algorithm == "sac"):
        raise UserError(f"init_policy={hp.init_policy}: its network ({theirs}) is not this run's ({ours})")
    return state


def deterministic_eval(cfg: NasraConfig, hp: TrainConfig, actor, env: TransformedEnv) -> dict[str, float]:
    """Mean-action episodes on fixed trial seeds, through the same controller class `nasra eval` uses; the
    seeds split over hp.env_threads threads (one task and controller each: the physics releases the GIL)."""
    from concurrent.futures import ThreadPoolExecutor

    from nasra.rl.policy import PPOController
    from nasra.rollout import run_episode
    from nasra.task.assembly import AssemblyTask

    state = policy_state(actor, env, cfg, hp)

    def episodes(seeds: list[int]) -> list[dict]:
        task, controller = AssemblyTask(cfg), PPOController.from_state(state, deterministic=True)
        return [run_episode(task, controller, seed) for seed in seeds]

    seeds = [hp.eval_seed + i for i in range(hp.eval_trials)]
    threads = max(1, min(hp.env_threads, len(seeds)))
    with ThreadPoolExecutor(threads) as pool:
        recs = [r for chunk in pool.map(episodes, [seeds[k::threads] for k in range(threads)]) for r in chunk]
    # metric name -> the trial record's field it averages (held, over_seat: the eval's funnel, nasra.evaluate.funnel)
    fields = {"success_rate": "success", "return": "return", "peak_impact_force_n": "peak_impact_force_n",
              "held_rate": "held", "over_seat_rate": "over_seat"}  # fmt: skip
    return {f"eval/{name}": float(np.mean([r[field] for r in recs])) for name, field in fields.items()}
