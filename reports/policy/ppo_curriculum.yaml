cell:
  task: assemble
  reach_tol: 0.03
  reach_height: 0.1
  timestep: 0.002
  action_filter: 0.2
  action_space: tool
  tool_speed: 0.5
  tool_rate: 2.0
  tool_tilt: level
  tcp_floor: false
  control_hz: 25.0
  horizon_s: 10.0
  integrator: implicit
  impratio: 5.0
  table_center:
  - 0.35
  - 0.0
  table_half_size:
  - 0.7
  - 0.7
  - 0.02
  table_friction: 0.8
  pick_center:
  - 0.45
  - -0.25
  pick_half_extent:
  - 0.06
  - 0.06
  fixture_pos:
  - 0.45
  - 0.3
  fixture_half_size:
  - 0.15
  - 0.15
  fixture_height: 0.02
  seat_offsets:
    pin:
    - -0.075
    - -0.075
    bore:
    - 0.075
    - -0.075
    boss:
    - -0.075
    - 0.075
    cradle:
    - 0.075
    - 0.075
  seat_layout: fixed
  seat_clearance: 0.003
  seat_nominal:
    pin:
      bore_radius: 0.01
    bore:
      radius: 0.013
    boss:
      inner_radius: 0.029
    cradle: {}
  lateral_tol: 0.005
  cradle_lateral_tol: 0.02
  depth_tol: 0.006
  tilt_tol_deg: 10.0
  hold_s: 0.2
  camera_height: 1.2
  camera_fovy: 60.0
  collision_filter_s: 0.005
  f_limit_n: 140.0
robot:
  kv:
  - 400.0
  - 400.0
  - 250.0
  - 40.0
  - 40.0
  - 40.0
  armature:
  - 0.4
  - 0.4
  - 0.2
  - 0.05
  - 0.05
  - 0.05
  damping: 0.5
  base_pos:
  - 0.0
  - 0.0
  - 0.0
  home:
  - 2.78
  - -1.9
  - 1.9
  - -1.571
  - -1.571
  - 0.0
  home_noise: 0.05
  speed_scale: 1.0
gripper:
  coupling: paper
  alpha_min: 0.0
  alpha_max: 1.0
  k_soft: 0.2
  kappa: 10.0
  b_soft: 0.01
  max_torque: 3.0
  response_s: 0.1
  palm_radius: 0.04
  finger_radius: 0.036
  link_lengths:
  - 0.045
  - 0.04
  - 0.035
  link_radius: 0.009
  link_mass: 0.02
  palm_mass: 0.35
  theta_open:
  - -0.35
  - 0.0
  - 0.0
  theta_closed:
  - 1.0
  - -1.0
  - 0.0
  pad_solref:
  - 0.01
  - 1.0
  pad_friction: 1.0
  tcp_offset: 0.11
objects:
  name: seen
  parts:
  - name: gear
    kind: gear
    dims:
      tip_radius: 0.04
      root_radius: 0.034
      bore_radius: 0.01
      thickness: 0.02
      teeth: 14.0
    mass: 0.15
    friction: 0.8
  - name: shaft
    kind: shaft
    dims:
      radius: 0.013
      length: 0.09
    mass: 0.1
    friction: 0.8
  - name: housing
    kind: housing
    dims:
      outer_radius: 0.035
      inner_radius: 0.029
      height: 0.04
      top_thickness: 0.006
    mass: 0.2
    friction: 0.8
randomization:
  mass_scale:
  - 0.8
  - 1.2
  friction_scale:
  - 0.8
  - 1.2
  size_scale:
  - 0.97
  - 1.03
noise:
  q: 0.002
  qd: 0.02
  f_ext: 1.0
  tactile: 0.05
  part_pos: 0.002
  part_yaw: 0.03
  target_pos: 0.0005
  depth: 0.002
  occlusion: 0.0
perturbation:
  rate_hz: 0.3
  force_n:
  - 5.0
  - 25.0
  duration_s: 0.15
  links:
  - link3
  - link4
  - link5
reward:
  w1: 1.0
  w2: 0.001
  w3: 0.01
  w4: 50.0
  unheld_seat: at_release
  tilt_length: 0.1
  collision_linear: 0.0
  hold_potential: 0.0
  grasp_term: both_stages
  seat_when_lifted: false
  seat_approach_height: 0.04
  seat_path: manhattan
  grasp_fingers: 2
  failure: absorbing
  seat_precision: 1.0
  seat_precision_scale: 0.05
  grasp_precision: 1.0
  grasp_precision_scale: 0.02
  approach_stiffness: 1.0
  approach_stiffness_scale: 0.02
perception:
  kind: state
  width: 320
  height: 240
  held_z: true
  weights: null
  pretrained: true
logger:
  tracking_uri: sqlite:///runs/s56/G8Z.db
  experiment: nasra
controller:
  _target_: nasra.rl.policy.PPOController
  name: ppo_g8Z_level_kl5_w2_gb
  checkpoint: null
  deterministic: true
  hparams:
    algorithm: ppo
    total_frames: 40000000
    num_envs: 32
    frames_per_batch: 4096
    env_threads: 2
    update_threads: 2
    env_workers: 1
    epochs: 5
    minibatch_size: 512
    lr: 0.0003
    desired_kl: 0.005
    gripper_log_std: null
    fixed_log_std: null
    log_std_final: null
    log_std_decay_frames:
    - 0
    - 2000000
    bc_anchor: 0.0
    gamma: 0.99
    lmbda: 0.95
    clip_epsilon: 0.2
    entropy_coeff: 0.001
    critic_coeff: 0.5
    max_grad_norm: 0.5
    hidden:
    - 256
    - 256
    init_log_std: -1.0
    init_alpha: 0.9
    reward_scale: 0.1
    joint_speed_scale: 0.5
    checkpoint_every_frames: 100000
    eval_every_frames: 200000
    eval_trials: 20
    eval_seed: 1000000
    init: scratch
    init_policy: null
    demos: []
    bc_epochs: 30
    bc_lr: 0.001
    bc_batch: 512
    bc_lr_schedule: cosine
    bc_loss: mse
    critic_warmup_iters: 0
    in_hand_starts: 0.0
    over_seat_starts: 0.0
    reverse_starts: 0.9
    reverse_step: 0.025
    reverse_band: 0.05
    reverse_advance_at: 0.1
    reverse_window: 64
    reverse_end: pick
    reverse_closing: 0.1
    reverse_gate: per_kind
    reverse_replay: uniform
    collector:
      kind: processes
      num_collectors: 2
      env_threads: 1
eval:
  trials: 500
  seed: 0
  workers: null
  videos: 0
  deterministic: true
sim:
  episodes: 3
train: null
report:
  out_dir: reports
  controllers:
  - pid_rigid
  - impedance_soft
  - ppo
  extras:
  - ppo_in_hand
  - bc_dagger
  - ppo_bc
  - ppo_bc_w2c
  - ppo_bc_w2s_floor
  - bc_dagger_mse
  - bc_w2t
  - ppo_bc_w2t_fls4
  - sac
  eval_runs:
    seen:
      pid_rigid: null
      impedance_soft: null
      ppo: null
    unseen:
      pid_rigid: null
      impedance_soft: null
      ppo: null
  train_runs: []
  policy_dir: reports/policy
  min_trials: 1
  allow_missing: false
  alpha_figure: true
  log_mlflow: true
  sweep: null
bench:
  sections:
  - physics
  - env
  - train
  - sb3
  - latency
  num_envs: 32
  frames: 16384
  env_steps: 100
demos:
  expert: reactive
  teacher: null
  episodes: 500
  seed: 2000000
  joint_speed_scale: 0.5
  squeeze: 1.0
  reactive: {}
  learner: null
  beta: 0.5
  keep_failed: false
  workers: null
server:
  host: 127.0.0.1
  port: 5000
  backend_store_uri: null
  artifacts_destination: null
  workers: 2
  allowed_hosts: null
experiment: null
debug: null
seed: 0
resume: runs/train/s56_G8Z_seed0
out: null
noise_enabled: true
perturbation_enabled: true
randomization_enabled: true
