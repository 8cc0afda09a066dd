"""The assembly MDP (paper sections 3.2-3.3, 4.1), shared by every adapter and controller.

One episode: one part at a random pose in the pick region, the arm at a randomized home pose; pick the
part and seat it on its fixture seat. Ends in success, failure (part off the table, physics divergence)
or truncation at the horizon. Each step holds one Command for `cell.substeps` physics steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from nasra import names
from nasra.config import REVERSE_ENDS, NasraConfig
from nasra.control.hybrid import ArmServo, Command
from nasra.control.ik import ArmKinematics, dls, tool_down, tool_yaw
from nasra.perception import latent_shape, make_perception
from nasra.sim.cell import BuiltCell, build_cell, shuffled_seats
from nasra.sim.gripper import MIN_TCP_Z, GripperDrive, grasp_tcp_z
from nasra.sim.substeps import OpenLoopSubsteps
from nasra.task import rewards
from nasra.task.metrics import ContactMeter, tilt_deg
from nasra.task.uncertainty import PushSchedule, randomize_part, trial_streams

N_ARM = 6
TOOL_DAMPING = 0.05  # cell.action_space=tool: damped-least-squares lambda of the Jacobian inverse (the reactive expert's)
TOOL_LEVEL_GAIN = 10.0  # 1/s, cell.tool_tilt=level: the tool's turn rate back to straight down per radian of tilt (0.4 of it per 25 Hz step)
START_KINDS = ("pick", "in_hand", "over_seat", "reverse")  # AssemblyTask.reset's start: the trial's own, or a training curriculum's
OVER_SEAT_RADIUS = 0.06  # m: an over_seat start puts the held part's base within this of the seat axis (uniform on the disc)
OVER_SEAT_HEIGHT = (0.045, 0.10)  # m above the seat: clear of the tallest seat feature (the 3.5 cm pin)
# reverse starts (reverse_path_point): the held part's base on a path from ENGAGED_HEIGHT above its seat, on the axis (a gear's
# bore already around the pin: a still hand that opens there seats 24 of 24 probe trials, where from 4.5 cm it seats 1 of 9
# gears, which catch tilted on the pin; session 39), up the axis to CARRY_HEIGHT, across to above the pick pose, down to it
ENGAGED_HEIGHT = 0.01  # m above the seat
CARRY_HEIGHT = 0.10  # m above the seat: the path's level between the seat and the pick pose
CLOSE_STEPS = 8  # control steps of the closing ramp before a held start (AssemblyTask._grasp_at_start)
REVERSE_JITTER = 0.02  # m: a reverse start's lateral offset from the path, uniform on a disc of this radius, only where clear of the seat
# reverse starts past depth 1 (controller.hparams.reverse_end=pick; _open_hand_at): the hand open, on the pick start's approach
# run backwards, from the grasp pose (depth 1, open) straight up by CARRY_HEIGHT (the open tips clear the 9 cm shaft), then
# on a line in joint space to the trial's home pose (depth REVERSE_ENDS["pick"] = 2: the pick start itself). With a closing
# stage (reset's closing > 0, controller.hparams.reverse_closing), depths (1, 1 + closing] are the grasp part done at the grasp
# pose, arm still (start_grip), and the open hand's path is squeezed into (1 + closing, 2]: from held starts alone the policy
# never meets a grip that has not settled, and lifts while it closes (session 43's grip trace). Session 44: the stage is
# crossed in 0.1-0.5 M frames, but the open hand above the grasp pose still stalls (reports/README.md)


def start_grip(start: str, depth: float = 0.0, closing: float = 0.0) -> float:
    """The share of the grasp's closing ramp (AssemblyTask._grasp_at_start, CLOSE_STEPS steps) done when
    AssemblyTask.reset(start=start, depth=depth, closing=closing) begins: 1, the part grasped (every curriculum start up to
    depth 1); 0, the hand open (the pick start, a reverse start past depth 1 + closing); in the closing stage
    (1, 1 + closing], falling from 1 to 0 in whole ramp steps (rounded up: any start inside the stage has one)."""
    one = REVERSE_ENDS["in_hand"]
    if start == "pick":
        return 0.0
    if start != "reverse" or depth <= one:
        return 1.0
    share = max(0.0, (one + closing - depth) / closing) if closing > 0 else 0.0
    return int(np.ceil(share * CLOSE_STEPS - 1e-9)) / CLOSE_STEPS


def starts_held(start: str, depth: float = 0.0, closing: float = 0.0) -> bool:
    """Whether AssemblyTask.reset(start=start, depth=depth, closing=closing) begins with the part grasped, the grip closed."""
    return start_grip(start, depth, closing) == 1.0


@dataclass
class ObsLayout:
    """Slices of the flat observation vector (for readers, perception swaps and tests)."""

    sizes: dict[str, int]

    def slices(self) -> dict[str, slice]:
        out, i = {}, 0
        for k, n in self.sizes.items():
            out[k] = slice(i, i + n)
            i += n
        return out

    @property
    def dim(self) -> int:
        return sum(self.sizes.values())


def action_dim(cfg: NasraConfig) -> int:
    return 7 if cfg.gripper.coupling == "paper" else 8


def action_scale(n_action: int, joint_speed_scale: float) -> np.ndarray:
    """Policy action -> command_from_action's input: the joint entries times joint_speed_scale (a policy's
    1.0 is that fraction of the speed limit), the gripper entries unchanged."""
    return np.array([joint_speed_scale] * N_ARM + [1.0] * (n_action - N_ARM))


def obs_layout(cfg: NasraConfig) -> ObsLayout:
    """The flat observation's entries; `regulator` (the lagged alpha, and closure if decoupled, in action
    units) only with gripper.response_s > 0, where the commanded prev_action no longer tells the hand's state."""
    n_tactile = names.N_FINGERS * len(cfg.gripper.link_lengths)
    regulator = {"regulator": action_dim(cfg) - N_ARM} if cfg.gripper.response_s > 0 else {}
    return ObsLayout(
        {
            "q": 6, "qd": 6, "f_ext": 6, "tactile": n_tactile, "prev_action": action_dim(cfg), **regulator,
            "tcp_pos": 3, "tcp_rot": 6, "part_pos": 3, "part_yaw": 2, "part_extent": 2,
            "target_pos": 3, "part_minus_tcp": 3, "target_minus_part": 3, "time_frac": 1,
        } | ({"latent": int(np.prod(shape))} if (shape := latent_shape(cfg)) else {})
    )  # fmt: skip


class AssemblyTask:
    def __init__(self, cfg: NasraConfig):
        self.cfg = cfg
        nz = cfg.noise
        n_tactile = names.N_FINGERS * len(cfg.gripper.link_lengths)
        self.noise_std = np.concatenate(
            [[nz.q] * 6, [nz.qd] * 6, [nz.f_ext] * 6, [nz.tactile] * n_tactile, [nz.part_pos] * 3, [nz.part_yaw], [nz.target_pos] * 3]
        )  # one std per noisy observation entry, drawn in one call per step
        if not cfg.noise_enabled:
            self.noise_std = np.zeros_like(self.noise_std)
        self.substeps = cfg.cell.substeps
        self.control_dt = self.substeps * cfg.cell.timestep
        self.max_steps = int(round(cfg.cell.horizon_s / self.control_dt))
        self.layout = obs_layout(cfg)
        self.n_action = action_dim(cfg)
        self.alpha_range = (cfg.gripper.alpha_min, cfg.gripper.alpha_max)
        # pneumatic regulator: first-order lag, exact for a command held over one control period
        tau = cfg.gripper.response_s
        self.has_regulator = tau > 0
        self.regulator_gain = 1.0 - float(np.exp(-self.control_dt / tau)) if tau > 0 else 1.0
        self.reach_only = cfg.cell.task == "reach"
        self.perception = make_perception(cfg)  # None for perception=state (noisy true poses)
        self.open_loop = OpenLoopSubsteps(self.substeps)
        self.cell: BuiltCell  # set by reset()

    # ----------------------------------------------------------------- reset
    def reset(self, seed: int, start: str = "pick", depth: float = 0.0, closing: float = 0.0) -> tuple[np.ndarray, dict]:
        """A new episode from trial seed `seed`. start (START_KINDS): pick, the trial as drawn (every evaluation);
        the training curricula in_hand, the part already grasped at its pick pose (_grasp_at_start),
        over_seat, grasped and then carried, hand and all, to a random point above its seat (_move_over_seat), or
        reverse, grasped and carried to the point `depth` (0: at the seat, 1: the pick pose) along reverse_path_point's path, or
        past 1 with the hand open on the way back to the home pose (_open_hand_at; 2: the pick start), the first `closing` of
        that the grasp part closed at the grasp pose (start_grip)."""
        cfg = self.cfg
        self.seed = seed
        scene, self.noise_rng, push_rng = trial_streams(seed)
        part = cfg.objects.parts[scene.integers(len(cfg.objects.parts))]
        part = randomize_part(cfg, part, scene)
        layout = shuffled_seats(cfg.cell, np.random.default_rng([seed, 0x1A70])) if cfg.cell.seat_layout == "shuffle" else cfg.cell
        self.cell = build_cell(layout, cfg.robot, cfg.gripper, part)  # its own stream: the trial's part and poses as with fixed seats
        m = self.model = self.cell.model
        d = self.data = mujoco.MjData(m)
        self.kin = mujoco.MjData(m)  # scratch data: the controller's own kinematics of measured q
        self.servo = ArmServo(m, cfg.robot)
        self.drive = GripperDrive(m, cfg.gripper)
        self.meter = ContactMeter(m, cfg.cell.collision_filter_s)
        self.ids = _Ids(m)
        home = np.asarray(cfg.robot.home) + scene.uniform(-1, 1, N_ARM) * cfg.robot.home_noise
        d.qpos[:N_ARM] = home
        c = cfg.cell
        xy = np.asarray(c.pick_center) + scene.uniform(-1, 1, 2) * np.asarray(c.pick_half_extent)
        yaw = scene.uniform(-np.pi, np.pi)
        qa = self.ids.part_qpos
        d.qpos[qa : qa + 3] = [xy[0], xy[1], 0.0005]
        d.qpos[qa + 3 : qa + 7] = [np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)]
        link_ids = {n: m.body(n).id for n in names.ARM_LINKS}
        self.pushes = PushSchedule(cfg.perturbation, cfg.perturbation_enabled, c.horizon_s, push_rng, link_ids)
        self.drive.apply(d, 0.0, 0.0)
        self.servo.command_velocity(d, np.zeros(N_ARM))
        mujoco.mj_forward(m, d)
        self.step_count = 0
        self.prev_action = np.zeros(self.n_action)
        if start not in START_KINDS:
            raise ValueError(f"start must be one of {START_KINDS}, got {start!r}")
        grip = start_grip(start, depth, closing)
        if start != "pick":
            self._grasp_at_start(grip)
        if start == "over_seat":
            self._move_over_seat(np.random.default_rng([seed, 0x5EA7]))
        one, two = REVERSE_ENDS["in_hand"], REVERSE_ENDS["pick"]
        if start == "reverse" and grip == 0.0:
            self._open_hand_at((min(depth, two) - one - closing) / (two - one - closing), home)
        elif start == "reverse" and grip == 1.0:
            self._carry_to(self.reverse_path_point(depth, np.random.default_rng([seed, 0xBAC4])))
        if self.perception is not None:
            self.perception.reset(m, d, seed, self.cell.geometry)
        self.seated_since: float | None = None
        self.success_time: float | None = None
        self.peak_collision = 0.0
        self.peak_assembly = 0.0
        self.alpha, self.closure = self.drive.alpha or 0.0, self.drive.closure or 0.0  # what the regulator holds now
        self.qacc_warnings = 0
        self.mass_vec = np.zeros(m.nv)
        self.jac = np.zeros((6, m.nv))
        self.meter.attach(d)
        self.seat_at_release = 0.0 if self.reach_only else self.seat_term_distance()
        fingers = self.meter.fingers_on_part() if start != "pick" else 0
        self.held = self.ever_held = fingers >= 2
        self.grasped = fingers >= self.cfg.reward.grasp_fingers
        return self._observe(), self._info(terms=None, collision=0.0, assembly=0.0)

    def _grasp_at_start(self, grip: float = 1.0) -> None:
        """The arm put by IK at the grasp pose over the part (tool down, open fingers around it, at rest),
        then alpha = closure ramped toward 1 over CLOSE_STEPS control steps with the arm servo holding still, the first
        grip * CLOSE_STEPS of them (start_grip; grip 1: closed); no pushes meanwhile. The clock then restarts at zero, and the
        previous action is the grip reached. grip 0: the open hand left there, at rest, the pick start's previous action
        (zero) kept."""
        m, d = self.model, self.data
        arm = ArmKinematics(m)
        _, rot = arm.update(d.qpos[:N_ARM])
        d.qpos[:N_ARM] = arm.solve(d.qpos[:N_ARM], self.grasp_point(), tool_down(tool_yaw(rot)), iters=50)
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        if grip <= 0.0:
            return
        lo, hi = self.alpha_range
        for k in range(1, round(grip * CLOSE_STEPS) + 1):
            f = k / CLOSE_STEPS
            self.drive.apply(d, lo + f * (hi - lo), f)
            self.servo.command_velocity(d, np.zeros(N_ARM))
            self.open_loop.run(m, d)
        d.time = 0.0
        self.prev_action = np.array([0.0] * N_ARM + [grip] * (self.n_action - N_ARM))

    def _move_over_seat(self, rng: np.random.Generator) -> None:
        """After _grasp_at_start: the held part's base carried to a random point above its seat, within OVER_SEAT_RADIUS of
        the axis and OVER_SEAT_HEIGHT above it (_carry_to)."""
        radius, angle = OVER_SEAT_RADIUS * np.sqrt(rng.random()), rng.uniform(-np.pi, np.pi)
        self._carry_to(self.cell.seat_pos + np.array([radius * np.cos(angle), radius * np.sin(angle), rng.uniform(*OVER_SEAT_HEIGHT)]))

    def reverse_path_point(self, depth: float, rng: np.random.Generator) -> np.ndarray:
        """After _grasp_at_start: where a reverse start (depth in [0, 1], by arc length) puts the held part's base. The path:
        ENGAGED_HEIGHT above the seat on its axis (depth 0), up the axis to CARRY_HEIGHT, level to above the pick pose,
        down to the pick pose (depth 1: the in-hand start's). Off the axis's lower part, a lateral offset uniform on a
        disc of REVERSE_JITTER (ramped in from OVER_SEAT_HEIGHT up to CARRY_HEIGHT, so no start puts a part into a pin)."""
        seat, pick = self.cell.seat_pos, self.data.xpos[self.ids.part_body].copy()
        level = seat[2] + CARRY_HEIGHT
        points = np.array([seat + [0, 0, ENGAGED_HEIGHT], seat + [0, 0, CARRY_HEIGHT], [pick[0], pick[1], level], pick])
        lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
        s = float(np.clip(depth, 0.0, 1.0)) * lengths.sum()
        k = min(int(np.searchsorted(np.cumsum(lengths), s, side="right")), len(lengths) - 1)
        into = (s - lengths[:k].sum()) / lengths[k]
        point = points[k] + into * (points[k + 1] - points[k])
        clear = 1.0 if k > 0 else float(np.clip((point[2] - seat[2] - OVER_SEAT_HEIGHT[0]) / (CARRY_HEIGHT - OVER_SEAT_HEIGHT[0]), 0.0, 1.0))
        radius, angle = clear * REVERSE_JITTER * np.sqrt(rng.random()), rng.uniform(-np.pi, np.pi)
        return point + np.array([radius * np.cos(angle), radius * np.sin(angle), 0.0])

    def _open_hand_at(self, f: float, home: np.ndarray) -> None:
        """After _grasp_at_start(grip=0), the open hand at the grasp pose: the arm put f of the way (0: there, 1: the
        trial's home pose) back along the approach, first straight up by CARRY_HEIGHT (IK, the tool's rotation kept), then
        on a line in joint space to home, each segment's share of f its share of the tool's path (the second by its chord).
        The part stays where it lies; the fingers are put in their open rest shape (spread: at the model's straight zero
        pose they would touch a gear or housing at the grasp pose), as at a pick start (whose arm pose f = 1 is)."""
        m, d = self.model, self.data
        finger_joints = m.actuator_trnid[self.drive.ids, 0]  # the drive's actuators, finger by finger, link by link
        d.qpos[m.jnt_qposadr[finger_joints]] = np.tile(self.cfg.gripper.rest_angles(0.0), names.N_FINGERS)
        arm = ArmKinematics(m)
        q_grasp = d.qpos[:N_ARM].copy()
        tcp, rot = arm.update(q_grasp)
        up = np.array([0.0, 0.0, CARRY_HEIGHT])
        across = float(np.linalg.norm(arm.update(home)[0] - (tcp + up)))
        s = f * (CARRY_HEIGHT + across)
        q_up = arm.solve(q_grasp, tcp + up * min(1.0, s / CARRY_HEIGHT), rot, iters=100)
        d.qpos[:N_ARM] = q_up + max(0.0, s - CARRY_HEIGHT) / across * (home - q_up)
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)

    def _carry_to(self, goal: np.ndarray, settle_steps: int = 4) -> None:
        """After _grasp_at_start: the arm put by IK where the held part's base is at `goal` (the tool's rotation kept), the
        part put back where it sat in the hand, velocities zero, then settle_steps control steps with the arm still and
        the grip closed. The clock restarts at zero. Only a curriculum's start: the move is a teleport, not a carry."""
        m, d, ids = self.model, self.data, self.ids
        tcp, rot = d.site_xpos[ids.tcp].copy(), d.site_xmat[ids.tcp].reshape(3, 3).copy()
        part = d.xpos[ids.part_body].copy()
        in_hand_pos = rot.T @ (part - tcp)  # the part in the tool frame
        in_hand_rot = rot.T @ d.xmat[ids.part_body].reshape(3, 3)
        d.qpos[:N_ARM] = ArmKinematics(m).solve(d.qpos[:N_ARM], goal + tcp - part, rot, iters=100)
        mujoco.mj_kinematics(m, d)
        tcp, rot = d.site_xpos[ids.tcp].copy(), d.site_xmat[ids.tcp].reshape(3, 3).copy()
        qa = ids.part_qpos
        d.qpos[qa : qa + 3] = tcp + rot @ in_hand_pos
        mujoco.mju_mat2Quat(d.qpos[qa + 3 : qa + 7], (rot @ in_hand_rot).ravel())
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        hi = self.alpha_range[1]
        for _ in range(settle_steps):
            self.drive.apply(d, hi, 1.0)
            self.servo.command_velocity(d, np.zeros(N_ARM))
            self.open_loop.run(m, d)
        d.time = 0.0

    def close(self) -> None:
        """Free the perception's GL context (rendering perceptions); the task can still step, not render."""
        if self.perception is not None:
            self.perception.close()

    # ------------------------------------------------------------------ step
    def command_from_action(self, action: np.ndarray) -> Command:
        """Policy action -> Command: [-1, 1] joint velocities scaled to the speed limits (cell.action_space=tool: the tool's
        twist, _tool_to_joints), alpha in
        [0, 1] mapped onto [alpha_min, alpha_max]; closure = alpha (paper coupling) or its own entry.
        With cell.action_filter w < 1 the joint entries applied are w * action + (1 - w) * the previous
        applied ones (prev_action, in the observation, so the state stays Markov)."""
        a = np.asarray(action, dtype=float)
        w = self.cfg.cell.action_filter
        if w < 1.0:
            a = np.concatenate([w * a[:N_ARM] + (1.0 - w) * self.prev_action[:N_ARM], a[N_ARM:]])
        lo, hi = self.alpha_range
        alpha = lo + float(np.clip(a[6], 0.0, 1.0)) * (hi - lo)
        closure = alpha if self.n_action == 7 else float(np.clip(a[7], 0.0, 1.0))
        arm = np.clip(a[:N_ARM], -1.0, 1.0)
        qd = self._tool_to_joints(arm) if self.cfg.cell.action_space == "tool" else arm * self.servo.speed_limit
        if self.cfg.cell.tcp_floor:
            qd = self._above_floor(qd)
        return Command(alpha, closure, qd=qd, action=a)

    def _arm_jacobian(self) -> np.ndarray:
        """The TCP site's 6 x 6 Jacobian (linear; angular) over the arm joints at the true q: the robot controller's own
        encoders, not the policy's noisy observation."""
        jac = self.jac
        mujoco.mj_jacSite(self.model, self.data, jac[:3], jac[3:], self.ids.tcp)
        return jac[:, :N_ARM]

    def _tool_to_joints(self, arm: np.ndarray) -> np.ndarray:
        """cell.action_space=tool: the six arm entries in [-1, 1] as the tool's twist in the world frame (linear times
        cell.tool_speed m/s, angular times cell.tool_rate rad/s) -> the joint velocities that make it (damped least
        squares), clipped to the speed limits. A constant action then moves the tool the same way anywhere in the
        workspace, where a joint-velocity action's effect on the tool turns with the arm's configuration. cell.tool_tilt=level
        replaces the roll and pitch rates with a proportional turn back to straight down (TOOL_LEVEL_GAIN)."""
        c = self.cfg.cell
        turn = arm[3:] * c.tool_rate
        if c.tool_tilt == "level":  # omega = k (z x down) turns the tool axis z toward straight down; yaw about world z as commanded
            z = self.data.site_xmat[self.ids.tcp][2::3]  # the tool axis: the row-major rotation's third column (a view)
            turn = np.array([-TOOL_LEVEL_GAIN * z[1], TOOL_LEVEL_GAIN * z[0], turn[2]])
        twist = np.concatenate([arm[:3] * c.tool_speed, turn])
        limit = self.servo.speed_limit
        return np.clip(dls(self._arm_jacobian(), twist, TOOL_DAMPING), -limit, limit)

    def _above_floor(self, qd: np.ndarray) -> np.ndarray:
        """cell.tcp_floor: qd changed so that the TCP's vertical speed is at least what keeps it at or above
        MIN_TCP_Z over one control step, the other five components of its twist (J qd) unchanged; qd itself
        when it already keeps the TCP there. The change is J^-1 (damped) of the vertical correction."""
        j = self._arm_jacobian()
        v_min = (MIN_TCP_Z - self.data.site_xpos[self.ids.tcp][2]) / self.control_dt
        vz = float(j[2] @ qd)
        if vz >= v_min:
            return qd
        twist = np.zeros(6)
        twist[2] = v_min - vz
        limit = self.servo.speed_limit
        return np.clip(qd + dls(j, twist, 1e-3), -limit, limit)

    def step(self, cmd: Command) -> tuple[np.ndarray, float, bool, bool, dict]:
        m, d = self.model, self.data
        g = self.regulator_gain  # 1: the command takes effect at once
        self.alpha += g * (cmd.alpha - self.alpha)
        self.closure += g * (cmd.closure - self.closure)
        self.drive.apply(d, self.alpha, self.closure)
        if cmd.qd is not None:
            self.servo.command_velocity(d, cmd.qd)
        self.pushes.apply(d.xfrc_applied, d.time)
        t_start = d.time
        meter, law, step = self.meter, cmd.torque_law, mujoco.mj_step
        step_collision = step_assembly = 0.0
        if law is None:  # the command is held: all substeps in one C call
            step_collision, step_assembly = meter.sample_substeps(self.open_loop.run(m, d))
        else:  # a torque law closes the loop at every physics step
            meter.begin_control_step()
            for _ in range(self.substeps):
                self.servo.command_torque(d, law(d))
                step(m, d)
                meter.sample()
                step_collision = max(step_collision, meter.collision)
                step_assembly = max(step_assembly, meter.assembly)
        self.step_count += 1
        self.peak_collision = max(self.peak_collision, step_collision)
        self.peak_assembly = max(self.peak_assembly, step_assembly)

        # MuJoCo resets the data itself after a blow-up (time jumps back) and counts a warning
        diverged = (
            d.time < t_start + 0.5 * self.control_dt
            or d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0
            or not np.isfinite(d.qpos).all()
        )
        rw = self.cfg.reward
        fingers = meter.fingers_on_part()
        self.held = fingers >= 2  # the metrics' and the success test's "held"
        grasped_before, self.grasped = self.grasped, fingers >= rw.grasp_fingers  # the reward's
        self.ever_held |= self.held
        success = self._update_success(d.time)
        part_pos = d.xpos[self.ids.part_body]
        off_table = part_pos[2] < -0.05 or np.any(np.abs(part_pos[:2] - self.cfg.cell.table_center) > self.cfg.cell.table_half_size[:2])
        failure = "physics_divergence" if diverged else ("part_off_table" if off_table else "")
        terminated = success or bool(failure)
        truncated = not terminated and self.step_count >= self.max_steps

        action = cmd.action if cmd.action is not None else self._implied_action(cmd)
        seat_distance = 0.0 if self.reach_only else self.seat_term_distance()
        unheld_seat = rw.unheld_seat
        carried = self.grasped and not (rw.seat_when_lifted and meter.part_on_table())  # dragging on the table is not carrying
        if unheld_seat != "current" and not carried:  # moving the part without holding it (pushing) earns nothing
            frozen = self.seat_at_release
            seat_distance = frozen if unheld_seat == "at_release" else max(frozen, seat_distance)  # no_gain: losses count
        else:
            self.seat_at_release = seat_distance
        grasp_distance = self.grasp_distance()
        terms = {
            "task": rewards.task_term(grasp_distance, seat_distance, self.grasped, self.tool_tilt(), rw.tilt_length, rw.grasp_term == "both_stages"),
            "collision": rewards.collision_term(step_collision),
            "collision_linear": step_collision,  # ||F_col||, N (reward.collision_linear)
            "smoothness": rewards.smoothness_term(action, self.prev_action),
            "success": rewards.success_term(success),
            "hold_shaping": rewards.hold_shaping(grasped_before, self.grasped, terminated),
        }
        if rw.seat_precision > 0:
            terms["precision"] = rewards.precision_term(seat_distance, rw.seat_precision_scale)
        if rw.grasp_precision > 0:  # the reach's last cm, until the reward's hand-over to the seat stage (R_task's staging)
            terms["grasp_precision"] = 0.0 if self.grasped else rewards.precision_term(grasp_distance, rw.grasp_precision_scale)
        if rw.approach_stiffness > 0:
            alpha = self._alpha_action(self.alpha)
            terms["approach_stiffness"] = 0.0 if self.grasped else rewards.approach_stiffness_term(alpha, grasp_distance, rw.approach_stiffness_scale)
        terms["absorbing"] = rewards.absorbing_term(rewards.distance_cost(rw, terms), self.max_steps - self.step_count, bool(failure))
        reward = rewards.total(rw, terms)
        self.prev_action = action
        obs = self._observe() if not diverged else np.zeros(self.layout.dim)
        info = self._info(terms, step_collision, step_assembly)
        info["failure_reason"] = failure or ("timeout" if truncated else "")
        return obs, float(reward), terminated, truncated, info

    def _implied_action(self, cmd: Command) -> np.ndarray:
        """The 7/8-D action a scripted command corresponds to (for the smoothness term)."""
        qd = cmd.qd if cmd.qd is not None else self.data.qvel[:N_ARM]
        a = [*np.clip(qd / self.servo.speed_limit, -1, 1), self._alpha_action(cmd.alpha)]
        return np.asarray(a if self.n_action == 7 else a + [cmd.closure])

    # --------------------------------------------------------------- success
    def seated(self) -> bool:
        c = self.cfg.cell
        d = self.data
        base = d.xpos[self.ids.part_body]
        seat = self.cell.seat_pos
        lateral = np.linalg.norm(base[:2] - seat[:2])
        tol = self.lateral_tol()
        depth_ok = abs(base[2] - seat[2]) <= c.depth_tol
        tilt_ok = self.cell.geometry.symmetric or tilt_deg(d.xquat[self.ids.part_body]) <= c.tilt_tol_deg
        return bool(lateral <= tol and depth_ok and tilt_ok)

    def lateral_tol(self) -> float:
        c = self.cfg.cell
        return c.cradle_lateral_tol if self.cell.part.kind in ("cylinder", "sphere") else c.lateral_tol

    def _update_success(self, t: float) -> bool:
        if self.reach_only:
            if self.grasp_distance() < self.cfg.cell.reach_tol:
                self.success_time = t
                return True
            return False
        if self.seated() and not self.held:
            if self.seated_since is None:
                self.seated_since = t
            if t - self.seated_since >= self.cfg.cell.hold_s - 1e-9:
                self.success_time = t
                return True
        else:
            self.seated_since = None
        return False

    # ----------------------------------------------------------- observation
    def grasp_point(self) -> np.ndarray:
        """The TCP position of the grasp pose: above the part's base, at the height where this gripper
        closes on it (nasra.sim.gripper.grasp_tcp_z), so the staged target is reachable."""
        d = self.data
        base = d.xpos[self.ids.part_body]
        point = np.array([base[0], base[1], grasp_tcp_z(base[2], self.cell.geometry.height)])
        if self.reach_only:
            point = point + np.array([0.0, 0.0, self.cfg.cell.reach_height])
        return point

    def tool_tilt(self) -> float:
        """Angle (rad) between the tool axis and straight down; 0 for a tool_down pose at any yaw."""
        down = -self.data.site_xmat[self.ids.tcp][8]  # minus the world z component of the tool z axis
        return float(np.arccos(np.clip(down, -1.0, 1.0)))

    def grasp_distance(self) -> float:
        """TCP to grasp pose, m (R_task's first stage)."""
        return float(np.linalg.norm(self.data.site_xpos[self.ids.tcp] - self.grasp_point()))

    def seat_distance(self) -> float:
        """Part base to its seat, m."""
        return float(np.linalg.norm(self.data.xpos[self.ids.part_body] - self.cell.seat_pos))

    def seat_term_distance(self) -> float:
        """R_task's second stage: seat_distance, or the path over the seat under reward.seat_approach_height."""
        part = self.data.xpos[self.ids.part_body]
        rw = self.cfg.reward
        return rewards.seat_path_distance(part, self.cell.seat_pos, rw.seat_approach_height, self.lateral_tol(), rw.seat_path)

    def external_wrench(self) -> np.ndarray:
        """F_ext at the tool from the arm's actuator efforts (as from motor currents):
        tau_ext = M qacc + bias - tau_actuator - tau_passive on the arm joints, mapped through J^T."""
        m, d = self.model, self.data
        mujoco.mj_mulM(m, d, self.mass_vec, d.qacc)
        tau = (self.mass_vec + d.qfrc_bias - d.qfrc_actuator - d.qfrc_passive)[:N_ARM]
        j = self._arm_jacobian()
        return np.linalg.solve(j @ j.T + 1e-4 * np.eye(6), j @ tau)

    def _observe(self) -> np.ndarray:
        d = self.data
        e = self.noise_std * self.noise_rng.standard_normal(self.noise_std.size) if self.cfg.noise_enabled else self.noise_std
        n_t = self.ids.touch.size
        q = d.qpos[:N_ARM] + e[0:6]
        qd = d.qvel[:N_ARM] + e[6:12]
        f_ext = self.external_wrench() + e[12:18]
        tactile = d.sensordata[self.ids.touch] + e[18 : 18 + n_t]
        rest = e[18 + n_t :]
        kin = self.kin
        kin.qpos[:N_ARM] = q
        mujoco.mj_kinematics(self.model, kin)
        tcp = kin.site_xpos[self.ids.tcp].copy()
        rot = kin.site_xmat[self.ids.tcp].reshape(3, 3)[:, :2].T.ravel()
        true_pos = d.xpos[self.ids.part_body] + rest[0:3]  # what perception=state observes (noisy true pose)
        true_yaw = _yaw(d.xquat[self.ids.part_body]) + rest[3]
        target = self.cell.seat_pos + rest[4:7]
        own = [q, qd, f_ext, tactile, self.prev_action, *self._regulator_state(), tcp, rot]
        # privileged_obs: this step as perception=state sees it (same noise draw), a teacher's input (demos.expert=teacher)
        self.privileged_obs = self._compose(own, tcp, true_pos, true_yaw, target, [])
        if self.perception is None:
            return self.privileged_obs
        part_pos, yaw = self.perception.observe(d, tcp, tactile)
        latent = [self.perception.latent] if self.perception.latent is not None else []
        return self._compose(own, tcp, part_pos, yaw, target, latent)

    def _regulator_state(self) -> list[np.ndarray]:
        """The regulator's actual alpha (and closure, decoupled) in action units; empty when it has no lag."""
        if not self.has_regulator:
            return []
        a = self._alpha_action(self.alpha)
        return [np.array([a] if self.n_action == 7 else [a, self.closure])]

    def _alpha_action(self, alpha: float) -> float:
        """alpha in action units: [alpha_min, alpha_max] -> [0, 1] (command_from_action's inverse)."""
        lo, hi = self.alpha_range
        return 0.0 if hi == lo else (alpha - lo) / (hi - lo)

    def _compose(self, own: list, tcp: np.ndarray, part_pos: np.ndarray, yaw: float, target: np.ndarray, latent: list) -> np.ndarray:
        """The flat observation (ObsLayout order): the robot's own sensing, then the part and seat poses."""
        geom = self.cell.geometry
        return np.concatenate(
            [*own, part_pos, [np.cos(yaw), np.sin(yaw)], [geom.radius, geom.height], target, part_pos - tcp,
             target - part_pos, [self.step_count / self.max_steps], *latent], dtype=np.float32,
        )  # fmt: skip

    def _info(self, terms: dict | None, collision: float, assembly: float) -> dict:
        d = self.data
        info = {
            "is_success": self.success_time is not None,
            "collision_force": float(collision),
            "assembly_force": float(assembly),
            "peak_collision_force": self.peak_collision,
            "stiffness": self.alpha,
            "closure": self.closure,
            "phase": self.phase(),
            "sim_time": float(d.time),
            "part": self.cell.part.name,
            "held": self.held,
        }
        for k, v in (terms or {"task": 0.0, "collision": 0.0, "smoothness": 0.0, "success": 0.0}).items():
            info[f"reward_{k}"] = float(v)
        return info

    def phase(self) -> str:
        if self.success_time is not None:
            return "seated"
        if self.held:
            lateral = np.linalg.norm(self.data.xpos[self.ids.part_body][:2] - self.cell.seat_pos[:2])
            return "insert" if lateral < 0.03 else "transport"
        return "release" if self.ever_held and self.seated() else "approach"


class _Ids:
    def __init__(self, m: mujoco.MjModel):
        self.part_body = m.body(names.PART).id
        self.part_qpos = int(m.jnt_qposadr[m.joint(names.PART_JOINT).id])
        self.tcp = m.site(names.TCP_SITE).id
        touch: list[int] = []
        for s in range(m.nsensor):
            if m.sensor(s).name.startswith("finger") and "_touch" in m.sensor(s).name:
                touch.extend(range(m.sensor_adr[s], m.sensor_adr[s] + m.sensor_dim[s]))
        self.touch = np.asarray(touch)


def _yaw(quat: np.ndarray) -> float:
    w, x, y, z = quat
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
