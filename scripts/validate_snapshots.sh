#!/usr/bin/env bash
# validate_snapshots.sh <train run dir> <name> <out file> [eval overrides]: 200 validation trials (seeds 1 000 000..,
# disjoint from the 500-trial test seeds 0..499) of every policy snapshot in <run dir>/policies, under the overrides
# (e.g. cell.tcp_floor=true); without a controller= among them, under controller=ppo_bc experiment=paper_mdp (the
# warm-start runs'), else under the overrides alone (e.g. controller=sac for a run trained under the defaults). One line per snapshot is
# appended to <out file>: "policy_<frames> <success 0..1> <mean peak impact force N> <trials>", the means from the
# eval's trials.parquet by nasra.evaluate.summarize (the metrics' one definition); snapshots already in <out file> are
# skipped, so a killed run resumes.
# Run from the repository root; the eval dirs go to runs/eval/val_<name>/. A snapshot is then chosen by a rule
# written down before (reports/policy/README.md) and only it runs the test trials.
set -euo pipefail
run=$1; name=$2; out=$3; shift 3
[[ " $* " == *" controller="* ]] || set -- controller=ppo_bc experiment=paper_mdp "$@"
mkdir -p "$(dirname "$out")"
for snap in "$run"/policies/policy_*.pt; do
  f=$(basename "$snap" .pt)
  grep -q "^$f " "$out" 2>/dev/null && continue
  d=runs/eval/val_${name}/$f; mkdir -p "runs/eval/val_${name}"
  nasra eval "$@" controller.name="${name}_val" controller.checkpoint="$snap" \
    eval.trials=200 eval.seed=1000000 hydra.run.dir="$d" > "$d.log" 2>&1 || { echo "eval of $snap failed: $d.log" >&2; exit 1; }
  python -c "from pathlib import Path; from nasra.config import CellConfig; from nasra.evaluate import read_trials, summarize
s = summarize(read_trials(Path('$d/trials.parquet')), CellConfig().f_limit_n)
print('$f', f'{s[\"success_rate\"]:.3f}', f'{s[\"peak_force_mean_n\"]:.4f}', s['trials'])" >> "$out"
done
cat "$out"
