"""The hybrid soft-rigid end-effector: a palm and three jamming fingers at 120 degrees.

Each finger is a pseudo-rigid-body chain of hinged links. Each finger joint is a variable-stiffness
actuator  tau = k(alpha) * (theta*(c) - theta) - b(alpha) * theta_dot  with
k(alpha) = k_soft * (1 + (kappa - 1) * alpha): alpha is the jamming (vacuum) level, c the pneumatic
closure that sets the rest angles theta*. Damping keeps a constant damping ratio:
b(alpha) = b_soft * sqrt(k(alpha) / k_soft). Both are per-step updates of actuator parameters of the
(per-environment) MjModel, not a recompile. Every finger segment's collision geom is its soft pad.
"""

from __future__ import annotations

import mujoco
import numpy as np

from nasra import names
from nasra.config import GripperConfig

PALM_HALF_HEIGHT = 0.015


# Where this gripper holds a part (one definition for the planner and the task's grasp pose):
TIP_DROP = 0.037  # finger-tip contact height below the TCP as the fingers close, m
GRASP_FRAC = 0.5  # the tips close at this fraction of the part height
MIN_TCP_Z = 0.05  # lowest TCP height over the table at which the open finger tips clear it, m


def grasp_tcp_z(base_z: float, part_height: float, tip_drop: float = TIP_DROP, frac: float = GRASP_FRAC, min_z: float = MIN_TCP_Z) -> float:
    """TCP height of the grasp pose for a part whose base is at base_z."""
    return max(base_z + tip_drop + frac * part_height, min_z)


def build_gripper(flange: mujoco.MjsBody, p: GripperConfig) -> None:
    """Palm, fingers, pads, touch sites and the TCP site under the flange (flange z points out)."""
    palm = flange.add_body(name=names.PALM, gravcomp=1.0)
    palm.add_geom(
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[p.palm_radius, PALM_HALF_HEIGHT, 0],
        pos=[0, 0, PALM_HALF_HEIGHT],
        mass=p.palm_mass,
        rgba=[0.25, 0.25, 0.3, 1],
        contype=names.ROBOT_CONTYPE,
        conaffinity=names.ROBOT_CONAFFINITY,
    )
    palm.add_site(name=names.TCP_SITE, pos=[0, 0, p.tcp_offset], size=[0.006, 0, 0], rgba=[1, 0, 0, 0.5])
    n_seg = len(p.link_lengths)
    for f in range(names.N_FINGERS):
        phi = 2 * np.pi * f / names.N_FINGERS
        body = palm.add_body(
            name=names.finger_root(f),
            pos=[p.finger_radius * np.cos(phi), p.finger_radius * np.sin(phi), 2 * PALM_HALF_HEIGHT],
            quat=[np.cos(phi / 2), 0, 0, np.sin(phi / 2)],  # local x points radially outward
        )
        for s, length in enumerate(p.link_lengths):
            body = body.add_body(name=names.finger_segment(f, s), pos=[0, 0, 0] if s == 0 else [0, 0, p.link_lengths[s - 1]], gravcomp=1.0)
            body.add_joint(
                name=names.finger_joint(f, s),
                type=mujoco.mjtJoint.mjJNT_HINGE,
                axis=[0, -1, 0],  # positive angle curls the finger toward the palm axis
                range=[-0.6, 1.7],
                armature=2e-4,
            )
            body.add_geom(
                name=names.finger_pad(f, s),
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                fromto=[0, 0, 0, 0, 0, length],
                size=[p.link_radius, 0, 0],
                mass=p.link_mass,
                friction=[p.pad_friction, 0.01, 0.001],
                solref=list(p.pad_solref),
                condim=4,
                rgba=[0.9, 0.55, 0.2, 1],
                contype=names.ROBOT_CONTYPE,
                conaffinity=names.ROBOT_CONAFFINITY,
            )
            body.add_site(
                name=names.finger_touch(f, s),
                type=mujoco.mjtGeom.mjGEOM_BOX,
                pos=[0, 0, length / 2],
                size=[p.link_radius + 0.004, p.link_radius + 0.004, length / 2 + 0.004],
                rgba=[0, 0, 0, 0],
            )
            if s == n_seg - 1:
                body.add_site(name=names.finger_tip_site(f), pos=[0, 0, length], size=[0.004, 0, 0])


def add_gripper_actuators_and_sensors(spec: mujoco.MjSpec, p: GripperConfig) -> None:
    for f in range(names.N_FINGERS):
        for s in range(len(p.link_lengths)):
            spec.add_actuator(
                name=f"vsa_{names.finger_joint(f, s)}",
                target=names.finger_joint(f, s),
                trntype=mujoco.mjtTrn.mjTRN_JOINT,
                gaintype=mujoco.mjtGain.mjGAIN_FIXED,
                gainprm=[p.k_soft] + [0.0] * 9,
                biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                biasprm=[0.0, -p.k_soft, -p.b_soft] + [0.0] * 7,
                ctrllimited=mujoco.mjtLimited.mjLIMITED_FALSE,
                forcelimited=mujoco.mjtLimited.mjLIMITED_TRUE,
                forcerange=[-p.max_torque, p.max_torque],
            )
            spec.add_sensor(
                name=names.finger_touch(f, s),
                type=mujoco.mjtSensor.mjSENS_TOUCH,
                objtype=mujoco.mjtObj.mjOBJ_SITE,
                objname=names.finger_touch(f, s),
            )


class GripperDrive:
    """Writes (alpha, closure) into a model's finger actuators: the pneumatic regulator."""

    def __init__(self, model: mujoco.MjModel, p: GripperConfig):
        self.p = p
        ids = [
            model.actuator(f"vsa_{names.finger_joint(f, s)}").id
            for f in range(names.N_FINGERS)
            for s in range(len(p.link_lengths))
        ]
        self.ids = np.asarray(ids)
        self.model = model
        self.alpha: float | None = None
        self.closure: float | None = None
        self.rest = np.zeros(len(ids))

    def apply(self, data: mujoco.MjData, alpha: float, closure: float) -> None:
        """Write stiffness/damping into the model (only when alpha changed) and the rest angles into data."""
        if self.alpha != alpha:
            self.alpha = alpha
            k = self.p.stiffness(alpha)
            m = self.model
            m.actuator_gainprm[self.ids, 0] = k
            m.actuator_biasprm[self.ids, 1] = -k
            m.actuator_biasprm[self.ids, 2] = -self.p.damping(alpha)
        if self.closure != closure:
            self.closure = closure
            self.rest = np.tile(self.p.rest_angles(closure), names.N_FINGERS)
        data.ctrl[self.ids] = self.rest
