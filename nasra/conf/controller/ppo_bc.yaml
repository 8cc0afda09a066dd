# "PPO + BC init" (an extra, labelled row; the NASRA row stays PPO from scratch): the PPO actor is first
# cloned from `nasra demos` (the reactive expert in the 7-D action space, DAgger rounds aggregated), then fine-tuned by PPO.
defaults:
  - ppo
  - _self_
name: ppo_bc
hparams:
  init: bc                  # clone the actor on controller.hparams.demos (empty: the latest runs/demos/*)
  total_frames: 300000      # PPO fine-tuning frames after cloning (0: the cloned policy alone); with ~0.3 M demo steps, < 1 M in all
  critic_warmup_iters: 10   # PPO iterations that fit only the critic, so the first policy steps use a sensible value
  init_log_std: -1.5        # before cloning (cloning fits the scale)
  lr: 1.0e-4                # fine-tuning: smaller steps than from scratch
