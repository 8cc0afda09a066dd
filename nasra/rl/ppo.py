"""PPO's learner (ppo_mujoco's pieces): a value network, GAE and ClipPPOLoss over each collected batch."""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDict
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from nasra.config import PPOConfig
from nasra.rl.bc import demo_nll
from nasra.rl.models import make_critic

LOSS_STATS = ("loss_objective", "loss_critic", "loss_entropy", "entropy", "kl_approx", "clip_fraction", "ESS")
LR_BOUNDS = (1e-5, 1e-2)


def adapted_lr(lr: float, kl: float, desired_kl: float) -> float:
    """rsl_rl's adaptive schedule: shrink the step by 1.5 when the epoch's KL overshoots twice the target,
    grow it by 1.5 when the KL stays under half of it; bounded to LR_BOUNDS."""
    if kl > 2.0 * desired_kl:
        lr /= 1.5
    elif kl < 0.5 * desired_kl:
        lr *= 1.5
    return min(max(lr, LR_BOUNDS[0]), LR_BOUNDS[1])


class PPOLearner:
    collector_kwargs: dict[str, Any] = {}

    def __init__(self, hp: PPOConfig, actor, obs_dim: int, example: TensorDict, latent: tuple[int, ...] | None = None):
        self.hp = hp
        self.critic = make_critic(obs_dim, hp.hidden, latent)
        with torch.no_grad():
            self.critic(example)
        self.advantage = GAE(gamma=hp.gamma, lmbda=hp.lmbda, value_network=self.critic, average_gae=False)
        self.loss_fn = ClipPPOLoss(actor, self.critic, clip_epsilon=hp.clip_epsilon, entropy_coeff=hp.entropy_coeff,
                                   critic_coeff=hp.critic_coeff, loss_critic_type="smooth_l1", normalize_advantage=True)  # fmt: skip
        self.optim = torch.optim.Adam(self.loss_fn.parameters(), lr=hp.lr)
        self.actor = actor
        self.demos: tuple[torch.Tensor, torch.Tensor] | None = None

    def anchor_to(self, obs_norm: torch.Tensor, action: torch.Tensor) -> None:
        """bc_anchor > 0: each actor step also lowers bc_anchor x the NLL of minibatch_size random demonstration
        pairs (normalized observations, `bc.labels` actions): DAPG's imitation term, kept constant, so that a bad
        batch cannot pull a cloned policy far from its demonstrations."""
        self.demos = (obs_norm, action)

    def state_dict(self) -> dict[str, Any]:
        return {"critic": self.critic.state_dict(), "optim": self.optim.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.critic.load_state_dict(state["critic"])
        self.optim.load_state_dict(state["optim"])

    def update(self, data: TensorDict, critic_only: bool = False) -> dict[str, float]:
        """GAE on the batch, then `epochs` passes of minibatch clipped-surrogate steps (critic_only: value loss only)."""
        hp = self.hp
        with torch.no_grad():
            self.advantage(data)
        flat = data.reshape(-1)
        sums: dict[str, float] = {}
        count = 0
        for _ in range(hp.epochs):
            kl_before, count_before = sums.get("kl_approx", 0.0), count
            for idx in torch.randperm(flat.numel()).split(hp.minibatch_size):
                out = self.loss_fn(flat[idx])
                loss = out["loss_critic"] if critic_only else out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
                if self.demos is not None and not critic_only:
                    obs_d, act_d = self.demos
                    pick = torch.randint(len(act_d), (hp.minibatch_size,))
                    bc_nll, _ = demo_nll(self.actor, obs_d[pick], act_d[pick])
                    loss = loss + hp.bc_anchor * bc_nll
                    sums["bc_nll"] = sums.get("bc_nll", 0.0) + float(bc_nll.detach())
                if not torch.isfinite(loss):  # stop before a step that would make the weights NaN (and the next checkpoint with them)
                    terms = ", ".join(f"{k} {float(out[k].detach().mean()):.3g}" for k in ("loss_objective", "loss_critic", "loss_entropy") if k in out.keys())
                    raise FloatingPointError(f"non-finite PPO loss ({terms})")
                self.optim.zero_grad()
                loss.backward()
                grad_norm = torch.nn.utils.clip_grad_norm_(self.loss_fn.parameters(), hp.max_grad_norm)
                if not torch.isfinite(grad_norm):
                    raise FloatingPointError(f"non-finite PPO gradient (loss {float(loss.detach()):.3g})")
                self.optim.step()
                count += 1
                for k in LOSS_STATS:
                    if k in out.keys():
                        sums[k] = sums.get(k, 0.0) + float(out[k].detach().mean())
                sums["grad_norm"] = sums.get("grad_norm", 0.0) + float(grad_norm)
            if hp.desired_kl is not None and not critic_only:
                epoch_kl = (sums["kl_approx"] - kl_before) / (count - count_before)  # this epoch's mean KL
                for group in self.optim.param_groups:  # the lr lives in the optimizer state: checkpoints keep it
                    group["lr"] = adapted_lr(group["lr"], epoch_kl, hp.desired_kl)
        stats = {f"loss/{k}": v / count for k, v in sums.items()}
        return stats | {"loss/lr": self.optim.param_groups[0]["lr"]}
