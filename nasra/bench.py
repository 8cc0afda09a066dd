"""Speed figures (`nasra bench`, `nox -s bench`): the physics ceiling and what the env adds on top.

Measured side by side in one run on the same trajectory: the env steps a random-action episode
(timed); the same episode is stepped again untimed to record what reached MuJoCo (controls, pushes,
gripper gains) per control step; then bare mj_step replays that record from the same initial state
(timed). Best of `repeats` for each, so a noisy shared machine biases both the same way."""

from __future__ import annotations

import time
from pathlib import Path

import mujoco
import numpy as np

from nasra.config import NasraConfig
from nasra.task.assembly import AssemblyTask


def _actions(task: AssemblyTask, steps: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.uniform(-0.3, 0.3, size=(steps, task.n_action))
    a[:, 6:] = rng.uniform(0.0, 1.0, size=(steps, task.n_action - 6))
    return a


def _timed_env(task: AssemblyTask, actions: np.ndarray, seed: int) -> tuple[float, int]:
    task.reset(seed)
    n = 0
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = task.step(task.command_from_action(a))
        n += 1
        if term or trunc:
            break
    return time.perf_counter() - t0, n


def _record(task: AssemblyTask, actions: np.ndarray, seed: int) -> tuple[mujoco.MjData, list[tuple[np.ndarray, ...]]]:
    task.reset(seed)
    start = mujoco.MjData(task.model)
    mujoco.mj_copyData(start, task.model, task.data)
    ids = task.drive.ids
    log = []
    for a in actions:
        m, d = task.model, task.data
        task.step(task.command_from_action(a))  # leaves this step's ctrl, pushes and gains in place
        log.append((d.ctrl.copy(), d.xfrc_applied.copy(), m.actuator_gainprm[ids].copy(), m.actuator_biasprm[ids].copy()))
    return start, log


def _timed_raw(task: AssemblyTask, start: mujoco.MjData, log: list) -> float:
    m, d = task.model, task.data
    mujoco.mj_copyData(d, m, start)
    ids, sub, step = task.drive.ids, task.substeps, mujoco.mj_step
    t0 = time.perf_counter()
    for ctrl, xfrc, gain, bias in log:
        d.ctrl[:] = ctrl
        d.xfrc_applied[:] = xfrc
        m.actuator_gainprm[ids] = gain
        m.actuator_biasprm[ids] = bias
        for _ in range(sub):
            step(m, d)
    return time.perf_counter() - t0


def env_vs_raw(cfg: NasraConfig, steps: int = 250, seed: int = 0, repeats: int = 3) -> dict[str, float]:
    """Env control steps/s vs bare mj_step on the same trajectory."""
    task = AssemblyTask(cfg)
    actions = _actions(task, steps, seed)
    env_best = raw_best = np.inf
    for _ in range(repeats):
        env_s, n = _timed_env(task, actions, seed)
        start, log = _record(task, actions[:n], seed)
        raw_s = _timed_raw(task, start, log)
        env_best, raw_best = min(env_best, env_s / n), min(raw_best, raw_s / n)
    sub = task.substeps
    return {
        "part": task.cell.part.name,
        "substeps": sub,
        "raw_mj_step_per_s": sub / raw_best,
        "physics_ceiling_env_steps_per_s": 1.0 / raw_best,
        "env_steps_per_s": 1.0 / env_best,
        "env_overhead_pct": 100.0 * (env_best / raw_best - 1.0),
    }


def main(cfg: NasraConfig, run_dir: Path) -> int:
    print(f"nasra bench: env vs raw physics, {cfg.cell.substeps} substeps of {cfg.cell.timestep * 1e3:.1f} ms per control step")
    print(f"{'seed':>4} {'part':<14} {'raw mj_step/s':>14} {'ceiling steps/s':>16} {'env steps/s':>12} {'overhead':>9}")
    rows = []
    for seed in range(6):
        r = env_vs_raw(cfg, seed=seed)
        rows.append(r)
        print(f"{seed:>4} {r['part']:<14} {r['raw_mj_step_per_s']:>14.0f} {r['physics_ceiling_env_steps_per_s']:>16.0f} {r['env_steps_per_s']:>12.0f} {r['env_overhead_pct']:>8.1f}%")
    total_raw = sum(1.0 / r["physics_ceiling_env_steps_per_s"] for r in rows)
    total_env = sum(1.0 / r["env_steps_per_s"] for r in rows)
    print(f"overall env overhead over raw physics: {100 * (total_env / total_raw - 1):.1f}%")
    return 0
