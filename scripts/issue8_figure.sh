#!/usr/bin/env bash
# Regenerates reports/sample_efficiency_issue8.png (+ .csv): the series of sessions 19-23, whose run dirs went with that
# machine, read back from their committed points (reports/sample_efficiency_issue8_s19-23.csv, as measured then), and the
# runs of sessions 24-25 from this machine's runs/ (validation file of scripts/validate_snapshots.sh and the test eval
# dir of the chosen snapshot). Run from the repository root with the package installed.
set -euo pipefail
# demo=<env steps>:<s> of a bc_pipeline.sh run: every step of its five demonstration sets (demos.json) and the wall time
# of its demonstration and clone stages (runs/train/<name>_times.txt), both as the pipeline wrote them
demo() { python - "$1" <<'PY'
import json, sys
n = sys.argv[1]
steps = sum(json.load(open(f"runs/demos/{n}_x{r}/demos.json"))["env_steps"] for r in range(5))
secs = sum(int(t) for s, t in (line.split() for line in open(f"runs/train/{n}_times.txt")) if s.startswith(("demos_", "clone_")))
print(f"demo={steps}:{secs}")
PY
}
python scripts/sample_efficiency_runs.py reports/sample_efficiency_issue8.png \
 "csv=reports/sample_efficiency_issue8_s19-23.csv" \
 "the shipped recipe repeated from a fresh clone, seed 6 (session 24, beside other jobs);runs/train/w2s2;runs/s24/w2s2_val.txt;$(demo w2s2);star=602112:runs/eval/w2s2_rep_test" \
 "PPO + BC init, mode-MSE clones, seed 6 (session 25, timed alone, star: the clone at 0 PPO frames);runs/train/w2m;runs/s25/w2m_val.txt;$(demo w2m);star=0:runs/eval/w2m_test"
