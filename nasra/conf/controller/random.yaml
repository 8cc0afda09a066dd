# Uniform random actions over the action box: a test controller.
_target_: nasra.control.baselines.RandomPolicy
name: random
