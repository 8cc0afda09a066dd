# copies each new last.pt of G8P; after the first checkpoint past STOP (HHMM UTC) stops the run
F=/work/main/runs/train/s54_G8P_seed0/checkpoints/last.pt; STOP=${STOP:-0705}; prev=$(stat -c %Y $F)
while sleep 20; do
  m=$(stat -c %Y $F 2>/dev/null) || continue
  if [ "$m" != "$prev" ]; then sleep 5; prev=$m; cp $F /work/main/runs/s54/ckpt_G8P/$(date -u +%H%M%S).pt
    if [ $(date -u +%H%M) -ge $STOP ]; then pkill -TERM -f "controller.name=ppo_g8P_level_kl"; echo stopped $(date -u); exit; fi
  fi
done
