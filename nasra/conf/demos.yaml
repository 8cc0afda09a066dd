# nasra demos: scripted demonstrations in the policy's 7-D action space (c = alpha) for init=bc.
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
demos:
  expert: reactive       # reactive: phases read off the observation (nasra/rl/reactive.py); planner: PID-Rigid's planner (controller=pid_rigid);
                         # teacher: the policy demos.teacher on the privileged (perception=state) observation, to distil it into a vision student
  teacher: null          # teacher: a trained state policy (file, training run dir or MLflow run id)
  episodes: 500          # expert episodes (episode i uses seed demos.seed + i)
  seed: 2000000          # apart from the evals' seeds 0.. and the training evals' 1000000..
  joint_speed_scale: 0.5 # must match controller.hparams.joint_speed_scale of the policy trained on them
  squeeze: 1.0           # planner: under c = alpha the grip closes fully (alpha = 1 while holding)
  reactive: {}           # reactive: fields of nasra.rl.reactive.ReactiveParams to change, e.g. {release_depth: 0.03}
  learner: null          # DAgger: a policy checkpoint that acts in the expert's shadow (labels stay the expert's)
  beta: 0.5              # DAgger: probability that the expert's action is executed at a step
  keep_failed: false     # keep unsuccessful episodes (useful for DAgger rounds)
  workers: null          # null: one per core
