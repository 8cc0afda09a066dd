"""Why a TorchRL ParallelEnv of 2 batched envs ran slower than 1 thread (session 34, reports/README.md).

Interleaved rounds, 32 envs, random actions: 1 process on 1 and on 2 threads, then a ParallelEnv of 2 x 16 envs
with shared buffers (TorchRL's default: the parent spin-polls the workers' done flags in Python) and with
use_buffers=False (the data goes through the pipes; the parent blocks in select). Prints frames/s and the
parent's CPU time as a share of the wall time.

    python scripts/parallel_env_probe.py [steps=100] [rounds=2]
"""

import functools
import sys
import time

import torch
from torchrl.envs import ParallelEnv

from nasra.cli import compose_config
from nasra.envs.torchrl_env import BatchedAssemblyEnv


def rate(env, steps: int) -> tuple[int, float]:
    """(frames/s, the parent's CPU share) over `steps` batched steps after one warm-up step."""
    td = env.reset()
    td = env.step_and_maybe_reset(env.rand_action(td))[1]
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        td = env.step_and_maybe_reset(env.rand_action(td))[1]
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    env.close()
    return round(steps * env.batch_size.numel() / wall), round(cpu / wall, 2)


def parallel(cfg, buffers: bool) -> ParallelEnv:
    make = [functools.partial(BatchedAssemblyEnv, cfg, 16, threads=1, seed=7919 * w) for w in range(2)]
    return ParallelEnv(2, make, mp_start_method="spawn", use_buffers=buffers)


if __name__ == "__main__":
    torch.set_num_threads(1)
    cfg = compose_config("sim", [])
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    variants = {
        "1proc_1thr": lambda: BatchedAssemblyEnv(cfg, 32, threads=1, seed=0),
        "1proc_2thr": lambda: BatchedAssemblyEnv(cfg, 32, threads=2, seed=0),
        "penv_buffers": lambda: parallel(cfg, True),
        "penv_pipes": lambda: parallel(cfg, False),
    }
    for r in range(int(sys.argv[2]) if len(sys.argv) > 2 else 2):
        print(r, {k: rate(make(), steps) for k, make in variants.items()}, flush=True)
