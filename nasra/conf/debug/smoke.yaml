# @package _global_
# Shrinks any run to seconds: tiny evals and rollouts, a ~2 k-frame training run.
eval:
  trials: 4
  workers: 1
sim:
  episodes: 1
cell:
  horizon_s: 2.0
controller:
  hparams:
    total_frames: 2048
    num_envs: 8
    frames_per_batch: 512
    checkpoint_every_frames: 1024
    eval_every_frames: 2048
    eval_trials: 2
