"""The reverse curriculum (controller.hparams.reverse_starts; Florensa et al. 2017, "Reverse Curriculum Generation for
Reinforcement Learning"): training episodes that start with the part held on a path from its seat back to its pick pose
(AssemblyTask.reverse_path_point, depth 0 at the seat, 1 at the pick pose), first at the seat, where opening the hand
seats it, then deeper as the deepest starts succeed. The frontier moves on by reverse_step each time reverse_window
episodes started in its band [frontier - reverse_band, frontier] succeed at reverse_advance_at or more; it never moves
back. The batched env draws the depths (BatchedAssemblyEnv._draw_depths); this decides where its frontier is."""

from __future__ import annotations

from dataclasses import asdict, dataclass

from tensordict import TensorDict

from nasra.config import TrainConfig
from nasra.task.assembly import START_KINDS

REVERSE = START_KINDS.index("reverse")


@dataclass
class ReverseCurriculum:
    step: float
    band: float
    advance_at: float
    window: int
    frontier: float = 0.0
    band_episodes: int = 0  # since the last decision
    band_successes: int = 0

    @classmethod
    def of(cls, hp: TrainConfig) -> ReverseCurriculum:
        return cls(hp.reverse_step, hp.reverse_band, hp.reverse_advance_at, hp.reverse_window)

    def update(self, data: TensorDict) -> dict[str, float]:
        """Count the batch's finished reverse episodes that started in the band; decide once a window is full (the
        episodes past it count toward the next). Returns the metrics to log."""
        nxt = data["next"]
        done = nxt["done"].squeeze(-1)
        start, depth, success = (nxt[k].squeeze(-1)[done] for k in ("start", "start_depth", "success"))
        in_band = (start == REVERSE) & (depth >= self.frontier - self.band - 1e-6)
        self.band_episodes += int(in_band.sum())
        self.band_successes += int((success[in_band] > 0.5).sum())
        out = {}
        if self.band_episodes >= self.window:
            rate = self.band_successes / self.band_episodes
            out["train/reverse_band_success"] = rate
            if rate >= self.advance_at and self.frontier < 1.0:
                self.frontier = min(1.0, self.frontier + self.step)
            self.band_episodes = self.band_successes = 0
        out["train/reverse_frontier"] = self.frontier
        if (start == REVERSE).any():
            out["train/reverse_depth_mean"] = float(depth[start == REVERSE].mean())
        return out

    def state_dict(self) -> dict[str, float | int]:
        return asdict(self)

    def load_state_dict(self, state: dict) -> None:
        self.frontier = float(state["frontier"])
        self.band_episodes, self.band_successes = int(state["band_episodes"]), int(state["band_successes"])


def share_frontier(curriculum: ReverseCurriculum, collector, env) -> None:
    """Put the frontier into every env that draws training starts: the training process's own (collector=local) and the
    workers' (collector=processes, ray: nasra.collectors.WorkerCollection)."""
    from nasra.collectors import WorkerCollection

    env.base_env.set_reverse_frontier(curriculum.frontier, curriculum.band)
    if isinstance(collector, WorkerCollection):
        collector.set_reverse_frontier(curriculum.frontier, curriculum.band)

