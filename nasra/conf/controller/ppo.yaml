# The NASRA policy (TorchRL PPO). `nasra train controller=ppo` trains it; `nasra eval controller=ppo` evaluates it.
_target_: nasra.rl.policy.PPOController
name: ppo
checkpoint: null       # eval: checkpoint file, training run dir or MLflow run id; null: latest finished local run, else reports/policy
deterministic: true    # eval acts with the distribution's mode; false samples (seeded per trial)
hparams:               # training (schema: nasra.config.PPOConfig)
  algorithm: ppo               # ppo or sac (picks the schema and the learner)
  total_frames: 2000000        # environment steps, the paper's budget
  num_envs: 32                 # MuJoCo datas stepped by the batched TorchRL env (collector=processes: split over its processes)
  frames_per_batch: 4096       # frames collected per PPO iteration (num_envs x 128 steps)
  env_threads: 2               # threads stepping chunks of envs (mj_step releases the GIL); collector=processes sets its own (1)
  update_threads: 2            # torch threads of each PPO update (the env threads wait meanwhile; collection keeps 1): 2 cut it 1.32 -> 0.97 s here
  env_workers: 1               # >1: TorchRL ParallelEnv processes, each stepping num_envs / env_workers envs (see nasra bench)
  epochs: 5                    # passes over each batch
  minibatch_size: 512          # frames per gradient step
  lr: 3.0e-4                   # Adam learning rate (the start value when desired_kl is set)
  desired_kl: null             # null: constant lr; e.g. 0.01: after each epoch lr /= 1.5 if its mean KL > 2x this, lr *= 1.5 if < 1/2 of it (1e-5..1e-2)
  gripper_log_std: null        # null: the gripper entries start with the others' log std; e.g. 0.0: alpha's (and closure's) log std at the run's start, learned after
  fixed_log_std: null         # warm starts: null keeps the clone's fitted scale; e.g. -3.0: log std (before tanh) fixed there and frozen, PPO moves only the mode
  log_std_final: null          # null: the log std is learned (the paper); e.g. -4.0: not learned, but annealed on a line from init_log_std
  log_std_decay_frames: [0, 2000000]  # ... between these frame counts, and held at log_std_final after (exploration early, precision late)
  bc_anchor: 0.0               # init=bc: weight of the demonstrations' NLL (minibatches of as many demo pairs) added to each PPO step's loss; 0: none
  gamma: 0.99                  # discount (horizon 250 steps)
  lmbda: 0.95                  # GAE lambda
  clip_epsilon: 0.2            # PPO ratio clip
  entropy_coeff: 1.0e-3        # entropy bonus weight
  critic_coeff: 0.5            # value-loss weight
  max_grad_norm: 0.5           # gradient clipping
  hidden: [256, 256]           # MLP widths of actor and critic
  init_log_std: -1.0           # initial log std of the action distribution (before tanh)
  init_alpha: 0.2              # initial mode of alpha (null: 0.5, the middle of [0, 1]); 0.2: an open, compliant hand to start; 0.75 starts with a grip that holds a part
                               # (held-start curricula: with 0.2 the policy lets go at once and drops the part, reports/README.md session 40)
  reward_scale: 0.1            # the learner sees Eq. 1's reward times this (returns of order 10, not 100)
  joint_speed_scale: 0.5       # policy action 1.0 = this fraction of the pi rad/s joint speed limit
  checkpoint_every_frames: 100000  # atomic checkpoint period
  eval_every_frames: 200000    # deterministic evaluation period
  eval_trials: 20              # fixed trials of that evaluation (seeds eval_seed + i)
  eval_seed: 1000000           # far from the 500-trial eval's seeds 0..499
  init: scratch                # scratch: the paper's PPO from scratch; bc: clone the actor on demonstrations first; policy: start from init_policy
  init_policy: null            # policy: a trained policy file (actor + observation normalization), e.g. to fine-tune under another perception; bc: the clone starts from it and keeps its normalization
  demos: []                    # bc: `nasra demos` run dirs (aggregated); empty: the latest runs/demos/*
  bc_epochs: 30                # bc: passes over the demonstrations
  bc_lr: 1.0e-3                # bc: Adam learning rate of the cloning
  bc_batch: 512                # bc: minibatch size of the cloning
  bc_lr_schedule: cosine       # bc: cosine (bc_lr annealed to 0 over the cloning: a finer fit), or constant (every clone made before 2026-12-19)
  bc_loss: mse                 # bc: mse (the mode's error in action units; the NLL fits only the scale), or nll (the likelihood: every clone
                               # before 2026-12-19; its clones blur the gripper's decisions, reports/README.md session 25)
  critic_warmup_iters: 0       # first iterations that fit only the critic (keeps a cloned actor while the value catches up)
  in_hand_starts: 0.0          # curriculum: fraction of training episodes that start with the part grasped (evaluation: never)
  over_seat_starts: 0.0        # curriculum: fraction that start with the part held 4.5-10 cm above its seat, within 6 cm of its axis
                               # (a teleport after an in-hand grasp: the last stage practised from its own start; evaluation: never)
  reverse_starts: 0.0          # reverse curriculum (nasra/rl/curriculum.py): fraction that start held on the path from 1 cm over the seat
                               # (depth 0) up, across and down to the pick pose (depth 1), no deeper than a frontier that moves on as it succeeds
  reverse_step: 0.025          # reverse: share of the path the frontier moves on by (the path is 0.62-0.89 m long: ~1.8 cm)
  reverse_band: 0.05           # reverse: half the reverse starts lie in [frontier - band, frontier], half in [0, frontier]
  reverse_advance_at: 0.5      # reverse: the band's success rate that moves the frontier on
  reverse_window: 64           # reverse: band episodes per decision
  reverse_end: in_hand         # reverse: in_hand, the path ends held at the pick pose (depth 1); pick, it goes on with the hand open
                               # at the grasp pose, up 10 cm and back to the home pose (depth 2: the pick start, the curriculum's last stage)
  reverse_closing: 0.0         # reverse_end=pick: depths (1, 1 + this] are the grasp half done, the hand at the grasp pose closed part of the
                               # way with the arm still (1: closed, as held; 1 + this: open); the open hand's path then fills (1 + this, 2]
  reverse_gate: per_kind       # reverse: per_kind, the worst part kind's band success decides (each kind at least 1/8 of the window);
                               # pooled, all band episodes' (session 39's run R: the frontier moved on while every gear failed)
  reverse_replay: uniform      # reverse: the replayed half's depths: uniform on [0, frontier]; failing, each 0.05-wide bin drawn in
                               # proportion to its recent failure rate (at least 0.1): Florensa et al.'s starts of middling success,
                               # not the mastered ones (session 46: 24/24 seated at depth 0, 2-7/24 at 0.25-1.0)
