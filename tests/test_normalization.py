"""The training env's observation normalization keeps its running moments in float64 (nasra.rl.normalization)."""

import math

import torch
from tensordict import TensorDict

from nasra.rl.normalization import Float64VecNorm

KEYS = ("loc.-|-.observation", "var.-|-.observation", "count.-|-.observation")


def normalized_run(mean: float, spread: float, steps: int, vn: Float64VecNorm) -> torch.Tensor:
    """Batches of 16 observations of one entry ~ N(mean, spread^2), from moments that already hold them after 11 M
    frames (the bias correction spent, as late in session 49's run G8L2): what the normalizer returns, step by step."""
    vn._step(TensorDict({}, [16]), TensorDict({"observation": torch.zeros(16, 1)}, [16]))  # its moments exist from here
    m1, m2 = torch.tensor([mean], dtype=torch.float64), torch.tensor([mean * mean + spread * spread], dtype=torch.float64)
    vn.set_extra_state(dict(zip(KEYS, (m1, m2, torch.tensor(11_000_000)), strict=True)))
    gen = torch.Generator().manual_seed(0)
    steps_out = [vn._step(TensorDict({}, [16]), TensorDict({"observation": mean + spread * torch.randn(16, 1, generator=gen)}, [16]))["observation"] for _ in range(steps)]
    return torch.stack(steps_out)


def test_a_joint_held_near_minus_half_pi_normalizes_finite_and_to_unit_spread():
    """G8L's wrist: -pi/2 with a 1 mrad spread. In a 40 000-update replay of this setup with float32 moments (session 49's
    side script, not this test), TorchRL's VecNormV2 made 55 % of the steps NaN (sqrt of a negative m2 - m1^2) and its
    scale wandered 1.1-2.2 mrad; the float64 moments keep 1.0 mrad."""
    vn = Float64VecNorm(in_keys=["observation"], decay=0.99999, reduce_batch_dims=True)
    out = normalized_run(-math.pi / 2, 1e-3, 3000, vn)
    assert out.dtype == torch.float32 and torch.isfinite(out).all()  # the batches stay float32
    assert abs(float(out.std()) - 1.0) < 0.05 and abs(float(out.mean())) < 0.05
    assert vn.loc["observation"].dtype == torch.float64 and abs(float(vn.scale["observation"][0]) - 1e-3) < 2e-5
    state = vn.get_extra_state()
    assert state[KEYS[1]].dtype == torch.float64 and int(state[KEYS[2]]) == 11_000_000 + 16 * 3000


def test_a_checkpoints_float32_moments_load_as_float64():
    vn = Float64VecNorm(in_keys=["observation"], decay=0.99999, reduce_batch_dims=True)
    vn._step(TensorDict({}, [16]), TensorDict({"observation": torch.zeros(16, 1)}, [16]))
    vn.set_extra_state(dict(zip(KEYS, (torch.tensor([1.0]), torch.tensor([2.0]), torch.tensor(100)), strict=True)))  # sessions before 49
    assert vn._loc["observation"].dtype == vn._var["observation"].dtype == torch.float64 and vn._count["observation"].dtype == torch.int64
    out = vn._step(TensorDict({}, [16]), TensorDict({"observation": torch.ones(16, 1)}, [16]))["observation"]
    assert out.dtype == torch.float32 and torch.isfinite(out).all()
