"""Which contacts make a trial's peak impact force? Replays eval trials and attributes F_col to contact pairs.

    MUJOCO_GL=egl python scripts/force_sources.py 23,78,301 controller=ppo_bc controller.name=ppo_bc_w2c \
        controller.checkpoint=reports/policy/ppo_bc_w2c.pt

Each trial seed is run as `nasra eval` runs it (the same config, controller and seed), except that the
physics substeps of a held command are stepped one mj_step at a time in Python instead of one
mujoco.rollout call (the same trajectory, bit for bit: tests/test_metrics.py). After every substep
each contact between a robot geom and a non-robot geom is measured (mj_contactForce, normal
component). Printed per trial: the peak F_col the task's meter reports, then the (robot body, other body)
pairs with the largest normal force, when and in which task phase it happened. The finger-pad contacts with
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
from nasra.rollout import run_episode
from nasra.task.assembly import AssemblyTask


class ContactLog:
    """Substeps one at a time (in place of the task's OpenLoopSubsteps) and keeps, per (robot body, other
    body), the largest normal force and when it happened. Robot bodies: the tree under arm_base, as the
    force sensors and the pointcloud segmentation have it."""

    def __init__(self, task: AssemblyTask):
        self.task, self.substeps = task, task.substeps
        self.model: mujoco.MjModel | None = None  # each reset builds a new model: bind to it on first use
        self.peak: dict[tuple[str, str], tuple[float, str]] = collections.defaultdict(lambda: (0.0, ""))
        self.f6 = np.zeros(6)

    def run(self, m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
        if m is not self.model:
            self.model = m
            self.robot = m.body_rootid == m.body_rootid[m.body(names.ARM_BASE).id]
            self.part = m.body(names.PART).id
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
    task.open_loop = log = ContactLog(task)  # type: ignore[assignment]
    for seed in seeds:
        log.peak.clear()
        rec = run_episode(task, controller, seed)
        outcome = "seated" if rec["success"] else rec["failure_reason"]
        print(f"seed {seed}: {rec['part']}, {outcome}, peak F_col {rec['peak_impact_force_n']:.1f} N (filtered)")
        for (robot, other), (force, when) in sorted(log.peak.items(), key=lambda kv: -kv[1][0])[:4]:
            print(f"    {force:7.1f} N  {robot} on {other}  ({when})")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: python scripts/force_sources.py <seed,seed,...> [eval overrides...]")
    main([int(s) for s in sys.argv[1].split(",")], sys.argv[2:])
