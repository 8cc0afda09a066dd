# @package _global_
# Every eval Table 1 and the unseen table need, as one Hydra multirun: 3 controllers x {seen, unseen}
# parts, 500 paired trials each (trial i: seed i), on whichever launcher is chosen:
#   nasra eval experiment=table1 [hydra/launcher=ray|submitit_slurm] [logger.tracking_uri=http://...]
#   nasra report report.sweep=latest
# NASRA is the policy `nasra eval controller=ppo` picks (the latest finished local training run, else
# reports/policy/policy.pt); Figure 2's training curves come from reports/policy/runs.txt.
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      controller: ppo,pid_rigid,impedance_soft  # the longest evals first: parallel launchers finish sooner
      +objects: seen,unseen
eval:
  trials: 500
  seed: 0
