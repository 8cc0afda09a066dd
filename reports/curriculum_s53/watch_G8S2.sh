# copies each new last.pt of G8N; after the first checkpoint past STOP (HHMM UTC) stops the run
F=/work/main/runs/train/s53_G8S_seed0/checkpoints/last.pt; STOP=${STOP:-0448}; prev=$(stat -c %Y $F)
while sleep 20; do
  m=$(stat -c %Y $F 2>/dev/null) || continue
  if [ "$m" != "$prev" ]; then sleep 5; prev=$m; cp $F /work/main/runs/s53/ckpt_G8S/$(date -u +%H%M%S).pt
    if [ $(date -u +%H%M) -ge $STOP ]; then pkill -TERM -f "controller.name=ppo_g8S_level_kl"; echo stopped $(date -u); exit; fi
  fi
done
