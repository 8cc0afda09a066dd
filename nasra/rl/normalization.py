"""The training env's running observation normalization: TorchRL's VecNormV2 with its moments kept in float64.

VecNormV2 keeps m1 = E[x] and m2 = E[x^2] in the observation's dtype (float32) and normalizes with
sqrt(m2 - m1^2). Where an entry's mean is large against its spread, float32 cannot hold that difference:
- each update moves m1 and m2 by 1 - decay^n (1.6e-4 for 16 envs) times a deviation, which rounds away
  below half a unit in the last place (1.2e-7 at |x| ~ 2), so the moments stop following the data;
- m2 - m1^2 then comes out wrong, and negative at times; sqrt makes it NaN, and the whole batch of
  observations of that step is NaN.
Session 49 saw this in run G8L2 (and, most likely, G8L in session 48): with cell.tool_tilt=level the last wrist joint sits at -pi/2 with a
0.004 rad spread. Every 16 observations of one collector worker were NaN at the same step, which made the
actions NaN, then the physics and the PPO loss.

Here the moments are float64: the data is cast up for the update, and the normalized observation is cast
back to its own dtype, so the specs, the networks and the batches stay float32."""

from __future__ import annotations

import torch
from torchrl.envs.transforms import VecNormV2


class Float64VecNorm(VecNormV2):
    @staticmethod
    def _maybe_make_float(x: torch.Tensor) -> torch.Tensor:  # the moments' dtype at their first update
        return x.to(torch.float64)

    def _maybe_cast_to_float(self, data):  # the data each update averages into the moments
        return data.apply(lambda x: x.to(torch.float64))

    def _norm(self, data, loc, var, count):
        return super()._norm(data, loc, var, count).apply(lambda x, ref: x.to(ref.dtype), data)  # in_keys are the out_keys

    def set_extra_state(self, state) -> None:
        """A checkpoint's moments; those of a run before session 49 are float32, and are cast up."""
        up = {k: v.to(torch.float64) if torch.is_tensor(v) and v.is_floating_point() else v for k, v in state.items()}
        super().set_extra_state(up)
