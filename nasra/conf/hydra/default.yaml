# Run dirs under runs/ (git-ignored); sweeps in their own multirun dir.
run:
  dir: runs/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
sweep:
  dir: runs/multirun/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
