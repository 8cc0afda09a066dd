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
report:
  out_dir: reports          # tables and figures land here together, only once every one is made
  controllers: [pid_rigid, impedance_soft, ppo]   # Table 1 rows (ppo = NASRA), in this order
  extras: [ppo_in_hand, bc_dagger, ppo_bc, ppo_bc_w2c, ppo_bc_w2s_floor, bc_dagger_mse, bc_w2t, ppo_bc_w2t_fls4, sac]   # extra, labelled rows after them, each shown only when it has an eval
  eval_runs:                # pin eval runs: report.eval_runs.seen.ppo=<run id>; null: the latest FINISHED eval
    seen: {pid_rigid: null, impedance_soft: null, ppo: null}
    unseen: {pid_rigid: null, impedance_soft: null, ppo: null}
  train_runs: []            # pin PPO training runs (Figure 2); empty: <policy_dir>/runs.txt, else latest per seed
  policy_dir: reports/policy
  min_trials: 1             # when picking the latest eval, skip runs with fewer trials (e.g. 500)
  allow_missing: false      # development only: tables from the runs present, marked INCOMPLETE
  alpha_figure: true        # roll out trial 0 of each eval's config to plot alpha over an episode
  log_mlflow: true          # log the files as artifacts of a report run (tag nasra.command=report)
  sweep: null               # only runs of one multirun: its id (tag nasra.sweep, printed at the sweep's end) or latest
