# nasra report: Table 1, the unseen table and Figure 2 from the MLflow store (the cell config gives F_limit).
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
  - controller: hold
  - logger: mlflow
  - experiment: null
  - debug: null
seed: 0
