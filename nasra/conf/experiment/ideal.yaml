# @package _global_
# No sensor noise, no pushes, no randomization: the ceiling a controller reaches in a perfect world.
defaults:
  - override /noise: "off"  # quoted: YAML reads a bare off as false
  - override /perturbation: "off"  # quoted: YAML reads a bare off as false
  - override /randomization: "off"  # quoted: YAML reads a bare off as false
