"""The robot's own kinematic model: TCP forward kinematics, Jacobians and damped-least-squares IK.

Everything runs on a private MjData of the cell model with only the six arm joints set, so it uses
what a real controller knows (its kinematic model and its encoders), never the simulator's state.
"""

from __future__ import annotations

import mujoco
import numpy as np

from nasra import names
from nasra.config import GripperConfig

N_ARM = 6


def tool_down(yaw: float) -> np.ndarray:
    """Rotation of a tool pointing straight down (tool z = -world z) with its x axis at `yaw`."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])


def tool_yaw(rot: np.ndarray) -> float:
    """Yaw of a tool's x axis about world z."""
    return float(np.arctan2(rot[1, 0], rot[0, 0]))


def orientation_error(rot: np.ndarray, rot_d: np.ndarray) -> np.ndarray:
    """Rotation vector (world frame) that takes `rot` to `rot_d`: the log map of rot_d @ rot.T."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, (rot_d @ rot.T).ravel())
    err = np.empty(3)
    mujoco.mju_quat2Vel(err, quat, 1.0)
    return err


def dls(j: np.ndarray, twist: np.ndarray, damping: float) -> np.ndarray:
    """Damped-least-squares inverse of the 6xN Jacobian j applied to a twist (or pose error):
    J^T (J J^T + damping^2 I)^-1 twist."""
    return j.T @ np.linalg.solve(j @ j.T + damping**2 * np.eye(6), twist)


class ArmKinematics:
    """FK and the 6x6 geometric Jacobian (linear; angular) of the TCP site as functions of q."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.data = mujoco.MjData(model)
        self.site = model.site(names.TCP_SITE).id
        self.jac = np.zeros((6, model.nv))

    def update(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Set the arm joints to q; returns the TCP position and rotation matrix (copies)."""
        m, d = self.model, self.data
        d.qpos[:N_ARM] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        return d.site_xpos[self.site].copy(), d.site_xmat[self.site].reshape(3, 3).copy()

    def jacobian(self) -> np.ndarray:
        """Jacobian at the q of the last `update`: rows 0-2 linear, 3-5 angular velocity."""
        mujoco.mj_jacSite(self.model, self.data, self.jac[:3], self.jac[3:], self.site)
        return self.jac[:, :N_ARM]

    def solve(
        self, q0: np.ndarray, pos: np.ndarray, rot: np.ndarray, damping: float = 0.05, iters: int = 20, tol: float = 1e-4
    ) -> np.ndarray:
        """Damped-least-squares IK from q0 to the TCP pose (pos, rot):
        dq = J^T (J J^T + lambda^2 I)^-1 e, with e = (position error, rotation vector)."""
        q = np.array(q0, dtype=float)
        for _ in range(iters):
            p, r = self.update(q)
            err = np.concatenate([pos - p, orientation_error(r, rot)])
            if np.linalg.norm(err) < tol:
                break
            q += dls(self.jacobian(), err, damping)
        return q


def contact_closure(
    model: mujoco.MjModel, grip: GripperConfig, radius: float, z_top: float, z_bottom: float, n: int = 41
) -> float:
    """Smallest closure c at which the fingers' free rest shape (gripper kinematics, no contact) reaches
    a vertical cylinder of `radius` about the TCP axis, between heights z_top and z_bottom relative to
    the TCP (negative: below). The grasp squeezes by commanding a closure beyond this."""
    data = mujoco.MjData(model)
    tcp = model.site(names.TCP_SITE).id
    adr = [model.jnt_qposadr[model.joint(names.finger_joint(0, s)).id] for s in range(len(grip.link_lengths))]
    bodies = [model.body(names.finger_segment(0, s)).id for s in range(len(grip.link_lengths))]
    t = np.linspace(0.0, 1.0, 11)
    for c in np.linspace(0.0, 1.0, n):
        data.qpos[adr] = grip.rest_angles(c)
        mujoco.mj_kinematics(model, data)
        rot_t = data.site_xmat[tcp].reshape(3, 3).T
        for b, length in zip(bodies, grip.link_lengths, strict=True):
            axis = data.xmat[b].reshape(3, 3)[:, 2]
            pts = (data.xpos[b] + np.outer(t * length, axis) - data.site_xpos[tcp]) @ rot_t.T  # TCP frame
            z = -pts[:, 2]  # TCP frame z points down along the tool: height relative to the TCP is -z
            band = (z <= z_top + grip.link_radius) & (z >= z_bottom - grip.link_radius)
            if band.any() and np.hypot(pts[band, 0], pts[band, 1]).min() <= radius + grip.link_radius:
                return float(c)
    return 1.0
