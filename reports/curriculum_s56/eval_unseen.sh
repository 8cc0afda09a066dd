# usage: bash eval_unseen.sh POLICY_FILE LABEL  (eval.sh's command on the unseen parts)
cd /work/main; . .venv/bin/activate; export MUJOCO_GL=egl
nasra eval controller=ppo controller.checkpoint=$1 +objects=unseen cell.action_space=tool cell.tool_tilt=level reward.seat_approach_height=0.04 reward.seat_precision=1.0 reward.seat_path=manhattan reward.grasp_precision=1.0 reward.grasp_precision_scale=0.02 reward.approach_stiffness=1.0 reward.approach_stiffness_scale=0.02 logger.tracking_uri=sqlite:///runs/s56/eval.db hydra.run.dir=runs/eval/s56_$2 "${@:3}"
