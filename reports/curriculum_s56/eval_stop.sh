# Rule (c) of rule_s56.txt, at a run's stop: C = the average of all its snapshots gets the 200-trial seen eval (seeds
# 0..199), paired with A; then its last snapshot, unless rule (a) evaluated it. usage: bash eval_stop.sh RUN (Y or Z)
cd /work/main; . .venv/bin/activate
R=$1; P=runs/train/s56_G8${R}_seed0/policies; O=runs/s56; A=reports/curriculum_s55/eval_g8X_avg_trials.parquet
label_of() { python -c "print(f'{$1/1e6:.2f}M')"; }
frames=$(ls $P | sed 's/policy_\([0-9]*\).pt/\1/' | sort -n); last=$(echo "$frames" | tail -1)
win=g8${R}_avg_all_$(label_of $(echo "$frames" | head -1))-$(label_of $last)
python scripts/average_policies.py $O/policy_$win.pt $(for f in $frames; do echo $P/policy_$f.pt; done) > $O/average_$win.txt 2>&1
for label in $win g8${R}_$(label_of $last); do
  [ -f runs/eval/s56_$label/trials.parquet ] && continue
  policy=$O/policy_$win.pt; [ $label = $win ] || policy=$P/policy_$last.pt
  echo "$(date -u +%H:%M:%S) eval $label ($policy)"
  flock $O/eval.lock bash reports/curriculum_s56/eval.sh $policy $label eval.trials=200 > $O/eval_$label.log 2>&1
  echo "$(date -u +%H:%M:%S) done $label"; tr '\r' '\n' < $O/eval_$label.log | grep "^  success"
  python scripts/pair_trials.py $A runs/eval/s56_$label > $O/pair_$label.txt 2>&1
done
