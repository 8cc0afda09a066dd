"""Where a PPO policy's alpha sits before tanh: the actor's loc of alpha (and of the tool's z velocity) at the first step of
reverse starts, per depth, over eval trials 1000000 + 0..n-1, with alpha's log std. A loc more than about 3 log-std
widths past 0 means no training sample ever opens (or closes) the hand there (reports/README.md, session 45):

    MUJOCO_GL=egl python scripts/alpha_loc.py <checkpoint> [<checkpoint> ...] [--trials 4] [--depths 0.5 1.0 1.15 2.0] [--closing 0.1]

Policies trained with cell.action_space=tool (every reverse-curriculum run since session 40); --closing is the run's
controller.hparams.reverse_closing, so depths mean what they did in training.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict

from nasra.cli import compose_config
from nasra.rl.checkpoint import load
from nasra.rl.models import log_std_parameter
from nasra.rl.policy import PPOController
from nasra.task.assembly import AssemblyTask

ALPHA, TOOL_Z = 6, 2  # action entries


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoints", nargs="+", type=Path)
    ap.add_argument("--trials", type=int, default=4)
    ap.add_argument("--depths", type=float, nargs="+", default=[0.5, 1.0, 1.05, 1.1, 1.15, 1.3, 2.0])
    ap.add_argument("--closing", type=float, default=0.1)
    args = ap.parse_args(argv)
    if missing := [str(p) for p in args.checkpoints if not p.is_file()]:
        ap.exit(2, f"error: no checkpoint at {', '.join(missing)}\n")
    task = AssemblyTask(compose_config("sim", ["cell.action_space=tool"]))
    for path in args.checkpoints:
        state = load(path)
        if state.get("action_space") != "tool":
            ap.exit(2, f"error: {path} was not trained with cell.action_space=tool (its action entry {TOOL_Z} is no tool z velocity)\n")
        policy = PPOController.from_state(state)
        log_std = float(log_std_parameter(policy.actor)[ALPHA])
        print(f"{path}: {state['frames']} frames, alpha log std {log_std:.2f}")
        for depth in args.depths:
            locs = []
            for k in range(args.trials):
                obs, _ = task.reset(1_000_000 + k, start="reverse", depth=depth, closing=args.closing)
                with torch.no_grad():
                    td = policy.actor.module[0](policy.norm(TensorDict(observation=torch.as_tensor(obs))))  # loc and scale, before the distribution
                locs.append(td["loc"].numpy())
            loc = np.array(locs)
            alpha, tool_z = ([round(float(x), 2) for x in loc[:, i]] for i in (ALPHA, TOOL_Z))
            print(f"  depth {depth:5.3f}: alpha loc {alpha}  tool z loc {tool_z}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
