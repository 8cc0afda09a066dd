"""Collection frames/s of the PPO actor in 4096-frame batches (session 34, reports/README.md): TorchRL's local
Collector on one batched env of 32 envs x 2 threads against its MultiSyncCollector of 2 processes x 16 envs x 1
thread (collector=processes: each process runs its own inference). Interleaved rounds, one warm-up batch each.
With a policy file, both collect with that trained actor and its fixed observation normalization (a policy that
holds parts makes contact-rich, costlier physics steps than a fresh one).

    python scripts/collector_probe.py [batches=3] [rounds=2] [policy.pt]
"""

import dataclasses
import functools
import sys
import time

import torch
from torchrl.collectors import Collector, MultiSyncCollector

from nasra.cli import compose_config
from nasra.config import train_hparams
from nasra.rl.models import make_actor
from nasra.rl.train import init_policy_state, make_env
from nasra.task.assembly import action_dim, obs_layout


def worker_env(cfg, hp, seed: int):
    torch.set_num_threads(1)
    return make_env(cfg, hp, seed)


def timed(collector, batches: int) -> int:
    it = iter(collector)
    next(it)  # warm-up batch
    t0, n = time.perf_counter(), 0
    for _ in range(batches):
        n += next(it).numel()
    frames_per_s = round(n / (time.perf_counter() - t0))
    collector.shutdown()
    return frames_per_s


if __name__ == "__main__":
    torch.set_num_threads(1)
    policy = sys.argv[3] if len(sys.argv) > 3 else None
    trained = ["controller.hparams.init=policy", f"controller.hparams.init_policy={policy}"] if policy else []
    cfg = compose_config("train", ["controller=ppo", "collector=local", *trained])
    hp = train_hparams(cfg)
    actor = make_actor(obs_layout(cfg).dim, action_dim(cfg), hp.hidden, hp.init_log_std)
    if policy:
        actor.load_state_dict(init_policy_state(cfg, hp)["actor"])
    with torch.no_grad():
        actor(make_env(cfg, hp, 0).reset())
    half = dataclasses.replace(hp, num_envs=16, env_threads=1)
    batches = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    for r in range(int(sys.argv[2]) if len(sys.argv) > 2 else 2):
        local = timed(Collector(make_env(cfg, hp, r), actor, frames_per_batch=4096, total_frames=-1), batches)
        makers = [functools.partial(worker_env, cfg, half, 1000 * r + i) for i in range(2)]
        multi = timed(MultiSyncCollector(makers, actor, frames_per_batch=4096, total_frames=-1, cat_results="stack"), batches)
        print(r, {"local_32x2thr": local, "processes_2x16x1thr": multi}, flush=True)
