"""How far a policy's sampled alpha reaches on the first step of over-seat starts (the training curriculum's):

    MUJOCO_GL=egl python scripts/alpha_reach.py <policy> <seed> [<seed> ...]

Per trial: the mode of the alpha action (its units, [0, 1]), the 2.5 / 50 / 97.5 % points of 4 000 samples of the
actor's distribution, and the share of samples above 0.5. Where the mode sits near a bound, the TanhNormal squashes the
whole spread against it, and PPO never samples the other grip (reports/README.md, session 37).
"""

from __future__ import annotations

import sys

import numpy as np
import torch
from tensordict import TensorDict

from nasra.cli import UserError, compose_config
from nasra.control import make_controller
from nasra.task.assembly import AssemblyTask


def main(argv: list[str]) -> int:
    if len(argv) < 2 or not all(a.isdigit() for a in argv[1:]):
        print("alpha_reach: usage: alpha_reach.py <policy> <seed> [<seed> ...]", file=sys.stderr)
        return 2
    try:
        cfg = compose_config("eval", ["controller=ppo", f"controller.checkpoint={argv[0]}"])
        task, ctrl = AssemblyTask(cfg), make_controller(cfg)
    except UserError as e:
        print(f"alpha_reach: error: {e}", file=sys.stderr)
        return 2
    torch.manual_seed(0)
    for seed in map(int, argv[1:]):
        obs, _ = task.reset(seed, start="over_seat")
        ctrl.reset(task, obs)
        with torch.no_grad():
            td = ctrl.norm(TensorDict(observation=torch.as_tensor(obs, dtype=torch.float32)))
            alpha = ctrl.actor.get_dist(td).sample((4000,))[..., 6].reshape(-1).numpy()
        q = np.percentile(alpha, [2.5, 50, 97.5])
        print(f"{seed} {task.cell.part.kind:7s} mode {ctrl.action(obs)[6]:.3f}  samples {q[0]:.3f} / {q[1]:.3f} / {q[2]:.3f}"
              f"  P(>0.5) {np.mean(alpha > 0.5):.3f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
