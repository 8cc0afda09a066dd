# Run dirs under runs/ (git-ignored); sweeps in their own multirun dir.
# Multiruns (-m) go through a real launcher: joblib (local processes, n_jobs=-1: one job per core) by
# default; hydra/launcher=ray (a Ray cluster), submitit_slurm (SLURM) or submitit_local (nasra[dist]).
defaults:
  - override launcher: joblib
run:
  dir: runs/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
sweep:
  # absolute (the launch dir): a Ray or SLURM worker that starts elsewhere still writes here
  dir: ${hydra.runtime.cwd}/runs/multirun/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
callbacks:
  nasra_sweep:  # one MLflow store per sweep, runs tagged nasra.sweep (nasra/sweep.py)
    _target_: nasra.sweep.SweepCallback
