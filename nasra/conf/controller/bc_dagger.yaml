# "BC + DAgger" (an extra, labelled row): the PPO actor cloned on the reactive expert's demonstrations and
# the DAgger rounds (`nasra demos demos.learner=...`), with no RL after it. `nasra train controller=bc_dagger`
# clones (controller.hparams.demos=[...]); `nasra eval controller=bc_dagger` evaluates the result.
defaults:
  - ppo_bc
  - _self_
name: bc_dagger
hparams:
  total_frames: 0           # cloning alone
