# @package _global_
# The paper's MDP as written, before the defaults that made PPO from scratch grasp (reports/README.md, sessions 8-12):
# R_task to the target position only, rewards end at a failure, pushing the part toward its seat counts before a grasp,
# alpha acts at once, joint-velocity actions are applied as given, and the actor's alpha starts at 0.5.
# Every policy shipped before 2026-12-17 (reports/policy/*.pt, except the new default runs) was trained and is
# evaluated under these values: `nasra eval controller=ppo_bc experiment=paper_mdp` (a policy trained under the
# other values is refused with a one-line error that names them).
reward:
  tilt_length: 0.0
  failure: end
  unheld_seat: current
gripper:
  response_s: 0.0
cell:
  action_filter: 1.0
controller:
  hparams:
    init_alpha: null
