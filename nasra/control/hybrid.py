"""The hybrid controller's two low-level halves: the rigid-arm servo and the pneumatic regulator.

Arm: each joint's `general` actuator is either a velocity servo (force = kv * (qd_cmd - qd), the
motor drive of a real UR) or a raw torque input (force = ctrl). Both are torque-saturated at the UR5e
limits and gravity compensation is added by MuJoCo through the actuators (`actgravcomp`).
Gripper: see nasra.sim.gripper.GripperDrive.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from nasra import names
from nasra.config import RobotConfig
from nasra.sim.arm import SPEED_LIMIT

TorqueLaw = Callable[[mujoco.MjData], np.ndarray]


class ArmServo:
    def __init__(self, model: mujoco.MjModel, robot: RobotConfig):
        self.model = model
        self.ids = np.array([model.actuator(n).id for n in names.ARM_ACTUATORS])
        self.kv = np.asarray(robot.kv, dtype=float)
        self.speed_limit = np.asarray(SPEED_LIMIT) * robot.speed_scale
        self.mode = ""
        self.velocity_mode()

    def velocity_mode(self) -> None:
        if self.mode != "velocity":
            self.model.actuator_gainprm[self.ids, 0] = self.kv
            self.model.actuator_biasprm[self.ids, 2] = -self.kv
            self.mode = "velocity"

    def torque_mode(self) -> None:
        if self.mode != "torque":
            self.model.actuator_gainprm[self.ids, 0] = 1.0
            self.model.actuator_biasprm[self.ids, 2] = 0.0
            self.mode = "torque"

    def command_velocity(self, data: mujoco.MjData, qd: np.ndarray) -> None:
        self.velocity_mode()
        data.ctrl[self.ids] = np.clip(qd, -self.speed_limit, self.speed_limit)

    def command_torque(self, data: mujoco.MjData, tau: np.ndarray) -> None:
        self.torque_mode()
        data.ctrl[self.ids] = tau


class Command:
    """One control-step command: arm joint velocities (rad/s) or a torque law evaluated every physics
    step (so an impedance loop runs at the physics rate, like a 500 Hz robot controller), plus the
    gripper's jamming level alpha and closure c, and the raw action (for the smoothness term)."""

    __slots__ = ("qd", "torque_law", "alpha", "closure", "action")

    def __init__(
        self,
        alpha: float,
        closure: float,
        qd: np.ndarray | None = None,
        torque_law: TorqueLaw | None = None,
        action: np.ndarray | None = None,
    ):
        if (qd is None) == (torque_law is None):
            raise ValueError("a Command takes exactly one of qd or torque_law")
        self.qd, self.torque_law = qd, torque_law
        self.alpha, self.closure = float(alpha), float(closure)
        self.action = action
