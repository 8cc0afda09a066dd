# nasra train controller=ppo: TorchRL PPO (hyperparameters: conf/controller/ppo.yaml, controller.hparams).
defaults:
  - nasra_schema
  - _self_
  - hydra: default
  - cell: default
  - robot: ur5e
  - gripper: jamming
  - objects/seen@objects
  - randomization: default
  - noise: gaussian
  - perturbation: pushes
  - reward: eq1
  - perception: state
  - controller: ppo
  - collector: processes  # processes | local | ray (conf/collector/): processes trained fastest here (nasra bench, session 34)
  - logger: mlflow
  - experiment: null
  - debug: null
seed: 0
resume: null   # a training run dir: continue from its checkpoints/last.pt
