# The Gaussian noise plus occlusion of the overhead camera: with this probability per frame a random
# rectangle (a quarter to a half of each image side) of the depth image is lost (perception=pointcloud).
defaults:
  - gaussian
  - _self_
occlusion: 0.3
