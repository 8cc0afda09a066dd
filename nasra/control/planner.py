"""The scripted baselines' shared pick-and-place planner, driven by the perceived (noisy) part pose.

Phases: approach (above the part) -> descend -> close -> lift -> transport (above the seat) -> align
(servo the perceived part over the perceived seat) -> insert -> release -> retreat -> done.
The planner outputs a TCP reference (position, velocity, tool-down rotation at a fixed yaw) and the
gripper closure. The reference moves toward the current waypoint under speed and acceleration caps, so the arm
controllers below it (IK + joint PID, or Cartesian impedance) track a continuous path. A phase ends
when the reference has reached its waypoint and the measured TCP is within tolerance, or on its timer.
If a lift ends without the part in the hand, the planner opens (regrasp) and approaches again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nasra.control.ik import tool_down, tool_yaw
from nasra.sim import gripper


@dataclass
class PlannerParams:
    """Waypoint geometry, speeds, tolerances and timers of the planner (m, m/s, s)."""

    approach_height: float = 0.05  # TCP above the grasp point before descending
    tip_drop: float = gripper.TIP_DROP  # finger-tip contact height below the TCP as the fingers close
    grasp_frac: float = gripper.GRASP_FRAC  # finger tips close at this fraction of the part height
    min_grasp_z: float = gripper.MIN_TCP_Z  # lowest TCP height over the table: open finger tips clear it
    transport_clearance: float = 0.045  # part base above the seat while transporting (pin: 35 mm)
    insert_depth: float = 0.0  # command the part base this far below the seat height
    retreat_height: float = 0.1  # TCP rise after release
    speed: float = 0.4  # reference speed in free space
    fine_speed: float = 0.1  # reference speed of descents and insertion
    accel: float = 1.5  # reference acceleration limit, m/s^2
    pos_tol: float = 0.006  # measured TCP within this of a waypoint: reached
    align_tol: float = 0.0025  # perceived part within this of the perceived seat (xy): aligned
    align_gain: float = 0.15  # per-step fraction of the perceived misalignment added to the reference
    align_max_step: float = 0.01  # misalignment clipped to this before the gain (bounded corrections)
    align_min_s: float = 0.3  # align at least this long (the arm settles, the part average catches up)
    close_s: float = 0.3  # closure ramp 0 -> grip_closure
    settle_s: float = 0.1  # hold closed before lifting
    release_s: float = 0.25  # closure ramp back to 0
    dwell_s: float = 0.1  # stay at an insertion waypoint before releasing
    squeeze: float = 0.3  # closure commanded beyond the closure at which the fingers first touch the part
    phase_timeout_s: float = 2.5  # a motion phase that has not converged moves on after this
    filter: float = 0.25  # weight of a new observation in the perceived-pose averages
    lost_part_dist: float = 0.04  # after the lift, part this far from where the hand holds it: regrasp
    max_regrasps: int = 2


class PickPlacePlanner:
    """Phase machine over perceived poses; see the module docstring."""

    def __init__(self, params: PlannerParams, dt: float, slices: dict[str, slice], part_height: float, touch_closure: float):
        """part_height from the CAD geometry; touch_closure: closure at which the fingers reach the part
        (nasra.control.ik.contact_closure), so the grip closure is touch_closure + squeeze."""
        self.p, self.dt, self.s = params, dt, slices
        self.grasp_dz = self.grasp_offset(params, part_height)
        self.part_height = part_height
        self.grip = min(1.0, touch_closure + params.squeeze)

    @staticmethod
    def grasp_offset(params: PlannerParams, part_height: float) -> float:
        """Planned TCP height over the part base: the finger tips close at grasp_frac of the height."""
        return params.tip_drop + params.grasp_frac * part_height

    def reset(self, obs: np.ndarray, tcp_rot: np.ndarray) -> None:
        self._next("approach")
        self.ref = obs[self.s["tcp_pos"]].astype(float)
        self.vel = np.zeros(3)
        self.rot = tool_down(tool_yaw(tcp_rot))
        self.part = obs[self.s["part_pos"]].astype(float)
        self.seat = obs[self.s["target_pos"]].astype(float)
        self.closure = 0.0
        self.hold_offset = np.zeros(3)  # reference minus perceived part base, while held
        self.regrasps = 0
        self.aligned_steps = 0

    # ------------------------------------------------------------------ helpers
    def _perceive(self, obs: np.ndarray) -> None:
        a = self.p.filter
        self.part += a * (obs[self.s["part_pos"]] - self.part)
        self.seat += a * (obs[self.s["target_pos"]] - self.seat)

    def _goto(self, waypoint: np.ndarray, speed: float) -> bool:
        """Move the reference toward the waypoint under the speed and acceleration limits; True once there."""
        self.moved = True
        step = waypoint - self.ref
        dist = float(np.linalg.norm(step))
        v_des = step * (min(speed, np.sqrt(2.0 * self.p.accel * dist)) / dist) if dist > 1e-9 else np.zeros(3)
        dv = v_des - self.vel
        cap = self.p.accel * self.dt
        self.vel += dv * min(1.0, cap / max(float(np.linalg.norm(dv)), 1e-12))
        if float(np.linalg.norm(self.vel)) * self.dt >= dist:
            self.vel = step / self.dt
            self.ref = waypoint.copy()
            return True
        self.ref = self.ref + self.vel * self.dt
        return False

    def _next(self, phase: str) -> None:
        self.phase, self.t_phase, self.t_reached = phase, 0.0, 0.0

    def _grasp_point(self) -> np.ndarray:
        z = gripper.grasp_tcp_z(self.part[2], self.part_height, self.p.tip_drop, self.p.grasp_frac, self.p.min_grasp_z)
        return np.array([self.part[0], self.part[1], z])

    def _ramp(self, start: float, end: float, duration: float) -> float:
        return start + (end - start) * min(1.0, self.t_phase / duration)

    # ------------------------------------------------------------------- update
    def update(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """One control step: (TCP reference position, velocity, rotation, closure)."""
        p = self.p
        self._perceive(obs)
        tcp = obs[self.s["tcp_pos"]]
        self.t_phase += self.dt
        timed_out = self.t_phase > p.phase_timeout_s
        self.moved = False
        ph = self.phase

        def arrived(done: bool, waypoint: np.ndarray) -> bool:
            return bool(timed_out or (done and np.linalg.norm(tcp - waypoint) < p.pos_tol))

        if ph == "approach":
            wp = self._grasp_point() + [0.0, 0.0, p.approach_height]
            if arrived(self._goto(wp, p.speed), wp):
                self._next("descend")
        elif ph == "descend":
            wp = self._grasp_point()
            if arrived(self._goto(wp, p.fine_speed), wp):
                self._next("close")
        elif ph == "close":
            self.closure = self._ramp(0.0, self.grip, p.close_s)
            if self.t_phase >= p.close_s + p.settle_s:
                self.hold_offset = self.ref - self.part
                self._next("lift")
        elif ph == "lift":
            wp = np.array([*self.ref[:2], self.seat[2] + p.transport_clearance + self.grasp_dz])
            if arrived(self._goto(wp, p.speed), wp):
                lost = np.linalg.norm(self.ref - self.hold_offset - obs[self.s["part_pos"]]) > p.lost_part_dist
                if lost and self.regrasps < p.max_regrasps:
                    self.regrasps += 1
                    self._next("regrasp")
                elif lost:  # out of retries: open and withdraw
                    self._next("release")
                else:
                    self.hold_offset = self.ref - self.part
                    self._next("transport")
        elif ph == "regrasp":
            self.closure = self._ramp(self.grip, 0.0, p.release_s)
            if self.t_phase >= p.release_s:
                self._next("approach")
        elif ph == "transport":
            wp = np.array([*(self.seat[:2] + self.hold_offset[:2]), self.ref[2]])
            if arrived(self._goto(wp, p.speed), wp):
                self.aligned_steps = 0
                self._next("align")
        elif ph == "align":
            err = self.seat[:2] - self.part[:2]
            self.ref[:2] += p.align_gain * err * min(1.0, p.align_max_step / max(float(np.linalg.norm(err)), 1e-12))
            self.aligned_steps = self.aligned_steps + 1 if np.linalg.norm(err) < p.align_tol else 0
            if (self.aligned_steps >= 3 and self.t_phase >= p.align_min_s) or timed_out:
                self.hold_offset = self.ref - self.part
                self._next("insert")
        elif ph == "insert":
            wp = np.array([*self.ref[:2], self.seat[2] + self.hold_offset[2] - p.insert_depth])
            if not self._goto(wp, p.fine_speed):
                self.t_reached = self.t_phase
            if timed_out or self.t_phase - self.t_reached >= p.dwell_s:
                self._next("release")
        elif ph == "release":
            self.closure = self._ramp(self.grip, 0.0, p.release_s)
            if self.t_phase >= p.release_s:
                self._next("retreat")
        elif ph == "retreat":
            wp = np.array([*self.ref[:2], self.seat[2] + self.hold_offset[2] + p.retreat_height])
            if self._goto(wp, p.fine_speed):
                self._next("done")
        if not self.moved:
            self.vel = np.zeros(3)
        return self.ref.copy(), self.vel.copy(), self.rot, self.closure
