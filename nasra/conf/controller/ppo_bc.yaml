# "PPO + BC init" (an extra, labelled row; the NASRA row stays PPO from scratch): the PPO actor is first
# cloned from `nasra demos` (the reactive expert in the 7-D action space, DAgger rounds aggregated), then fine-tuned by PPO.
defaults:
  - ppo
  - _self_
name: ppo_bc
hparams:
  init: bc                  # clone the actor on controller.hparams.demos (empty: the latest runs/demos/*)
  total_frames: 700000      # PPO fine-tuning frames after cloning (0: the cloned policy alone): 171 batches = 700 416 frames, with the
                            # 286 491 demo steps of reports/policy/ppo_bc.pt 986 907 env steps in all (issue 8's budget: 1 M)
  critic_warmup_iters: 10   # PPO iterations that fit only the critic, so the first policy steps use a sensible value
  init_log_std: -1.5        # before cloning (cloning fits the scale)
  lr: 2.0e-5                # fine-tuning: small steps (lr 1e-4 with 5 epochs: approx. KL ~1-2 per batch, the clone's 48 % fell to 30 %)
  epochs: 3                 # passes over each batch (fewer than from scratch, for the same reason)
  eval_every_frames: 100000 # deterministic evaluation (and policy snapshot) period
  update_threads: 1         # the shipped ppo_bc*.pt were trained with 1 (a 2-thread update may sum gradients in another order)
