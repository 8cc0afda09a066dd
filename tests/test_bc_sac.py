"""Sample-efficiency variants: the coupled expert's demonstrations, behaviour cloning, DAgger recording,
SAC's target networks and entropy tuning, and the smoke runs of ppo_bc and sac through the CLI."""

import copy
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import ExplorationType, set_exploration_type

from nasra.cli import main
from nasra.config import PPOConfig, SACConfig
from nasra.control import make_controller
from nasra.control.baselines import RandomPolicy
from nasra.rl import checkpoint
from nasra.rl.bc import clone, demo_nll, labels
from nasra.rl.demos import load_demos, make_expert, rollout
from nasra.rl.models import fix_log_std, make_actor
from nasra.rl.policy import PPOController
from nasra.rl.ppo import PPOLearner
from nasra.rl.sac import SACLearner
from nasra.rollout import run_episode
from nasra.task.assembly import AssemblyTask

SMOKE = ["debug=smoke", "controller.hparams.env_threads=1", "collector=local"]  # no worker processes to start (test_scaleout.py runs them)


def _expert(cfg_factory, *overrides: str):
    """The scripted experts under the paper's MDP (instant alpha), where the shipped BC extras were recorded."""
    cfg = cfg_factory("demos", ["demos.episodes=1", "experiment=paper_mdp", *overrides])
    return AssemblyTask(cfg), make_expert(cfg)


@pytest.mark.parametrize("expert", ["reactive", "planner"])
def test_expert_seats_a_part_open_and_soft_on_approach_jammed_while_holding(cfg_factory, expert):
    task, ex = _expert(cfg_factory, f"demos.expert={expert}")
    held_alpha: list[float] = []
    obs, info = task.reset(2_000_002)
    ex.reset(task, obs)
    labels = []
    term = trunc = False
    while not (term or trunc):
        a = ex.action(obs, info)
        labels.append(a)
        obs, _, term, trunc, info = task.step(ex.execute(a))
        if info["held"]:
            held_alpha.append(info["stiffness"])
    labels_arr = np.asarray(labels)
    assert info["is_success"]
    assert labels_arr[0, 6] == 0.0  # approach: open, so alpha (= closure) is 0
    assert len(held_alpha) > 10 and np.median(held_alpha) == 1.0  # jammed while it holds the part
    assert np.abs(labels_arr[:, :6]).max() <= 1.0


def test_trial_record_gives_the_stiffness_profile_by_phase(cfg_factory):
    """The eval's alpha_<phase> columns: the reactive expert is soft and open on approach (alpha 0 but for
    its closing ramp), jammed while it carries and inserts (alpha 1), opening once the part is seated."""
    task, ex = _expert(cfg_factory)
    rec = run_episode(task, ex, 2_000_002)
    assert rec["success"]
    assert rec["alpha_approach"] < 0.3
    assert rec["alpha_transport"] > 0.95 and rec["alpha_insert"] > 0.9  # below 1: the ramps at the grasp and the release
    assert rec["alpha_release"] < rec["alpha_insert"]  # it opens to let go


def test_reactive_expert_released_higher_keeps_its_fingers_off_the_fixture(cfg_factory):
    """demos.reactive reaches the expert's ReactiveParams. Released at the default 12 mm above the seat, the
    fully closed finger tips, which meet on the tool axis above the thin gear, press on the top of its pin as
    the hand opens (the distal pads on the fixture's pin capsule, traced in session 18); released at 30 mm the
    gear drops down its pin and the tips stay clear. Unknown fields are refused."""
    for seed in (2_000_006, 2_000_010):  # gears the default expert seats with a fixture strike
        peaks = []
        for overrides in ([], ["+demos.reactive.release_depth=0.03"]):
            task, ex = _expert(cfg_factory, *overrides)
            rec = run_episode(task, ex, seed)
            assert rec["part"] == "gear" and rec["success"], (seed, overrides)
            peaks.append(rec["peak_impact_force_n"])
        assert ex.p.release_depth == 0.03
        assert peaks[0] > 10.0 > 1.0 > peaks[1], (seed, peaks)
    with pytest.raises(ValueError, match="unknown ReactiveParams field.*bogus"):
        _expert(cfg_factory, "+demos.reactive.bogus=1")


def test_release_tip_clearance_lets_a_thin_gear_go_higher_and_a_housing_at_its_usual_depth(cfg_factory):
    """release_tip_clearance=0.04 releases a part where its closed tips (half its height above its base) are 40 mm
    above the seat: the 20 mm gear at 30 mm, where its fingers clear the fixture (as above), the 40 mm housing at
    20 mm. Released at 30 mm like the gear, this housing does not seat."""
    task, ex = _expert(cfg_factory, "+demos.reactive.release_tip_clearance=0.04")
    assert ex.release_depth(0.02) == pytest.approx(0.03) and ex.release_depth(0.04) == pytest.approx(0.02)
    for seed in (2_000_006, 2_000_010):
        rec = run_episode(task, ex, seed)
        assert rec["part"] == "gear" and rec["success"] and rec["peak_impact_force_n"] < 1.0, (seed, rec["peak_impact_force_n"])
    rec = run_episode(task, ex, 2_000_052)
    assert rec["part"] == "housing" and rec["success"]
    assert not run_episode(*_expert(cfg_factory, "+demos.reactive.release_depth=0.03"), 2_000_052)["success"]


def test_reactive_expert_holding_at_its_touch_closure_plus_a_squeeze_keeps_its_tips_off_the_pin(cfg_factory):
    """hold_squeeze=0.5: the hand holds at the closure where its rest shape first reaches the part plus 0.5 (about
    0.8 for a gear; a shaft, thin, at 1), so the tips stay apart around the gear's pin. The same gears are seated
    with a tenth of the default's peak force, and the hold is below full jamming but above the approach."""
    for seed in (2_000_006, 2_000_010):
        peaks, holds = [], []
        for overrides in ([], ["+demos.reactive.hold_squeeze=0.5"]):
            task, ex = _expert(cfg_factory, *overrides)
            rec = run_episode(task, ex, seed)
            assert rec["part"] == "gear" and rec["success"], (seed, overrides)
            peaks.append(rec["peak_impact_force_n"])
            holds.append(rec["alpha_transport"])
        assert peaks[1] < 0.1 * peaks[0], (seed, peaks)
        assert holds[0] > 0.95 and 0.6 < holds[1] < 0.9, (seed, holds)


def test_reactive_labels_are_a_function_of_the_observation(cfg_factory):
    """What makes it clonable: a fresh reactive expert (other episode, no history) labels a recorded
    observation exactly as the one that produced it; the planner's hidden state makes its labels differ."""
    for overrides, same in ((["demos.expert=reactive"], True), (["+demos.reactive.hold_squeeze=0.5"], True), (["demos.expert=planner"], False)):
        task, ex = _expert(cfg_factory, *overrides)
        obs, act, _ = rollout(task, ex, 2_000_001)
        _, fresh = _expert(cfg_factory, *overrides)
        fresh.reset(task, task.reset(2_000_002)[0])  # a different episode's start; the same model sizes
        relabel = np.asarray([fresh.action(o, {}) for o in obs[::5]])
        assert np.allclose(relabel, act[::5], atol=1e-6) == same, overrides


def test_cloning_fits_demos_and_beats_random(cfg_factory):
    task, expert = _expert(cfg_factory)
    seeds = [2_000_000 + i for i in range(12)]
    obs, act = zip(*[rollout(task, expert, s)[:2] for s in seeds], strict=True)
    obs_np, act_np = np.concatenate(obs), np.concatenate(act)
    loc, scale = obs_np.mean(0), obs_np.std(0) + 1e-3
    torch.manual_seed(0)
    actor = make_actor(60, 7, [128, 128], -0.5)
    obs_norm = torch.as_tensor((obs_np - loc) / scale)
    log = list(clone(actor, obs_norm, act_np, epochs=40, lr=1e-3, batch=256, seed=0, schedule="cosine", loss="mse"))
    assert log[-1][1] < log[0][1] - 3.0  # the imitation NLL falls
    assert log[-1][2] < 0.5 * log[0][2]  # and the mode moves onto the labels
    state = {"actor": actor.state_dict(), "obs_loc": torch.as_tensor(loc), "obs_scale": torch.as_tensor(scale), "obs_dim": 60,
             "act_dim": 7, "hidden": [128, 128], "init_log_std": -0.5, "joint_speed_scale": 0.5}  # fmt: skip
    cloned = PPOController.from_state(state)
    rnd = RandomPolicy(seed=0)
    progress = {"clone": [], "random": []}
    for seed in seeds[:3]:
        for name, ctrl in (("clone", cloned), ("random", rnd)):
            task_terms: list[float] = []
            run_episode(task, ctrl, seed, on_step=lambda t, info, acc=task_terms: acc.append(info["reward_task"]))
            progress[name].append(max(task_terms))  # closest the staged distance (tool to part, part to seat) came
    assert np.mean(progress["clone"]) > np.mean(progress["random"]) + 0.05, progress


def test_mode_mse_cloning_keeps_the_gripper_decisions_the_likelihood_blurs(cfg_factory):
    """bc_loss=mse against the NLL on the same demonstrations: at the expert's first closing step (alpha 0 -> its
    first ramp value) the NLL clone's mode barely moves alpha (the likelihood is measured before the tanh, where
    the labels at alpha's bound dominate), the mode-MSE clone takes most of the step."""
    task, expert = _expert(cfg_factory)
    obs, act = zip(*[rollout(task, expert, 2_000_000 + i)[:2] for i in range(12)], strict=True)
    obs_np, act_np = np.concatenate(obs), np.concatenate(act)
    obs_norm = torch.as_tensor((obs_np - obs_np.mean(0)) / (obs_np.std(0) + 1e-3))
    prev = obs_np[:, task.layout.slices()["prev_action"]][:, 6]
    first_close = (prev < 0.05) & (act_np[:, 6] > prev + 0.05)
    assert first_close.sum() >= 12  # at least one per episode
    taken = {}
    for loss in ("nll", "mse"):
        torch.manual_seed(0)
        actor = make_actor(60, 7, [128, 128], -1.5)
        log = list(clone(actor, obs_norm, act_np, epochs=40, lr=1e-3, batch=256, seed=0, schedule="cosine", loss=loss))
        assert log[-1][1] < log[0][1] - 3.0  # the NLL falls under both (under mse it fits the scale alone)
        with torch.no_grad():
            mode = actor.get_dist(TensorDict(observation=obs_norm, batch_size=[len(obs_norm)])).deterministic_sample[:, 6].numpy()
        taken[loss] = float(np.mean((mode[first_close] - prev[first_close]) / (act_np[first_close, 6] - prev[first_close])))
    assert taken["mse"] > 0.5 and taken["mse"] > taken["nll"] + 0.2, taken


def _batch(n: int) -> TensorDict:
    z = lambda: torch.zeros(n, 1, dtype=torch.bool)  # noqa: E731
    nxt = TensorDict({"observation": torch.randn(n, 60), "reward": torch.randn(n, 1), "done": z(), "terminated": z(), "truncated": z()}, [n])
    return TensorDict({"observation": torch.randn(n, 60), "action": torch.rand(n, 7) * 2 - 1, "next": nxt, "done": z(), "terminated": z()}, [n])


class _FrozenNorm:
    frozen = True


def test_sac_soft_target_update_and_entropy_tuning():
    torch.manual_seed(0)
    hp = SACConfig(total_frames=10_000, init_random_frames=0, buffer_size=4096, batch_size=64, updates_per_frame=1 / 64, tau=0.05, alpha_init=1.0)
    actor = make_actor(60, 7, [32, 32], -0.5, state_scale=True)
    learner = SACLearner(hp, actor, 60, 7, TensorDict(observation=torch.randn(2, 60), batch_size=[2]), _FrozenNorm())
    def leaves(name: str) -> list[torch.Tensor]:
        return [t.detach().clone() for t in getattr(learner.loss_fn, name).values(True, True)]

    before = leaves("target_qvalue_network_params")
    assert all(torch.equal(t, o) for t, o in zip(before, leaves("qvalue_network_params"), strict=True))  # targets start as copies
    learner.update(_batch(64))  # exactly one gradient step
    after, online = leaves("target_qvalue_network_params"), leaves("qvalue_network_params")
    for t_new, t_old, o in zip(after, before, online, strict=True):
        assert torch.allclose(t_new, (1 - hp.tau) * t_old + hp.tau * o, atol=1e-6)  # theta' <- (1 - tau) theta' + tau theta
    assert any(not torch.equal(t_new, t_old) for t_new, t_old in zip(after, before, strict=True))
    alpha0 = float(learner.loss_fn.log_alpha.detach().exp())
    for _ in range(30):
        learner.update(_batch(64))
    # a fresh policy's entropy is far above the target -|A| = -7: the temperature must fall
    assert float(learner.loss_fn.log_alpha.detach().exp()) < alpha0


def _ppo_batch(actor, n: int) -> TensorDict:
    """`_batch`'s random steps, with the actions and log-probabilities the actor samples on them (what PPO needs)."""
    with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
        return actor(_batch(n))


def test_the_bc_anchor_keeps_a_fine_tuned_clone_on_its_demonstrations():
    """PPO on rewards of pure noise pulls a clone off its demonstrations; with bc_anchor the same updates keep
    (here: improve) its fit, so the anchor's gradient reaches the parameters PPO steps."""
    torch.manual_seed(0)
    obs = torch.randn(2048, 60)
    act = (0.8 * torch.tanh(obs @ torch.randn(60, 7) / 8)).numpy()
    act[:, 6] = 0.5 + 0.5 * act[:, 6]  # alpha in [0, 1]
    actor = make_actor(60, 7, [64, 64], -0.5)
    list(clone(actor, obs, act, epochs=20, lr=1e-3, batch=256, seed=0, schedule="cosine", loss="mse"))
    a = labels(act)
    with torch.no_grad():
        cloned = float(demo_nll(actor, obs, a)[0])
    after = {}
    for coeff in (0.0, 1.0):
        torch.manual_seed(1)
        policy = copy.deepcopy(actor)
        learner = PPOLearner(PPOConfig(lr=1e-3, epochs=3, minibatch_size=256, bc_anchor=coeff), policy, 60,
                             TensorDict(observation=torch.randn(2, 60), batch_size=[2]))  # fmt: skip
        if coeff:
            learner.anchor_to(obs, a)
        for _ in range(10):
            stats = learner.update(_ppo_batch(policy, 1024))
        assert ("loss/bc_nll" in stats) == bool(coeff)
        with torch.no_grad():
            after[coeff] = float(demo_nll(policy, obs, a)[0])
    assert after[0.0] > cloned + 0.3, (cloned, after)  # noise-driven PPO drifts off the demonstrations
    assert after[1.0] < cloned, (cloned, after)  # the anchored run does not


def test_a_fixed_log_std_stays_where_it_was_set_while_ppo_moves_the_mode():
    """fixed_log_std: PPO steps (with the entropy bonus, which would widen a free scale) change the loc head,
    not the frozen scale; and the actor samples with that scale (pre-tanh spread of the joint entries)."""
    torch.manual_seed(0)
    actor = make_actor(60, 7, [64, 64], -0.5)
    fix_log_std(actor, -3.0)
    obs = TensorDict(observation=torch.randn(4096, 60), batch_size=[4096])
    with torch.no_grad():
        mode_before = actor.get_dist(obs).deterministic_sample.clone()
    learner = PPOLearner(PPOConfig(lr=1e-3, epochs=3, minibatch_size=256, entropy_coeff=1.0), actor, 60, obs[:2])
    for _ in range(5):
        learner.update(_ppo_batch(actor, 1024))
    (scale,) = [p for n, p in actor.named_parameters() if n.endswith("state_independent_scale")]
    assert torch.equal(scale, torch.full_like(scale, -3.0))
    with torch.no_grad():
        dist = actor.get_dist(obs)
        moved = (dist.deterministic_sample - mode_before).abs().mean()
        with set_exploration_type(ExplorationType.RANDOM):
            sampled = actor(obs.clone())  # keeps the distribution's loc beside the action
    assert moved > 1e-3, moved
    spread = (torch.atanh(sampled["action"][:, :6].clamp(-0.999999, 0.999999)) - sampled["loc"][:, :6]).std()
    assert abs(float(spread) - np.exp(-3.0)) < 0.005, spread


def _cli(tmp: Path, *args: str) -> None:
    main([*args, f"logger.tracking_uri=sqlite:///{tmp / 'mlflow.db'}"])


def test_demos_bc_dagger_and_sac_smoke_runs_end_to_end(tmp_path):
    demos = tmp_path / "demos"
    _cli(tmp_path, "demos", "demos.episodes=3", "demos.workers=1", "demos.keep_failed=true", "debug=smoke", f"hydra.run.dir={demos}")
    obs, act, metas = load_demos([str(demos)])
    assert obs.shape[1] == 61 and act.shape == (len(obs), 7) and metas[0]["episodes"] == 3
    bc = tmp_path / "bc"
    _cli(tmp_path, "train", "controller=ppo_bc", *SMOKE, f"controller.hparams.demos=[{demos}]", "controller.hparams.bc_epochs=2",
         f"hydra.run.dir={bc}")  # fmt: skip
    state = checkpoint.load(bc / "checkpoints" / checkpoint.FINAL)
    assert state["frames"] == 2048 and state["algorithm"] == "ppo"
    ft = tmp_path / "ft"  # init=policy: a new run starts from that policy's actor and observation normalization
    _cli(tmp_path, "train", "controller=ppo", *SMOKE, "controller.hparams.init=policy",
         f"controller.hparams.init_policy={bc / 'checkpoints' / checkpoint.FINAL}", f"hydra.run.dir={ft}")  # fmt: skip
    start = checkpoint.load(ft / "policies" / "policy_00000000.pt")
    for k, v in state["actor"].items():
        torch.testing.assert_close(start["actor"][k], v)
    torch.testing.assert_close(start["obs_loc"], state["obs_loc"])
    torch.testing.assert_close(start["obs_scale"], state["obs_scale"])
    assert checkpoint.load(ft / "checkpoints" / checkpoint.FINAL)["frames"] == 2048
    dagger = tmp_path / "dagger"  # the cloned policy acts in the expert's shadow
    _cli(tmp_path, "demos", "demos.episodes=2", "demos.workers=1", "demos.keep_failed=true", "demos.beta=0.0", f"demos.learner={bc}",
         "debug=smoke", f"hydra.run.dir={dagger}")  # fmt: skip
    assert load_demos([str(demos), str(dagger)])[0].shape[0] > obs.shape[0]
    sac = tmp_path / "sac"
    _cli(tmp_path, "train", "controller=sac", *SMOKE, f"hydra.run.dir={sac}")
    state = checkpoint.load(sac / "checkpoints" / checkpoint.FINAL)
    assert state["algorithm"] == "sac" and state["state_scale"] and state["sac_frames"] == 2048
    ev = tmp_path / "ev"
    _cli(tmp_path, "eval", "controller=sac", f"controller.checkpoint={sac}", "eval.trials=2", "eval.workers=1", "cell.horizon_s=1.0", f"hydra.run.dir={ev}")
    assert list(pd.read_parquet(ev / "trials.parquet")["controller"]) == ["sac", "sac"]


def test_init_policy_normalizes_exactly_as_its_file(tmp_path):
    """init=policy trains with the loaded policy's observation normalization bit for bit (what `nasra eval` of that
    file uses). This file's features reach |loc| / scale = 294, where VecNormV2's float32 moments (var = m2 - m1^2)
    lost up to 0.16 % of the scale."""
    source = Path("reports/policy/ppo_bc_w2s_floor.pt")  # trained under the paper's MDP
    run = tmp_path / "ft"
    _cli(tmp_path, "train", "controller=ppo", *SMOKE, "experiment=paper_mdp", "controller.hparams.init=policy",
         f"controller.hparams.init_policy={source}", f"hydra.run.dir={run}")  # fmt: skip
    want = checkpoint.load(source)
    start, end = checkpoint.load(run / "policies" / "policy_00000000.pt"), checkpoint.load(run / "policy.pt")
    assert all(torch.equal(start["actor"][k], v) for k, v in want["actor"].items())
    for got in (start, end):  # the normalization stays the file's through fine-tuning
        assert torch.equal(got["obs_loc"], want["obs_loc"]) and torch.equal(got["obs_scale"], want["obs_scale"])
    assert not all(torch.equal(end["actor"][k], v) for k, v in want["actor"].items())  # PPO did update the actor


def test_init_policy_of_another_network_is_one_line_exit_2(tmp_path, capsys):
    """The policy file is checked against the run's network before the env normalizes with it."""
    with pytest.raises(SystemExit) as exc:  # policy.pt: the defaults' 61-D observation; the paper's MDP has 60
        _cli(tmp_path, "train", "controller=ppo", *SMOKE, "experiment=paper_mdp", "controller.hparams.init=policy",
             "controller.hparams.init_policy=reports/policy/policy.pt", f"hydra.run.dir={tmp_path / 'run'}")  # fmt: skip
    err = capsys.readouterr().err.strip()
    assert exc.value.code == 2 and len(err.splitlines()) == 1 and "is not this run's" in err, err


def test_a_student_cloned_from_its_teacher_starts_as_the_teacher(tmp_path, capsys):
    """demos.expert=teacher labels with a trained policy; init=bc with init_policy=<that policy> clones from its
    weights and keeps its normalization, so on the teacher's own (state) view the clone's error starts at zero,
    while a clone from scratch on the same labels starts far off."""
    teacher = "reports/policy/ppo_bc_w2c.pt"  # trained under the paper's MDP
    demos = tmp_path / "demos"
    _cli(tmp_path, "demos", "experiment=paper_mdp", "demos.expert=teacher", f"demos.teacher={teacher}", "demos.episodes=2", "demos.workers=1",
         "demos.keep_failed=true", "debug=smoke", f"hydra.run.dir={demos}")  # fmt: skip
    errors = {}
    for name, extra in (("student", [f"controller.hparams.init_policy={teacher}"]), ("scratch", [])):
        capsys.readouterr()
        _cli(tmp_path, "train", "controller=bc_dagger", *SMOKE, "experiment=paper_mdp", f"controller.hparams.demos=[{demos}]",
             "controller.hparams.bc_epochs=1", *extra, f"hydra.run.dir={tmp_path / name}")  # fmt: skip
        line = next(x for x in capsys.readouterr().out.splitlines() if "mean |mode - demo|" in x)
        errors[name] = float(line.split("mean |mode - demo|")[1].split("->")[0])
    assert errors["student"] < 1e-3 < 0.05 < errors["scratch"], errors
    start = checkpoint.load(Path(teacher))
    torch.testing.assert_close(checkpoint.load(tmp_path / "student" / "policy.pt")["obs_loc"], start["obs_loc"])


def test_planner_expert_refuses_a_torque_controller(cfg_factory):
    cfg = cfg_factory("demos", ["controller=impedance_soft", "demos.expert=planner"])
    with pytest.raises(ValueError, match="pid_rigid"):
        make_expert(cfg)
    assert make_controller(cfg_factory("demos")).name == "pid_rigid"


@pytest.mark.parametrize("name", ["ppo", "bc_dagger", "ppo_bc", "sac"])
def test_each_learned_controller_defaults_to_its_own_shipped_policy(cfg_factory, monkeypatch, tmp_path, capsys, name):
    """No local training runs: `nasra eval controller=<name>` loads reports/policy/<name>.pt (policy.pt for
    NASRA), never another controller's policy; the SAC file has SAC's state-dependent scale."""
    import nasra.rl.policy as policy

    monkeypatch.setattr(policy, "TRAIN_RUNS", tmp_path / "no_runs")
    ctrl = make_controller(cfg_factory("eval", [f"controller={name}"]))
    assert ctrl.name == name
    assert f"nasra: {name} checkpoint {policy.shipped_policy(name)}" in capsys.readouterr().out
    state = checkpoint.load(policy.shipped_policy(name))
    assert bool(state.get("state_scale", False)) == (name == "sac")


def test_the_tcp_floor_keeps_the_squeeze_policy_s_finger_tips_off_the_table_at_a_gear_grasp(cfg_factory):
    """reports/policy/ppo_bc_w2s_floor.pt, trained without the floor, on test trial 61 (a gear; session 18's contact
    trace: its distal finger segments on the table as the hand closes). Without the floor its grasp presses the
    tips into the table; with it the same policy seats the gear and touches nothing but the part."""
    policy = "reports/policy/ppo_bc_w2s_floor.pt"
    peaks = {}
    for floor in (False, True):
        task = AssemblyTask(cfg_factory("eval", ["experiment=paper_mdp", f"cell.tcp_floor={floor}"]))
        rec = run_episode(task, PPOController(checkpoint=policy), 61)
        assert rec["success"], floor
        peaks[floor] = rec["peak_impact_force_n"]
    assert peaks[False] > 10.0 and peaks[True] == 0.0, peaks


def test_the_clone_of_the_demonstrator_that_releases_gears_higher_keeps_its_fingers_off_the_fixture(cfg_factory):
    """Test trials 239 and 331 (gears): reports/policy/bc_dagger_mse.pt seats both with a finger striking the fixture
    as the hand opens (24-25 N, session 25); reports/policy/bc_w2t.pt, cloned from the demonstrator with
    release_tip_clearance=0.04, seats both touching nothing but the part."""
    task = AssemblyTask(cfg_factory("eval", ["experiment=paper_mdp", "cell.tcp_floor=true"]))
    for seed in (239, 331):
        peaks = {}
        for name in ("bc_dagger_mse", "bc_w2t"):
            rec = run_episode(task, PPOController(checkpoint=f"reports/policy/{name}.pt"), seed)
            assert rec["part"] == "gear" and rec["success"], (seed, name)
            peaks[name] = rec["peak_impact_force_n"]
        assert peaks["bc_dagger_mse"] > 10.0 and peaks["bc_w2t"] == 0.0, (seed, peaks)


def test_the_shipped_fine_tuned_clone_explored_at_its_frozen_scale_and_seats_where_the_shipped_clone_times_out(cfg_factory):
    """reports/policy/ppo_bc_w2t_fls4.pt was fine-tuned by PPO with fixed_log_std=-4.0: its actor's scale is still
    -4.0 in every dimension. On test trials 66 (housing) and 144 (gear) the shipped clone bc_w2t.pt times out;
    the fine-tuned policy seats both touching nothing but the part (session 28)."""
    state = checkpoint.load(Path("reports/policy/ppo_bc_w2t_fls4.pt"))
    (scale,) = [v for k, v in state["actor"].items() if k.endswith("state_independent_scale")]
    assert torch.equal(scale, torch.full_like(scale, -4.0))
    task = AssemblyTask(cfg_factory("eval", ["experiment=paper_mdp", "cell.tcp_floor=true"]))
    for seed, part in ((66, "housing"), (144, "gear")):
        clone = run_episode(task, PPOController(checkpoint="reports/policy/bc_w2t.pt"), seed)
        tuned = run_episode(task, PPOController(checkpoint="reports/policy/ppo_bc_w2t_fls4.pt"), seed)
        assert clone["part"] == tuned["part"] == part, (seed, clone["part"])
        assert clone["failure_reason"] == "timeout" and tuned["success"] and tuned["peak_impact_force_n"] == 0.0, (seed, clone, tuned)


def test_ensemble_acts_with_the_mean_of_its_members_and_refuses_a_mismatched_member(cfg_factory):
    """controller=bc_ensemble: each member normalizes the observation itself, the ensemble returns the mean action;
    members trained under other settings (response_s, action filter, observation size) are refused in one line."""
    from nasra.cli import UserError
    from nasra.rl.policy import EnsembleController

    files = ["reports/policy/bc_dagger_mse.pt", "reports/policy/ppo_bc_w2c.pt"]
    task = AssemblyTask(cfg_factory("sim", ["experiment=paper_mdp"]))
    ensemble, members = EnsembleController(checkpoints=files), [PPOController(checkpoint=f) for f in files]
    obs, _ = task.reset(3)
    for c in (ensemble, *members):
        c.reset(task, obs)
    for _ in range(20):
        a, each = ensemble.action(obs), [m.action(obs) for m in members]
        np.testing.assert_allclose(a, (each[0] + each[1]) / 2, atol=1e-6)
        obs, *_ = task.step(ensemble.act(obs, {}))
    assert np.abs(each[0] - each[1]).max() > 1e-3  # two different policies: the mean is not either of them
    with pytest.raises(UserError, match="other observations, settings"):
        EnsembleController(checkpoints=[files[0], "reports/policy/policy.pt"])  # trained with response_s 0.1, 61-D
    with pytest.raises(UserError, match="two or more"):
        EnsembleController(checkpoints=files[:1])
