# Pixel RL: the overhead RGB-D frame at low resolution in the observation, encoded by a small CNN that
# PPO trains end to end with the policy (nasra/perception/image.py, nasra/rl/models.py FusedInput).
# Depth noise and occlusion: noise.depth, noise.occlusion.
kind: cnn
width: 64    # pixels: the common pixel-RL size (64-84); the CNN's strides assume at least 36x36
height: 64
