"""Physical and numerical facts of the simulated cell: gripper stiffness, arm kinematics, servo tracking,
grasp robustness versus jamming, and determinism. These tests assert what the physics must give; a
failure is a finding about the model, not a tolerance to loosen."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from nasra import names
from nasra.control.hybrid import ArmServo
from nasra.sim.arm import dh_forward_kinematics
from nasra.sim.cell import build_cell
from nasra.sim.characterize import characterize, tip_stiffness
from nasra.sim.gripper import GripperDrive

QUIET = ["perturbation=off", "noise=off", "randomization=off"]
N_ARM = 6


# --------------------------------------------------------------------------- gripper stiffness


def test_tip_stiffness_ratio_matches_kappa(cfg_factory):
    cfg = cfg_factory("sim", QUIET)
    (a0, k0), (a_half, k_half), (a1, k1) = tip_stiffness(cfg, [0.0, 0.5, 1.0])
    assert k0 > 0 and np.isfinite([k0, k_half, k1]).all()
    ratio = k1 / k0
    assert abs(ratio - cfg.gripper.kappa) <= 0.10 * cfg.gripper.kappa, (
        f"k_tip(1)/k_tip(0) = {ratio:.3f}, kappa = {cfg.gripper.kappa}"
    )
    # k(alpha) is linear in alpha, so the tip stiffness is too (small deflections)
    assert k0 < k_half < k1
    assert abs(k_half - (k0 + k1) / 2) <= 0.05 * k_half


def test_characterize_writes_table_and_plot(cfg_factory, tmp_path):
    cfg = cfg_factory("sim", QUIET)
    res = characterize(cfg, tmp_path, alphas=[0.0, 0.5, 1.0])
    for key in ("csv", "md", "png"):
        assert (tmp_path / f"gripper_stiffness.{key}").stat().st_size > 0
    assert len(res["rows"]) == 3 and res["kappa"] == cfg.gripper.kappa
    assert res["rows"][0]["k_model"] == pytest.approx(res["rows"][0]["k_tip"])
    # the measurement agrees with the joint-model prediction 1 / (u^T J K^-1 J^T u) at the same pose
    for r in res["rows"]:
        assert r["k_tip"] == pytest.approx(r["k_pred"], rel=0.05)


# --------------------------------------------------------------------------- arm kinematics


def test_forward_kinematics_matches_dh(cfg_factory):
    base = [0.1, -0.2, 0.05]
    cfg = cfg_factory("sim", [*QUIET, f"robot.base_pos=[{base[0]},{base[1]},{base[2]}]"])
    m = build_cell(cfg.cell, cfg.robot, cfg.gripper, cfg.objects.parts[0]).model
    d = mujoco.MjData(m)
    site = m.site(names.FLANGE_SITE).id
    rng = np.random.default_rng(0)
    lo, hi = m.jnt_range[:N_ARM, 0], m.jnt_range[:N_ARM, 1]
    for _ in range(20):
        q = rng.uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi))
        d.qpos[:N_ARM] = q
        mujoco.mj_kinematics(m, d)
        ref = dh_forward_kinematics(q)
        pos = d.site_xpos[site] - np.asarray(base)
        rot = d.site_xmat[site].reshape(3, 3)
        assert np.linalg.norm(pos - ref[:3, 3]) < 1e-3, f"q={q}: position error {np.linalg.norm(pos - ref[:3, 3]):.2e} m"
        assert np.abs(rot - ref[:3, :3]).max() < 1e-3, f"q={q}: rotation error {np.abs(rot - ref[:3, :3]).max():.2e}"


# --------------------------------------------------------------------------- velocity servo


def test_velocity_servo_tracks_in_free_space(cfg_factory):
    cfg = cfg_factory("sim", QUIET)
    m = build_cell(cfg.cell, cfg.robot, cfg.gripper, cfg.objects.parts[0]).model
    d = mujoco.MjData(m)
    servo, drive = ArmServo(m, cfg.robot), GripperDrive(m, cfg.gripper)
    d.qpos[:N_ARM] = cfg.robot.home  # tool down, high above the table centre
    drive.apply(d, 0.5, 0.5)
    mujoco.mj_forward(m, d)
    qd_cmd = np.array([0.4, 0.0, 0.0, 0.6, -0.6, 1.2])  # shoulder pan and the wrist: stays in free space
    dt = m.opt.timestep
    n_transient, n_window = int(0.2 / dt), int(0.4 / dt)
    qd_sum = np.zeros(N_ARM)
    robot_contacts = 0
    for i in range(n_transient + n_window):
        servo.command_velocity(d, qd_cmd)
        mujoco.mj_step(m, d)
        if i >= n_transient:
            qd_sum += d.qvel[:N_ARM]
            robot_contacts += _robot_contacts(m, d)
    qd_mean = qd_sum / n_window
    assert robot_contacts == 0, "the tracking motion is not in free space"
    moving = qd_cmd != 0
    rel_err = np.abs(qd_mean[moving] - qd_cmd[moving]) / np.abs(qd_cmd[moving])
    assert rel_err.max() < 0.05, f"relative tracking error {rel_err} (mean qd {qd_mean}, commanded {qd_cmd})"
    assert np.abs(qd_mean[~moving]).max() < 0.05 * np.abs(qd_cmd).max(), f"joints commanded at rest drift: {qd_mean}"


def _robot_contacts(m: mujoco.MjModel, d: mujoco.MjData) -> int:
    n = 0
    for c in range(d.ncon):
        b1, b2 = m.geom_bodyid[d.contact[c].geom1], m.geom_bodyid[d.contact[c].geom2]
        n += int(
            m.body_rootid[b1] == m.body_rootid[m.body(names.ARM_BASE).id]
            or m.body_rootid[b2] == m.body_rootid[m.body(names.ARM_BASE).id]
        )
    return n


# --------------------------------------------------------------------------- grasp robustness

SHAKE_G = 1.0  # peak TCP acceleration of the shake, in g
SHAKE_HZ = 3.0


class _GraspRig:
    """Pick a part from the table with the real cell: DLS IK to the grasp point (tool down), fingers
    open around it, closure ramped to `closure` at jamming level alpha, lift 0.2 m, then shake the TCP
    along a circle in the x-z plane (joint velocity commands from the TCP Jacobian)."""

    def __init__(self, cfg, part_name: str):
        self.cfg = cfg
        part = next(p for p in cfg.objects.parts if p.name == part_name)
        self.built = build_cell(cfg.cell, cfg.robot, cfg.gripper, part)
        m = self.model = self.built.model
        self.tcp = m.site(names.TCP_SITE).id
        self.part = m.body(names.PART).id
        self.part_qpos = m.jnt_qposadr[m.joint(names.PART_JOINT).id]
        n_seg = len(cfg.gripper.link_lengths)
        self.finger_qpos = [
            m.jnt_qposadr[m.joint(names.finger_joint(f, s)).id] for f in range(names.N_FINGERS) for s in range(n_seg)
        ]
        self.jac = np.zeros((6, m.nv))

    def ik(self, d_scratch: mujoco.MjData, target: np.ndarray, q0: np.ndarray) -> np.ndarray:
        m, d = self.model, d_scratch
        d.qpos[:N_ARM] = q0
        for _ in range(100):
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            z_axis = d.site_xmat[self.tcp].reshape(3, 3)[:, 2]
            err = np.concatenate([target - d.site_xpos[self.tcp], np.cross(z_axis, [0.0, 0.0, -1.0])])
            if np.linalg.norm(err) < 1e-9:
                break
            mujoco.mj_jacSite(m, d, self.jac[:3], self.jac[3:], self.tcp)
            j = self.jac[:, :N_ARM]
            d.qpos[:N_ARM] += j.T @ np.linalg.solve(j @ j.T + 1e-6 * np.eye(6), err)
        assert np.linalg.norm(err) < 1e-6, "IK did not converge"
        return d.qpos[:N_ARM].copy()

    def tcp_rate(self, d: mujoco.MjData, v: np.ndarray) -> np.ndarray:
        mujoco.mj_jacSite(self.model, d, self.jac[:3], self.jac[3:], self.tcp)
        j = self.jac[:, :N_ARM]
        return j.T @ np.linalg.solve(j @ j.T + 1e-4 * np.eye(6), np.concatenate([v, np.zeros(3)]))

    def rel(self, d: mujoco.MjData) -> np.ndarray:
        """Part position in the TCP frame."""
        return d.site_xmat[self.tcp].reshape(3, 3).T @ (d.xpos[self.part] - d.site_xpos[self.tcp])

    def run(self, alpha: float, closure: float) -> dict:
        m, cfg = self.model, self.cfg
        d = mujoco.MjData(m)
        servo, drive = ArmServo(m, cfg.robot), GripperDrive(m, cfg.gripper)
        xy = np.asarray(cfg.cell.pick_center, dtype=float)
        qa = self.part_qpos
        d.qpos[qa : qa + 3] = [xy[0], xy[1], 0.0]
        d.qpos[qa + 3 : qa + 7] = [1.0, 0.0, 0.0, 0.0]
        grasp = np.array([xy[0], xy[1], self.built.geometry.grasp_height])
        d.qpos[:N_ARM] = self.ik(mujoco.MjData(m), grasp, np.asarray(cfg.robot.home))
        drive.apply(d, alpha, 0.0)
        d.qpos[self.finger_qpos] = d.ctrl[drive.ids]  # fingers open at their rest angles
        mujoco.mj_forward(m, d)
        assert _robot_contacts(m, d) == 0, "the open gripper touches something at the grasp pose"
        dt = m.opt.timestep
        w_max = [0.0]
        part_dof = m.jnt_dofadr[m.joint(names.PART_JOINT).id]

        def hold(seconds: float, fn) -> None:
            n = int(round(seconds / dt))
            for i in range(n):
                fn(i, n)
                mujoco.mj_step(m, d)
                w_max[0] = max(w_max[0], float(np.abs(d.qvel[part_dof + 3 : part_dof + 6]).max()))

        servo.command_velocity(d, np.zeros(N_ARM))
        hold(0.5, lambda i, n: drive.apply(d, alpha, closure * (i + 1) / n))  # pneumatic closure ramp
        hold(0.3, lambda i, n: None)
        r_grip = self.rel(d)
        hold(1.0, lambda i, n: servo.command_velocity(d, self.tcp_rate(d, np.array([0.0, 0.0, 0.2]))))
        hold(0.5, lambda i, n: servo.command_velocity(d, self.tcp_rate(d, np.zeros(3))))
        r_lift = self.rel(d)
        lifted_z = float(d.xpos[self.part][2])
        omega = 2 * np.pi * SHAKE_HZ
        v_amp = SHAKE_G * 9.81 / omega
        t0 = d.time
        slip_max = [0.0]

        def shake(i: int, n: int) -> None:
            s = d.time - t0
            servo.command_velocity(d, self.tcp_rate(d, v_amp * np.array([np.sin(omega * s), 0.0, np.cos(omega * s)])))
            slip_max[0] = max(slip_max[0], float(np.linalg.norm(self.rel(d) - r_lift)))

        hold(2.0, shake)
        hold(0.5, lambda i, n: servo.command_velocity(d, self.tcp_rate(d, np.zeros(3))))
        return {
            "lift_slip": float(np.linalg.norm(r_lift - r_grip)),
            "lifted_z": lifted_z,
            "shake_slip_max": slip_max[0],
            "shake_slip_final": float(np.linalg.norm(self.rel(d) - r_lift)),
            "part_omega_max": w_max[0],
            "finite": bool(np.isfinite(d.qpos).all()),
        }


def test_jammed_grip_survives_lift_and_shake_better_than_soft(cfg_factory):
    cfg = cfg_factory("sim", QUIET)
    rig = _GraspRig(cfg, "shaft")
    jammed = rig.run(alpha=1.0, closure=1.0)
    soft = rig.run(alpha=0.0, closure=1.0)
    report = f"alpha=1: {jammed}\nalpha=0: {soft}"
    assert jammed["finite"] and soft["finite"], report
    # the jammed grip lifts the part with the hand and keeps it through a 1 g, 3 Hz shake
    # (measured: 6.6 mm settling on lift, 14 mm peak slip in the soft pads during the shake)
    assert jammed["lifted_z"] > 0.15, report
    assert jammed["lift_slip"] < 0.01, report
    assert jammed["shake_slip_max"] < 0.03, report
    # a held part does not spin up (numerical blow-ups show here first)
    assert jammed["part_omega_max"] < 20.0, report
    # the same grip un-jammed (10x softer fingers) lets the part go during the shake
    assert soft["shake_slip_max"] > 0.05, report
    assert soft["shake_slip_max"] > 3 * jammed["shake_slip_max"], report


# --------------------------------------------------------------------------- determinism


def test_same_seed_same_trajectory(cfg_factory):
    from nasra.task.assembly import AssemblyTask

    cfg = cfg_factory("sim", [])  # noise, pushes and randomization on: every stream must be seeded
    actions = np.random.default_rng(123).uniform(-0.3, 1.0, size=(30, 7))
    actions[:, :6] = np.random.default_rng(7).uniform(-0.3, 0.3, size=(30, 6))

    def rollout(task: AssemblyTask, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        obs0, _ = task.reset(seed)
        obs, rew, qpos = [obs0], [], []
        for a in actions:
            o, r, term, trunc, _ = task.step(task.command_from_action(a))
            obs.append(o)
            rew.append(r)
            qpos.append(task.data.qpos.copy())
            if term or trunc:
                break
        return np.asarray(obs), np.asarray(rew), np.asarray(qpos)

    task = AssemblyTask(cfg)
    first = rollout(task, 11)
    again = rollout(task, 11)  # same instance, reset again
    fresh = rollout(AssemblyTask(cfg), 11)  # a new instance
    other = rollout(task, 12)
    for name, x, y, z in zip(("obs", "reward", "qpos"), first, again, fresh, strict=True):
        assert np.array_equal(x, y), f"{name} differs after re-reset with the same seed"
        assert np.array_equal(x, z), f"{name} differs between instances with the same seed"
    assert not np.array_equal(first[0][0], other[0][0]), "a different seed should give a different episode"
