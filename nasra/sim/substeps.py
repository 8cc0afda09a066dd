"""A control step's physics substeps in one C call (mujoco.rollout), for commands held open-loop.

A Python loop over mj_step leaves and re-enters the interpreter, and hands the GIL over, at every
substep: with two threads stepping different environments most of that handover is waiting. One
rollout call per control step runs all substeps in C with the GIL released. It steps the task's own
MjData from its current state and warm start, with its ctrl and xfrc_applied held, so the trajectory is
the loop's, bit for bit (tests/test_metrics.py); the sensor data of every substep comes back for the
contact meter. Rollout clears the data's warning counters and zeroes the user inputs it is not given
(qfrc_applied, mocap, eq_active, userdata), none of which the task uses.
"""

from __future__ import annotations

import mujoco
import numpy as np
from mujoco import rollout

STATE = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
CONTROL = int(mujoco.mjtState.mjSTATE_CTRL) | int(mujoco.mjtState.mjSTATE_XFRC_APPLIED)


class OpenLoopSubsteps:
    def __init__(self, substeps: int):
        self.substeps = substeps
        self.runner = rollout.Rollout(nthread=0)  # runs in the calling thread
        self.size: tuple[int, int, int, int] | None = None

    def _buffers(self, m: mujoco.MjModel) -> None:
        size = (mujoco.mj_stateSize(m, STATE), mujoco.mj_stateSize(m, CONTROL), m.nv, m.nsensordata)
        if size != self.size:  # parts differ in geoms, rarely in these sizes
            self.size = size
            n_state, n_control, nv, n_sensor = size
            self.state0 = np.zeros((1, n_state))
            self.control = np.zeros((1, self.substeps, n_control))
            self.warmstart = np.zeros((1, nv))
            self.sensordata = np.zeros((1, self.substeps, n_sensor))

    def run(self, m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
        """Step d by `substeps` mj_steps with its current controls; the sensor data after each step
        (substeps x nsensordata, a buffer reused by the next call)."""
        self._buffers(m)
        mujoco.mj_getState(m, d, self.state0[0], STATE)
        mujoco.mj_getState(m, d, self.control[0, 0], CONTROL)
        self.control[0, 1:] = self.control[0, 0]
        self.warmstart[0] = d.qacc_warmstart
        self.runner.rollout(
            [m], [d], self.state0, self.control, control_spec=CONTROL, skip_checks=True, nstep=self.substeps,
            initial_warmstart=self.warmstart, sensordata=self.sensordata,
        )  # fmt: skip
        return self.sensordata[0]
