"""The paper's metrics, one definition each (design.md, "Metrics").

Collision force F_col(t): total normal contact force between robot geoms (arm, palm, fingers) and any
non-robot geom, except finger-pad contacts with the target part (the intended grasp). Sampled every
physics step and passed through a first-order low-pass with time constant `cell.collision_filter_s`
(5 ms), discretised exactly (a = 1 - exp(-dt/tau)), so that single-step solver spikes do not make the
peak and the peak does not depend on the physics timestep. Contacts of the part with anything but the
robot are the assembly contact force, filtered the same way.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from nasra import names

COLLISION, ASSEMBLY = 0, 1
_FORCE = 1 << int(mujoco.mjtConDataField.mjCONDATA_FORCE)
_MAXFORCE = 2  # contact-sensor reduction: keep the `num` largest contacts, each in its contact frame
SLOTS = {"robot_any": 48, "grasp": 16, "part_any": 64, "part_robot": 32, "part_table": 8}
# F_col subtracts the grasp (tens of N) from robot-vs-anything, the assembly force part-vs-robot from
# part-vs-anything: with no other contact the difference is float residue (about 1e-15 N), not a force.
# A per-step sum below this counts as no contact, so a contact-free trial's peak is 0.0 N exactly.
FORCE_RESOLUTION_N = 1e-6


def _contact_sensor(spec: mujoco.MjSpec, name: str, obj: tuple, ref: tuple | None, num: int) -> None:
    spec.add_sensor(
        name=name,
        type=mujoco.mjtSensor.mjSENS_CONTACT,
        objtype=obj[0],
        objname=obj[1],
        reftype=ref[0] if ref else mujoco.mjtObj.mjOBJ_UNKNOWN,
        refname=ref[1] if ref else "",
        intprm=[_FORCE, _MAXFORCE, num],
    )


def add_force_sensors(spec: mujoco.MjSpec) -> None:
    """MuJoCo contact sensors whose normal components make F_col and the assembly force in C, inside
    mj_step: robot-vs-anything, each finger-vs-part (the grasp), part-vs-anything, part-vs-robot; and
    part-vs-table (is the part on the table: reward.seat_when_lifted)."""
    xbody, body = mujoco.mjtObj.mjOBJ_XBODY, mujoco.mjtObj.mjOBJ_BODY
    _contact_sensor(spec, "f_robot_any", (xbody, names.ARM_BASE), None, SLOTS["robot_any"])
    for f in range(names.N_FINGERS):
        _contact_sensor(spec, f"f_grasp{f}", (xbody, names.finger_root(f)), (body, names.PART), SLOTS["grasp"])
    _contact_sensor(spec, "f_part_any", (body, names.PART), None, SLOTS["part_any"])
    _contact_sensor(spec, "f_part_robot", (body, names.PART), (xbody, names.ARM_BASE), SLOTS["part_robot"])
    _contact_sensor(spec, "f_part_table", (body, names.PART), (body, names.TABLE), SLOTS["part_table"])


class ContactMeter:
    """F_col = robot-vs-anything minus finger-pads-vs-part; assembly = part-vs-anything minus part-vs-robot.
    Per physics step this is one matrix-vector product over the sensor data (normals of each slot)."""

    def __init__(self, model: mujoco.MjModel, filter_s: float):
        def normals(name: str) -> np.ndarray:
            s = model.sensor(name)
            return np.arange(s.adr[0], s.adr[0] + s.dim[0], 3)

        lo = min(model.sensor(n).adr[0] for n in ("f_robot_any", "f_part_robot"))
        hi = max(model.sensor(n).adr[0] + model.sensor(n).dim[0] for n in ("f_robot_any", "f_part_robot", "f_part_any"))
        self.window = slice(lo, hi)
        w = np.zeros((2 + names.N_FINGERS, hi - lo))
        w[COLLISION, normals("f_robot_any") - lo] = 1.0
        for f in range(names.N_FINGERS):
            w[COLLISION, normals(f"f_grasp{f}") - lo] -= 1.0
            w[2 + f, normals(f"f_grasp{f}") - lo] = 1.0
        w[ASSEMBLY, normals("f_part_any") - lo] = 1.0
        w[ASSEMBLY, normals("f_part_robot") - lo] -= 1.0
        self.weights = w[:2]
        self.finger_weights = w[2:]
        self.a = 1.0 - math.exp(-model.opt.timestep / filter_s) if filter_s > 0 else 1.0
        self.collision = self.assembly = 0.0
        self.view = np.zeros(0)  # bound to an MjData by attach()
        self.buf = np.zeros(hi - lo)
        self.raw = np.zeros(2)
        table = model.sensor("f_part_table")
        self.table_normals = slice(table.adr[0], table.adr[0] + table.dim[0], 3)  # a view, not a copy, per step
        self.table_view = np.zeros(0)
        self.table_buf = np.zeros(SLOTS["part_table"])
        self.table_force = 0.0  # the largest part-on-table normal force of the current control step

    def attach(self, data: mujoco.MjData) -> None:
        """Bind to one MjData (a view on its sensordata: no allocation per step) and zero the filter."""
        self.view = data.sensordata[self.window]
        self.table_view = data.sensordata[self.table_normals]
        self.table_force = 0.0
        self.collision = self.assembly = 0.0

    def sample(self) -> None:
        """Advance the filtered collision and assembly forces (N) by one physics step."""
        np.abs(self.view, out=self.buf)
        np.dot(self.weights, self.buf, out=self.raw)
        c, a = (0.0 if f < FORCE_RESOLUTION_N else f for f in self.raw.tolist())  # no mask array per physics step
        self.collision += self.a * (c - self.collision)
        self.assembly += self.a * (a - self.assembly)
        self.table_force = max(self.table_force, float(np.abs(self.table_view, out=self.table_buf).sum()))

    def sample_substeps(self, sensordata: np.ndarray) -> tuple[float, float]:
        """sample() for each row of a (substeps x nsensordata) record in turn; the peak filtered
        collision and assembly forces over these substeps (zero if none is positive)."""
        raw = np.abs(sensordata[:, self.window]) @ self.weights.T
        raw[raw < FORCE_RESOLUTION_N] = 0.0
        a, c, s = self.a, self.collision, self.assembly
        peak_c = peak_s = 0.0
        for raw_c, raw_s in raw.tolist():
            c += a * (raw_c - c)
            s += a * (raw_s - s)
            peak_c, peak_s = max(peak_c, c), max(peak_s, s)
        self.collision, self.assembly = c, s
        self.table_force = float(np.abs(sensordata[:, self.table_normals]).sum(axis=1).max())
        return peak_c, peak_s

    def fingers_on_part(self, min_force: float = 0.05) -> int:
        """Number of distinct fingers pressing on the part now."""
        per_finger = self.finger_weights @ np.abs(self.view)
        return int((per_finger > min_force).sum())

    def part_on_table(self, min_force: float = 0.05) -> bool:
        """Whether the part pressed on the table at any physics step of this control step (a dragged part
        hops: one step's contacts would miss it). sample_substeps sets this; the one-step path (sample)
        accumulates it after begin_control_step()."""
        return self.table_force > min_force

    def begin_control_step(self) -> None:
        self.table_force = 0.0


def safety_index(peak_force: float, f_limit: float) -> float:
    """max(0, 1 - F_peak / F_limit), F_limit the ISO/TS 15066 quasi-static limit (140 N hand/fingers)."""
    return max(0.0, 1.0 - peak_force / f_limit)


def tilt_deg(quat: np.ndarray) -> float:
    """Angle between a body's z axis and world z, from its quaternion (w, x, y, z)."""
    w, x, y, z = quat
    zz = 1.0 - 2.0 * (x * x + y * y)
    return math.degrees(math.acos(max(-1.0, min(1.0, zz))))
