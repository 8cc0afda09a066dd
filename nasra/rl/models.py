"""Actor and critics: MLPs over the normalized observation. The actor's TanhNormal is bounded per
dimension (joint velocities in [-1, 1], alpha and closure in [0, 1]). PPO's actor has a
state-independent scale (the usual on-policy choice); SAC's predicts loc and scale from the state."""

from __future__ import annotations

import torch
from tensordict.nn import AddStateIndependentNormalScale, NormalParamExtractor, TensorDictModule
from torch import nn
from torchrl.modules import MLP, ProbabilisticActor, TanhNormal, ValueOperator


def action_bounds(act_dim: int) -> tuple[torch.Tensor, torch.Tensor]:
    low = torch.tensor([-1.0] * 6 + [0.0] * (act_dim - 6))
    return low, torch.ones(act_dim)


def make_actor(obs_dim: int, act_dim: int, hidden: list[int], init_log_std: float, state_scale: bool = False) -> ProbabilisticActor:
    """state_scale=False: loc from the MLP, log-scale a free parameter (init_log_std); True: both from the MLP."""
    low, high = action_bounds(act_dim)
    if state_scale:
        net = nn.Sequential(
            MLP(in_features=obs_dim, out_features=2 * act_dim, num_cells=list(hidden), activation_class=nn.ReLU),
            NormalParamExtractor(scale_mapping="biased_softplus_1.0"),
        )
    else:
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


def make_qvalue(obs_dim: int, act_dim: int, hidden: list[int]) -> ValueOperator:
    """Q(s, a) for SAC: an MLP over [observation, action] (SACLoss makes the twin and target copies)."""
    net = MLP(in_features=obs_dim + act_dim, out_features=1, num_cells=list(hidden), activation_class=nn.ReLU)
    return ValueOperator(net, in_keys=["observation", "action"])
