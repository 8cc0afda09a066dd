"""Actor and critics: MLPs over the normalized observation. The actor's TanhNormal is bounded per
dimension (joint velocities in [-1, 1], alpha and closure in [0, 1]). PPO's actor has a
state-independent scale (the usual on-policy choice); SAC's predicts loc and scale from the state.

An observation that ends with an image latent (perception=resnet50 | cnn: `latent` = its shape) first
goes through FusedInput, the one fusion layer; every network (actor, critic, Q) has its own."""

from __future__ import annotations

import math

import torch
from tensordict.nn import AddStateIndependentNormalScale, NormalParamExtractor, TensorDictModule
from torch import nn
from torchrl.modules import MLP, ConvNet, ProbabilisticActor, TanhNormal, ValueOperator

from nasra.task.assembly import N_ARM

FUSED_WIDTH = 64  # features the image latent is fused to


class FusedInput(nn.Module):
    """The fusion layer: the latent at the end of the observation (the frozen ResNet-50's 2048-d vector,
    or (C, H, W) pixels through a Nature-DQN-sized CNN trained with the policy) -> Linear + LayerNorm +
    Tanh to FUSED_WIDTH features, concatenated with the rest (q, q_dot, F_ext, tactile, previous action...).
    The LayerNorm keeps the image features on the scale of the normalized proprioception."""

    def __init__(self, obs_dim: int, latent: tuple[int, ...]):
        super().__init__()
        self.shape = tuple(int(n) for n in latent)
        self.split = obs_dim - math.prod(self.shape)
        if len(self.shape) == 3:
            self.encoder: nn.Module = ConvNet(in_features=self.shape[0], num_cells=[32, 64, 64], kernel_sizes=[8, 4, 3], strides=[4, 2, 1], activation_class=nn.ReLU)
            with torch.no_grad():
                n = self.encoder(torch.zeros(1, *self.shape)).shape[-1]
        else:
            self.encoder, n = nn.Identity(), self.shape[0]
        self.fuse = nn.Sequential(nn.Linear(n, FUSED_WIDTH), nn.LayerNorm(FUSED_WIDTH), nn.Tanh())
        self.out_features = self.split + FUSED_WIDTH

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        rest, latent = obs[..., : self.split], obs[..., self.split :]
        return torch.cat([rest, self.fuse(self.encoder(latent.unflatten(-1, self.shape)))], dim=-1)


def _mlp(obs_dim: int, latent: tuple[int, ...] | None, extra_in: int = 0, **kw) -> nn.Module:
    """An MLP over the observation (and `extra_in` more input features: SAC's action), behind FusedInput
    when the observation ends with a latent; without one, the bare MLP (the layout of older checkpoints)."""
    if latent is None:
        return MLP(in_features=obs_dim + extra_in, **kw)
    fused = FusedInput(obs_dim, latent)
    return _Fused(fused, MLP(in_features=fused.out_features + extra_in, **kw))


class _Fused(nn.Module):
    def __init__(self, fused: FusedInput, mlp: MLP):
        super().__init__()
        self.fused, self.mlp = fused, mlp

    def forward(self, obs: torch.Tensor, *more: torch.Tensor) -> torch.Tensor:
        return self.mlp(self.fused(obs), *more)  # torchrl's MLP concatenates its inputs


def action_bounds(act_dim: int) -> tuple[torch.Tensor, torch.Tensor]:
    low = torch.tensor([-1.0] * 6 + [0.0] * (act_dim - 6))
    return low, torch.ones(act_dim)


def make_actor(obs_dim: int, act_dim: int, hidden: list[int], init_log_std: float, state_scale: bool = False,
               latent: tuple[int, ...] | None = None) -> ProbabilisticActor:  # fmt: skip
    """state_scale=False: loc from the MLP, log-scale a free parameter (init_log_std); True: both from the MLP."""
    low, high = action_bounds(act_dim)
    if state_scale:
        net = nn.Sequential(
            _mlp(obs_dim, latent, out_features=2 * act_dim, num_cells=list(hidden), activation_class=nn.ReLU),
            NormalParamExtractor(scale_mapping="biased_softplus_1.0"),
        )
    else:
        net = nn.Sequential(
            _mlp(obs_dim, latent, out_features=act_dim, num_cells=list(hidden), activation_class=nn.Tanh),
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


def set_initial_alpha(actor: ProbabilisticActor, act_dim: int, alpha: float) -> None:
    """Bias the loc head so that the mode of the gripper entries (action 6:, bounds [0, 1]) starts near alpha
    instead of the bounds' middle; the joint entries are untouched. The actor's last Linear is the loc head
    (SAC's: loc, then scale)."""
    head = [m for m in actor.modules() if isinstance(m, nn.Linear)][-1]
    with torch.no_grad():
        head.bias[6:act_dim] = math.atanh(2.0 * alpha - 1.0)  # TanhNormal on [0, 1]: mode = (tanh(loc) + 1) / 2


def log_std_parameter(actor: ProbabilisticActor) -> nn.Parameter | None:
    """PPO's state-independent log scale (before tanh), one entry per action dimension; None for an actor without
    one (SAC's predicts its scale from the state)."""
    scales = [m.state_independent_scale for m in actor.modules() if isinstance(m, AddStateIndependentNormalScale)]
    return scales[0] if scales else None


def fix_log_std(actor: ProbabilisticActor, log_std: float) -> None:
    """Set PPO's state-independent log scale (before tanh) to log_std in every dimension and freeze it: the
    fine-tuning of a clone then samples near the mode it is evaluated with and moves only the mode (the clone's
    own fitted scale samples a policy that seats far less than its mode, reports/README.md sessions 25, 28).
    Also the step of log_std_final's schedule (nasra.rl.train.follow_log_std_schedule)."""
    scale = log_std_parameter(actor)
    assert scale is not None, "a PPO actor (state-independent scale)"
    with torch.no_grad():
        scale.fill_(log_std)
    scale.requires_grad_(False)


def set_gripper_log_std(actor: ProbabilisticActor, log_std: float) -> None:
    """Set PPO's state-independent log scale of the gripper entries (action 6:) to log_std, still learned. Where the
    alpha mode sits near a bound, tanh squashes a small spread against it, so no sample closes (or opens) the hand
    (reports/README.md, session 37); a wider spread there samples both again."""
    _set_log_std(actor, log_std, slice(N_ARM, None))


def set_arm_log_std(actor: ProbabilisticActor, log_std: float) -> None:
    """Set PPO's state-independent log scale of the six arm entries (action :6) to log_std, still learned: the same
    squashing where an arm entry's mode sits far out on tanh (reports/README.md, session 46)."""
    _set_log_std(actor, log_std, slice(0, N_ARM))


def _set_log_std(actor: ProbabilisticActor, log_std: float, entries: slice) -> None:
    scale = log_std_parameter(actor)
    assert scale is not None, "a PPO actor (state-independent scale)"
    with torch.no_grad():
        scale[entries].fill_(log_std)


def mean_log_std(actor: ProbabilisticActor) -> float | None:
    """The mean over dimensions of PPO's state-independent log scale; None for an actor without one (SAC's)."""
    scale = log_std_parameter(actor)
    return None if scale is None else float(scale.detach().mean())


def make_critic(obs_dim: int, hidden: list[int], latent: tuple[int, ...] | None = None) -> ValueOperator:
    net = _mlp(obs_dim, latent, out_features=1, num_cells=list(hidden), activation_class=nn.Tanh)
    return ValueOperator(net, in_keys=["observation"])


def make_qvalue(obs_dim: int, act_dim: int, hidden: list[int], latent: tuple[int, ...] | None = None) -> ValueOperator:
    """Q(s, a) for SAC: an MLP over [observation, action] (SACLoss makes the twin and target copies)."""
    net = _mlp(obs_dim, latent, extra_in=act_dim, out_features=1, num_cells=list(hidden), activation_class=nn.ReLU)
    return ValueOperator(net, in_keys=["observation", "action"])
