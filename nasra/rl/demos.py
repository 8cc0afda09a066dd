"""Demonstrations for the warm start, recorded in the policy's own action space.

Three demonstrators share `ActionSpaceExpert`: each labels a step with the 7-D action [joint velocities /
(speed limit * joint_speed_scale), alpha] and executes it through task.command_from_action exactly as the
policy's action would be, so a demonstration is something the policy can reproduce, clipping included.
Under the paper coupling the closure *is* alpha (open and compliant on approach, closed and jammed while
holding).
- `demos.expert=reactive` (the default, nasra.rl.reactive.ReactiveExpert): phases read off the observation.
- `demos.expert=planner` (`CoupledExpert`): PID-Rigid's planner and joint PID, its closure as alpha.
- `demos.expert=teacher` (`TeacherExpert`): a trained state policy (`demos.teacher`) acting on the privileged
  observation, the step as perception=state sees it, while the recorded observation is the task's own (e.g.
  perception=pointcloud): DAgger rounds with it distil the state policy into a vision student.

`record` rolls the expert out (optionally in shadow mode beside a learner, DAgger-style: the learner acts
with probability 1 - beta, the expert's label is stored either way) and keeps successful episodes.
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing as mp
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from nasra.config import NasraConfig, default_workers
from nasra.control.baselines import PidRigid
from nasra.task.assembly import AssemblyTask, action_scale

DEMOS_FILE = "demos.npz"
DEMOS_DIR = Path("runs") / "demos"


class ActionSpaceExpert:
    """What both demonstrators share: 7-D labels in policy units, executed as the policy's would be."""

    def __init__(self, joint_speed_scale: float):
        self.jss = joint_speed_scale

    def reset(self, task: AssemblyTask, obs: np.ndarray) -> None:
        if task.n_action != 7:
            raise ValueError("demonstrations are recorded for the paper coupling (7-D action)")
        if task.cfg.cell.action_space != "joint":
            raise ValueError("demonstrations are recorded as joint-velocity actions (cell.action_space=joint)")
        self.task = task
        self.limit = task.servo.speed_limit * self.jss
        self.exec_scale = action_scale(7, self.jss)

    def label(self, qd: np.ndarray, alpha: float) -> np.ndarray:
        """Joint velocities (rad/s) and alpha in [0, 1] -> the action the actor should output."""
        return np.concatenate([np.clip(qd / self.limit, -1.0, 1.0), [alpha]])

    def action(self, obs: np.ndarray, info: dict) -> np.ndarray:
        raise NotImplementedError

    def execute(self, action: np.ndarray):
        return self.task.command_from_action(action * self.exec_scale)

    def act(self, obs: np.ndarray, info: dict):
        return self.execute(self.action(obs, info))


class CoupledExpert(ActionSpaceExpert):
    """PID-Rigid (its joint-velocity commands are what the policy outputs) with its closure as alpha."""

    def __init__(self, base: PidRigid, joint_speed_scale: float):
        super().__init__(joint_speed_scale)
        self.base = base
        self.name = f"{base.name}_coupled"

    def reset(self, task: AssemblyTask, obs: np.ndarray) -> None:
        super().reset(task, obs)
        self.base.reset(task, obs)
        lo, hi = task.alpha_range
        self.alpha_lo, self.alpha_span = lo, max(hi - lo, 1e-9)

    def action(self, obs: np.ndarray, info: dict) -> np.ndarray:
        cmd = self.base.act(obs, info)
        assert cmd.qd is not None
        return self.label(cmd.qd, float(np.clip((cmd.closure - self.alpha_lo) / self.alpha_span, 0.0, 1.0)))


class TeacherExpert(ActionSpaceExpert):
    """A trained policy on `task.privileged_obs` (noisy true poses), labelling what the student should do."""

    def __init__(self, checkpoint: str, joint_speed_scale: float):
        from nasra.rl.policy import PPOController

        super().__init__(joint_speed_scale)
        self.teacher = PPOController(name="teacher", checkpoint=checkpoint, deterministic=True)
        if not np.allclose(self.teacher.scale, action_scale(7, joint_speed_scale)):
            raise ValueError(f"demos.teacher acts at joint_speed_scale {self.teacher.scale[0]}, demos.joint_speed_scale is {joint_speed_scale}")
        self.name = "teacher"

    def reset(self, task: AssemblyTask, obs: np.ndarray) -> None:
        super().reset(task, obs)
        self.teacher.reset(task, task.privileged_obs)

    def action(self, obs: np.ndarray, info: dict) -> np.ndarray:
        return self.teacher.action(self.task.privileged_obs)


def rollout(task: AssemblyTask, expert: ActionSpaceExpert, seed: int, learner=None, beta: float = 1.0) -> tuple[np.ndarray, np.ndarray, bool]:
    """One episode; returns (observations, expert labels, success). With a learner, the executed action
    is the learner's with probability 1 - beta at each step (seeded by the trial), the label always the expert's."""
    obs, info = task.reset(seed)
    expert.reset(task, obs)
    if learner is not None:
        learner.reset(task, obs)
    coin = np.random.default_rng([seed, 7])
    observations, labels = [], []
    term = trunc = False
    while not (term or trunc):
        label = expert.action(obs, info)
        observations.append(obs)
        labels.append(label)
        act = label if learner is None or coin.random() < beta else learner.action(obs)
        obs, _, term, trunc, info = task.step(expert.execute(act))
    return np.asarray(observations, dtype=np.float32), np.asarray(labels, dtype=np.float32), bool(info["is_success"])


def make_expert(cfg: NasraConfig) -> ActionSpaceExpert:
    """demos.expert=reactive (observation-only phases, nasra.rl.reactive), teacher (a trained state policy on
    the privileged observation) or planner (PID-Rigid's planner)."""
    from nasra.control import make_controller
    from nasra.rl.reactive import ReactiveExpert, ReactiveParams

    if cfg.demos.expert == "reactive":
        fields = {f.name for f in dataclasses.fields(ReactiveParams)}
        if unknown := sorted(set(cfg.demos.reactive) - fields):
            raise ValueError(f"demos.reactive: unknown ReactiveParams field(s) {', '.join(unknown)} (known: {', '.join(sorted(fields))})")
        return ReactiveExpert(cfg.demos.joint_speed_scale, ReactiveParams(**cfg.demos.reactive))
    if cfg.demos.expert == "teacher":
        if not cfg.demos.teacher:
            raise ValueError("demos.expert=teacher needs demos.teacher=<policy file, training run dir or MLflow run id>")
        return TeacherExpert(cfg.demos.teacher, cfg.demos.joint_speed_scale)
    base = make_controller(cfg)
    if not isinstance(base, PidRigid):
        raise ValueError(f"demos.expert=planner needs controller=pid_rigid (joint-velocity commands), not {base.name}")
    base.params.squeeze = cfg.demos.squeeze
    return CoupledExpert(base, cfg.demos.joint_speed_scale)


_worker: dict[str, Any] = {}


def _init_worker(cfg: NasraConfig) -> None:
    import torch

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    torch.set_num_threads(1)
    learner = None
    if cfg.demos.learner:
        from nasra.rl.policy import PPOController

        learner = PPOController(checkpoint=cfg.demos.learner, deterministic=True)
    _worker.update(cfg=cfg, task=AssemblyTask(cfg), expert=make_expert(cfg), learner=learner)


def _run(seed: int) -> tuple[int, np.ndarray, np.ndarray, bool]:
    w = _worker
    obs, act, ok = rollout(w["task"], w["expert"], seed, w["learner"], w["cfg"].demos.beta)  # beta only matters with a learner
    return seed, obs, act, ok


def record(cfg: NasraConfig, run_dir: Path) -> int:
    """`nasra demos`: roll the expert out (or DAgger with demos.learner) and write run_dir/demos.npz."""
    from nasra.cli import UserError

    d = cfg.demos
    try:
        make_expert(cfg)
    except ValueError as e:
        raise UserError(str(e)) from None
    t0 = time.perf_counter()
    seeds = [d.seed + i for i in range(d.episodes)]
    workers = max(1, min(d.workers or default_workers(), len(seeds)))
    mode = f"DAgger (learner {d.learner}, beta {d.beta})" if d.learner else "expert only"
    print(f"nasra demos: {d.episodes} episodes of the {d.expert} expert under c = alpha, {mode}, {workers} workers -> {run_dir}")
    kept_obs, kept_act, episode, successes = [], [], [], []
    env_steps = 0  # every episode's steps, kept or not: the sample cost of the demonstrations
    bar = tqdm(total=len(seeds), desc="demos", unit="episode", dynamic_ncols=True)
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=_init_worker, initargs=(cfg,)) as pool:
        for seed, obs, act, ok in pool.map(_run, seeds):
            successes.append(ok)
            env_steps += len(obs)
            if ok or d.keep_failed:
                kept_obs.append(obs)
                kept_act.append(act)
                episode.append(np.full(len(obs), seed))
            bar.update(1)
            bar.set_postfix(success=f"{np.mean(successes):.1%}")
    bar.close()
    if not kept_obs:
        raise UserError("no episode was kept (no success and demos.keep_failed=false)")
    run_dir.mkdir(parents=True, exist_ok=True)
    tmp = run_dir / "demos.tmp.npz"
    np.savez_compressed(tmp, obs=np.concatenate(kept_obs), action=np.concatenate(kept_act), episode=np.concatenate(episode))
    os.replace(tmp, run_dir / DEMOS_FILE)
    meta = {"episodes": d.episodes, "successes": int(np.sum(successes)), "kept_episodes": len(kept_obs),
            "samples": int(sum(len(o) for o in kept_obs)), "env_steps": env_steps, "joint_speed_scale": d.joint_speed_scale, "squeeze": d.squeeze,
            "reactive": dict(d.reactive),
            "learner": d.learner, "beta": d.beta if d.learner else 1.0, "seed": d.seed, "objects": cfg.objects.name, "expert": d.expert,
            "wall_s": round(time.perf_counter() - t0, 1)}  # fmt: skip
    (run_dir / "demos.json").write_text(json.dumps(meta, indent=1) + "\n")
    print(f"success {np.mean(successes):.1%} ({meta['successes']}/{d.episodes}); kept {meta['kept_episodes']} episodes, {meta['samples']} samples")
    return 0


def load_demos(dirs: list[str]) -> tuple[np.ndarray, np.ndarray, list[dict]]:
    """Observations and labels of one or more `nasra demos` runs (DAgger aggregates them); no dirs: the latest."""
    from nasra.cli import UserError

    if not dirs:
        found = sorted(DEMOS_DIR.glob(f"*/{DEMOS_FILE}"), key=lambda p: p.stat().st_mtime)
        if not found:
            raise UserError("init=bc needs demonstrations: run `nasra demos` first or set controller.hparams.demos=[<run dir>]")
        dirs = [str(found[-1].parent)]
    obs, act, metas = [], [], []
    for d in dirs:
        path = Path(d) / DEMOS_FILE
        if not path.is_file():
            raise UserError(f"controller.hparams.demos: no {DEMOS_FILE} in {d}")
        with np.load(path) as z:
            obs.append(z["obs"])
            act.append(z["action"])
        metas.append(json.loads((Path(d) / "demos.json").read_text()) | {"dir": str(d)})
    return np.concatenate(obs), np.concatenate(act), metas
