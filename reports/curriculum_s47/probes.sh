# usage: bash probes.sh LABEL CKPT "depths" [extra overrides]; writes runs/s47/probe_LABEL_D.txt
cd /work/main; . .venv/bin/activate; export MUJOCO_GL=egl
L=$1; C=$2; X=$4
for D in $3; do
  python scripts/seat_probe.py 24 --start reverse --depth $D controller=ppo controller.checkpoint=$C cell.action_space=tool controller.hparams.reverse_closing=0.1 $X > runs/s47/probe_${L}_$D.txt 2>&1
done
