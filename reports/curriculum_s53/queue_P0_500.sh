while pgrep -f "queue_P0.sh" > /dev/null; do sleep 15; done
bash runs/s53/eval_unseen.sh runs/s53/policy_16535552.pt P0_unseen eval.trials=500 > runs/s53/P0_unseen_500.log 2>&1
