# The tool-to-grasp-pose height (dz, m), lateral offset, alpha, closure, F_col and phase per control step of P0 (16.54 M) on eval seeds given; steps 25-59.
# usage: MUJOCO_GL=egl python reports/curriculum_s54/descent_trace.py SEED ...
import sys
from nasra.cli import compose_config
from nasra.control import make_controller
from nasra.rollout import run_episode
from nasra.task.assembly import AssemblyTask
K="cell.action_space=tool cell.tool_tilt=level reward.seat_approach_height=0.04 reward.seat_precision=1.0 reward.seat_path=manhattan reward.grasp_precision=1.0 reward.grasp_precision_scale=0.02 reward.approach_stiffness=1.0 reward.approach_stiffness_scale=0.02".split()
cfg = compose_config("eval", ["controller=ppo", "controller.checkpoint=reports/curriculum_s53/policy_g8O_level_16.54M.pt", *K])
task, ctl = AssemblyTask(cfg), make_controller(cfg)
for seed in map(int, sys.argv[1:]):
    rows = []
    def rec(t, info):
        tcp = t.data.site_xpos[t.ids.tcp]; g = t.grasp_point()
        rows.append((len(rows), tcp[2]-g[2], ((tcp[:2]-g[:2])**2).sum()**.5, info["stiffness"], info["closure"], info["collision_force"], info["held"], info["phase"]))
    r = run_episode(task, ctl, seed, rec)
    print("seed", seed, r["part"], r["success"], r["peak_impact_force_n"])
    for row in rows[25:60]:
        print("%3d dz %+.3f lat %.3f a %.2f c %.2f F %6.1f held %d %s" % row)
