# Rule (a) of rule_s55.txt (12:19 amendment): for each target T (frames), the first G8X policy snapshot at or past
# T - 100 000 (the eval period is 196 608-200 704 frames, so it is the one nearest T) gets a 200-trial seen eval
# (seeds 0..199) when it appears, then its pairings with P19.14M and W21.14M (session 54's trials).
# usage: bash eval_queue.sh T ...
cd /work/main; . .venv/bin/activate
S=reports/curriculum_s54; P=runs/train/s55_G8X_seed0/policies
for t in "$@"; do
  until f=$(ls $P | sed 's/policy_\([0-9]*\).pt/\1/' | sort -n | awk -v t=$t '$1 >= t - 100000 {print; exit}'); [ -n "$f" ]; do sleep 30; done
  sleep 10; label=g8X_$(python -c "print(f'{$f/1e6:.2f}M')")
  echo "$(date -u +%H:%M:%S) eval $label ($f)"
  bash reports/curriculum_s55/eval.sh $P/policy_$f.pt $label eval.trials=200 > runs/s55/eval_$label.log 2>&1
  { python scripts/pair_trials.py $S/eval_g8P_19.14M_trials.parquet runs/eval/s55_$label; echo; \
    python scripts/pair_trials.py $S/eval_g8W_21.14M_trials.parquet runs/eval/s55_$label; } > runs/s55/pair_$label.txt 2>&1
  echo "$(date -u +%H:%M:%S) done $label"; tr '\r' '\n' < runs/s55/eval_$label.log | grep "^  success"
done
