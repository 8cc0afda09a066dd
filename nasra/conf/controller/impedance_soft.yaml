# Impedance-Soft baseline: Cartesian impedance (Hogan 1985) through the torque interface; gripper soft.
# tau = J^T (K (x_d - x) + D (v_d - v)); gravity compensation g(q) is added by MuJoCo (actgravcomp).
_target_: nasra.control.baselines.ImpedanceSoft
name: impedance_soft
alpha: 0.15         # jamming level held throughout (soft)
k_trans: 1500.0     # translational stiffness, N/m
d_trans: 200.0      # translational damping, N*s/m
k_rot: 40.0         # rotational stiffness, N*m/rad
d_rot: 3.0          # rotational damping, N*m*s/rad
planner:            # nasra.control.planner.PlannerParams (defaults there)
  speed: 0.4
  fine_speed: 0.08
  accel: 1.5
  squeeze: 0.7
