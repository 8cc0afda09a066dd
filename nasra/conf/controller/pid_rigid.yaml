# PID-Rigid baseline: planner -> DLS IK -> joint-space PID on joint-velocity commands; gripper jammed.
_target_: nasra.control.baselines.PidRigid
name: pid_rigid
alpha: 1.0          # jamming level held throughout (rigid)
kp: 8.0             # joint PID proportional gain, (rad/s)/rad
ki: 2.0             # integral gain, (rad/s)/(rad*s)
kd: 0.0             # derivative gain on the low-passed error rate, (rad/s)/(rad/s)
kd_filter_s: 0.05   # low-pass time constant of the error rate, s
i_limit: 0.05       # clamp of the error integral, rad*s
ik_damping: 0.05    # damped-least-squares lambda
planner:            # nasra.control.planner.PlannerParams (defaults there)
  speed: 0.8
  fine_speed: 0.12
  accel: 3.0
  squeeze: 0.3
