"""Exploratory (session 55): where the held part is, sideways, when it first goes below the approach height
(reward.seat_approach_height, 4 cm above the seat) and below 2 cm, per eval trial; then by kind and outcome.
usage: MUJOCO_GL=egl python reports/curriculum_s55/descent_offset.py POLICY N"""
import sys, numpy as np, pandas as pd
from nasra.cli import compose_config
from nasra.control import make_controller
from nasra.rollout import run_episode
from nasra.task.assembly import AssemblyTask
K="cell.action_space=tool cell.tool_tilt=level reward.seat_approach_height=0.04 reward.seat_precision=1.0 reward.seat_path=manhattan reward.grasp_precision=1.0 reward.grasp_precision_scale=0.02 reward.approach_stiffness=1.0 reward.approach_stiffness_scale=0.02".split()
cfg = compose_config("eval", ["controller=ppo", f"controller.checkpoint={sys.argv[1]}", *K])
task, ctl = AssemblyTask(cfg), make_controller(cfg)
out = []
for seed in range(int(sys.argv[2])):
    s = []
    def rec(t, info):
        part, tcp = t.data.xpos[t.ids.part_body], t.data.site_xpos[t.ids.tcp]
        o = part - t.cell.seat_pos
        s.append((info["held"] and info["phase"] in ("insert", "transport"), np.linalg.norm(o[:2]), o[2],
                  np.linalg.norm(tcp[:2] - t.cell.seat_pos[:2]), np.linalg.norm(tcp[:2] - part[:2])))
    r = run_episode(task, ctl, seed, rec)
    row = dict(seed=seed, kind=r["kind"], success=r["success"], over_seat=r["over_seat"])
    held_steps = [i for i, x in enumerate(s) if x[0]]
    row["grip_offset_cm_held5"] = 100 * s[held_steps[4]][4] if len(held_steps) > 4 else np.nan  # the grip 5 held steps after the grasp
    for h in (0.04, 0.02):
        k = next((i for i, (held, lat, z, _, _) in enumerate(s) if held and z < h and lat < 0.1), None)
        row[f"lat_cm_below_{int(h*100)}cm"] = 100 * s[k][1] if k is not None else np.nan
        if h == 0.04:  # there, the tool's own offset from the seat axis and the part's from the tool (the grip's)
            row["tcp_lat_cm_at_4cm"] = 100 * s[k][3] if k is not None else np.nan
            row["grip_offset_cm_at_4cm"] = 100 * s[k][4] if k is not None else np.nan
    out.append(row)
df = pd.DataFrame(out); pd.set_option("display.width", 200)
print(df.to_string(index=False, float_format=lambda x: f"{x:.2f}"))
d = df[df.over_seat]
print("\nover-seat trials, median lateral offset (cm) on first going below each height:")
print(d.groupby(["kind", "success"])[["lat_cm_below_4cm", "lat_cm_below_2cm", "tcp_lat_cm_at_4cm", "grip_offset_cm_at_4cm", "grip_offset_cm_held5"]].agg(["median", "count"]).to_string(float_format=lambda x: f"{x:.2f}"))
