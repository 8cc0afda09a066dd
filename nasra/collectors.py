"""Where `nasra train` collects its frames: `controller.hparams.collector` (conf/collector/).

- `local`: TorchRL's `Collector` on the one batched env of the training process (the default until session 34).
- `processes` (the default): TorchRL's multi-process collector, `Collector(backend="process")` (a `MultiSyncCollector`): the
  num_envs envs split over `num_collectors` local processes, each a TorchRL Collector with its own copy of the
  actor and `env_threads` threads. Each process runs its own inference and step bookkeeping while the other steps
  physics, and they meet once a batch instead of once a step: on the 2-core host, 2 x 16 envs x 1 thread collected
  570-584 frames/s where the local Collector's 32 envs x 2 threads collected 417-439 (session 34).
- `ray`: TorchRL's own distributed collector, `Collector(backend="ray")` = `torchrl.collectors.distributed.
  RayCollector`: `num_collectors` remote TorchRL Collectors (Ray actors, `cpus_per_collector` CPUs each) on
  a Ray cluster, each stepping its own batched env of `num_envs` envs, in sync: every batch holds
  frames_per_batch / num_collectors frames from each, collected with the weights of the latest update
  (pushed before each batch), so PPO stays on-policy. The training process keeps its own env for the
  periodic evaluation and the checkpoints' observation normalization: after every batch the remote
  normalizers are averaged into it (equal counts: the exact merge of their running moments) and, with
  more than one collector, sent back, so all of them normalize alike. `processes` does the same.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

from torchrl.collectors import Collector
from torchrl.weight_update import SharedMemWeightSyncScheme

from nasra.config import NasraConfig, TrainConfig


def make_collector(cfg: NasraConfig, hp: TrainConfig, env, actor, seed: int, **kwargs: Any):
    """The collector of `nasra train`: kwargs are Collector's (frames_per_batch, total_frames, ...)."""
    if hp.collector.kind == "local":
        # no auto-registered transforms (here and in every worker's collector): the actor is not recurrent, and torchrl
        # 0.16 would otherwise append an InitTracker to the env (an extra "is_init" entry in every frame)
        return Collector(env, actor, auto_register_policy_transforms=False, **kwargs)
    return WorkerCollection(cfg, hp, env, actor, seed, **kwargs)


def vecnorm(env):
    """The training env's VecNormV2, None for a fixed normalization (nasra.rl.train.vecnorm_of; imported here,
    train imports this module)."""
    from nasra.rl.train import vecnorm_of

    return vecnorm_of(env)


class RemoteCollector(Collector):
    """TorchRL's Collector as a Ray actor or a worker process: a one-line repr (Ray prefixes every log line of an actor with
    it and RayCollector prints it once per actor; the Collector's own repr is a screenful), and access
    to its env's observation normalizer."""

    def __repr__(self) -> str:
        return f"nasra-collector-{getattr(self, 'worker_idx', '?')}"

    def print_remote_collector_info(self):
        print(f"{self!r}: {self.env.batch_size.numel()} envs")

    def norm_state(self) -> dict:
        from nasra.rl.train import norm_state

        return norm_state(self.env)

    def set_norm_state(self, state: dict, freeze: bool = False) -> None:
        vn = vecnorm(self.env)
        vn.set_extra_state(state)
        if freeze:
            vn.freeze()

    def set_reverse_frontier(self, frontier: float, band: float, replay_weights: list[float] | None = None) -> None:
        self.env.base_env.set_reverse_frontier(frontier, band, replay_weights)


def _remote_env(cfg: NasraConfig, hp: TrainConfig, seed: int):
    """Runs in a Ray actor or a worker process: one batched env, seeded, with the training process's settings."""
    import torch

    from nasra.rl.train import make_env

    torch.manual_seed(seed)
    torch.set_num_threads(1)  # the physics threads take the cores; the MLP is small
    return make_env(cfg, hp, seed)


class WorkerCollection:
    """TorchRL's RayCollector (collector=ray) or multi-process collector (collector=processes) behind the local
    Collector's interface (iterate, shutdown), with the training process's normalizer kept as their merge."""

    def __init__(self, cfg: NasraConfig, hp: TrainConfig, env, actor, seed: int, **kwargs: Any):
        c = hp.collector
        self.env = env
        if c.kind == "ray":
            have = _ray_cpus(c)
            options = {"remote_configs": {"num_cpus": c.cpus_per_collector, "num_gpus": 0}, "collector_class": RemoteCollector,
                       "ray_init_config": {"address": c.address}, "update_after_each_batch": True,
                       "collector_kwargs": {"auto_register_policy_transforms": False}}  # fmt: skip
            part, started = hp, f"collector=ray: {c.num_collectors} remote collectors x {hp.num_envs} envs on {have:g} cluster CPUs"
        else:  # sync: each batch is collected with the latest weights; the main process keeps 1 torch thread
            # atomic=False (in-place shared weights, torchrl 0.15's behaviour, named so that 0.16's default does not change it):
            # a sync collector's workers are idle while the update runs, so no batch mixes two weight versions
            options = {"collector_class": RemoteCollector, "update_at_each_batch": True, "cat_results": "stack", "num_threads": 1,
                       "weight_sync_schemes": {"policy": SharedMemWeightSyncScheme(atomic=False)},
                       "auto_register_policy_transforms": False}  # fmt: skip
            part = dataclasses.replace(hp, num_envs=hp.num_envs // c.num_collectors, env_threads=c.env_threads or hp.env_threads)
            started = f"collector=processes: {c.num_collectors} processes x {part.num_envs} envs x {part.env_threads} env thread(s)"
        makers = [functools.partial(_remote_env, cfg, part, seed + 1_000_003 * i) for i in range(c.num_collectors)]
        self.n = c.num_collectors
        self.collector = Collector(makers, actor, backend="ray" if c.kind == "ray" else "process", num_collectors=self.n, sync=True,
                                   backend_options=options, **kwargs)  # fmt: skip
        try:
            self._start(started)
        except BaseException:
            self.collector.shutdown()  # or its processes outlive the error
            raise

    def _start(self, started: str) -> None:
        self.collector.update_policy_weights_()  # the first sync (then before every batch)
        print(started)
        vn = vecnorm(self.env)
        self.frozen = vn is None or bool(vn.frozen)  # init=bc or init_policy: the warm-started actor's input scaling stays
        if vn is not None:
            self._push(vn.get_extra_state(), freeze=self.frozen)

    def _push(self, state: dict, freeze: bool = False) -> None:
        self.collector.map_fn("set_norm_state", list_of_args=[(state, freeze)] * self.n)

    def _pull(self) -> None:
        """Average the remote normalizers (equal counts: the exact merge of their running moments) into the
        local one and, with several collectors, send the average back."""
        import torch

        states = self.collector.map_fn("norm_state")
        if not states or not states[0]:
            return
        merged = {k: torch.stack([torch.as_tensor(s[k]) for s in states]).double().mean(0).to(torch.as_tensor(states[0][k]).dtype) for k in states[0]}
        vecnorm(self.env).set_extra_state(merged)
        if len(states) > 1:
            self._push(merged)

    def set_reverse_frontier(self, frontier: float, band: float, replay_weights: list[float] | None = None) -> None:
        """The reverse curriculum's frontier (and replay weights) into every worker's env (nasra.rl.curriculum), between two batches."""
        self.collector.map_fn("set_reverse_frontier", list_of_args=[(frontier, band, replay_weights)] * self.n)

    def __iter__(self):
        for data in self.collector:
            if not self.frozen:
                self._pull()
            # [collectors, envs, time] -> [collectors * envs, time]: the local Collector's layout
            yield data.reshape(-1, data.shape[-1]) if data.ndim > 2 else data

    def shutdown(self) -> None:
        self.collector.shutdown()


def _ray_cpus(c) -> float:
    """Connect to the Ray cluster of collector=ray; its CPUs, after checking they hold the collectors."""
    from nasra.cli import UserError
    from nasra.sweep import connect_ray

    connect_ray({"address": c.address}, "collector=ray")
    import ray

    have = float(ray.cluster_resources().get("CPU", 0.0))
    need = c.num_collectors * c.cpus_per_collector
    if need > have:
        raise UserError(
            f"collector=ray: {c.num_collectors} collectors x {c.cpus_per_collector:g} CPUs need {need:g} CPUs, the Ray cluster has "
            f"{have:g} (lower controller.hparams.collector.num_collectors or cpus_per_collector, or add nodes)"
        )
    return have
