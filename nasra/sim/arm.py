"""UR5e arm built from its published DH parameters (standard DH convention).

Each DH link i becomes one body carrying hinge joint i about its local z; the child body sits at
(a_i, 0, d_i) rotated by Rx(alpha_i). Collision geometry is primitive capsules along the DH segments.
Actuators are `general` actuators whose gain/bias are switched at run time between a velocity servo
(gain kv, bias -kv*qdot) and a plain torque interface (gain 1); gravity compensation is routed through
the actuators (`actgravcomp`), so it shares the torque limits like a real controller's feed-forward.
"""

from __future__ import annotations

import mujoco
import numpy as np

from nasra import names
from nasra.config import RobotConfig

# Published UR5e facts (Universal Robots DH table and technical specification).
DH_D = (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996)
DH_A = (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0)
DH_ALPHA = (np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0)
LINK_MASS = (3.761, 8.058, 2.846, 1.37, 1.3, 0.365)
SPEED_LIMIT = (np.pi,) * 6  # rad/s
TORQUE_LIMIT = (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)  # N*m
JOINT_RANGE = ((-2 * np.pi, 2 * np.pi),) * 2 + ((-np.pi, np.pi),) + ((-2 * np.pi, 2 * np.pi),) * 3
LINK_RADIUS = (0.06, 0.054, 0.04, 0.035, 0.035, 0.032)


def _quat_rx(angle: float) -> list[float]:
    return [float(np.cos(angle / 2)), float(np.sin(angle / 2)), 0.0, 0.0]


def dh_forward_kinematics(q: np.ndarray) -> np.ndarray:
    """4x4 pose of the flange in the arm-base frame from the DH table (numpy reference model)."""
    pose = np.eye(4)
    for i in range(6):
        ct, st = np.cos(q[i]), np.sin(q[i])
        ca, sa = np.cos(DH_ALPHA[i]), np.sin(DH_ALPHA[i])
        link = np.array(
            [
                [ct, -st * ca, st * sa, DH_A[i] * ct],
                [st, ct * ca, -ct * sa, DH_A[i] * st],
                [0.0, sa, ca, DH_D[i]],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
        pose = pose @ link
    return pose


def build_arm(parent: mujoco.MjsBody, params: RobotConfig) -> mujoco.MjsBody:
    """Add the six links under `parent`; returns the flange body (where the gripper mounts)."""
    body = parent
    for i in range(6):
        pos = [0.0, 0.0, 0.0] if i == 0 else [DH_A[i - 1], 0.0, DH_D[i - 1]]
        quat = [1.0, 0.0, 0.0, 0.0] if i == 0 else _quat_rx(DH_ALPHA[i - 1])
        body = body.add_body(name=names.ARM_LINKS[i], pos=pos, quat=quat, gravcomp=1.0)
        seg = np.array([DH_A[i], 0.0, DH_D[i]])
        length = float(np.linalg.norm(seg))
        r = LINK_RADIUS[i]
        body.explicitinertial = True
        body.mass = LINK_MASS[i]
        body.ipos = (seg / 2).tolist()
        inertia = LINK_MASS[i] * (3 * r**2 + max(length, 2 * r) ** 2) / 12
        body.inertia = [inertia] * 3
        body.add_joint(
            name=names.ARM_JOINTS[i],
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0, 0, 1],
            range=list(JOINT_RANGE[i]),
            armature=params.armature[i],
            damping=params.damping,
            actgravcomp=True,
            actfrclimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            actfrcrange=[-TORQUE_LIMIT[i], TORQUE_LIMIT[i]],
        )
        # joint housing (a short capsule about the joint axis) plus the link segment
        body.add_geom(
            name=f"{names.ARM_LINKS[i]}_joint",
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            fromto=[0, 0, -r * 0.8, 0, 0, r * 0.8],
            size=[r, 0, 0],
            rgba=[0.55, 0.6, 0.68, 1],
            contype=names.ROBOT_CONTYPE,
            conaffinity=names.ROBOT_CONAFFINITY,
            mass=0.0,
        )
        if length > 1e-6:
            body.add_geom(
                name=f"{names.ARM_LINKS[i]}_seg",
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                fromto=[0, 0, 0, *seg.tolist()],
                size=[r * 0.8, 0, 0],
                rgba=[0.7, 0.72, 0.78, 1],
                contype=names.ROBOT_CONTYPE,
                conaffinity=names.ROBOT_CONAFFINITY,
                mass=0.0,
            )
    flange = body.add_body(name=names.FLANGE, pos=[0.0, 0.0, DH_D[5]], gravcomp=1.0)
    flange.add_site(name=names.FLANGE_SITE, size=[0.005, 0, 0])
    return flange


def add_arm_actuators(spec: mujoco.MjSpec, params: RobotConfig) -> None:
    """One `general` actuator per joint, starting as velocity servos (see `set_arm_mode`)."""
    for i in range(6):
        spec.add_actuator(
            name=names.ARM_ACTUATORS[i],
            target=names.ARM_JOINTS[i],
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gaintype=mujoco.mjtGain.mjGAIN_FIXED,
            gainprm=[params.kv[i]] + [0.0] * 9,
            biastype=mujoco.mjtBias.mjBIAS_AFFINE,
            biasprm=[0.0, 0.0, -params.kv[i]] + [0.0] * 7,
            ctrllimited=mujoco.mjtLimited.mjLIMITED_FALSE,
            forcelimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            forcerange=[-TORQUE_LIMIT[i], TORQUE_LIMIT[i]],
        )
