# "SAC" (an extra, labelled row beside NASRA): TorchRL SAC on the same batched env, 7-D action and observation.
# `nasra train controller=sac` trains it; `nasra eval controller=sac` evaluates it (same policy file format as PPO).
_target_: nasra.rl.policy.PPOController
name: sac
checkpoint: null       # eval: checkpoint file, training run dir or MLflow run id; null: latest finished local sac run, else reports/policy/sac.pt
deterministic: true    # eval acts with the distribution's mode
hparams:               # training (schema: nasra.config.SACConfig)
  algorithm: sac
  total_frames: 1000000        # environment steps (the sample-efficiency issue's budget)
  num_envs: 16                 # MuJoCo datas stepped by the one batched TorchRL env
  frames_per_batch: 256        # frames collected between update rounds (num_envs x 16 steps)
  env_threads: 2               # threads stepping chunks of envs
  env_workers: 1               # >1: TorchRL ParallelEnv processes, each stepping num_envs / env_workers envs (see nasra bench)
  lr: 3.0e-4                   # Adam learning rate (actor, critics, temperature)
  gamma: 0.99                  # discount (horizon 250 steps)
  max_grad_norm: 10.0          # gradient clipping
  hidden: [256, 256]           # MLP widths of actor and twin critics (ReLU)
  init_log_std: -0.5           # unused by SAC's state-dependent scale (kept for the shared schema)
  batch_size: 256              # transitions per gradient step
  updates_per_frame: 0.0625    # gradient steps per environment frame (16 per batch of 256; ~20 ms each on this CPU)
  buffer_size: 1000000         # replay capacity (frames)
  init_random_frames: 10000    # uniform random actions first (capped at total_frames / 10); observation statistics freeze after them
  tau: 0.005                   # target-network soft-update rate
  alpha_init: 0.2              # initial entropy temperature, tuned toward the target entropy -|A|
  reward_scale: 0.1            # the learner sees Eq. 1's reward times this
  joint_speed_scale: 0.5       # policy action 1.0 = this fraction of the pi rad/s joint speed limit
  checkpoint_every_frames: 100000  # atomic checkpoint period (networks, targets, optimizers; not the replay buffer)
  eval_every_frames: 100000    # deterministic evaluation period
  eval_trials: 20              # fixed trials of that evaluation (seeds eval_seed + i)
  eval_seed: 1000000           # far from the 500-trial eval's seeds 0..499
  init: scratch                # scratch, or bc: clone the actor on demonstrations first; policy: start from init_policy
  init_policy: null            # policy: a trained policy file (actor + observation normalization), e.g. to fine-tune under another perception
  demos: []                    # bc: `nasra demos` run dirs; empty: the latest runs/demos/*
  bc_epochs: 30                # bc: passes over the demonstrations
  bc_lr: 1.0e-3                # bc: Adam learning rate of the cloning
  bc_batch: 512                # bc: minibatch size of the cloning
  critic_warmup_iters: 0       # first update rounds that fit only the critics (keeps a cloned actor meanwhile)
  in_hand_starts: 0.0          # curriculum: fraction of training episodes that start with the part grasped (evaluation: never)
  over_seat_starts: 0.0        # curriculum: fraction that start with the part held 4.5-10 cm above its seat (evaluation: never)
  reverse_starts: 0.0          # reverse curriculum: fraction that start held on the path seat -> pick pose (its other keys: ppo.yaml)
