"""The equal-weight average of several PPO policy snapshots of one run (weight averaging, as in SWA), as one policy file:

    python scripts/average_policies.py OUT.pt POLICY.pt POLICY.pt ...

Each snapshot acts on (obs - obs_loc) / obs_scale, with its own normalizer statistics, so averaging the raw weights
would mix layers fitted to different inputs. Each snapshot's normalizer is first folded into its first Linear layer
(W / scale, b - W @ (loc / scale): the same actions, exactly), then every actor tensor is averaged; the output acts on
the raw observation (obs_loc 0, obs_scale 1). Its other keys (the MDP it was trained under, seed, run id) are the last
snapshot's, its `frames` the last's, and `averaged_frames` lists the snapshots' frames. `nasra eval controller=ppo
controller.checkpoint=OUT.pt` evaluates it like any snapshot. Snapshots that differ in shape or in the MDP keys they
were trained with are refused: one line, exit 2.
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

from nasra.rl import checkpoint

FIRST_LAYER = "module.0.module.0.0"  # the actor MLP's first Linear (state perception, no latent encoder)
MUST_AGREE = ("obs_dim", "act_dim", "hidden", "latent_shape", "state_scale", "joint_speed_scale", "coupling", *checkpoint.TRAINED_WITH)


def folded(state: dict) -> dict[str, torch.Tensor]:
    """The actor's tensors with the observation normalizer folded into its first layer."""
    actor = {k: v.double() for k, v in state["actor"].items()}
    loc, scale = state["obs_loc"].double(), state["obs_scale"].double()
    w, b = actor[f"{FIRST_LAYER}.weight"], actor[f"{FIRST_LAYER}.bias"]
    actor[f"{FIRST_LAYER}.weight"] = w / scale
    actor[f"{FIRST_LAYER}.bias"] = b - w @ (loc / scale)
    return actor


def average(states: list[dict]) -> dict:
    """One policy state: the mean of the folded actors, the last state's other keys."""
    first = states[0]
    for s in states[1:]:
        differ = [k for k in MUST_AGREE if s.get(k) != first.get(k)]
        if differ:
            raise ValueError(f"the snapshots differ in {differ[0]} ({first.get(differ[0])} against {s.get(differ[0])})")
    if first.get("latent_shape") or f"{FIRST_LAYER}.weight" not in first["actor"]:
        raise ValueError(f"only state-perception MLP policies (first layer {FIRST_LAYER}, no latent encoder) can be averaged")
    actors = [folded(s) for s in states]
    mean = {k: (sum(a[k] for a in actors) / len(actors)).float() for k in actors[0]}
    last = states[-1]
    return {**last, "actor": mean, "obs_loc": torch.zeros(last["obs_dim"]), "obs_scale": torch.ones(last["obs_dim"]),
            "averaged_frames": [int(s["frames"]) for s in states]}  # fmt: skip


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print("average_policies: usage: python scripts/average_policies.py OUT.pt POLICY.pt POLICY.pt ...", file=sys.stderr)
        return 2
    try:
        states = [checkpoint.load_or_explain(Path(p)) for p in argv[1:]]
        missing = [p for p, s in zip(argv[1:], states, strict=True) if "actor" not in s or "obs_loc" not in s]
        if missing:
            raise ValueError(f"{missing[0]} is not a PPO policy file (no actor or normalizer)")
        out = average(states)
    except ValueError as e:
        print(f"average_policies: {e}", file=sys.stderr)
        return 2
    checkpoint.save(out, Path(argv[0]))
    print(f"wrote {argv[0]}: the average of {len(states)} snapshots, frames {out['averaged_frames'][0]}-{out['averaged_frames'][-1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
