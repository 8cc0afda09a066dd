# usage: bash probes.sh LABEL CKPT "depths" [extra overrides]; writes runs/s50/probe_LABEL_D.txt (SHAFT=1: objects = the shaft alone)
cd /work/main; . .venv/bin/activate; export MUJOCO_GL=egl
L=$1; C=$2; X=$4
for D in $3; do
  if [ -n "$SHAFT" ]; then
    python scripts/seat_probe.py 24 --start reverse --depth $D controller=ppo controller.checkpoint=$C cell.action_space=tool controller.hparams.reverse_closing=0.1 'objects.parts=[{name: shaft, kind: shaft, dims: {radius: 0.013, length: 0.09}, mass: 0.1, friction: 0.8}]' $X > runs/s50/probe_${L}_$D.txt 2>&1
  else
    python scripts/seat_probe.py 24 --start reverse --depth $D controller=ppo controller.checkpoint=$C cell.action_space=tool controller.hparams.reverse_closing=0.1 $X > runs/s50/probe_${L}_$D.txt 2>&1
  fi
done
