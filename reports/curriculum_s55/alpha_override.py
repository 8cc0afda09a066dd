"""Diagnostic: the policy's own run against the same with alpha (and closure, coupled) forced to A in the insert phase."""
import sys, numpy as np, pandas as pd
from nasra.cli import compose_config
from nasra.control import make_controller
from nasra.rollout import run_episode
from nasra.task.assembly import AssemblyTask
K="cell.action_space=tool cell.tool_tilt=level reward.seat_approach_height=0.04 reward.seat_precision=1.0 reward.seat_path=manhattan reward.grasp_precision=1.0 reward.grasp_precision_scale=0.02 reward.approach_stiffness=1.0 reward.approach_stiffness_scale=0.02".split()
cfg = compose_config("eval", ["controller=ppo", f"controller.checkpoint={sys.argv[1]}", *K])
task, ctl = AssemblyTask(cfg), make_controller(cfg)
A = float(sys.argv[3]); lo = cfg.gripper.alpha_min if hasattr(cfg.gripper, "alpha_min") else 0.0
class Forced:
    def __init__(self, c): self.c = c
    def reset(self, t, o): self.c.reset(t, o)
    def act(self, obs, info):
        cmd = self.c.act(obs, info)
        if info["phase"] == "insert" and cmd.alpha >= 0.5:
            cmd.alpha = A; cmd.closure = A
        return cmd
rows = []
for seed in range(int(sys.argv[2])):
    a = run_episode(task, ctl, seed); b = run_episode(task, Forced(ctl), seed)
    rows.append(dict(seed=seed, kind=a["kind"], own=a["success"], forced=b["success"], over=a["over_seat"]))
df = pd.DataFrame(rows)
print(df.groupby("kind")[["own", "forced", "over"]].sum()); print("own", df.own.sum(), "forced", df.forced.sum(), "own only", (df.own & ~df.forced).sum(), "forced only", (~df.own & df.forced).sum())
