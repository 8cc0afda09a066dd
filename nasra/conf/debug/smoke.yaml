# @package _global_
# Shrinks any run to seconds.
eval:
  trials: 4
  workers: 1
sim:
  episodes: 1
cell:
  horizon_s: 2.0
