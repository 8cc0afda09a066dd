"""Speed figures (`nasra bench`, `nox -s bench`): the physics ceiling and what the env adds on top.

Measured side by side in one run on the same trajectory: the env steps a random-action episode
(timed); the same episode is stepped again untimed to record what reached MuJoCo (controls, pushes,
gripper gains) per control step; then bare mj_step replays that record from the same initial state
(timed). Best of `repeats` for each, so a noisy shared machine biases both the same way."""

from __future__ import annotations

import importlib.util
import time
from functools import partial
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from nasra.config import NasraConfig, train_hparams
from nasra.steal import StealMeter
from nasra.task.assembly import AssemblyTask


def _actions(task: AssemblyTask, steps: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.uniform(-0.3, 0.3, size=(steps, task.n_action))
    a[:, 6:] = rng.uniform(0.0, 1.0, size=(steps, task.n_action - 6))
    return a


def _timed_env(task: AssemblyTask, actions: np.ndarray, seed: int) -> tuple[float, int]:
    task.reset(seed)
    n = 0
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = task.step(task.command_from_action(a))
        n += 1
        if term or trunc:
            break
    return time.perf_counter() - t0, n


def _record(task: AssemblyTask, actions: np.ndarray, seed: int) -> tuple[mujoco.MjData, list]:
    task.reset(seed)
    start = mujoco.MjData(task.model)
    mujoco.mj_copyData(start, task.model, task.data)
    ids = task.drive.ids
    log = []
    for a in actions:
        m, d = task.model, task.data
        task.step(task.command_from_action(a))  # leaves this step's ctrl, pushes and gains in place
        log.append((d.ctrl.copy(), d.xfrc_applied.copy(), m.actuator_gainprm[ids].copy(), m.actuator_biasprm[ids].copy()))
    return start, log


def _timed_raw(task: AssemblyTask, start: mujoco.MjData, log: list) -> float:
    m, d = task.model, task.data
    mujoco.mj_copyData(d, m, start)
    ids, sub, step = task.drive.ids, task.substeps, mujoco.mj_step
    t0 = time.perf_counter()
    for ctrl, xfrc, gain, bias in log:
        d.ctrl[:] = ctrl
        d.xfrc_applied[:] = xfrc
        m.actuator_gainprm[ids] = gain
        m.actuator_biasprm[ids] = bias
        for _ in range(sub):
            step(m, d)
    return time.perf_counter() - t0


def env_vs_raw(cfg: NasraConfig, steps: int = 250, seed: int = 0, repeats: int = 3) -> dict[str, Any]:
    """Env control steps/s vs bare mj_step on the same trajectory."""
    task = AssemblyTask(cfg)
    actions = _actions(task, steps, seed)
    env_best = raw_best = np.inf
    for _ in range(repeats):
        env_s, n = _timed_env(task, actions, seed)
        start, log = _record(task, actions[:n], seed)
        raw_s = _timed_raw(task, start, log)
        env_best, raw_best = min(env_best, env_s / n), min(raw_best, raw_s / n)
    sub = task.substeps
    return {
        "part": task.cell.part.name,
        "substeps": sub,
        "raw_mj_step_per_s": sub / raw_best,
        "physics_ceiling_env_steps_per_s": 1.0 / raw_best,
        "env_steps_per_s": 1.0 / env_best,
        "env_overhead_pct": 100.0 * (env_best / raw_best - 1.0),
    }


def batched_env_rate(cfg: NasraConfig, num_envs: int, threads: int, steps: int, workers: int = 1, balanced: bool = True,
                     buffers: bool | None = None) -> float:  # fmt: skip
    """Frames/s of the batched TorchRL env under random actions (workers > 1: a ParallelEnv of batched envs,
    exchanging through shared buffers or pipes (`nasra.rl.train.batched_env`); balanced=False: each thread steps a
    fixed half of the tasks, as before 2026-12-18)."""
    import torch

    from nasra.envs.torchrl_env import BatchedAssemblyEnv
    from nasra.rl.train import batched_env

    env = batched_env(cfg, num_envs, threads, workers, seed=0, buffers=buffers) if balanced else BatchedAssemblyEnv(cfg, num_envs, threads, seed=0, balanced=False)
    td = env.reset()
    td = env.step_and_maybe_reset(env.rand_action(td))[1]  # workers: started
    t0 = time.perf_counter()
    for _ in range(steps):
        td = env.step_and_maybe_reset(env.rand_action(td))[1]
    rate = steps * num_envs / (time.perf_counter() - t0)
    env.close()
    torch.set_num_threads(1)
    return rate


def train_rate(cfg: NasraConfig, num_envs: int, frames: int, tmp: Path, workers: int = 1, collector: str = "local") -> float:
    """End-to-end PPO training frames/s (collection + updates), from the run's own per-iteration figure."""
    import mlflow

    from nasra.cli import main as cli

    cli(["train", "controller=ppo", f"controller.hparams.total_frames={frames}", f"controller.hparams.num_envs={num_envs}",
         f"controller.hparams.frames_per_batch={num_envs * 128}", "controller.hparams.eval_every_frames=1000000000",
         f"controller.hparams.env_workers={workers}", f"collector={collector}"] + (["controller.hparams.env_threads=1"] if workers > 1 else [])
        + [f"hydra.run.dir={tmp / f'train_{collector}{workers}'}", f"logger.tracking_uri=sqlite:///{tmp / 'bench.db'}"])  # fmt: skip
    mlflow.set_tracking_uri(f"sqlite:///{tmp / 'bench.db'}")
    run = mlflow.search_runs(experiment_names=["nasra"], order_by=["attributes.start_time DESC"]).iloc[0]
    hist = mlflow.tracking.MlflowClient().get_metric_history(run["run_id"], "frames_per_s")
    return float(np.mean([m.value for m in hist]))


def sb3_rate(cfg: NasraConfig, num_envs: int, frames: int, vec: str, hidden: list[int] | None) -> float:
    """Stable-Baselines3 PPO (MlpPolicy) on the same task through the Gymnasium API, same env count,
    the same batch (num_envs x 128), epochs and minibatch as ours; wall time of learn(). hidden: the widths of
    its actor and critic MLPs (ours, for the same work per update); None: SB3's default, 64 x 64."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from nasra.envs.gym_env import AssemblyEnv

    cls = DummyVecEnv if vec == "dummy" else SubprocVecEnv
    kwargs = {} if vec == "dummy" else {"start_method": "forkserver"}
    env = make_vec_env(AssemblyEnv, n_envs=num_envs, seed=0, env_kwargs={"cfg": cfg}, vec_env_cls=cls, vec_env_kwargs=kwargs)
    policy_kwargs = {"net_arch": {"pi": list(hidden), "vf": list(hidden)}} if hidden is not None else None
    model = PPO("MlpPolicy", env, n_steps=128, batch_size=512, n_epochs=5, policy_kwargs=policy_kwargs, device="cpu", verbose=0, seed=0)
    t0 = time.perf_counter()
    model.learn(total_timesteps=frames)
    rate = model.num_timesteps / (time.perf_counter() - t0)
    env.close()
    return rate


def policy_latency_ms(cfg: NasraConfig, calls: int = 500) -> float:
    """Median wall time of one PPO action (normalize + actor, deterministic), state perception."""
    import torch

    from nasra.rl import checkpoint
    from nasra.rl.models import make_actor
    from nasra.rl.policy import PPOController
    from nasra.task.assembly import action_dim, obs_layout

    obs_dim, act_dim = obs_layout(cfg).dim, action_dim(cfg)
    actor = make_actor(obs_dim, act_dim, [256, 256], -1.0)
    state = {"actor": actor.state_dict(), "obs_loc": torch.zeros(obs_dim), "obs_scale": torch.ones(obs_dim), "obs_dim": obs_dim,
             "act_dim": act_dim, "hidden": [256, 256], "init_log_std": -1.0, "joint_speed_scale": 0.5,
             **checkpoint.trained_with(cfg)}  # fmt: skip  (an untrained actor "trained" under this config's MDP)
    ctrl = PPOController.from_state(state)
    task = AssemblyTask(cfg)
    obs, _ = task.reset(0)
    ctrl.reset(task, obs)
    return median_ms(lambda: ctrl.act(obs, {}), calls)


def median_ms(fn, calls: int) -> float:
    """Median wall time of fn() over `calls` calls after one warm-up call (first render, first forward), ms."""
    fn()
    times = []
    for _ in range(calls):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def main(cfg: NasraConfig, run_dir: Path) -> int:
    b = cfg.bench
    if "sb3" in b.sections and importlib.util.find_spec("stable_baselines3") is None:  # say so before minutes of other sections
        from nasra.cli import UserError

        raise UserError("bench section sb3 needs Stable-Baselines3: pip install -e '.[bench]' (or leave sb3 out of bench.sections)")
    if "physics" in b.sections:
        physics_table(cfg)
    if "env" in b.sections:
        for threads, workers, balanced, buffers in ((1, 1, True, None), (2, 1, False, None), (2, 1, True, None), (1, 2, True, True), (1, 2, True, False)):
            meter = StealMeter()
            rate = batched_env_rate(cfg, b.num_envs, threads, b.env_steps, workers, balanced, buffers)
            exchange = "shared buffers, the parent spin-polls" if buffers else "pipes, the parent blocks"
            how = f"ParallelEnv of {workers} processes x {b.num_envs // workers} envs, {threads} thread each, {exchange}" if workers > 1 else (
                "1 thread" if threads == 1 else f"{threads} threads, " + ("jobs shared (the default)" if balanced else "a fixed half of the envs each"))
            print(f"batched TorchRL env, {b.num_envs} envs, {how}, random actions: {rate:.0f} frames/s{steal_note(meter.share())}")
    ours = None  # (frames/s, that as a fraction of the env rate measured around it)
    if "train" in b.sections:
        for workers, collector, how in ((1, "local", "collector=local, 2 env threads"), (2, "local", "collector=local, env_workers=2 (ParallelEnv, 1 thread each)"),
                                        (1, "processes", "collector=processes (the default; TorchRL's multi-process collector: 2 processes x 1 env thread)")):  # fmt: skip
            rate, env_rate, steal = bracketed(cfg, b, partial(train_rate, cfg, b.num_envs, b.frames, run_dir, workers, collector))
            print(f"nasra PPO training (TorchRL), {b.num_envs} envs, {how}: {rate:.0f} frames/s{share(rate, env_rate)}{steal_note(steal)}")
            ours = max(ours or (0.0, 0.0), (rate, rate / env_rate))
    if "sb3" in b.sections:
        # the peer: our actor and critic widths (the same work per update); then, for reference, SB3's default
        # 64 x 64 MlpPolicy (before 2026-12-20 the bench compared with that one alone) on the faster vec env
        from nasra.cli import compose_config

        hidden = list(train_hparams(compose_config("train", ["controller=ppo"])).hidden)  # what train_rate trains

        def peer(vec: str, widths: list[int] | None) -> float:
            rate, env_rate, steal = bracketed(cfg, b, partial(sb3_rate, cfg, b.num_envs, b.frames, vec, widths))
            ratio = f"; nasra / SB3 = {ours[0] / rate:.2f}x, {ours[1] / (rate / env_rate):.2f}x as fractions of the env rate" if ours else ""
            net = f"MlpPolicy {widths} (ours)" if widths else "MlpPolicy [64, 64] (SB3's default)"
            print(f"Stable-Baselines3 PPO, {vec} vec env, {b.num_envs} envs, {net}: {rate:.0f} frames/s{share(rate, env_rate)}{ratio}{steal_note(steal)}")
            return rate

        matched = {vec: peer(vec, hidden) for vec in ("dummy", "subproc")}
        peer(max(matched, key=lambda v: matched[v]), None)
    if "latency" in b.sections:
        ms = policy_latency_ms(cfg)
        print(f"PPO action latency (state perception): {ms:.2f} ms median = {1e3 / ms:.0f} Hz (paper: 25 Hz)")
    if "perception" in b.sections:
        from nasra.perception.latency import print_latency

        print_latency(cfg)
    return 0


def bracketed(cfg: NasraConfig, b, measure) -> tuple[float, float, float]:
    """measure() -> frames/s, with the batched env's random-action rate (2 threads, the default) measured just
    before and just after it: (rate, mean of the two env rates, CPU steal during measure()). On a shared host the
    speed drifts by up to 2x over minutes (reports/README.md sessions 28-29), so a throughput is compared with
    the env rate beside it, not with one measured sections earlier."""
    before = batched_env_rate(cfg, b.num_envs, 2, b.env_steps)
    meter = StealMeter()
    rate = measure()
    steal = meter.share()
    return rate, 0.5 * (before + batched_env_rate(cfg, b.num_envs, 2, b.env_steps)), steal


def steal_note(steal: float) -> str:
    return f" (CPU steal {steal:.0%})" if np.isfinite(steal) else ""


def share(rate: float, env_rate: float) -> str:
    return f" = {100 * rate / env_rate:.0f} % of the batched env's {env_rate:.0f} frames/s measured around it"


def physics_table(cfg: NasraConfig) -> None:
    print(f"nasra bench: env vs raw physics, {cfg.cell.substeps} substeps of {cfg.cell.timestep * 1e3:.1f} ms per control step")
    print(f"{'seed':>4} {'part':<14} {'raw mj_step/s':>14} {'ceiling steps/s':>16} {'env steps/s':>12} {'overhead':>9}")
    rows = []
    for seed in range(6):
        r = env_vs_raw(cfg, seed=seed)
        rows.append(r)
        print(f"{seed:>4} {r['part']:<14} {r['raw_mj_step_per_s']:>14.0f} {r['physics_ceiling_env_steps_per_s']:>16.0f} {r['env_steps_per_s']:>12.0f} {r['env_overhead_pct']:>8.1f}%")
    total_raw = sum(1.0 / r["physics_ceiling_env_steps_per_s"] for r in rows)
    total_env = sum(1.0 / r["env_steps_per_s"] for r in rows)
    print(f"overall env overhead over raw physics: {100 * (total_env / total_raw - 1):.1f}%")
