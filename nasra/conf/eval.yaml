# nasra eval: paired trials of one controller (trial i uses seed eval.seed + i).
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
eval:
  trials: 500        # number of trials
  seed: 0            # trial i uses seed + i for everything random in it
  workers: null      # null: one worker process per core
  videos: 0          # record the first K trials as MP4
  deterministic: true
