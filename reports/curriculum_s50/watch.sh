# copies each new last.pt of G8M; after the first checkpoint past STOP (HHMM UTC) stops the run
F=/work/main/runs/train/s50_G8M_seed0/checkpoints/last.pt; STOP=${STOP:-1600}; prev=$(stat -c %Y $F)
while sleep 20; do
  m=$(stat -c %Y $F 2>/dev/null) || continue
  if [ "$m" != "$prev" ]; then sleep 5; prev=$m; cp $F /work/main/runs/s50/ckpt_G8M/$(date -u +%H%M%S).pt
    if [ $(date -u +%H%M) -ge $STOP ]; then pkill -TERM -f "controller.name=ppo_g8M_level_kl"; sleep 20; pkill -f "from multiprocess"; echo stopped $(date -u); exit; fi
  fi
done
