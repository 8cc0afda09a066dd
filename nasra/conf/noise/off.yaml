# @package _global_
noise_enabled: false
