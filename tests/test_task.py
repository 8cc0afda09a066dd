"""The MDP: Gymnasium API, Eq. 1, info contents, action bounds."""

import dataclasses

import gymnasium as gym
import mujoco
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

import nasra  # noqa: F401  (registers nasra/Assembly-v0)
from nasra import names
from nasra.cli import compose_config
from nasra.config import ConfigError, RewardConfig, train_hparams
from nasra.control import make_controller
from nasra.rollout import run_episode
from nasra.sim.gripper import MIN_TCP_Z
from nasra.sim.parts import SEATS
from nasra.task import rewards
from nasra.task.assembly import AssemblyTask, starts_held

INFO_KEYS = {"is_success", "collision_force", "stiffness", "closure", "phase", "sim_time",
             "reward_task", "reward_collision", "reward_smoothness", "reward_success", "reward_hold_shaping"}  # fmt: skip


def test_check_env_passes():
    env = gym.make("nasra/Assembly-v0")
    check_env(env.unwrapped, skip_render_check=True)
    assert env.unwrapped.model.nu == 15 and env.unwrapped.data is not None


def test_spaces_and_info():
    env = gym.make("nasra/Assembly-v0")
    assert env.action_space.shape == (7,)
    assert np.allclose(env.action_space.low, [-1] * 6 + [0]) and np.allclose(env.action_space.high, 1)
    obs, info = env.reset(seed=3)
    assert obs.shape == env.observation_space.shape and np.isfinite(obs).all()
    obs, r, term, trunc, info = env.step(env.action_space.sample())
    assert INFO_KEYS <= set(info) and np.isfinite(r)


def test_decoupled_coupling_has_8d_action():
    cfg = compose_config("sim", ["gripper.coupling=decoupled"])
    env = gym.make("nasra/Assembly-v0", cfg=cfg)
    assert env.action_space.shape == (8,)
    task = env.unwrapped.task
    env.reset(seed=0)
    cmd = task.command_from_action(np.array([0, 0, 0, 0, 0, 0, 0.2, 0.9]))
    assert cmd.alpha == pytest.approx(0.2) and cmd.closure == pytest.approx(0.9)
    paper = AssemblyTask(compose_config("sim", []))
    paper.reset(0)
    assert paper.command_from_action(np.array([0, 0, 0, 0, 0, 0, 0.3])).closure == pytest.approx(0.3)


def test_action_bounds_are_enforced():
    task = AssemblyTask(compose_config("sim", []))
    task.reset(0)
    cmd = task.command_from_action(np.array([5, -5, 0, 0, 0, 0, 7.0]))
    assert np.allclose(np.abs(cmd.qd[:2]), np.pi) and cmd.alpha == 1.0
    low = compose_config("sim", ["gripper.alpha_min=0.2", "gripper.alpha_max=0.6"])
    t2 = AssemblyTask(low)
    t2.reset(0)
    assert t2.command_from_action(np.r_[np.zeros(6), 0.0]).alpha == pytest.approx(0.2)
    assert t2.command_from_action(np.r_[np.zeros(6), 1.0]).alpha == pytest.approx(0.6)


def test_eq1_on_hand_built_terms():
    w = RewardConfig(w1=2.0, w2=0.5, w3=3.0, w4=10.0)
    terms = {"task": -0.3, "collision": 4.0, "smoothness": 0.25, "success": 1.0, "hold_shaping": 1.0}
    assert rewards.total(w, terms) == pytest.approx(2.0 * -0.3 - 0.5 * 4.0 - 3.0 * 0.25 + 10.0)
    assert rewards.collision_term(3.0) == 9.0
    assert rewards.smoothness_term(np.array([1.0, 0.0]), np.array([0.0, 2.0])) == 5.0
    # continuity at the hand-over: tool exactly at the grasp pose, held or not, same value
    assert rewards.task_term(0.0, 0.4, held=False) == rewards.task_term(0.0, 0.4, held=True) == -0.4
    assert rewards.task_term(0.1, 0.4, held=False) == pytest.approx(-0.5)
    linear = RewardConfig(w1=2.0, w2=0.5, w3=3.0, w4=10.0, collision_linear=0.25)  # minus 0.25 per N of F_col
    assert rewards.total(linear, {**terms, "collision_linear": 2.0}) == pytest.approx(rewards.total(w, terms) - 0.5)


def test_step_reward_equals_eq1_of_its_terms():
    cfg = compose_config("sim", ["reward.tilt_length=0", "reward.unheld_seat=current"])  # R_task as the paper writes it
    task = AssemblyTask(cfg)
    task.reset(1)
    rng = np.random.default_rng(0)
    for _ in range(15):
        a = np.r_[rng.uniform(-0.5, 0.5, 6), rng.uniform(0, 1)]
        _, r, *_, info = task.step(task.command_from_action(a))
        w = cfg.reward
        expect = w.w1 * info["reward_task"] - w.w2 * info["reward_collision"] - w.w3 * info["reward_smoothness"] + w.w4 * info["reward_success"]
        assert r == pytest.approx(expect)
        assert info["reward_collision"] == pytest.approx(info["collision_force"] ** 2)
        # the task term is the staged distance recomputed from the true state
        seat = np.linalg.norm(task.data.xpos[task.ids.part_body] - task.cell.seat_pos)
        grasp = np.linalg.norm(task.data.site_xpos[task.ids.tcp] - task.grasp_point())
        assert info["reward_task"] == pytest.approx(-(seat + (0 if info["held"] else grasp)))


def test_seat_approach_height_makes_lifting_over_the_pin_pay_where_the_straight_line_charges_it():
    """A part 3 cm beside the seat axis, 2 cm up (below the 3.5 cm pin's top): lifting it to 4 cm shortens the path
    via the point 4 cm above the seat and lengthens the straight line; inside the funnel, and with h = 0, the two agree."""
    seat = np.array([0.5, 0.1, 0.02])
    low, lifted = seat + [0.03, 0.0, 0.02], seat + [0.03, 0.0, 0.04]
    path = lambda p, h=0.04: rewards.seat_path_distance(p, seat, h, funnel_radius=0.005)  # noqa: E731
    assert path(lifted) == pytest.approx(0.07) and path(low) == pytest.approx(np.hypot(0.03, 0.02) + 0.04)
    assert path(lifted) < path(low) and np.linalg.norm(lifted - seat) > np.linalg.norm(low - seat)
    for p in (low, lifted, seat + [0.004, 0.0, 0.02]):
        assert path(p, h=0.0) == pytest.approx(np.linalg.norm(p - seat))
    assert path(seat + [0.004, 0.0, 0.02]) == pytest.approx(np.hypot(0.004, 0.02))  # inside the funnel: straight down


def test_manhattan_seat_path_pays_centring_as_much_as_descent():
    """reward.seat_path=manhattan: from 9 cm up and 2 cm off the axis, 1 cm of centring and 1 cm of descent each shorten
    the path by 1 cm (euclid: 0.29 cm against 0.92 cm); 2 cm below the approach point, 3 cm off, the descent costs its
    full 2 cm (euclid: 0.61 cm); inside the funnel both are the straight line."""
    seat, h = np.array([0.5, 0.1, 0.02]), 0.04
    path = lambda p, kind: rewards.seat_path_distance(seat + p, seat, h, 0.005, kind)  # noqa: E731
    high = np.array([0.02, 0.0, 0.09])
    gain = {k: (path(high, k) - path(high - [0.01, 0, 0], k), path(high, k) - path(high - [0, 0, 0.01], k)) for k in ("euclid", "manhattan")}
    assert gain["manhattan"] == pytest.approx((0.01, 0.01))
    assert gain["euclid"][0] == pytest.approx(0.0029, abs=1e-4) and gain["euclid"][1] == pytest.approx(0.0092, abs=1e-4)
    at_h, below = np.array([0.03, 0.0, h]), np.array([0.03, 0.0, h - 0.02])
    assert path(below, "manhattan") - path(at_h, "manhattan") == pytest.approx(0.02)
    assert path(below, "euclid") - path(at_h, "euclid") == pytest.approx(np.hypot(0.03, 0.02) - 0.03)
    inside = np.array([0.004, 0.0, 0.03])
    assert path(inside, "manhattan") == path(inside, "euclid") == pytest.approx(np.linalg.norm(inside))


@pytest.mark.parametrize("path", ["euclid", "manhattan"])
def test_the_task_charges_the_seat_path_under_seat_approach_height(path):
    """A held gear's R_task is minus the path over the seat (reward.seat_path's), computed from the true state, at every step."""
    task = AssemblyTask(compose_config("sim", ["reward.seat_approach_height=0.04", f"reward.seat_path={path}", "reward.tilt_length=0", "perturbation=off"]))
    task.reset(2, start="in_hand")
    for _ in range(3):
        info = task.step(task.command_from_action(np.r_[np.zeros(6), 1.0]))[4]
        part = task.data.xpos[task.ids.part_body]
        assert info["held"] and np.linalg.norm(part[:2] - task.cell.seat_pos[:2]) > 0.05
        assert info["reward_task"] == pytest.approx(-rewards.seat_path_distance(part, task.cell.seat_pos, 0.04, 0.005, path))
        assert -info["reward_task"] > task.seat_distance() + 1e-4  # far from the seat the path is longer than the line


def test_collision_linear_charges_the_step_collision_force_once_per_newton():
    """Press the open hand into the table: on the steps with F_col > 0 the reward with reward.collision_linear=0.1
    is the default's minus 0.1 per N of that step's F_col, and the same otherwise."""
    rewards_of = {}
    for c in (0.0, 0.1):
        task = AssemblyTask(compose_config("sim", [f"reward.collision_linear={c}", "perturbation=off", "noise=off"]))
        task.reset(2)
        steps = []
        for _ in range(25):
            qd = np.zeros(6)
            qd[1] = 0.6  # the shoulder-lift joint drives the open hand down onto the table
            _, r, *_, info = task.step(task.command_from_action(np.r_[qd, 0.0]))
            steps.append((r, info["collision_force"]))
        rewards_of[c] = np.array(steps)
    base, lin = rewards_of[0.0], rewards_of[0.1]
    assert np.array_equal(base[:, 1], lin[:, 1]) and (base[:, 1] > 1.0).any()  # the same trajectory, with contacts
    assert lin[:, 0] == pytest.approx(base[:, 0] - 0.1 * base[:, 1])


def test_tilt_term_measures_the_tool_axis_from_straight_down_at_any_yaw():
    """reward.tilt_length: spinning the wrist about the tool axis leaves the tilt alone; bending wrist 2 (an
    axis across the tool) by 0.3 rad tilts it by 0.3 rad, up to the home pose's own ~2 degrees; and the
    step's task term is the positional one minus tilt_length times that tilt."""
    task = AssemblyTask(compose_config("sim", ["reward.tilt_length=0.25", "reward.unheld_seat=current"]))
    task.reset(1)
    m, d = task.model, task.data
    base = task.tool_tilt()
    assert base < np.radians(3)
    d.qpos[5] += 1.0  # wrist 3 turns the flange about the tool axis
    mujoco.mj_kinematics(m, d)
    assert task.tool_tilt() == pytest.approx(base, abs=1e-9)
    d.qpos[4] += 0.3  # wrist 2
    mujoco.mj_kinematics(m, d)
    assert abs(task.tool_tilt() - 0.3) <= base + 1e-6
    _, _, _, _, info = task.step(task.command_from_action(np.r_[np.zeros(6), 0.0]))
    seat = np.linalg.norm(d.xpos[task.ids.part_body] - task.cell.seat_pos)
    grasp = np.linalg.norm(d.site_xpos[task.ids.tcp] - task.grasp_point())
    assert task.tool_tilt() > 0.25
    assert info["reward_task"] == pytest.approx(-(seat + grasp + 0.25 * task.tool_tilt()))


def test_hold_shaping_is_potential_based_and_sums_to_zero_over_a_seated_episode():
    from nasra.control import make_controller

    cfg = compose_config("eval", ["controller=pid_rigid", "reward.hold_potential=5"])
    task, ctrl = AssemblyTask(cfg), make_controller(cfg)
    obs, info = task.reset(0)
    ctrl.reset(task, obs)
    shaping, held_before, term, trunc = [], False, False, False
    while not (term or trunc):
        obs, r, term, trunc, info = task.step(ctrl.act(obs, info))
        eq1 = rewards.total(dataclasses.replace(cfg.reward, hold_potential=0.0), {k: info[f"reward_{k}"] for k in ("task", "collision", "smoothness", "success", "hold_shaping")})
        assert r == pytest.approx(eq1 + 5 * info["reward_hold_shaping"])
        assert info["reward_hold_shaping"] == (0.0 if term else float(info["held"])) - float(held_before)
        shaping.append(info["reward_hold_shaping"])
        held_before = info["held"]
    assert info["is_success"] and shaping.count(1.0) >= 1 and shaping.count(-1.0) >= 1  # grasped, released
    assert sum(shaping) == 0.0  # telescopes: the episode's return is Eq. 1's
    obs, info = task.reset(1, start="in_hand")  # a grasped start is already at Phi = 1: no free grasp reward
    assert task.held and task.step(task.command_from_action(np.r_[np.zeros(6), 1.0]))[4]["reward_hold_shaping"] == 0.0


@pytest.mark.parametrize("unheld_seat", ["current", "at_release", "no_gain"])
@pytest.mark.parametrize("toward", [True, False])
def test_moving_the_unheld_part_counts_as_each_seat_term_says(unheld_seat, toward):
    """Shove the free part 8 cm along the table, toward its seat (as a push would) or away (as a dropped part
    rolling off would): current counts both, at_release neither, no_gain only the loss."""
    task = AssemblyTask(compose_config("sim", [f"reward.unheld_seat={unheld_seat}", "reward.tilt_length=0", "perturbation=off"]))
    task.reset(1)
    seat0 = task.seat_distance()
    qa = task.ids.part_qpos
    gap = task.cell.seat_pos[:2] - task.data.qpos[qa : qa + 2]
    task.data.qpos[qa : qa + 2] += (0.08 if toward else -0.08) * gap / np.linalg.norm(gap)
    mujoco.mj_forward(task.model, task.data)
    info = task.step(task.command_from_action(np.zeros(7)))[4]
    seat, grasp = task.seat_distance(), np.linalg.norm(task.data.site_xpos[task.ids.tcp] - task.grasp_point())
    assert not info["held"] and (seat < seat0 - 0.05 if toward else seat > seat0 + 0.05)
    counted = unheld_seat == "current" or (unheld_seat == "no_gain" and not toward)
    assert info["reward_task"] == pytest.approx(-((seat if counted else seat0) + grasp))


@pytest.mark.parametrize("grasp_fingers", [2, 3])
def test_a_two_finger_pinch_hands_over_to_the_seat_stage_only_when_grasp_fingers_allows(grasp_fingers):
    """Open a grasped gear's hand slowly until exactly two fingers press on it (seed 2: at closure 0.4).
    It is still "held" for the metrics; the reward's seat stage counts it under grasp_fingers=2, while under 3
    R_task goes back to the first stage: the tool-to-grasp-pose distance again, the seat term frozen."""
    from nasra.control.hybrid import Command

    cfg = compose_config("sim", [f"reward.grasp_fingers={grasp_fingers}", "reward.tilt_length=0", "perturbation=off", "gripper.response_s=0.0"])
    task = AssemblyTask(cfg)
    task.reset(2, start="in_hand")
    assert task.cell.part.kind == "gear" and task.meter.fingers_on_part() == 3
    for closure in np.linspace(1.0, 0.0, 21):
        seat_before = task.seat_distance()
        info = task.step(Command(task.alpha_range[1], float(closure), qd=np.zeros(6)))[4]
        if task.meter.fingers_on_part() < 3:
            break
        assert info["reward_task"] == pytest.approx(-task.seat_distance())  # three fingers: the seat stage either way
    assert task.meter.fingers_on_part() == 2 and info["held"]
    grasp = task.grasp_distance()
    assert grasp > 0.005  # the two predictions below differ by this much
    expected = -task.seat_distance() if grasp_fingers == 2 else -(seat_before + grasp)
    assert info["reward_task"] == pytest.approx(expected)


@pytest.mark.parametrize("grasp_term", ["first_stage", "both_stages"])
def test_the_grasp_offset_counts_while_held_only_under_both_stages(grasp_term):
    """A grasped start holds the gear about 7 mm off the grasp point; only both_stages charges that offset."""
    task = AssemblyTask(compose_config("sim", [f"reward.grasp_term={grasp_term}", "reward.tilt_length=0", "perturbation=off"]))
    task.reset(2, start="in_hand")
    info = task.step(task.command_from_action(np.r_[np.zeros(6), 1.0]))[4]
    grasp = task.grasp_distance()
    assert info["held"] and grasp > 0.005
    assert info["reward_task"] == pytest.approx(-(task.seat_distance() + (grasp if grasp_term == "both_stages" else 0.0)))


def test_truncation_at_horizon_not_termination():
    cfg = compose_config("sim", ["cell.horizon_s=0.4"])
    task = AssemblyTask(cfg)
    task.reset(0)
    flags = [task.step(task.command_from_action(np.zeros(7)))[2:4] for _ in range(10)]
    assert flags[-1] == (False, True) and all(f == (False, False) for f in flags[:-1])


def _move_tool(task: AssemblyTask, velocity, steps: int = 15) -> tuple[float, int, list[dict]]:
    """Move the tool at a constant linear velocity (m/s) with the grip closed; (rise of the part in m,
    steps it was held, the steps' infos)."""
    import mujoco

    from nasra.control.hybrid import Command

    z0 = task.data.xpos[task.ids.part_body][2]
    jac = np.zeros((6, task.model.nv))
    held, infos = 0, []
    for _ in range(steps):
        mujoco.mj_jacSite(task.model, task.data, jac[:3], jac[3:], task.ids.tcp)
        j = jac[:, :6]
        qd = j.T @ np.linalg.solve(j @ j.T + 1e-4 * np.eye(6), np.r_[velocity, 0, 0, 0])
        infos.append(task.step(Command(task.alpha_range[1], 1.0, qd=qd))[4])
        held += infos[-1]["held"]
    return task.data.xpos[task.ids.part_body][2] - z0, held, infos


def _lift(task: AssemblyTask, steps: int = 15) -> tuple[float, int]:
    """Raise the tool at 0.1 m/s with the grip closed; (rise of the part in m, steps it was held)."""
    return _move_tool(task, [0, 0, 0.1], steps)[:2]


@pytest.mark.parametrize("lifted_only", [False, True])
def test_dragging_a_held_part_along_the_table_counts_only_without_seat_when_lifted(lifted_only):
    """A grasped start (the gear of seed 2), pressed onto the table and dragged 4 cm toward its seat with the
    hand: the seat term counts the drag by default, stays frozen under reward.seat_when_lifted; lifted off
    the table, the held gear's seat term moves in both."""
    cfg = compose_config("sim", [f"reward.seat_when_lifted={lifted_only}", "reward.tilt_length=0", "perturbation=off", "noise=off"])
    task = AssemblyTask(cfg)
    task.reset(2, start="in_hand")  # held 4 mm above the table
    _move_tool(task, [0, 0, -0.1], steps=3)
    assert task.meter.part_on_table()
    seat0 = task.seat_distance()
    gap = task.cell.seat_pos[:2] - task.data.site_xpos[task.ids.tcp][:2]
    _, held, infos = _move_tool(task, [*(0.1 * gap / np.linalg.norm(gap)), -0.01], steps=10)
    assert held == 10 and task.meter.part_on_table() and task.seat_distance() < seat0 - 0.02  # dragged, still on the table
    if lifted_only:
        assert {i["reward_task"] for i in infos} == {infos[0]["reward_task"]} and -infos[0]["reward_task"] > task.seat_distance() + 0.02
    else:
        assert infos[-1]["reward_task"] == pytest.approx(-task.seat_distance())
    rise, held, infos = _move_tool(task, [0, 0, 0.1], steps=10)
    assert rise > 0.02 and held == 10 and not task.meter.part_on_table()
    assert infos[-1]["reward_task"] == pytest.approx(-task.seat_distance())  # carried: counts either way


def test_seat_when_lifted_needs_a_frozen_seat_term():

    with pytest.raises(ConfigError, match="reward.seat_when_lifted"):
        compose_config("sim", ["reward.seat_when_lifted=true", "reward.unheld_seat=current"])


def test_manhattan_seat_path_needs_an_approach_height():
    with pytest.raises(ConfigError, match="reward.seat_path"):
        compose_config("sim", ["reward.seat_path=manhattan"])
    assert compose_config("sim", ["reward.seat_path=manhattan", "reward.seat_approach_height=0.04"]).reward.seat_path == "manhattan"


def test_in_hand_start_holds_the_part_and_the_curriculum_mixes_starts():
    from nasra.envs.torchrl_env import BatchedAssemblyEnv

    cfg = compose_config("sim", [])
    task = AssemblyTask(cfg)
    for seed in (0, 1, 3):  # housing, gear, shaft
        obs, _ = task.reset(seed, start="in_hand")
        assert obs[task.layout.slices()["prev_action"]][6] == 1.0  # the closed grip is the previous action
        rise, held = _lift(task)
        assert rise > 0.04 and held == 15 and task.peak_collision < 1.0  # lifted 6 cm with the hand, no collision
        task.reset(seed)
        assert abs(_lift(task)[0]) < 0.002  # a normal start: the hand rises alone
    env = BatchedAssemblyEnv(cfg, 8, seed=0, starts={"in_hand": 0.5})
    action = torch.zeros(8, 7)
    action[:, 6] = 1.0
    held = env.step(env.reset().set("action", action))["next", "held"].sum()
    assert 0 < held < 8  # some episodes start grasped, some do not


def _part_in_tool_frame(task: AssemblyTask) -> np.ndarray:
    d, ids = task.data, task.ids
    return d.site_xmat[ids.tcp].reshape(3, 3).T @ (d.xpos[ids.part_body] - d.site_xpos[ids.tcp])


def test_over_seat_start_holds_the_part_above_its_seat_as_the_hand_held_it():
    """controller.hparams.over_seat_starts: the grasped part moved, hand and all, to within OVER_SEAT_RADIUS of its
    seat's axis and OVER_SEAT_HEIGHT above it; it sits in the hand where the in-hand start of the same trial holds
    it, stays held for a second of closed grip, and the batched env mixes the three kinds of start."""
    from nasra.envs.torchrl_env import BatchedAssemblyEnv
    from nasra.task.assembly import OVER_SEAT_HEIGHT, OVER_SEAT_RADIUS

    cfg = compose_config("sim", [])
    task = AssemblyTask(cfg)
    close = np.zeros(7)
    close[6] = 1.0
    for seed in (0, 1, 3):  # housing, gear, shaft
        task.reset(seed, start="in_hand")
        in_hand = _part_in_tool_frame(task)
        task.reset(seed, start="over_seat")
        offset = task.data.xpos[task.ids.part_body] - task.cell.seat_pos
        assert task.held and np.linalg.norm(offset[:2]) <= OVER_SEAT_RADIUS + 0.002
        assert OVER_SEAT_HEIGHT[0] - 0.004 <= offset[2] <= OVER_SEAT_HEIGHT[1]  # the settle sags a few mm at most
        np.testing.assert_allclose(_part_in_tool_frame(task), in_hand, atol=0.002)
        held = sum(task.step(task.command_from_action(close))[4]["held"] for _ in range(25))
        assert held == 25 and task.peak_collision < 1.0
    with pytest.raises(ValueError, match="start must be one of"):
        task.reset(0, start="on_seat")
    env = BatchedAssemblyEnv(cfg, 12, seed=0, starts={"in_hand": 0.25, "over_seat": 0.5})
    starts = env.reset()["start"].squeeze(-1).tolist()  # START_KINDS indices: 0 pick, 1 in_hand, 2 over_seat
    near_seat = [t.seat_distance() < 0.12 for t in env.tasks]  # the pick area lies farther from every seat
    assert near_seat == [k == 2 for k in starts]
    held = [t.held for t in env.tasks]
    assert 0 < sum(near_seat) < sum(held) < 12  # over-seat starts are held; in-hand starts held away from the seat
    assert all(h for n, h in zip(near_seat, held, strict=True) if n)
    with pytest.raises(ConfigError, match="over_seat_starts"):
        train_hparams(compose_config("train", ["controller=ppo", "controller.hparams.in_hand_starts=0.5", "controller.hparams.over_seat_starts=0.6"]))


def test_reverse_start_holds_the_part_on_its_path_and_an_open_hand_seats_it_from_depth_zero():
    """controller.hparams.reverse_starts: depth 0 holds the part ENGAGED_HEIGHT above its seat on the axis, where opening
    the hand with the arm still seats a housing, a gear (its bore already around the pin) and a shaft; depth 1 is the
    in-hand start's pick pose (plus the lateral jitter); in between the part is held where the path puts it. The batched
    env draws the depths below its frontier, half of them in the band under it."""
    from nasra.envs.torchrl_env import BatchedAssemblyEnv
    from nasra.task.assembly import ENGAGED_HEIGHT, REVERSE_JITTER

    cfg = compose_config("sim", [])
    task = AssemblyTask(cfg)
    open_still = np.zeros(7)
    for seed in (0, 1, 3):  # housing, gear, shaft
        task.reset(seed, start="in_hand")
        pick = task.data.xpos[task.ids.part_body].copy()
        np.testing.assert_allclose(task.reverse_path_point(0.0, np.random.default_rng(5)), task.cell.seat_pos + [0, 0, ENGAGED_HEIGHT])
        end = task.reverse_path_point(1.0, np.random.default_rng(5))
        assert end[2] == pytest.approx(pick[2]) and 0 < np.linalg.norm(end[:2] - pick[:2]) <= REVERSE_JITTER
        for depth in (0.3, 0.0):
            task.reset(seed, start="in_hand")
            goal = task.reverse_path_point(depth, np.random.default_rng([seed, 0xBAC4]))  # the stream reset draws from
            task.reset(seed, start="reverse", depth=depth)
            assert task.held and np.linalg.norm(task.data.xpos[task.ids.part_body] - goal) < 0.004
        success = any(task.step(task.command_from_action(open_still))[4]["is_success"] for _ in range(40))
        assert success, f"seed {seed} ({task.cell.part.kind}) not seated by opening the hand at depth 0"
    env = BatchedAssemblyEnv(cfg, 24, seed=0, starts={"reverse": 1.0})
    env.set_reverse_frontier(0.4, 0.1)
    depth = env.reset()["start_depth"].squeeze(-1).numpy()
    assert (depth <= 0.4 + 1e-6).all() and 6 <= (depth >= 0.3 - 1e-6).sum() <= 20  # half in the band, a quarter of the rest
    with pytest.raises(ValueError, match="unknown start kinds"):
        BatchedAssemblyEnv(cfg, 2, starts={"on_seat": 0.5})
    with pytest.raises(ConfigError, match="reverse_starts"):
        train_hparams(compose_config("train", ["controller=ppo", "controller.hparams.over_seat_starts=0.5", "controller.hparams.reverse_starts=0.6"]))


def test_a_held_shaft_needs_a_stiffer_grip_than_a_gear_to_stay_in_the_hand():
    """The grip's hold depends on alpha and on the part: with the arm still at reverse depth 0.175, every part stays held
    for 30 control steps under an alpha action of 0.9, the gear also under 0.5, while the shaft (the narrowest part)
    slips out of a 0.5 grip within 30 steps (session 41's runs let shafts go early; reports/README.md "Session 41")."""
    task = AssemblyTask(compose_config("sim", []))

    def steps_held(seed, alpha):
        task.reset(seed, start="reverse", depth=0.175)
        for step in range(30):
            if not task.step(task.command_from_action(np.r_[np.zeros(6), alpha]))[4]["held"]:
                return step
        return 30

    kinds = {}
    for seed in (0, 1, 3):  # housing, gear, shaft
        assert steps_held(seed, 0.9) == 30, f"seed {seed} ({task.cell.part.kind}) not held under a stiff grip"
        kinds[task.cell.part.kind] = seed
    assert steps_held(kinds["gear"], 0.5) == 30
    assert steps_held(kinds["shaft"], 0.5) < 30


def test_reverse_starts_past_depth_one_open_the_hand_on_the_way_back_to_the_pick_start():
    """controller.hparams.reverse_end=pick: just past depth 1 the open hand stands at the grasp pose, where closing it
    grasps the part; deeper it stands higher and nearer home, nothing touching the part (which stays put while the arm
    holds still); depth 2 is the pick start's arm pose exactly."""
    cfg = compose_config("sim", ["noise=off", "perturbation=off"])
    task = AssemblyTask(cfg)
    for seed in (0, 1, 3):  # housing, gear, shaft
        task.reset(seed, start="pick")
        home, lying = task.data.qpos[:6].copy(), task.data.xpos[task.ids.part_body].copy()
        task.reset(seed, start="reverse", depth=2.0)
        np.testing.assert_allclose(task.data.qpos[:6], home)
        heights, to_home = [], []
        for depth in (1.0001, 1.15, 1.5, 1.9):
            task.reset(seed, start="reverse", depth=depth)
            d = task.data
            heights.append(d.site_xpos[task.ids.tcp][2])
            to_home.append(np.linalg.norm(d.qpos[:6] - home))
            assert not task.held and task.meter.fingers_on_part() == 0
            for _ in range(10):
                task.step(task.command_from_action(np.zeros(7)))
            assert np.linalg.norm(d.xpos[task.ids.part_body] - lying) < 0.002 and task.peak_collision == 0.0
        assert heights[1] > heights[0] + 0.05 and to_home == sorted(to_home, reverse=True)
        task.reset(seed, start="reverse", depth=1.0001)
        held = [task.step(task.command_from_action(np.r_[np.zeros(6), 1.0]))[4]["held"] for _ in range(12)]
        assert held[-1], f"seed {seed} ({task.cell.part.kind}): closing at depth 1+ did not grasp"


def test_reverse_closing_stage_starts_the_grasp_part_closed_with_the_arm_at_the_grasp_pose():
    """closing > 0 (controller.hparams.reverse_closing): through (1, 1 + closing] the hand stands at the grasp pose, closed
    less the deeper the start (1: as held, 1 + closing: open), the previous action the grip reached; holding alpha = 1 with
    the arm still grasps the part; past 1 + closing the open hand's path is squeezed into (1 + closing, 2], its end the
    pick start's arm pose, as without the stage."""
    cfg = compose_config("sim", ["noise=off", "perturbation=off"])
    task = AssemblyTask(cfg)
    closing = 0.1
    for seed in (0, 1, 3):  # housing, gear, shaft
        task.reset(seed, start="pick")
        home = task.data.qpos[:6].copy()
        task.reset(seed, start="reverse", depth=1.0 + closing, closing=closing)  # the open hand at the grasp pose
        grasp_q = task.data.qpos[:6].copy()
        assert task.closure == 0.0 and task.meter.fingers_on_part() == 0
        closures = []
        for depth in (1.0, 1.03, 1.06, 1.09):
            task.reset(seed, start="reverse", depth=depth, closing=closing)
            closures.append(task.closure)
            assert task.prev_action[6] == pytest.approx(task.closure)
            if depth > 1.0:
                np.testing.assert_allclose(task.data.qpos[:6], grasp_q, atol=2e-3)  # the arm held at the grasp pose (the servo yields < 2 mrad)
        assert closures[0] == 1.0 and closures == sorted(closures, reverse=True) and 0 < closures[-1] < 0.5, closures
        task.reset(seed, start="reverse", depth=1.06, closing=closing)
        held = [task.step(task.command_from_action(np.r_[np.zeros(6), 1.0]))[4]["held"] for _ in range(12)]
        assert held[-1], f"seed {seed} ({task.cell.part.kind}): closing from a half-closed grip did not grasp"
        task.reset(seed, start="reverse", depth=2.0, closing=closing)
        np.testing.assert_allclose(task.data.qpos[:6], home)
    assert [starts_held("reverse", d, closing) for d in (1.0, 1.05, 1.2)] == [True, False, False]


def test_regulator_lag_follows_a_first_order_step_response_and_is_observed():
    """gripper.response_s: alpha = closure after n held steps is 1 - exp(-n dt / tau), it enters the
    observation, and the fingers curl in more slowly than with the instant regulator."""
    root_angles = {}
    for tau in (0.0, 0.2):
        task = AssemblyTask(compose_config("sim", [f"gripper.response_s={tau}", "noise=off", "perturbation=off"]))
        task.reset(seed=3)
        close = np.zeros(7)
        close[6] = 1.0
        n_steps = 3
        for _ in range(n_steps):
            obs, _, _, _, info = task.step(task.command_from_action(close))
        root_angles[tau] = task.data.qpos[task.model.joint(names.finger_joint(0, 0)).qposadr[0]]
        if tau:
            expected = 1.0 - np.exp(-n_steps * task.control_dt / tau)
            assert info["stiffness"] == pytest.approx(expected) and info["closure"] == pytest.approx(expected)
            assert obs[task.layout.slices()["regulator"]] == pytest.approx([expected])
        else:
            assert info["stiffness"] == 1.0 and "regulator" not in task.layout.sizes
    assert root_angles[0.2] < root_angles[0.0] - 0.1


def test_action_filter_blends_joint_actions_with_the_previous_applied_ones_and_leaves_alpha():
    task = AssemblyTask(compose_config("sim", ["cell.action_filter=0.25", "noise=off", "perturbation=off"]))
    obs, _ = task.reset(seed=2)
    action = np.r_[np.ones(6), 0.7]
    for n in range(1, 4):
        cmd = task.command_from_action(action)
        assert cmd.action[:6] == pytest.approx(np.full(6, 1.0 - 0.75**n)) and cmd.alpha == pytest.approx(0.7)
        obs, *_ = task.step(cmd)
        assert obs[task.layout.slices()["prev_action"]][:6] == pytest.approx(cmd.action[:6])


@pytest.mark.parametrize("tcp_floor", [False, True])
def test_the_tcp_floor_stops_a_straight_descent_where_the_open_tips_clear_the_table(tcp_floor):
    task = AssemblyTask(compose_config("sim", ["cell.action_filter=1.0", "noise=off", "perturbation=off", f"cell.tcp_floor={tcp_floor}"]))
    task.reset(seed=1)
    m, d, tcp = task.model, task.data, task.ids.tcp
    jac = np.zeros((6, m.nv))
    lowest, peak = np.inf, 0.0
    for _ in range(60):  # the tool straight down at 0.2 m/s, its orientation held: 12 cm past the table top
        mujoco.mj_jacSite(m, d, jac[:3], jac[3:], tcp)
        qd = np.linalg.solve(jac[:, :6], np.array([0.0, 0.0, -0.2, 0.0, 0.0, 0.0]))
        _, _, _, _, info = task.step(task.command_from_action(np.r_[qd / task.servo.speed_limit, 0.0]))
        lowest, peak = min(lowest, d.site_xpos[tcp][2]), max(peak, info["collision_force"])
    if tcp_floor:
        assert lowest > MIN_TCP_Z - 0.003 and peak == 0.0
    else:
        assert lowest < MIN_TCP_Z - 0.03 and peak > 50.0  # the finger tips pressed into the table
    up = np.r_[0.3, -0.2, 0.1, 0.0, 0.2, 0.0, 0.5]
    qd_up = up[:6] * task.servo.speed_limit
    mujoco.mj_jacSite(m, d, jac[:3], jac[3:], tcp)
    assert jac[2, :6] @ qd_up > 0.0 and task.command_from_action(up).qd == pytest.approx(qd_up)  # a rising TCP: untouched


@pytest.mark.parametrize("space", ["joint", "tool"])
def test_a_constant_tool_action_moves_the_tool_straight_at_its_speed_and_a_joint_action_does_not(space):
    """cell.action_space=tool: the six arm entries are the tool's twist (world frame), so a constant action along x moves
    the TCP along x at 0.4 * tool_speed, its orientation held; the same action as joint velocities turns the base joint alone and
    swings the tool on an arc about the base (its path is neither along x nor straight)."""
    task = AssemblyTask(compose_config("sim", ["cell.action_filter=1.0", "noise=off", "perturbation=off", f"cell.action_space={space}"]))
    task.reset(seed=3)
    d, tcp = task.data, task.ids.tcp
    act = np.r_[0.4, np.zeros(5), 0.0]
    for _ in range(3):  # the servos take up the speed
        task.step(task.command_from_action(act))
    p0, r0 = d.site_xpos[tcp].copy(), d.site_xmat[tcp].reshape(3, 3).copy()
    for _ in range(10):
        task.step(task.command_from_action(act))
    move = d.site_xpos[tcp] - p0
    off_x = np.degrees(np.arccos(move[0] / np.linalg.norm(move)))
    turn = np.degrees(np.arccos(np.clip((np.trace(r0.T @ d.site_xmat[tcp].reshape(3, 3)) - 1) / 2, -1, 1)))
    if space == "tool":
        assert off_x < 3.0 and np.linalg.norm(move) / (10 * task.control_dt) == pytest.approx(0.4 * task.cfg.cell.tool_speed, rel=0.1)
        assert turn < 1.0
    else:
        assert off_x > 30.0 and turn > 5.0


def test_a_level_tool_ignores_roll_and_pitch_turns_a_tilt_back_and_keeps_yaw():
    """cell.tool_tilt=level: a constant roll action that tilts a free tool 10 degrees or more leaves a level one within a degree
    of straight down; switched on under a tilted tool it turns it back; its yaw entry still turns the tool about the vertical."""
    task = AssemblyTask(compose_config("sim", ["cell.action_filter=1.0", "noise=off", "perturbation=off", "cell.action_space=tool"]))
    task.reset(seed=3)
    tilt0 = np.degrees(task.tool_tilt())
    roll = np.r_[0.1, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0]
    for _ in range(10):
        task.step(task.command_from_action(roll))
    tilted = np.degrees(task.tool_tilt())
    assert tilted > tilt0 + 10.0
    task.cfg.cell.tool_tilt = "level"
    for _ in range(15):
        task.step(task.command_from_action(roll))
    assert np.degrees(task.tool_tilt()) < 1.0
    x0 = task.data.site_xmat[task.ids.tcp].reshape(3, 3)[:, 0].copy()
    for _ in range(10):
        task.step(task.command_from_action(np.r_[0.0, 0.0, 0.0, 0.4, 0.4, 0.4, 0.0]))
    x1 = task.data.site_xmat[task.ids.tcp].reshape(3, 3)[:, 0]
    assert np.degrees(task.tool_tilt()) < 1.0 and np.degrees(np.arccos(np.clip(x0 @ x1, -1, 1))) > 10.0
    with pytest.raises(ConfigError, match="cell.tool_tilt"):
        compose_config("sim", ["cell.tool_tilt=upright"])


def test_demonstrations_refuse_the_tool_action_space():
    from nasra.rl.demos import ActionSpaceExpert

    task = AssemblyTask(compose_config("sim", ["cell.action_space=tool"]))
    obs, _ = task.reset(seed=0)
    with pytest.raises(ValueError, match="cell.action_space=joint"):
        ActionSpaceExpert(0.5).reset(task, obs)
    with pytest.raises(ConfigError, match="cell.action_space"):
        compose_config("sim", ["cell.action_space=cartesian"])


@pytest.mark.parametrize(("failure", "precision"), [("end", 0.0), ("absorbing", 0.0), ("absorbing", 2.0)])
def test_a_failure_is_charged_for_the_steps_left_only_when_absorbing(failure, precision):
    """reward.failure=absorbing: the step that knocks the part off the table also pays its distance cost (w1 R_task,
    and the seat-precision cost when on) for every step left to the horizon, so failing early never pays; end: the
    step's reward alone."""
    task = AssemblyTask(compose_config("sim", [f"reward.failure={failure}", f"reward.seat_precision={precision}", "noise=off", "perturbation=off"]))
    task.reset(seed=1)
    hold = np.r_[np.zeros(6), 0.0]
    for _ in range(5):
        task.step(task.command_from_action(hold))
    qa = task.ids.part_qpos
    task.data.qpos[qa : qa + 3] = [3.0, 0.0, 0.5]  # beyond the table's edge
    _, r, terminated, _, info = task.step(task.command_from_action(hold))
    assert terminated and info["failure_reason"] == "part_off_table"
    keys = ("task", "collision", "smoothness", "success", "hold_shaping") + (("precision",) if precision else ())
    step_reward = rewards.total(dataclasses.replace(task.cfg.reward, failure="end"), {k: info[f"reward_{k}"] for k in keys})
    steps_left = task.max_steps - 6
    per_step = task.cfg.reward.w1 * info["reward_task"] + precision * info.get("reward_precision", 0.0)
    assert info["reward_task"] < -2.0 and info["reward_absorbing"] == pytest.approx(per_step * steps_left)
    assert precision == 0.0 or info["reward_precision"] == pytest.approx(-1.0)  # far from the seat: the flat end
    assert r == pytest.approx(step_reward + (info["reward_absorbing"] if failure == "absorbing" else 0.0))


def test_seat_precision_is_steep_at_the_seat_and_flat_far_from_it():
    """reward.seat_precision: -tanh(d / scale) of R_task's seat distance, added to the step reward with its weight. Its
    last centimetre to the seat pays over 20x the centimetre from 20 to 21 cm (R_task's linear distance: the same);
    from an over-seat start it is the seat distance the task reports, and the step reward carries it."""
    assert rewards.precision_term(0.0, 0.05) == 0.0 and rewards.precision_term(0.05, 0.05) == pytest.approx(-np.tanh(1.0))
    last_cm = rewards.precision_term(0.0, 0.05) - rewards.precision_term(0.01, 0.05)
    far_cm = rewards.precision_term(0.20, 0.05) - rewards.precision_term(0.21, 0.05)
    assert last_cm > 20 * far_cm > 0
    cfg = compose_config("sim", ["reward.seat_precision=2", "reward.seat_approach_height=0.04", "noise=off", "perturbation=off"])
    task = AssemblyTask(cfg)
    task.reset(0, start="over_seat")
    hold = np.r_[np.zeros(6), 1.0]
    for _ in range(3):
        _, r, *_, info = task.step(task.command_from_action(hold))
        assert info["held"]
        assert info["reward_precision"] == pytest.approx(-np.tanh(task.seat_term_distance() / 0.05))
        plain = rewards.total(dataclasses.replace(cfg.reward, seat_precision=0.0), {k[7:]: v for k, v in info.items() if k.startswith("reward_") and k != "reward_precision"})
        assert r == pytest.approx(plain + 2 * info["reward_precision"]) and -1.0 < info["reward_precision"] < -0.5


def test_grasp_precision_and_approach_stiffness_charge_a_hand_above_the_part_and_nothing_once_it_is_held():
    """reward.grasp_precision: -tanh(d / scale) of the tool-to-grasp-pose distance while the part is not held, with its
    weight in the step reward: 2-3 cm above the grasp pose (a reverse start past the closing stage) it is most of its
    weight, and with the part in the hand it is 0. Like the seat cost, its last cm pays far more than a far one.
    reward.approach_stiffness: -alpha tanh(d / scale) there, so a hand that stiffens short of the part pays more each step."""
    last_cm = rewards.precision_term(0.0, 0.02) - rewards.precision_term(0.01, 0.02)
    far_cm = rewards.precision_term(0.10, 0.02) - rewards.precision_term(0.11, 0.02)
    assert last_cm > 100 * far_cm > 0
    cfg = compose_config("sim", ["reward.grasp_precision=2", "reward.approach_stiffness=3", "noise=off", "perturbation=off"])
    task = AssemblyTask(cfg)
    task.reset(1, start="reverse", depth=1.15, closing=0.1)  # a gear: fingers closing 2.5 cm above it meet nothing
    stiff = []
    for _ in range(3):
        _, r, *_, info = task.step(task.command_from_action(np.r_[np.zeros(6), 1.0]))  # the hand stiffens where it is
        d = task.grasp_distance()
        assert not info["held"] and 0.015 < d < 0.04
        assert info["reward_grasp_precision"] == pytest.approx(-np.tanh(d / 0.02))
        assert info["reward_approach_stiffness"] == pytest.approx(-task._alpha_action(task.alpha) * np.tanh(d / 0.02))
        stiff.append(info["reward_approach_stiffness"])
        plain = dataclasses.replace(cfg.reward, grasp_precision=0.0, approach_stiffness=0.0)
        plain_r = rewards.total(plain, {k[7:]: v for k, v in info.items() if k.startswith("reward_")})
        assert r == pytest.approx(plain_r + 2 * info["reward_grasp_precision"] + 3 * info["reward_approach_stiffness"])
    assert -1.0 < info["reward_grasp_precision"] < -0.5 and stiff[0] > stiff[1] > stiff[2]
    task.reset(0, start="in_hand")
    _, r, *_, info = task.step(task.command_from_action(np.r_[np.zeros(6), 1.0]))
    assert info["held"] and info["reward_grasp_precision"] == 0.0 and info["reward_approach_stiffness"] == 0.0


def test_a_shuffled_layout_moves_each_seat_with_its_target_and_keeps_the_rest_of_the_trial():
    """cell.seat_layout=shuffle: per trial the four seats are dealt to the four corners of cell.seat_offsets (a permutation),
    the seat's geometry is built where its target is (site, geoms and the observed target_pos agree), over a dozen trials
    a part's seat lands on more than one corner, the trial's part and poses are those of the fixed layout, and PID-Rigid,
    which servos to the observed target, seats parts whose seats moved (an unknown layout: tests/test_config_cli.py)."""
    fixed = AssemblyTask(compose_config("sim", ["noise_enabled=false"]))
    shuffled = AssemblyTask(compose_config("sim", ["noise_enabled=false", "cell.seat_layout=shuffle"]))
    corners = {tuple(v) for v in fixed.cfg.cell.seat_offsets.values()}
    fixture_xy = np.asarray(fixed.cfg.cell.fixture_pos)
    target = shuffled.layout.slices()["target_pos"]
    moved = 0
    for seed in range(12):
        obs_fixed, _ = fixed.reset(seed)
        obs, _ = shuffled.reset(seed)
        assert shuffled.cell.part == fixed.cell.part
        np.testing.assert_allclose(shuffled.data.qpos, fixed.data.qpos)
        m, d = shuffled.model, shuffled.data
        dealt, fixture = set(), m.body(names.FIXTURE).id
        for seat in SEATS:
            site = d.site_xpos[m.site(names.seat_site(seat)).id]
            dealt.add(tuple(np.round(site[:2] - fixture_xy, 6)))
            near = [g for g in range(m.ngeom) if fixture in (m.geom_bodyid[g], m.body_parentid[m.geom_bodyid[g]])
                    and np.linalg.norm(d.geom_xpos[g][:2] - site[:2]) < 0.06]  # a pin or boss, or a ring's segments
            assert near, f"seed {seed}: no {seat} geometry near its site"
            np.testing.assert_allclose(d.geom_xpos[near, :2].mean(axis=0), site[:2], atol=1e-9)  # centred on it
        assert dealt == corners  # each corner holds one seat
        np.testing.assert_allclose(obs[target], shuffled.cell.seat_pos)
        np.testing.assert_allclose(obs_fixed[target], fixed.cell.seat_pos)
        moved += not np.allclose(shuffled.cell.seat_pos, fixed.cell.seat_pos)
    assert 3 <= moved <= 12  # about three in four trials put the part's seat at another corner
    pid_cfg = compose_config("sim", ["noise_enabled=false", "cell.seat_layout=shuffle", "controller=pid_rigid"])
    pid_task, pid = AssemblyTask(pid_cfg), make_controller(pid_cfg)
    for seed in (0, 1, 3):  # a housing, a gear and a shaft, each seat moved: PID-Rigid seats them where the target says
        fixed.reset(seed)
        assert run_episode(pid_task, pid, seed)["success"]
        assert not np.allclose(pid_task.cell.seat_pos, fixed.cell.seat_pos)
