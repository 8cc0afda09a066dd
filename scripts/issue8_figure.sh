#!/usr/bin/env bash
# Regenerates reports/sample_efficiency_issue8.png (+ .csv) from this store's runs (sessions 19-23): every series the
# issue names, its validation file (scripts/validate_snapshots.sh) and the test eval dir of its chosen snapshot.
# Run from the repository root with the package installed; the run dirs are in runs/ (not in git).
set -euo pipefail
python scripts/sample_efficiency_runs.py reports/sample_efficiency_issue8.png \
 "PPO + BC init, seed 6 (shipped, floor at execution, timed alone);runs/train/w2s2;runs/s19/w2s2floor_val.txt;demo=255203:1042;star=503808:runs/eval/w2s_floor_shipped_seen" \
 "the same, seed 7;runs/train/w2s_seed7;runs/s19/w2s7floor_val.txt;demo=255203:1042;star=102400:runs/eval/w2s7_floor_seen" \
 "the same, seed 8;runs/train/w2s_seed8;runs/s20/w2s8floor_val.txt;demo=255203:1042;star=200704:runs/eval/w2s_seed8_test" \
 "the same, seed 6, bc_anchor = 0.1 (session 23, beside PPO);runs/train/w2s_anchor_seed6;runs/s23/w2s_anchor6_val.txt;demo=255203:1042;star=503808:runs/eval/w2s_anchor6_test" \
 "the same, seed 7, bc_anchor = 0.1 (session 21, beside SAC);runs/train/w2s_anchor_seed7;runs/s21/w2s_anchor7_val.txt;demo=255203:1042;star=602112:runs/eval/w2s_anchor7_test" \
 "the same, seed 8, bc_anchor = 0.1 (session 22, beside PPO);runs/train/w2s_anchor_seed8;runs/s22/w2s_anchor8_val.txt;demo=255203:1042;star=503808:runs/eval/w2s_anchor8_test" \
 "SAC from scratch, seed 0, defaults (session 21, beside 1-3 jobs);runs/train/sac_seed0;runs/s21/sac_seed0_val.txt;star=700160:runs/eval/sac_seed0_test" \
 "PPO from scratch (NASRA recipe), seed 0, defaults (sessions 21-23, beside 1-2 jobs);runs/train/ppo_seed0;runs/s23/ppo_seed0_val.txt;star=503808:runs/eval/ppo_seed0_test"
