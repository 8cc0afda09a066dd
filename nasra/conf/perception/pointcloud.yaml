# Part pose from the overhead depth camera: back-projection, table-plane removal, segmentation, pose
# (nasra/perception/pointcloud.py). Depth noise and occlusion: noise.depth, noise.occlusion.
kind: pointcloud
width: 320   # depth image, pixels: 320x240 is ~6 mm a pixel on the table, 160x120 (~12 mm) 2.5x faster and less accurate (README)
height: 240
held_z: true  # while held, correct the part's height from its top face seen past the palm (it slips down in the hand); false: carried rigidly
