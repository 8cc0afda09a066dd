# Rules (a)/(b) of the 14:13 amendment: each G8Z eval paired with G8Y's eval of the same target (snapshot) or window
# (average), on seeds 0..199; Y is "A" and Z is "B" in pair_trials.py's output. usage: bash pair_Z_Y.sh
cd /work/main; . .venv/bin/activate
for z in runs/eval/s56_g8Z_*; do
  y=${z/g8Z/g8Y}; [ -f $y/trials.parquet ] && [ -f $z/trials.parquet ] || continue
  echo "== ${y#runs/eval/s56_} vs ${z#runs/eval/s56_}"; python scripts/pair_trials.py $y $z; echo
done
