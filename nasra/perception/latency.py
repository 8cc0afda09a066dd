"""`nasra bench bench.sections=[perception]`: per-step latency of render + perceive/encode + policy, for
each perception kind at its resolution, against the paper's 25 Hz (40 ms a step)."""

from __future__ import annotations

import copy

from nasra.bench import median_ms
from nasra.config import NasraConfig

CASES = (("state", 0, 0), ("pointcloud", 320, 240), ("pointcloud", 160, 120), ("resnet50", 224, 224), ("cnn", 64, 64))


def perception_latency(cfg: NasraConfig, calls: int = 20) -> list[dict]:
    """One row per case: observe (render + estimate or encode, plus the proprioception) and the PPO
    actor on that observation (with its fusion layer, and for cnn its CNN), median ms. resnet50 runs from a
    random init (the cost is the same)."""
    import torch
    from tensordict import TensorDict

    from nasra.perception import latent_shape
    from nasra.rl.models import make_actor
    from nasra.task.assembly import AssemblyTask

    rows = []
    for kind, w, h in CASES:
        c = copy.deepcopy(cfg)
        c.perception.kind, c.perception.pretrained = kind, False
        if w:
            c.perception.width, c.perception.height = w, h
        task = AssemblyTask(c)
        obs, _ = task.reset(0)
        actor = make_actor(task.layout.dim, task.n_action, [256, 256], -1.0, latent=latent_shape(c))
        td = TensorDict({"observation": torch.as_tensor(obs)[None]}, batch_size=[1])

        def policy(actor=actor, td=td):
            with torch.inference_mode():
                actor(td.clone())

        observe_ms, policy_ms = median_ms(task._observe, calls), median_ms(policy, calls)
        task.close()
        size = f"{w}x{h}" if w else "-"
        rows.append({"kind": kind, "size": size, "observe_ms": observe_ms, "policy_ms": policy_ms, "total_ms": observe_ms + policy_ms})
    return rows


def print_latency(cfg: NasraConfig) -> None:
    import torch

    torch.set_num_threads(1)  # as in an eval worker (one per core)
    print("per-step perception latency, 1 torch thread; the paper's 25 Hz allows 40 ms")
    print(f"{'perception':<11} {'image':>8} {'observe ms':>11} {'policy ms':>10} {'total ms':>9} {'rate Hz':>8}")
    for r in perception_latency(cfg):
        print(f"{r['kind']:<11} {r['size']:>8} {r['observe_ms']:>11.1f} {r['policy_ms']:>10.2f} {r['total_ms']:>9.1f} {1e3 / r['total_ms']:>8.0f}")
