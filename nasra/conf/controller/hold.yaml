# Holds the arm still with the gripper open: a test controller.
_target_: nasra.control.baselines.Hold
name: hold
