#!/usr/bin/env bash
# Regenerates reports/sample_efficiency_issue8.png (+ .csv): the series of sessions 19-23, whose run dirs went with that
# machine, read back from their committed points (reports/sample_efficiency_issue8_s19-23.csv, as measured then), and the
# runs of sessions 24-27 from this machine's runs/ (validation file of scripts/validate_snapshots.sh and the test eval
# dir of the chosen snapshot). Run from the repository root with the package installed.
set -euo pipefail
# demo=<env steps>:<s> of a bc_pipeline.sh run: every step of its five demonstration sets (demos.json) and the wall time
# of its demonstration and clone stages (runs/train/<name>_times.txt), both as the pipeline wrote them
# demo <name> all: the same steps and the whole pipeline's time (its final clone too), for a fine-tune started from that clone
demo() { python - "$@" <<'PY'
import json, sys
n, stages = sys.argv[1], ("demos_", "clone_", "ppo_bc") if sys.argv[2:] == ["all"] else ("demos_", "clone_")
steps = sum(json.load(open(f"runs/demos/{n}_x{r}/demos.json"))["env_steps"] for r in range(5))
secs = sum(int(t) for s, t in (line.split() for line in open(f"runs/train/{n}_times.txt")) if s.startswith(stages))
print(f"demo={steps}:{secs}")
PY
}
# session 28's fine-tunes: each replicate's clone (0 PPO frames) and its fixed-scale PPO snapshots; in the issue-8
# figure, then alone and zoomed
fls=()
for k in 11 12; do
  fls+=("clone then PPO, fixed log std -3, replicate $k (session 28, alone, star: its test at 204 800);runs/train/w2t${k}_fls;runs/s28/w2t${k}_fls_val.txt;$(demo w2t$k all);star=204800:runs/eval/w2t${k}_fls_test")
done
for k in 11 12 13 14 15 16; do
  fls+=("clone then PPO, fixed log std -4, replicate $k (session 28, alone, star: its test at 204 800);runs/train/w2t${k}_fls4;runs/s28/w2t${k}_fls4_val.txt;$(demo w2t$k all);star=204800:runs/eval/w2t${k}_fls4_test")
done
python scripts/sample_efficiency_runs.py reports/sample_efficiency_issue8.png \
 "csv=reports/sample_efficiency_issue8_s19-23.csv" \
 "the shipped recipe repeated from a fresh clone, seed 6 (session 24, beside other jobs);runs/train/w2s2;runs/s24/w2s2_val.txt;$(demo w2s2);star=602112:runs/eval/w2s2_rep_test" \
 "PPO + BC init, mode-MSE clones, seed 6 (session 25, timed alone, star: the clone at 0 PPO frames);runs/train/w2m;runs/s25/w2m_val.txt;$(demo w2m);star=0:runs/eval/w2m_test" \
 "mode-MSE clones, PPO lr 5e-6, replicate 1, seed 11 (session 26, alone, star: the validation-chosen clone at 0 frames);runs/train/w2f1;runs/s26/w2f1_val.txt;$(demo w2f1);star=0:runs/eval/w2f1_test" \
 "mode-MSE clones, PPO lr 5e-6, replicate 2, seed 12 (session 26, alone, star: the validation-chosen clone at 0 frames);runs/train/w2f2;runs/s26/w2f2_val.txt;$(demo w2f2);star=0:runs/eval/w2f2_test" \
 "mode-MSE clones, PPO lr 5e-6, replicate 3, seed 13 (session 26, alone, star: the validation-chosen clone at 0 frames);runs/train/w2f3;runs/s26/w2f3_val.txt;$(demo w2f3);star=0:runs/eval/w2f3_test" \
 "mode-MSE clones, gears released higher, no PPO, replicate 11, seed 21 (session 27, star: its test);runs/train/w2t11;runs/s27/w2t11_val.txt;$(demo w2t11);star=0:runs/eval/w2t11_test" \
 "mode-MSE clones, gears released higher, no PPO, replicate 12, seed 22 (session 27, star: its test);runs/train/w2t12;runs/s27/w2t12_val.txt;$(demo w2t12);star=0:runs/eval/w2t12_test" \
 "mode-MSE clones, gears released higher, no PPO, replicate 13, seed 23 (session 27, star: its test);runs/train/w2t13;runs/s27/w2t13_val.txt;$(demo w2t13);star=0:runs/eval/w2t13_test" \
 "${fls[@]}"
python scripts/sample_efficiency_runs.py reports/sample_efficiency_fixed_scale.png ymin=80 "${fls[@]}"
