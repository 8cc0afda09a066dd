"""The collision-force metric: an impact is seen, and its filtered peak does not depend on the timestep."""

import mujoco
import numpy as np
import pytest

from nasra.cli import compose_config
from nasra.control.hybrid import Command
from nasra.task.assembly import AssemblyTask


def drive_into_table(timestep: float, speed: float = 0.3) -> AssemblyTask:
    """Tool driven straight down at `speed` (velocity servo, torque-saturated) until it hits the table."""
    cfg = compose_config("sim", ["noise=off", "perturbation=off", "randomization=off", f"cell.timestep={timestep}"])
    task = AssemblyTask(cfg)
    task.reset(0)
    m, d = task.model, task.data
    jac = np.zeros((6, m.nv))
    for _ in range(60):
        mujoco.mj_jacSite(m, d, jac[:3], jac[3:], task.ids.tcp)
        j = jac[:, :6]
        qd = j.T @ np.linalg.solve(j @ j.T + 1e-4 * np.eye(6), np.array([0, 0, -speed, 0, 0, 0]))
        task.step(Command(0.0, 0.0, qd=qd))
    return task


def test_impact_peak_survives_halving_the_timestep():
    coarse = drive_into_table(0.002).peak_collision
    fine = drive_into_table(0.001).peak_collision
    assert coarse > 100.0  # a hard impact of the arm on the table is measured (hundreds of N)
    # measured: 931 N at 2 ms, 906 N at 1 ms
    assert fine == pytest.approx(coarse, rel=0.15)


def test_grasp_contacts_are_not_collisions():
    """PID-Rigid seats a part holding it with two or more fingers: pad-part contacts do not count in F_col,
    and with no other contact F_col is exactly zero, not the float residue of subtracting the grasp from
    robot-vs-anything (1.5e-15 N on this trial before FORCE_RESOLUTION_N)."""
    from nasra.control import make_controller
    from nasra.rollout import run_episode

    cfg = compose_config("eval", ["controller=pid_rigid", "noise=off", "perturbation=off"])
    task = AssemblyTask(cfg)
    log = []
    rec = run_episode(task, make_controller(cfg), seed=1, on_step=lambda t, info: log.append((t.meter.fingers_on_part(), info["collision_force"])))
    held = [force for fingers, force in log if fingers >= 2]
    assert rec["success"] and len(held) > 20  # the part was held by two or more fingers through the carry
    assert all(force == 0.0 for force in held)
    assert rec["peak_impact_force_n"] < 5.0


def test_open_loop_substeps_are_the_mj_step_loop_bit_for_bit():
    """A held command's substeps run in one mujoco.rollout call; the same episode stepped by a Python
    loop of mj_step (with pushes and noise on) gives the same state exactly and the same peak forces. The loop
    applies each command at once, so the regulator lag is off here (gripper.response_s=0)."""
    cfg = compose_config("sim", ["perturbation.rate_hz=2.0", "gripper.response_s=0.0"])
    fast, loop = AssemblyTask(cfg), AssemblyTask(cfg)
    fast.reset(3)
    loop.reset(3)
    rng = np.random.default_rng(0)
    jac = np.zeros((6, fast.model.nv))
    touched = on_table = 0
    for _ in range(80):  # the tool driven down into the table, with random wrist motion and alpha
        mujoco.mj_jacSite(fast.model, fast.data, jac[:3], jac[3:], fast.ids.tcp)
        j = jac[:, :6]
        qd = j.T @ np.linalg.solve(j @ j.T + 1e-4 * np.eye(6), np.array([0, 0, -0.2, *rng.uniform(-0.5, 0.5, 3)]))
        cmd = Command(rng.uniform(), rng.uniform(), qd=qd)
        _, _, term, _, info = fast.step(cmd)
        m, d = loop.model, loop.data
        loop.drive.apply(d, cmd.alpha, cmd.closure)
        loop.servo.command_velocity(d, cmd.qd)
        loop.pushes.apply(d.xfrc_applied, d.time)
        peak = 0.0
        loop.meter.begin_control_step()
        for _ in range(loop.substeps):
            mujoco.mj_step(m, d)
            loop.meter.sample()
            peak = max(peak, loop.meter.collision)
        assert np.array_equal(fast.data.qpos, d.qpos) and np.array_equal(fast.data.qvel, d.qvel)
        assert np.array_equal(fast.data.sensordata, d.sensordata) and fast.data.time == d.time
        assert info["collision_force"] == pytest.approx(peak, rel=1e-9, abs=1e-9)
        assert fast.meter.table_force == loop.meter.table_force  # the part-on-table test of both paths
        touched += peak > 1.0
        on_table += fast.meter.part_on_table()
        if term:
            break
    assert touched > 0 and on_table > 0  # the comparison covered contact forces, not only free motion
