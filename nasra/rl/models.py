"""Actor and critic: MLPs over the normalized observation. The actor's TanhNormal is bounded per
dimension (joint velocities in [-1, 1], alpha and closure in [0, 1]) with a state-independent scale."""

from __future__ import annotations

import torch
from tensordict.nn import AddStateIndependentNormalScale, TensorDictModule
from torch import nn
from torchrl.modules import MLP, ProbabilisticActor, TanhNormal, ValueOperator


def action_bounds(act_dim: int) -> tuple[torch.Tensor, torch.Tensor]:
    low = torch.tensor([-1.0] * 6 + [0.0] * (act_dim - 6))
    return low, torch.ones(act_dim)


def make_actor(obs_dim: int, act_dim: int, hidden: list[int], init_log_std: float) -> ProbabilisticActor:
    low, high = action_bounds(act_dim)
    net = nn.Sequential(
        MLP(in_features=obs_dim, out_features=act_dim, num_cells=list(hidden), activation_class=nn.Tanh),
        AddStateIndependentNormalScale(act_dim, init_value=init_log_std),
    )
    module = TensorDictModule(net, in_keys=["observation"], out_keys=["loc", "scale"])
    return ProbabilisticActor(
        module,
        in_keys=["loc", "scale"],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": low, "high": high},
        return_log_prob=True,
    )


def make_critic(obs_dim: int, hidden: list[int]) -> ValueOperator:
    net = MLP(in_features=obs_dim, out_features=1, num_cells=list(hidden), activation_class=nn.Tanh)
    return ValueOperator(net, in_keys=["observation"])
