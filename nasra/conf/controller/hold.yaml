# Holds the arm still with the gripper at a fixed alpha: a test controller.
_target_: nasra.control.baselines.Hold
name: hold
alpha: 0.0   # alpha = closure, held on every step (0: open and soft)
