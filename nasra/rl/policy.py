"""`controller=ppo` for evaluation: a trained actor with its frozen observation normalization."""

from __future__ import annotations

import multiprocessing as mp
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.envs.transforms import ObservationNorm
from torchrl.envs.utils import ExplorationType, set_exploration_type

from nasra.control.hybrid import Command
from nasra.rl import checkpoint
from nasra.rl.checkpoint import load_or_explain, policy_part  # `checkpoint` is also a constructor argument below
from nasra.rl.models import make_actor
from nasra.task.assembly import action_scale

SHIPPED = Path(__file__).resolve().parents[2] / "reports" / "policy" / "policy.pt"
TRAIN_RUNS = Path("runs") / "train"


def shipped_policy(name: str) -> Path:
    """The committed policy of a controller: reports/policy/policy.pt (NASRA), reports/policy/<name>.pt (extras)."""
    return SHIPPED if name == "ppo" else SHIPPED.with_name(f"{name}.pt")


def _trained_as(run_dir: Path) -> str:
    """The controller name a training run dir was made with (its config.yaml)."""
    from omegaconf import OmegaConf

    try:
        return str(OmegaConf.load(run_dir / "config.yaml").controller.name)
    except Exception:  # noqa: BLE001 - an unreadable run dir is simply not a match
        return ""


def resolve_checkpoint(spec: str | None, name: str = "ppo") -> Path:
    """A checkpoint file, a training run dir, an MLflow run id; default: the latest finished local
    training run of this controller (by name), else its shipped policy."""
    from nasra.cli import UserError
    from nasra.rl.train import DONE_MARKER

    if spec:
        p = Path(spec)
        if p.is_file():
            return p
        if p.is_dir():
            for name in (checkpoint.FINAL, checkpoint.LAST):
                if (p / "checkpoints" / name).is_file():
                    return p / "checkpoints" / name
            raise UserError(f"controller.checkpoint={spec}: no checkpoints/final.pt or last.pt in that run dir")
        if len(spec) == 32 and all(c in "0123456789abcdef" for c in spec):
            return _from_mlflow(spec)
        raise UserError(f"controller.checkpoint={spec}: not a file, a run dir or an MLflow run id")
    finished = [d for d in TRAIN_RUNS.glob("*") if (d / DONE_MARKER).exists() and _trained_as(d) == name]
    if finished:
        return max(finished, key=lambda d: (d / DONE_MARKER).stat().st_mtime) / "checkpoints" / checkpoint.FINAL
    if shipped_policy(name).is_file():
        return shipped_policy(name)
    raise UserError(f"no {name} checkpoint: train one (nasra train controller={name}) or pass controller.checkpoint=<path|run dir|MLflow run id>")


def _from_mlflow(run_id: str) -> Path:
    import mlflow

    from nasra.cli import UserError

    try:
        return Path(mlflow.artifacts.download_artifacts(run_id=run_id, artifact_path=f"checkpoints/{checkpoint.FINAL}"))
    except Exception as e:  # noqa: BLE001 - MLflow raises many kinds; the user needs one line
        raise UserError(f"controller.checkpoint={run_id}: cannot fetch checkpoints/{checkpoint.FINAL} from MLflow ({type(e).__name__})") from None


class PPOController:
    def __init__(self, name: str = "ppo", checkpoint: str | None = None, deterministic: bool = True):
        from nasra.cli import UserError

        self.name = name
        self.source = resolve_checkpoint(checkpoint, name)
        if mp.parent_process() is None:  # not again in each eval worker
            print(f"nasra: {name} checkpoint {self.source}")
        try:
            state = load_or_explain(self.source)
        except ValueError as e:
            raise UserError(f"cannot read PPO checkpoint {e}") from None
        self.policy_state = policy_part(state)  # the weights as loaded here (evaluate.freeze_policy hands them to its workers)
        self._build(state, deterministic)

    @classmethod
    def from_state(cls, state: dict[str, Any], deterministic: bool = True) -> PPOController:
        self = cls.__new__(cls)
        self.name = "ppo"
        self._build(state, deterministic)
        return self

    def _build(self, state: dict[str, Any], deterministic: bool) -> None:
        self.train_run = state.get("mlflow_run_id")  # the training run it came from (evals tag it)
        latent = tuple(state.get("latent_shape") or ()) or None
        self.actor = make_actor(state["obs_dim"], state["act_dim"], state["hidden"], state["init_log_std"], bool(state.get("state_scale", False)), latent)
        self.actor.load_state_dict(state["actor"])
        self.actor.eval()
        self.norm = ObservationNorm(loc=state["obs_loc"], scale=state["obs_scale"], in_keys=["observation"], standard_normal=True)
        self.obs_dim = state["obs_dim"]
        self.trained_with = {k: state.get(k, checkpoint.BEFORE_RECORDED[k]) for k in checkpoint.TRAINED_WITH}
        self.scale = action_scale(state["act_dim"], state.get("joint_speed_scale", 1.0))
        self.deterministic = deterministic

    def reset(self, task, obs: np.ndarray) -> None:
        from nasra.cli import UserError

        ours = checkpoint.trained_with(task.cfg)
        differ = " ".join(f"{'.'.join(checkpoint.TRAINED_WITH[k])}={v}" for k, v in self.trained_with.items() if ours[k] != v)
        if differ:
            raise UserError(f"this policy was trained with {differ}: evaluate it with the same (add: {differ})")
        if obs.shape[0] != self.obs_dim:
            raise UserError(
                f"PPO checkpoint expects {self.obs_dim}-D observations, the task gives {obs.shape[0]}"
                " (evaluate with the perception it was trained with: its .yaml)"
            )
        self.task = task
        if not self.deterministic:
            torch.manual_seed(task.seed)

    def action(self, obs: np.ndarray) -> np.ndarray:
        """The actor's action in its own units (joints in [-1, 1] before joint_speed_scale, alpha in [0, 1])."""
        mode = ExplorationType.DETERMINISTIC if self.deterministic else ExplorationType.RANDOM
        with torch.no_grad(), set_exploration_type(mode):
            td = self.norm(TensorDict(observation=torch.as_tensor(obs, dtype=torch.float32)))
            return self.actor(td)["action"].reshape(-1).numpy()

    def act(self, obs: np.ndarray, info: dict) -> Command:
        return self.task.command_from_action(self.action(obs) * self.scale)


class EnsembleController:
    """`controller=bc_ensemble`: the mean of several policies' actions, each after its own observation normalization
    (e.g. the final clones of independent `scripts/bc_pipeline.sh` replicates). One clone's rare deviation from its
    demonstrator is outvoted where the others do not share it."""

    def __init__(self, name: str = "bc_ensemble", checkpoints: list[str] | None = None, deterministic: bool = True):
        from nasra.cli import UserError

        checkpoints = list(checkpoints or [])
        if len(checkpoints) < 2:
            raise UserError("controller.checkpoints: an ensemble needs two or more policies, e.g. controller.checkpoints=[a.pt,b.pt]")
        self.name = name
        self.members = [PPOController(name, c, deterministic) for c in checkpoints]
        first = self.members[0]
        for path, m in zip(checkpoints[1:], self.members[1:], strict=True):
            if (m.obs_dim, m.trained_with, tuple(m.scale)) != (first.obs_dim, first.trained_with, tuple(first.scale)):
                raise UserError(f"controller.checkpoints: {path} was trained with other observations, settings or joint speed than {checkpoints[0]}")
        self.scale = first.scale
        self.train_run = None  # several training runs: none is tagged

    def reset(self, task, obs: np.ndarray) -> None:
        for m in self.members:
            m.reset(task, obs)
        self.task = task

    def action(self, obs: np.ndarray) -> np.ndarray:
        return np.mean([m.action(obs) for m in self.members], axis=0)

    def act(self, obs: np.ndarray, info: dict) -> Command:
        return self.task.command_from_action(self.action(obs) * self.scale)
