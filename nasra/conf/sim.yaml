# nasra sim / export-xml / gripper: the cell and a rollout.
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
  - controller: pid_rigid
  - logger: mlflow
  - experiment: null
  - debug: null
seed: 0
sim:
  episodes: 3      # episodes to roll out

