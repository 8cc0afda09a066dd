# UR5e drive parameters that are ours; the DH table, masses and limits are facts in nasra/sim/arm.py.
kv: [400.0, 400.0, 250.0, 40.0, 40.0, 40.0]   # velocity-servo gain per joint, N*m*s/rad
armature: [0.4, 0.4, 0.2, 0.05, 0.05, 0.05]   # reflected rotor inertia, kg*m^2
damping: 0.5                                  # joint viscous friction, N*m*s/rad
home: [2.78, -1.9, 1.9, -1.571, -1.571, 0.0]  # home pose, rad: tool down above the table centre
home_noise: 0.05                              # +- uniform randomization of the home pose, rad
speed_scale: 1.0                              # action 1.0 = this fraction of the pi rad/s limit
