# Rules (a) and (b) of rule_s56.txt: for each target T (frames), the first policy snapshot of run G8<RUN> (Y or Z) at or past T - 100 000
# gets a 200-trial seen eval (seeds 0..199), paired with G8X's snapshot at T (where session 55 evaluated one) and with A;
# then window k, the snapshots after the previous target's snapshot up to this one, is averaged and gets the same eval,
# paired with this snapshot. One eval at a time across both runs' queues (flock on runs/s56/eval.lock).
# usage: bash eval_queue.sh RUN PREV_FRAMES T ...   (PREV_FRAMES: the frame count before the first window, 23142400)
cd /work/main; . .venv/bin/activate
R=$1; shift; S=reports/curriculum_s55; P=runs/train/s56_G8${R}_seed0/policies; O=runs/s56
label_of() { python -c "print(f'{$1/1e6:.2f}M')"; }
evaluate() {  # POLICY LABEL
  echo "$(date -u +%H:%M:%S) eval $2 ($1)"
  flock $O/eval.lock bash reports/curriculum_s56/eval.sh $1 $2 eval.trials=200 > $O/eval_$2.log 2>&1
  echo "$(date -u +%H:%M:%S) done $2"; tr '\r' '\n' < $O/eval_$2.log | grep "^  success"
}
prev=$1; shift
for t in "$@"; do
  until f=$(ls $P | sed 's/policy_\([0-9]*\).pt/\1/' | sort -n | awk -v t=$t '$1 >= t - 100000 {print; exit}'); [ -n "$f" ]; do sleep 30; done
  sleep 10; snap=g8${R}_$(label_of $f)
  evaluate $P/policy_$f.pt $snap
  g8x=$S/eval_g8X_$(label_of $t)_trials.parquet
  { [ -f $g8x ] && { python scripts/pair_trials.py $g8x runs/eval/s56_$snap; echo; }; \
    python scripts/pair_trials.py $S/eval_g8X_avg_trials.parquet runs/eval/s56_$snap; } > $O/pair_$snap.txt 2>&1
  members=$(ls $P | sed 's/policy_\([0-9]*\).pt/\1/' | sort -n | awk -v a=$prev -v b=$f '$1 > a && $1 <= b {printf "%s/policy_%s.pt ", P, $1}' P=$P)
  win=g8${R}_avg_$(label_of $prev)-$(label_of $f)
  python scripts/average_policies.py $O/policy_$win.pt $members > $O/average_$win.txt 2>&1
  echo "$(date -u +%H:%M:%S) $win: $(echo $members | wc -w) snapshots"
  evaluate $O/policy_$win.pt $win
  python scripts/pair_trials.py runs/eval/s56_$snap runs/eval/s56_$win > $O/pair_$win.txt 2>&1
  prev=$f
done
