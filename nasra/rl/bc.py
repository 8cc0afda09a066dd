"""Behaviour cloning, the warm start of `controller.hparams.init=bc`: fit the PPO actor to recorded
demonstrations (nasra/rl/demos.py), its mode by squared error in action units and its scale by the likelihood
under its own bounded TanhNormal (bc_loss=mse; bc_loss=nll: the likelihood alone, as before 2026-12-19), on the
observation normalization the demonstrations define (frozen for the fine-tuning that follows)."""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.envs.transforms import VecNormV2
from torchrl.modules import ProbabilisticActor

from nasra.rl.models import action_bounds

# labels on the action bounds have zero density under a TanhNormal: pull them this far inside
BOUND_MARGIN = 1e-3


def set_obs_stats(vecnorm: VecNormV2, obs: np.ndarray) -> None:
    """Make the env's VecNorm normalize with the demonstrations' mean and std, then freeze it."""
    x = torch.as_tensor(obs, dtype=torch.float64)
    set_norm(vecnorm, x.mean(0), x.var(0), len(x))


def set_norm(vecnorm: VecNormV2, mean: torch.Tensor, var: torch.Tensor, count: int) -> None:
    """Set VecNormV2's observation moments so that it normalizes with this mean and variance, then freeze it.
    VecNormV2 keeps bias-corrected running moments (loc = m1 / c, var = (m2 - m1^2) / c with c = 1 - decay^count),
    so the moments are set from the target values. The training env's are float64 (nasra.rl.normalization); in
    float32, before session 49, the variance read back was off by rounding where the mean is large against the spread
    (up to 0.16 % in scale). init_policy carries another run's normalization as a fixed ObservationNorm
    (nasra.rl.train.observation_norm)."""
    c = 1.0 - vecnorm.decay**count
    m1 = mean.double() * c
    vecnorm._loc["observation"].copy_(m1)
    vecnorm._var["observation"].copy_(var.double() * c + m1**2)
    vecnorm._count["observation"].fill_(count)
    vecnorm.freeze()


def labels(action: np.ndarray) -> torch.Tensor:
    """Demonstrated actions as targets of the likelihood: float32, just inside the action bounds."""
    low, high = action_bounds(action.shape[1])
    a = torch.as_tensor(action, dtype=torch.float32)
    return torch.minimum(torch.maximum(a, low + BOUND_MARGIN), high - BOUND_MARGIN)


def demo_nll(actor: ProbabilisticActor, obs_norm: torch.Tensor, a: torch.Tensor):
    """Mean -log pi(a | s) over demonstration pairs (a from `labels`), and the distribution it came from."""
    dist = actor.get_dist(TensorDict(observation=obs_norm, batch_size=[len(a)]))
    return -dist.log_prob(a).mean(), dist


def mode_mse_loss(actor: ProbabilisticActor, obs_norm: torch.Tensor, a: torch.Tensor):
    """bc_loss=mse: the mean squared error of the mode (the action `nasra eval` takes) in action units, plus the NLL
    of the labels under the same distribution with its loc detached, so that the likelihood fits only the scale
    (the exploration PPO starts from). Returns (loss, NLL, distribution).
    Why not the NLL alone: a TanhNormal's likelihood is measured before the tanh, where alpha 0.001 and 0.01 lie
    1.2 apart while the decisions to close or release (alpha 0 -> 0.1, hold -> hold - 0.16) move it 0.4-2.3;
    so the NLL spends the fit on labels at the bounds, and the clone blurs the gripper's decisions."""
    td = TensorDict(observation=obs_norm, batch_size=[len(a)])
    dist = actor.get_dist(td)
    mse = ((dist.deterministic_sample - a) ** 2).sum(-1).mean()
    nll = -actor.build_dist_from_params(TensorDict(loc=td["loc"].detach(), scale=td["scale"], batch_size=[len(a)])).log_prob(a).mean()
    return mse + nll, nll, dist


def clone(actor: ProbabilisticActor, obs_norm: torch.Tensor, action: np.ndarray, epochs: int, lr: float, batch: int, seed: int, *,
          schedule: str, loss: str):  # fmt: skip
    """Fit the actor to the demonstrations over minibatches (loss=nll: maximize log pi(a_demo | s_demo); mse:
    `mode_mse_loss`); yields (epoch, mean NLL, mean |mode - a_demo|) per epoch.
    schedule=cosine anneals the learning rate from lr to 0 over all the minibatch steps (torch's CosineAnnealingLR):
    a constant lr leaves the fit at Adam's noise floor, coarser than the fine motions near a seat."""
    a = labels(action)
    gen = torch.Generator().manual_seed(seed)
    optim = torch.optim.Adam(actor.parameters(), lr=lr)
    steps = epochs * -(-len(a) // batch)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(optim, T_max=steps) if schedule == "cosine" else None
    for epoch in range(epochs):
        nll_sum, err_sum, n = 0.0, 0.0, 0
        for idx in torch.randperm(len(a), generator=gen).split(batch):
            if loss == "mse":
                total, nll, dist = mode_mse_loss(actor, obs_norm[idx], a[idx])
            else:
                nll, dist = demo_nll(actor, obs_norm[idx], a[idx])
                total = nll
            optim.zero_grad()
            total.backward()
            optim.step()
            if sched is not None:
                sched.step()
            with torch.no_grad():
                err = (dist.deterministic_sample - a[idx]).abs().mean()
            nll_sum += float(nll.detach()) * len(idx)
            err_sum += float(err) * len(idx)
            n += len(idx)
        yield epoch, nll_sum / n, err_sum / n
