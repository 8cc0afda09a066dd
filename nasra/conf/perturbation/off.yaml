# @package _global_
perturbation_enabled: false
