"""SAC's learner (TorchRL's sac example pieces): twin Q networks with target copies (SACLoss),
automatic entropy tuning toward -|A|, a replay buffer, and `updates_per_frame` gradient steps per
collected frame. The observation statistics freeze once the random warm-up frames are in, so stored
(normalized) observations stay comparable."""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.objectives import SACLoss, SoftUpdate

from nasra.config import SACConfig
from nasra.rl.models import make_qvalue


class SACLearner:
    def __init__(self, hp: SACConfig, actor, obs_dim: int, act_dim: int, example: TensorDict, vecnorm, latent: tuple[int, ...] | None = None):
        self.hp, self.vecnorm = hp, vecnorm
        self.qvalue = make_qvalue(obs_dim, act_dim, hp.hidden, latent)
        with torch.no_grad():
            self.qvalue(actor(example.clone()))
        self.loss_fn = SACLoss(actor, self.qvalue, num_qvalue_nets=2, loss_function="l2", alpha_init=hp.alpha_init,
                               target_entropy=-float(act_dim), delay_qvalue=True)  # fmt: skip
        self.loss_fn.make_value_estimator(gamma=hp.gamma)
        self.target = SoftUpdate(self.loss_fn, tau=hp.tau)
        self.optim_actor = torch.optim.Adam(self.loss_fn.actor_network_params.flatten_keys().values(), lr=hp.lr)
        self.optim_q = torch.optim.Adam(self.loss_fn.qvalue_network_params.flatten_keys().values(), lr=hp.lr)
        self.optim_alpha = torch.optim.Adam([self.loss_fn.log_alpha], lr=hp.lr)
        self.optims = (self.optim_actor, self.optim_q, self.optim_alpha)
        self.buffer = TensorDictReplayBuffer(storage=LazyTensorStorage(hp.buffer_size), batch_size=hp.batch_size)
        self.frames = 0
        self.updates_owed = 0.0
        warmup = min(hp.init_random_frames, hp.total_frames // 10)  # short runs (debug=smoke) update too
        self.warmup = -(-warmup // hp.frames_per_batch) * hp.frames_per_batch  # whole collector batches
        self.collector_kwargs = {"init_random_frames": self.warmup}

    def state_dict(self) -> dict[str, Any]:
        """Networks, targets, temperature and optimizers; the replay buffer is not kept (a resume refills it)."""
        return {"sac_loss": self.loss_fn.state_dict(), "optim_actor": self.optim_actor.state_dict(),
                "optim_q": self.optim_q.state_dict(), "optim_alpha": self.optim_alpha.state_dict(), "sac_frames": self.frames}  # fmt: skip

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.loss_fn.load_state_dict(state["sac_loss"])
        self.optim_actor.load_state_dict(state["optim_actor"])
        self.optim_q.load_state_dict(state["optim_q"])
        self.optim_alpha.load_state_dict(state["optim_alpha"])
        self.frames = int(state["sac_frames"])

    def update(self, data: TensorDict, critic_only: bool = False) -> dict[str, float]:
        hp = self.hp
        self.buffer.extend(data.reshape(-1).exclude("loc", "scale", "sample_log_prob", "action_log_prob"))
        self.frames += data.numel()
        if self.frames < self.warmup:
            return {}
        if self.vecnorm is not None and not self.vecnorm.frozen:  # None: a fixed normalization (init_policy)
            self.vecnorm.freeze()
        self.updates_owed += hp.updates_per_frame * data.numel()
        n = int(self.updates_owed)
        self.updates_owed -= n
        sums: dict[str, float] = {}
        for _ in range(n):
            out = self.loss_fn(self.buffer.sample())
            loss = out["loss_qvalue"] if critic_only else out["loss_qvalue"] + out["loss_actor"] + out["loss_alpha"]
            for optim in self.optims:
                optim.zero_grad()
            loss.backward()
            for optim in self.optims:
                torch.nn.utils.clip_grad_norm_(optim.param_groups[0]["params"], hp.max_grad_norm)
                optim.step()
            self.target.step()
            for k in ("loss_qvalue", "loss_actor", "loss_alpha", "alpha", "entropy"):
                sums[k] = sums.get(k, 0.0) + float(out[k].detach().mean())
        return {f"loss/{k}": v / n for k, v in sums.items()} | {"loss/updates": float(n)} if n else {}
