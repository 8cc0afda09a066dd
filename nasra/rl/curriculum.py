"""The reverse curriculum (controller.hparams.reverse_starts; Florensa et al. 2017, "Reverse Curriculum Generation for
Reinforcement Learning"): training episodes that start with the part held on a path from its seat back to its pick pose
(AssemblyTask.reverse_path_point, depth 0 at the seat, 1 at the pick pose; with reverse_end=pick on to depth 2, the hand
open on the way back to the pick start), first at the seat, where opening the hand seats it, then deeper as the deepest
starts succeed. The frontier moves on by reverse_step each time a window of
reverse_window episodes started in its band [frontier - reverse_band, frontier] succeeds at reverse_advance_at or more;
it never moves back. Half the reverse starts are drawn in the band, half replay [0, frontier]: uniformly
(reverse_replay=uniform), or (failing) each REPLAY_BIN-wide bin in proportion to its recent failure rate, at least
REPLAY_FLOOR, so that the replay goes where the policy still fails (Florensa et al. keep the starts of middling success
and drop the mastered ones). reverse_gate per_kind (the default) takes the worst part kind's band success, each kind with at
least KIND_MIN_SHARE of the window: pooled over the kinds, a frontier moves on while one kind (session 39: the gear, whose
bore must be lowered around its pin before the hand opens) fails everywhere past some depth. The batched env draws the
depths (BatchedAssemblyEnv._draw_depths); this decides where its frontier is."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from tensordict import TensorDict

from nasra.config import REVERSE_ENDS, TrainConfig
from nasra.envs.torchrl_env import PART_KINDS, REPLAY_BIN
from nasra.task.assembly import START_KINDS

REVERSE = START_KINDS.index("reverse")
KIND_MIN_SHARE = 1 / 8  # per_kind: a kind decides once it has this share of the window's episodes
REPLAY_DECAY = 0.98  # failing: each batch keeps this share of a bin's tally (~50 batches' memory)
REPLAY_FLOOR = 0.1  # failing: a mastered bin's weight, beside 1 for one that always fails: the learned stages stay rehearsed


@dataclass
class ReverseCurriculum:
    step: float
    band: float
    advance_at: float
    window: int
    gate: str = "per_kind"
    end: float = 1.0  # the deepest frontier: 1, the in-hand start; 2, past it with the hand open to the pick start (reverse_end)
    replay: str = "uniform"  # reverse_replay: uniform, or failing (replay_weights)
    frontier: float = 0.0
    counts: dict[str, list[int]] = field(default_factory=dict)  # part kind -> [band episodes, successes] since the last decision
    replay_tally: list[list[float]] = field(default_factory=list)  # failing: depth bin -> [episodes, successes], decayed

    @classmethod
    def of(cls, hp: TrainConfig) -> ReverseCurriculum:
        end = REVERSE_ENDS[hp.reverse_end]
        return cls(hp.reverse_step, hp.reverse_band, hp.reverse_advance_at, hp.reverse_window, hp.reverse_gate, end, hp.reverse_replay)

    def replay_weights(self) -> list[float] | None:
        """failing: each depth bin's draw weight for the replayed half, max(REPLAY_FLOOR, its failure rate); 1 for a bin
        not yet seen. None for uniform replay."""
        if self.replay == "uniform":
            return None
        return [1.0 if n <= 0 else max(REPLAY_FLOOR, 1.0 - s / n) for n, s in self.replay_tally]

    def _tally_replay(self, depth, success) -> None:
        bins = math.ceil(self.end / REPLAY_BIN - 1e-9)
        if not self.replay_tally:
            self.replay_tally = [[0.0, 0.0] for _ in range(bins)]
        for tally in self.replay_tally:
            tally[0] *= REPLAY_DECAY
            tally[1] *= REPLAY_DECAY
        for d, ok in zip(depth.tolist(), (success > 0.5).tolist(), strict=True):
            tally = self.replay_tally[min(int(d / REPLAY_BIN), bins - 1)]
            tally[0] += 1
            tally[1] += ok

    def update(self, data: TensorDict) -> dict[str, float]:
        """Count the batch's finished reverse episodes that started in the band, by part kind; decide once the window is
        full (and, per_kind, each kind seen holds its share). Returns the metrics to log."""
        nxt = data["next"]
        done = nxt["done"].squeeze(-1)
        start, depth, success, kind = (nxt[k].squeeze(-1)[done] for k in ("start", "start_depth", "success", "part_kind"))
        in_band = (start == REVERSE) & (depth >= self.frontier - self.band - 1e-6)
        for k in kind[in_band].unique().tolist():
            mine = in_band & (kind == k)
            tally = self.counts.setdefault(PART_KINDS[int(k)], [0, 0])
            tally[0] += int(mine.sum())
            tally[1] += int((success[mine] > 0.5).sum())
        out = {}
        if self.replay != "uniform":
            self._tally_replay(depth[start == REVERSE], success[start == REVERSE])
        if (start == REVERSE).any():
            out["train/reverse_depth_mean"] = float(depth[start == REVERSE].mean())
        total = sum(n for n, _ in self.counts.values())
        full = total >= self.window and (self.gate == "pooled" or min(n for n, _ in self.counts.values()) >= KIND_MIN_SHARE * self.window)
        if full:
            rates = {k: s / n for k, (n, s) in self.counts.items()}
            rate = min(rates.values()) if self.gate == "per_kind" else sum(s for _, s in self.counts.values()) / total
            out |= {"train/reverse_band_success": rate} | {f"train/reverse_band_success_{k}": r for k, r in rates.items()}
            if rate >= self.advance_at:
                self.frontier = min(self.end, self.frontier + self.step)
            self.counts = {}
        return out | {"train/reverse_frontier": self.frontier}

    def state_dict(self) -> dict:
        return {"frontier": self.frontier, "counts": {k: list(v) for k, v in self.counts.items()}, "replay_tally": [list(t) for t in self.replay_tally]}

    def load_state_dict(self, state: dict) -> None:
        self.frontier = min(self.end, float(state["frontier"]))  # a fork's (fork_checkpoint.py) past this run's reverse_end: its end
        self.counts = {k: [int(n), int(s)] for k, (n, s) in state.get("counts", {}).items()}
        self.replay_tally = [[float(n), float(s)] for n, s in state.get("replay_tally", [])]  # none before session 46: a fresh tally


def share_frontier(curriculum: ReverseCurriculum, collector, env) -> None:
    """Put the frontier (and failing's replay weights) into every env that draws training starts: the training process's
    own (collector=local) and the workers' (collector=processes, ray: nasra.collectors.WorkerCollection)."""
    from nasra.collectors import WorkerCollection

    args = (curriculum.frontier, curriculum.band, curriculum.replay_weights())
    env.base_env.set_reverse_frontier(*args)
    if isinstance(collector, WorkerCollection):
        collector.set_reverse_frontier(*args)
