# "PPO + in-hand starts" (an extra, labelled row; the NASRA row stays the paper's PPO): PPO from scratch, no
# demonstrations, with a start-state curriculum: half of the training episodes begin with the part already grasped
# at its pick pose (IK + closed fingers, nasra.task.assembly._grasp_at_start), so transport, insertion and release
# are rewarded long before a grasp is found by chance. Evaluation always starts from the home pose.
defaults:
  - ppo
  - _self_
name: ppo_in_hand
hparams:
  in_hand_starts: 0.5       # fraction of training episodes that start grasped
