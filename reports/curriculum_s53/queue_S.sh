# at G8S's stop: its last policy snapshot S, 200 trials each on seeds 0..199 (rule 02:58)
while pgrep -f "controller.name=ppo_g8S_level_kl" > /dev/null; do sleep 10; done
S=$(ls runs/train/s53_G8S_seed0/policies/policy_*.pt | sort -V | tail -1); cp $S runs/s53/; S=runs/s53/$(basename $S); echo $S > runs/s53/S.txt
bash runs/s53/eval.sh $S S_seen_fixed eval.trials=200 > runs/s53/S_seen_fixed.log 2>&1
bash runs/s53/eval.sh $S S_seen_shuffle cell.seat_layout=shuffle eval.trials=200 > runs/s53/S_seen_shuffle.log 2>&1
bash runs/s53/eval_unseen.sh $S S_unseen eval.trials=200 > runs/s53/S_unseen.log 2>&1
