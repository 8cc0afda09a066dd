"""Which contacts make a trial's peak impact force? Replays eval trials and attributes F_col to geom pairs.

    MUJOCO_GL=egl python scripts/force_sources.py 23,78,301 controller=ppo_bc controller.name=ppo_bc_w2c \
        controller.checkpoint=reports/policy/ppo_bc_w2c.pt

Each trial seed is run as `nasra eval` runs it (the same config, controller and seed), except that the
physics substeps of a held command are stepped one mj_step at a time in Python instead of one
mujoco.rollout call (the same trajectory up to float rounding; tests/test_metrics.py). After every
substep each contact between a robot geom and a non-robot geom is measured (mj_contactForce, normal
component). Printed per trial: the peak F_col the task's meter reports, then the robot/other geom pairs
with the largest normal force, when and in which task phase it happened. The finger-pad contacts with
the part are the grasp (not in F_col) and are left out.
"""

from __future__ import annotations

import collections
import sys

import mujoco
import numpy as np

from nasra import names
from nasra.cli import compose_config
from nasra.control import make_controller
from nasra.task.assembly import AssemblyTask


class ContactLog:
    """Substeps one at a time (in place of OpenLoopSubsteps) and keeps, per (robot geom, other geom), the
    largest normal force and when it happened."""

    def __init__(self, task: AssemblyTask):
        self.task, self.m = task, task.model
        self.substeps = task.substeps
        root = self.m.body(names.ARM_BASE).id
        self.robot = np.array([self._under(b, root) for b in range(self.m.nbody)])
        self.part = self.m.body(names.PART).id
        self.peak: dict[tuple[str, str], tuple[float, str]] = collections.defaultdict(lambda: (0.0, ""))
        self.f6 = np.zeros(6)

    def _under(self, body: int, root: int) -> bool:
        while body > 0 and body != root:
            body = self.m.body_parentid[body]
        return body == root

    def run(self, m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
        out = np.zeros((self.substeps, m.nsensordata))
        for i in range(self.substeps):
            mujoco.mj_step(m, d)
            out[i] = d.sensordata
            self._record(m, d)
        return out

    def _record(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        for i in range(d.ncon):
            b1, b2 = m.geom_bodyid[d.contact[i].geom1], m.geom_bodyid[d.contact[i].geom2]
            if self.robot[b1] == self.robot[b2]:
                continue
            rb, ob = (b1, b2) if self.robot[b1] else (b2, b1)
            if ob == self.part and m.body(rb).name.startswith("finger"):
                continue  # the grasp
            mujoco.mj_contactForce(m, d, i, self.f6)
            key = (m.body(rb).name, m.body(ob).name or "world")
            if self.f6[0] > self.peak[key][0]:
                self.peak[key] = (float(self.f6[0]), f"t = {d.time:.2f} s, {self.task.phase()}")


def main(seeds: list[int], overrides: list[str]) -> None:
    cfg = compose_config("eval", overrides)
    task, controller = AssemblyTask(cfg), make_controller(cfg)
    for seed in seeds:
        obs, info = task.reset(seed)
        task.open_loop = log = ContactLog(task)  # type: ignore[assignment]
        controller.reset(task, obs)
        term = trunc = False
        while not (term or trunc):
            obs, _, term, trunc, info = task.step(controller.act(obs, info))
        outcome = "seated" if info["is_success"] else info["failure_reason"]
        print(f"seed {seed}: {info['part']}, {outcome}, peak F_col {task.peak_collision:.1f} N (filtered)")
        for (robot, other), (force, when) in sorted(log.peak.items(), key=lambda kv: -kv[1][0])[:4]:
            print(f"    {force:7.1f} N  {robot} on {other}  ({when})")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: python scripts/force_sources.py <seed,seed,...> [eval overrides...]")
    main([int(s) for s in sys.argv[1].split(",")], sys.argv[2:])
