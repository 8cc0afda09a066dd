# Three-finger granular-jamming gripper: k(alpha) = k_soft * (1 + (kappa - 1) * alpha).
coupling: paper      # paper: closure c = alpha (7-D action); decoupled: closure is an 8th action
alpha_min: 0.0       # the action's alpha in [0, 1] maps onto [alpha_min, alpha_max]
alpha_max: 1.0
k_soft: 0.2          # un-jammed finger-joint stiffness, N*m/rad (jammed: kappa * k_soft = 2 N*m/rad)
kappa: 10.0          # jammed / un-jammed stiffness ratio ("roughly 10x")
b_soft: 0.01         # joint damping at alpha=0, N*m*s/rad; scales with sqrt(k) (constant damping ratio)
max_torque: 3.0      # pneumatic torque limit per finger joint, N*m
response_s: 0.1      # regulator time constant, s: alpha and closure lag the command (first order); 0 = instant (the paper). >0 adds the regulator state to the observation
link_lengths: [0.045, 0.04, 0.035]  # finger links from root to tip, m
theta_open: [-0.35, 0.0, 0.0]       # rest angles at closure 0, rad (positive curls inward)
theta_closed: [1.0, -1.0, 0.0]      # rest angles at closure 1: the root curls in, the distal links stay parallel (pads, not tips, grip)
pad_solref: [0.01, 1.0]  # soft pads: contact time constant (s) and damping ratio
pad_friction: 1.0
tcp_offset: 0.11     # grasp centre below the flange, m
