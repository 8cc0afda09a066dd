# after rule (b)'s eval: D3 (P0 seen, shuffled layout) then P0 unseen (fixed), 200 trials each (rule 02:58)
while pgrep -f "s53_g8O_16.54M" > /dev/null; do sleep 15; done
P=runs/s53/policy_16535552.pt
bash runs/s53/eval.sh $P D3_P0_shuffle_seen cell.seat_layout=shuffle eval.trials=200 > runs/s53/D3.log 2>&1
bash runs/s53/eval_unseen.sh $P P0_unseen eval.trials=200 > runs/s53/P0_unseen.log 2>&1
