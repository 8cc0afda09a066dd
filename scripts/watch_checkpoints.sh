#!/usr/bin/env bash
# Keeps a copy of each new checkpoint of a background training run and stops the run after its first checkpoint past
# STOP (HHMM UTC), so a session's run ends on a saved state:
#   bash scripts/watch_checkpoints.sh RUN_DIR CONTROLLER_NAME COPY_DIR STOP
# e.g. bash scripts/watch_checkpoints.sh runs/train/s54_G8P_seed0 ppo_g8P_level_kl runs/s54/ckpt_G8P 0630
# Each copy is COPY_DIR/<HHMMSS>.pt. The run is stopped with SIGTERM to the processes whose command line holds
# controller.name=CONTROLLER_NAME, seconds after its checkpoint was written: resume=RUN_DIR goes on from that one.
set -u
if [ $# -ne 4 ] || ! [[ $4 =~ ^[0-2][0-9][0-5][0-9]$ ]]; then
  echo "usage: bash scripts/watch_checkpoints.sh RUN_DIR CONTROLLER_NAME COPY_DIR STOP(HHMM UTC)" >&2; exit 2
fi
f=$1/checkpoints/last.pt; name=$2; copies=$3; stop=$4
mkdir -p "$copies"
prev=$(stat -c %Y "$f" 2>/dev/null || echo 0)
while sleep 20; do
  m=$(stat -c %Y "$f" 2>/dev/null) || continue
  [ "$m" = "$prev" ] && continue
  sleep 5; prev=$m; cp "$f" "$copies/$(date -u +%H%M%S).pt"
  if [ "$(date -u +%H%M)" -ge "$stop" ]; then
    pkill -TERM -f "controller.name=$name( |$)"; echo "stopped $name $(date -u)"; exit 0
  fi
done
