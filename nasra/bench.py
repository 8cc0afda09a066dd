"""Speed figures (`nasra bench`): the physics ceiling and what the env adds on top of it.

Ratios are measured side by side in one run on the same trajectory: the env's steps are recorded
(controls and pushes), then replayed with bare mj_step from the same initial state."""

from __future__ import annotations

import time

import mujoco
import numpy as np

from nasra.config import NasraConfig
from nasra.task.assembly import AssemblyTask


def env_vs_raw(cfg: NasraConfig, steps: int = 250, seed: int = 0, repeats: int = 3) -> dict[str, float]:
    """Env step rate vs bare mj_step on the same trajectory (random actions). Best of `repeats`."""
    task = AssemblyTask(cfg)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-0.3, 0.3, size=(steps, task.n_action))
    actions[:, 6:] = rng.uniform(0, 1, size=(steps, task.n_action - 6))
    env_best = raw_best = np.inf
    for _ in range(repeats):
        task.reset(seed)
        m, d = task.model, task.data
        start = mujoco.MjData(m)
        mujoco.mj_copyData(start, m, d)
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        ctrl_log, xfrc_log = [], []
        n = 0
        t0 = time.perf_counter()
        for a in actions:
            _, _, term, trunc, _ = task.step(task.command_from_action(a))
            n += 1
            if term or trunc:
                break
        env_s = time.perf_counter() - t0
        # record the controls the env produced, by replaying its command path without timing
        task.reset(seed)
        for a in actions[:n]:
            task.drive.apply(task.data, *_alpha_closure(task, a))
            task.servo.command_velocity(task.data, task.command_from_action(a).qd)
            task.pushes.apply(task.data.xfrc_applied, task.data.time)
            ctrl_log.append(task.data.ctrl.copy())
            xfrc_log.append(task.data.xfrc_applied.copy())
            for _ in range(task.substeps):
                mujoco.mj_step(task.model, task.data)
        state = np.zeros(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, start, state, spec)
        mujoco.mj_setState(m, d, state, spec)
        # the gripper gains of the last step stay in the model: raw replay uses the env's final gains,
        # which leaves the contact and solver work (what costs) unchanged
        sub = task.substeps
        t0 = time.perf_counter()
        for ctrl, xfrc in zip(ctrl_log, xfrc_log):
            d.ctrl[:] = ctrl
            d.xfrc_applied[:] = xfrc
            for _ in range(sub):
                mujoco.mj_step(m, d)
        raw_s = time.perf_counter() - t0
        env_best = min(env_best, env_s / n)
        raw_best = min(raw_best, raw_s / n)
    sub = task.substeps
    return {
        "substeps": sub,
        "raw_mj_step_per_s": sub / raw_best,
        "physics_ceiling_env_steps_per_s": 1.0 / raw_best,
        "env_steps_per_s": 1.0 / env_best,
        "env_overhead_pct": 100.0 * (env_best / raw_best - 1.0),
    }


def _alpha_closure(task: AssemblyTask, a: np.ndarray) -> tuple[float, float]:
    cmd = task.command_from_action(a)
    return cmd.alpha, cmd.closure
