"""A reactive demonstrator: pick-and-place as a function of the current observation alone.

The planner behind PID-Rigid carries hidden state (its phase, filtered poses, a reference trajectory
and the PID integral), so the same observation can come with different labels; a memoryless policy
cloned from it averages them, and DAgger labels gathered off its path disagree further. This expert
reads its phase from what the policy also sees (the previous alpha = closure, the finger touch sensors,
the noisy part and seat poses) and commands a Cartesian velocity toward the phase's waypoint, mapped to
joint velocities through the damped-least-squares Jacobian at the measured q:

  open, not at the part     -> over the part, then down to the grasp pose (alpha 0: compliant)
  at the grasp pose         -> ramp alpha (= closure) up to the hold closure: 1, or with hold_squeeze the closure
                               where the fingers reach the part plus the squeeze (alpha < 0.05 reads as open,
                               within 0.05 of the hold as closed)
  closed, >= 2 fingers on   -> lift to transport height, over the seat, down onto it (alpha = the hold: jammed)
  closed, fewer fingers     -> missed: open while rising, then approach again
  part at the seat          -> open in place, then retreat upward

Its labels are a function of the observation, so behaviour cloning can fit them and DAgger converges.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nasra import names
from nasra.control.ik import ArmKinematics, contact_closure, dls, orientation_error, tool_down, tool_yaw
from nasra.rl.demos import ActionSpaceExpert
from nasra.sim.gripper import GRASP_FRAC, grasp_tcp_z
from nasra.task.assembly import AssemblyTask


@dataclass
class ReactiveParams:
    approach_height: float = 0.05  # TCP above the grasp pose before descending, m
    transport_clearance: float = 0.045  # part base above the seat while moving over it, m
    free_speed: float = 0.5  # Cartesian speed far from a waypoint, m/s
    fine_speed: float = 0.1  # speed near a waypoint and while descending onto the part or seat, m/s
    gain: float = 8.0  # velocity = gain * position error (then capped), 1/s
    rot_gain: float = 4.0  # angular velocity per rad of tilt, 1/s
    align_tol: float = 0.004  # xy error to the part within which the descent onto it is complete, m
    far: float = 0.02  # xy error above which the arm first rises to the travel height (and no descent), m
    seat_align_tol: float = 0.0015  # the same funnel over the seat: narrower (pins and bores)
    seat_far: float = 0.012
    grasp_tol: float = 0.005  # TCP within this of the (perceived) grasp pose: start closing, m
    abort_tol: float = 0.015  # TCP farther than this from the grasp pose while closing: give up, open, m
    in_hand_tol: float = 0.015  # part within this of where the closed hand holds it: in hand, m
    release_depth: float = 0.012  # part base within this above the seat (and aligned): open, it drops in, m
    release_tip_clearance: float | None = None  # None: release_depth for every part. A height c: release no lower than where the
    # closed tips (GRASP_FRAC of the part height above its base) are c above the seat, i.e. at max(release_depth,
    # c - GRASP_FRAC * height): a thin gear is let go higher, so the opening fingers clear the fixture, m
    release_lateral: float = 0.003  # part base within this of the seat axis to release, m
    insert_overshoot: float = 0.002  # command the part this far below the seat while inserting, m
    touch_n: float = 0.3  # a finger touches when its segments' sensors sum above this, N
    open_alpha: float = 0.05  # alpha (= closure) below this reads as open, at or above closed_alpha as closed: margins,
    closed_alpha: float = 0.95  # so a learner's near-0 or near-1 alpha (DAgger) is read as the expert means it
    hold_squeeze: float | None = None  # None: hold at closure 1 (fully closed, jammed). A number s: hold at the closure where the
    # fingers' rest shape first reaches the part plus s, as PID-Rigid's planner (its squeeze 0.3); closed then reads from
    # hold - (1 - closed_alpha). Fully closed, the finger tips meet on the tool axis, where the gear's pin comes up
    close_s: float = 0.3  # closure ramp time 0 -> 1, s
    open_s: float = 0.25  # closure ramp time 1 -> 0, s
    damping: float = 0.05  # DLS lambda of the Jacobian inverse


class ReactiveExpert(ActionSpaceExpert):
    name = "reactive"

    def __init__(self, joint_speed_scale: float, params: ReactiveParams | None = None):
        super().__init__(joint_speed_scale)
        self.p = params or ReactiveParams()

    def reset(self, task: AssemblyTask, obs: np.ndarray) -> None:
        super().reset(task, obs)
        self.s = task.layout.slices()
        self.kin = ArmKinematics(task.model)
        self.dt = task.control_dt
        self.n_seg = len(task.cfg.gripper.link_lengths)
        self.model, self.grip = task.model, task.cfg.gripper
        self._holds: dict[tuple[float, float], float] = {}

    def hold_closure(self, extent: np.ndarray) -> float:
        """The closure (= alpha) the hand holds a part of this observed (radius, height) at; cached per extent,
        so the labels stay a function of the observation."""
        if self.p.hold_squeeze is None:
            return 1.0
        key = (float(extent[0]), float(extent[1]))
        if key not in self._holds:
            dz = grasp_tcp_z(0.0, key[1])  # TCP over the part base at the grasp
            touch = contact_closure(self.model, self.grip, key[0], key[1] - dz, -dz)
            self._holds[key] = min(1.0, touch + self.p.hold_squeeze)
        return self._holds[key]

    def release_depth(self, height: float) -> float:
        """Part base above the seat at which the hand opens, for a part of this observed height."""
        if self.p.release_tip_clearance is None:
            return self.p.release_depth
        return max(self.p.release_depth, self.p.release_tip_clearance - GRASP_FRAC * height)

    def fingers_on(self, obs: np.ndarray) -> int:
        touch = obs[self.s["tactile"]].reshape(names.N_FINGERS, self.n_seg).sum(1)
        return int((touch > self.p.touch_n).sum())

    @staticmethod
    def _funnel(dist: float, tol: float, far: float) -> float:
        """Fraction of the clearance height to keep at a lateral error `dist`: 0 once within tol, 1 beyond far.
        Continuous in dist, so noisy poses make the descent wobble, not jump between waypoints."""
        return float(np.clip((dist - tol) / (far - tol), 0.0, 1.0))

    def waypoint(self, obs: np.ndarray) -> tuple[np.ndarray, float, float]:
        """(TCP target, speed cap, next alpha) for the phase this observation shows."""
        p, s = self.p, self.s
        tcp, part, seat = obs[s["tcp_pos"]], obs[s["part_pos"]], obs[s["target_pos"]]
        c = float(obs[s["prev_action"]][6])
        extent = obs[s["part_extent"]]  # (radius, height)
        hold, height = self.hold_closure(extent), float(extent[1])
        up, down = min(hold, c + self.dt / p.close_s), max(0.0, c - self.dt / p.open_s)
        grasp = np.array([part[0], part[1], grasp_tcp_z(part[2], height)])
        hold_dz = grasp_tcp_z(0.0, height)  # TCP above the part base when the part sits in the hand
        in_hand = np.linalg.norm(part[:2] - tcp[:2]) < p.in_hand_tol and -p.in_hand_tol < tcp[2] - part[2] - hold_dz < 2 * p.in_hand_tol
        to_seat = seat[:2] - part[:2]
        seat_dist = float(np.linalg.norm(to_seat))
        depth = self.release_depth(height)
        at_seat = seat_dist < p.release_lateral and part[2] - seat[2] < depth
        near_seat = seat_dist < 2 * p.release_lateral + 0.004 and part[2] - seat[2] < depth + 0.01
        closed, opened = c >= hold - (1.0 - p.closed_alpha), c < p.open_alpha
        holding = closed and (self.fingers_on(obs) >= 1 or in_hand)
        if (at_seat and closed) or (near_seat and not closed and seat_dist < 0.02):  # release in place, then retreat
            return (tcp if not opened else tcp + [0.0, 0.0, 0.05]), p.fine_speed, 0.0 if opened else down
        if holding:  # lift, carry over the seat, descend onto it through the funnel
            insert_z = tcp[2] + seat[2] - part[2] - p.insert_overshoot
            travel_z = seat[2] + p.transport_clearance + (tcp[2] - part[2])
            f = self._funnel(seat_dist, p.seat_align_tol, p.seat_far)
            offset = tcp[:2] - part[:2]  # where the part sits in the hand, bounded: a part caught on the seat
            offset *= min(1.0, p.in_hand_tol / max(float(np.linalg.norm(offset)), 1e-9))  # must not drag the hand away
            xy = tcp[:2] if tcp[2] < travel_z - 0.01 and seat_dist > p.far else seat[:2] + offset
            return np.array([*xy, insert_z + f * (travel_z - insert_z)]), p.free_speed if seat_dist > p.far else p.fine_speed, hold
        if closed or (not opened and np.linalg.norm(tcp - grasp) > p.abort_tol):  # missed or lost: open while rising
            return tcp + [0.0, 0.0, 0.05], p.fine_speed, down
        if not opened:  # closing on the part at the grasp pose
            return grasp, p.fine_speed, up
        dist = float(np.linalg.norm(grasp[:2] - tcp[:2]))
        above_z = grasp[2] + p.approach_height
        xy = tcp[:2] if tcp[2] < above_z - 0.01 and dist > p.far else grasp[:2]
        target = np.array([*xy, grasp[2] + self._funnel(dist, p.align_tol, p.far) * p.approach_height])
        start = max(up, 2 * p.open_alpha)  # the first closing step leaves the open band for sure
        return target, p.free_speed if dist > p.far else p.fine_speed, start if np.linalg.norm(tcp - grasp) < p.grasp_tol else 0.0

    def action(self, obs: np.ndarray, info: dict) -> np.ndarray:
        p, s = self.p, self.s
        target, speed, alpha = self.waypoint(obs)
        tcp = obs[s["tcp_pos"]]
        v = p.gain * (target - tcp)
        norm = float(np.linalg.norm(v))
        if norm > speed:
            v *= speed / norm
        _, rot = self.kin.update(obs[s["q"]].astype(float))
        w = p.rot_gain * orientation_error(rot, tool_down(tool_yaw(rot)))
        qd = dls(self.kin.jacobian(), np.concatenate([v, w]), p.damping)
        return self.label(qd, alpha)
