# Gaussian sensor noise, one std per sensor. noise=off switches all of it off.
q: 0.002         # joint positions, rad
qd: 0.02         # joint velocities, rad/s
f_ext: 1.0       # external-force estimate, N (and N*m)
tactile: 0.05    # touch sensors, N
part_pos: 0.002  # perceived part position, m
part_yaw: 0.03   # perceived part yaw, rad
target_pos: 0.0005  # perceived seat position, m
depth: 0.002     # perception=pointcloud: overhead depth per pixel, m
occlusion: 0.0   # perception=pointcloud: probability per frame of a lost rectangle of the depth image (noise=occlusion)
