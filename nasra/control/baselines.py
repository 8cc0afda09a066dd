"""Scripted controllers: the paper's two baselines (PID-Rigid, Impedance-Soft) and two test controllers.

Every controller has `name`, `reset(task, obs)` (after task.reset) and `act(obs, info) -> Command`. The
baselines use only the observation, the robot's own kinematic model (a private MjData of task.model)
and the part's CAD geometry; never the simulator's true part pose. Both share PickPlacePlanner.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from nasra.control.hybrid import Command
from nasra.control.ik import N_ARM, ArmKinematics, contact_closure, dls, orientation_error
from nasra.control.planner import PickPlacePlanner, PlannerParams
from nasra.task.assembly import AssemblyTask


def _params(planner: dict[str, Any] | None) -> PlannerParams:
    return PlannerParams(**dict(planner or {}))


class Hold:
    """Arm still (zero joint velocity), gripper at alpha = closure = `alpha` (default 0: open and soft)."""

    def __init__(self, name: str = "hold", alpha: float = 0.0):
        self.name, self.alpha = name, alpha

    def reset(self, task: AssemblyTask, obs: np.ndarray) -> None:
        pass

    def act(self, obs: np.ndarray, info: dict) -> Command:
        return Command(self.alpha, self.alpha, qd=np.zeros(N_ARM))


class RandomPolicy:
    """Uniform random actions over the action box ([-1, 1] velocities, [0, 1] gripper entries).

    The generator is seeded in reset from `seed` and the trial seed, so a trial's actions do not depend
    on which worker runs it or in what order."""

    def __init__(self, name: str = "random", seed: int = 0):
        self.name, self.seed = name, seed

    def reset(self, task: AssemblyTask, obs: np.ndarray) -> None:
        self.task = task
        self.rng = np.random.default_rng([self.seed, task.seed])

    def act(self, obs: np.ndarray, info: dict) -> Command:
        a = self.rng.uniform(-1.0, 1.0, self.task.n_action)
        a[N_ARM:] = (a[N_ARM:] + 1.0) / 2.0
        return self.task.command_from_action(a)


class _PlannedBaseline:
    """Shared reset: the robot's kinematics and the planner on the perceived poses."""

    name: str
    params: PlannerParams

    def reset(self, task: AssemblyTask, obs: np.ndarray) -> None:
        if "latent" in task.layout.sizes:
            from nasra.cli import UserError

            raise UserError(f"{self.name} plans on a part pose: use perception=state or perception=pointcloud, not {task.cfg.perception.kind}")
        self.s = task.layout.slices()
        self.kin = ArmKinematics(task.model)
        self.dt = task.control_dt
        q = obs[self.s["q"]].astype(float)
        _, rot = self.kin.update(q)
        geom = task.cell.geometry
        dz = PickPlacePlanner.grasp_offset(self.params, geom.height)
        touch = contact_closure(task.model, task.cfg.gripper, geom.radius, geom.height - dz, -dz)
        self.planner = PickPlacePlanner(self.params, self.dt, self.s, geom.height, touch)
        self.planner.reset(obs, rot)


class PidRigid(_PlannedBaseline):
    """PID-Rigid: planner waypoints -> damped-least-squares IK -> joint-space PID on joint-velocity
    commands (feed-forward of the reference velocity through the DLS inverse), gripper jammed (alpha=1).

    qd_cmd = J^+ v_ref + kp e + ki integral(e) + kd de/dt,   e = q_ik - q_measured (noisy encoders),
    with de/dt low-passed (time constant `kd_filter_s`) and the integral clamped at `i_limit`."""

    def __init__(
        self,
        name: str = "pid_rigid",
        alpha: float = 1.0,
        kp: float = 8.0,
        ki: float = 2.0,
        kd: float = 0.0,
        kd_filter_s: float = 0.05,
        i_limit: float = 0.05,
        ik_damping: float = 0.05,
        planner: dict[str, Any] | None = None,
    ):
        self.name, self.alpha = name, alpha
        self.kp, self.ki, self.kd, self.kd_filter_s, self.i_limit = kp, ki, kd, kd_filter_s, i_limit
        self.ik_damping = ik_damping
        self.params = _params(planner)

    def reset(self, task: AssemblyTask, obs: np.ndarray) -> None:
        super().reset(task, obs)
        self.q_ref = obs[self.s["q"]].astype(float)
        self.integral = np.zeros(N_ARM)
        self.e_prev: np.ndarray | None = None
        self.de = np.zeros(N_ARM)

    def act(self, obs: np.ndarray, info: dict) -> Command:
        pos, vel, rot, closure = self.planner.update(obs)
        self.q_ref = self.kin.solve(self.q_ref, pos, rot, damping=self.ik_damping)
        j = self.kin.jacobian()  # at q_ref, from the last IK iteration
        qd_ff = dls(j, np.concatenate([vel, np.zeros(3)]), self.ik_damping)
        e = self.q_ref - obs[self.s["q"]]
        self.integral = np.clip(self.integral + e * self.dt, -self.i_limit, self.i_limit)
        if self.e_prev is not None:
            a = self.dt / (self.kd_filter_s + self.dt)
            self.de += a * ((e - self.e_prev) / self.dt - self.de)
        self.e_prev = e
        qd = qd_ff + self.kp * e + self.ki * self.integral + self.kd * self.de
        return Command(self.alpha, closure, qd=qd)


class ImpedanceSoft(_PlannedBaseline):
    """Impedance-Soft: Cartesian impedance (Hogan 1985) on the planner's reference, gripper held soft.

    tau = J(q)^T [ K_t (x_d - x) + D_t (v_d - v) ;  K_r log(R_d R^T) - D_r omega ] + g(q).
    g(q) is not in the returned law: MuJoCo already adds gravity compensation through the arm's
    actuators (actgravcomp), so the law returns only the J^T(...) term. It runs at the physics rate
    (every substep) and reads only the arm's joint encoders (data.qpos/qvel of the six arm joints)
    through the robot's own kinematic model."""

    def __init__(
        self,
        name: str = "impedance_soft",
        alpha: float = 0.15,
        k_trans: float = 800.0,
        d_trans: float = 80.0,
        k_rot: float = 40.0,
        d_rot: float = 3.0,
        planner: dict[str, Any] | None = None,
    ):
        self.name, self.alpha = name, alpha
        self.k_t, self.d_t, self.k_r, self.d_r = k_trans, d_trans, k_rot, d_rot
        self.params = _params(planner)

    def act(self, obs: np.ndarray, info: dict) -> Command:
        pos, vel, rot, closure = self.planner.update(obs)
        kin, k_t, d_t, k_r, d_r = self.kin, self.k_t, self.d_t, self.k_r, self.d_r
        wrench = np.zeros(6)

        def law(data: mujoco.MjData) -> np.ndarray:
            q, qd = data.qpos[:N_ARM], data.qvel[:N_ARM]
            x, r = kin.update(q)
            j = kin.jacobian()
            twist = j @ qd
            wrench[:3] = k_t * (pos - x) + d_t * (vel - twist[:3])
            wrench[3:] = k_r * orientation_error(r, rot) - d_r * twist[3:]
            return j.T @ wrench

        return Command(self.alpha, closure, torque_law=law)
