"""Batched TorchRL env: one EnvBase with batch_size=[N] stepping N AssemblyTasks (N MjModel/MjData pairs)
on the shared task code. Threads step chunks of tasks in parallel: mj_step releases the GIL, so on 2 cores
two chunks overlap their physics. When a perception renders, each chunk always runs on its own thread, so a
task's GL context stays current in one thread (EGL refuses a context current in another thread). Otherwise
(perception=state) the tasks are cut into JOBS_PER_THREAD smaller chunks per thread on one shared pool: a part's
physics costs differ (a gear step about 1.8x a shaft's), and a fixed half of the tasks per thread leaves the
faster thread waiting for the slower (7.5 % over the ideal split on 32 random-action tasks)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from nasra.config import NasraConfig
from nasra.sim.parts import KINDS
from nasra.task.assembly import START_KINDS, AssemblyTask, action_scale
from nasra.task.assembly import action_dim as cfg_action_dim

STEP_INFO = ("success", "collision_force", "alpha", "held")  # written at every step
# written at each reset: start, the episode's START_KINDS index; start_depth, a reverse start's depth along its path
# (AssemblyTask.reverse_path_point), else 0; part_kind, the part's index in PART_KINDS
INFO_KEYS = (*STEP_INFO, "start", "start_depth", "part_kind")
PART_KINDS = tuple(KINDS)
JOBS_PER_THREAD = 4
REPLAY_BIN = 0.05  # reverse_replay=failing: the replayed depths' bins (share of the path; reverse_band's default width)


class BatchedAssemblyEnv(EnvBase):
    def __init__(self, cfg: NasraConfig, num_envs: int, threads: int = 1, seed: int = 0, joint_speed_scale: float = 1.0,
                 starts: dict[str, float] | None = None, balanced: bool = True, reverse_closing: float = 0.0):  # fmt: skip
        super().__init__(batch_size=torch.Size([num_envs]), device="cpu")
        self.cfg = cfg
        self.num_envs = num_envs
        # curricula: the fractions of episodes per start kind other than pick (config.start_fractions), in START_KINDS order
        starts = starts or {}
        unknown = set(starts) - set(START_KINDS[1:])
        if unknown:
            raise ValueError(f"starts: unknown start kinds {sorted(unknown)} (choose from {START_KINDS[1:]})")
        self.start_fractions = {k: starts.get(k, 0.0) for k in START_KINDS[1:]}
        self.reverse_frontier = self.reverse_band = 0.0  # the reverse starts' deepest depth and its band (set_reverse_frontier)
        self.replay_weights: np.ndarray | None = None  # per REPLAY_BIN bin from depth 0; None: the replay is uniform on [0, frontier]
        self.reverse_closing = reverse_closing  # the closing stage's span past depth 1 (AssemblyTask.reset's closing)
        self.scale = action_scale(cfg_action_dim(cfg), joint_speed_scale)
        self.tasks = [AssemblyTask(cfg) for _ in range(num_envs)]
        task = self.tasks[0]
        obs_dim, act_dim = task.layout.dim, task.n_action
        n = num_envs
        low = torch.tensor([-1.0] * 6 + [0.0] * (act_dim - 6)).expand(n, act_dim)
        self.action_spec = Bounded(low=low, high=torch.ones(n, act_dim), shape=(n, act_dim))
        self.observation_spec = Composite(
            observation=Unbounded(shape=(n, obs_dim)),
            **{k: Unbounded(shape=(n, 1)) for k in INFO_KEYS},
            shape=(n,),
        )
        self.reward_spec = Unbounded(shape=(n, 1))
        self.done_spec = Composite(
            done=Categorical(2, shape=(n, 1), dtype=torch.bool),
            terminated=Categorical(2, shape=(n, 1), dtype=torch.bool),
            truncated=Categorical(2, shape=(n, 1), dtype=torch.bool),
            shape=(n,),
        )
        self.obs = np.zeros((n, obs_dim), dtype=np.float32)
        self.info = np.zeros((n, len(INFO_KEYS)), dtype=np.float32)
        self.reward = np.zeros((n, 1), dtype=np.float32)
        self.term = np.zeros((n, 1), dtype=bool)
        self.trunc = np.zeros((n, 1), dtype=bool)
        self.threads = max(1, min(threads, n))
        # pinned: chunk i always on thread i (a rendering task's GL context); else any chunk on any thread
        self.pinned = self.threads > 1 and (not balanced or any(t.perception is not None for t in self.tasks))
        shared = self.threads > 1 and not self.pinned
        self.chunks = np.array_split(np.arange(n), min(n, self.threads * JOBS_PER_THREAD) if shared else self.threads)
        if self.pinned:
            self.pools = [ThreadPoolExecutor(1) for _ in self.chunks]
        else:
            self.pools = [ThreadPoolExecutor(self.threads)] if shared else []
        self._set_seed(seed)

    def _set_seed(self, seed: int | None) -> None:
        self.seed_rng = np.random.default_rng(seed)

    def _map(self, fn, idx_sets) -> None:
        """fn on each chunk's indices (idx_sets in chunk order): pinned, chunk i on thread i; else the threads take
        the next chunk as they finish one (balanced)."""
        if not self.pools:
            for idx in idx_sets:
                fn(idx)
        else:
            pools = self.pools if self.pinned else self.pools * len(idx_sets)
            for f in [pool.submit(fn, idx) for pool, idx in zip(pools, idx_sets, strict=True)]:
                f.result()

    def set_reverse_frontier(self, frontier: float, band: float, replay_weights: list[float] | None = None) -> None:
        """Where the next reverse starts are drawn (_draw_depths); nasra.rl.curriculum moves it during training."""
        self.reverse_frontier, self.reverse_band = float(frontier), float(band)
        self.replay_weights = None if replay_weights is None else np.asarray(replay_weights, dtype=float)

    def _reset_some(self, idx: np.ndarray, seeds: np.ndarray, starts: np.ndarray, depths: np.ndarray) -> None:
        for i, s, start, depth in zip(idx, seeds, starts, depths, strict=True):
            obs, _ = self.tasks[i].reset(int(s), start=str(start), depth=float(depth), closing=self.reverse_closing)
            self.obs[i] = obs
            self.info[i] = 0.0
            self.info[i, len(STEP_INFO) :] = (START_KINDS.index(start), depth, PART_KINDS.index(self.tasks[i].cell.part.kind))

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        if tensordict is not None and "_reset" in tensordict.keys():
            mask = tensordict["_reset"].reshape(-1).numpy()
        else:
            mask = np.ones(self.num_envs, dtype=bool)
        idx = np.flatnonzero(mask)
        seeds = self.seed_rng.integers(0, 2**31 - 1, size=idx.size)  # drawn in env order: deterministic
        starts = self._draw_starts(idx.size)
        depths = self._draw_depths(starts)
        by_chunk = [(idx[m], seeds[m], starts[m], depths[m]) for m in (np.isin(idx, c) for c in self.chunks)]
        self._map(lambda args: self._reset_some(*args), by_chunk)
        self.term[:] = False
        self.trunc[:] = False
        return self._out(reward=False)

    def _draw_starts(self, n: int) -> np.ndarray:
        """Each reset's start kind (AssemblyTask.reset): one uniform draw per reset against the curricula's
        cumulative fractions, the rest pick; no draw without a curriculum (the seeds stay those of older runs)."""
        fractions = self.start_fractions
        if sum(fractions.values()) <= 0:
            return np.full(n, "pick")
        u = self.seed_rng.random(n)
        edges = np.cumsum(list(fractions.values()))
        return np.array([*fractions, "pick"])[np.searchsorted(edges, u, side="right")]

    def _draw_depths(self, starts: np.ndarray) -> np.ndarray:
        """Each reverse start's depth: half of them on [0, frontier] (the stages already learned, replayed: uniform, or
        by replay_weights), half uniform on the band [frontier - band, frontier] (where the curriculum decides whether to
        advance); 0 for the other starts. No draw without reverse starts (the seeds stay those of older runs)."""
        depths = np.zeros(starts.size)
        rev = np.flatnonzero(starts == "reverse")
        if rev.size:
            f = self.reverse_frontier
            replayed = self.seed_rng.random(rev.size) < 0.5
            low = np.where(replayed, 0.0, max(0.0, f - self.reverse_band))
            depths[rev] = low + self.seed_rng.random(rev.size) * (f - low)
            if self.replay_weights is not None and replayed.any() and f > 0:
                depths[rev[replayed]] = self._weighted_replay(int(replayed.sum()), f, self.replay_weights)
        return depths

    def _weighted_replay(self, n: int, frontier: float, weights: np.ndarray) -> np.ndarray:
        """n depths on [0, frontier]: a REPLAY_BIN bin drawn by its weight times its width below the frontier, then
        uniform within it."""
        lo = np.arange(0.0, frontier - 1e-9, REPLAY_BIN)
        width = np.minimum(lo + REPLAY_BIN, frontier) - lo
        w = np.ones(lo.size)
        k = min(lo.size, weights.size)
        w[:k] = weights[:k]
        pick = self.seed_rng.choice(lo.size, size=n, p=w * width / (w * width).sum())
        return lo[pick] + self.seed_rng.random(n) * width[pick]

    def _step_some(self, idx: np.ndarray, actions: np.ndarray) -> None:
        for i in idx:
            task = self.tasks[i]
            obs, r, term, trunc, info = task.step(task.command_from_action(actions[i]))
            self.obs[i] = obs
            self.reward[i, 0] = r
            self.term[i, 0] = term
            self.trunc[i, 0] = trunc
            self.info[i, : len(STEP_INFO)] = (info["is_success"], info["collision_force"], info["stiffness"], info["held"])

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        actions = tensordict["action"].detach().numpy().astype(np.float64) * self.scale
        self._map(lambda idx: self._step_some(idx, actions), self.chunks)
        return self._out(reward=True)

    def _out(self, reward: bool) -> TensorDictBase:
        out = {
            "observation": torch.from_numpy(self.obs.copy()),
            "terminated": torch.from_numpy(self.term.copy()),
            "truncated": torch.from_numpy(self.trunc.copy()),
            "done": torch.from_numpy(self.term | self.trunc),
        }
        info = torch.from_numpy(self.info.copy())
        for j, k in enumerate(INFO_KEYS):
            out[k] = info[:, j : j + 1]
        if reward:
            out["reward"] = torch.from_numpy(self.reward.copy())
        return TensorDict(out, batch_size=self.batch_size)

    def close(self, **kwargs) -> None:
        for pool in self.pools:
            pool.shutdown()
        self.pools = []
        for task in self.tasks:
            task.close()
        super().close(**kwargs)
