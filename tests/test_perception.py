"""perception=pointcloud: back-projection, segmentation and pose estimates on rendered frames, the
in-hand fit, the tracker's occlusion rules, headless-GL errors and an eval through the CLI."""

import ctypes.util
import importlib.util
import os
import subprocess
import sys

import mujoco
import numpy as np
import pandas as pd
import pytest

from nasra.cli import UserError, main
from nasra.config import ConfigError
from nasra.evaluate import TRIALS_FILE
from nasra.perception import camera as camera_mod
from nasra.perception.camera import DepthSegCamera, backproject
from nasra.perception.pointcloud import Estimate, PartTracker, fit_held_xy
from nasra.task.assembly import AssemblyTask

POINTCLOUD = ["perception=pointcloud"]


def _quat(axis: str, angle: float) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, np.eye(3)["xyz".index(axis)], angle)
    return q


def test_backprojection_recovers_a_known_box():
    centre, half = np.array([0.08, -0.05, 0.03]), np.array([0.04, 0.025, 0.03])
    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 320, 240
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 0.01])
    spec.worldbody.add_geom(name="box", type=mujoco.mjtGeom.mjGEOM_BOX, size=half.tolist(), pos=centre.tolist())
    cam_q = np.zeros(4)  # yawed 30 deg and tilted 10 deg: the extrinsics matter, not only the intrinsics
    mujoco.mju_mulQuat(cam_q, _quat("z", np.deg2rad(30)), _quat("x", np.deg2rad(10)))
    spec.worldbody.add_camera(name="cam", pos=[0.0, -0.2, 0.9], quat=cam_q.tolist(), fovy=50)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    cam = DepthSegCamera("cam", 320, 240)
    cam.bind(model)
    depth, geom = cam.render(data)
    cam_pos, cam_mat = data.cam_xpos[0], data.cam_xmat[0].reshape(3, 3)
    box = geom == model.geom("box").id
    pts = backproject(depth[box], cam.rays[box], cam_pos, cam_mat)
    top_z = centre[2] + half[2]
    top = pts[pts[:, 2] > top_z - 0.002]
    assert len(top) > 100
    assert np.abs(top[:, 2] - top_z).max() < 0.002
    assert np.linalg.norm(top[:, :2].mean(axis=0) - centre[:2]) < 0.003  # the whole top face is in view
    assert np.all(np.abs(top[:, :2] - centre[:2]) <= half[:2] + 0.003)
    floor = (geom == 0) & np.isfinite(depth)
    assert np.abs(backproject(depth[floor], cam.rays[floor], cam_pos, cam_mat)[:, 2]).max() < 0.002
    cam.close()


@pytest.fixture
def pointcloud_task(cfg_factory):
    task = AssemblyTask(cfg_factory("sim", POINTCLOUD))
    yield task
    task.perception.frames.camera.close()


def test_pose_estimate_on_rendered_scenes(pointcloud_task):
    task, s = pointcloud_task, pointcloud_task.layout.slices()
    seen = set()
    for seed in range(6):
        obs, _ = task.reset(seed)
        seen.add(task.cell.part.name)
        true = task.data.xpos[task.ids.part_body]
        est = obs[s["part_pos"]]
        assert np.linalg.norm(est[:2] - true[:2]) < 0.003, (task.cell.part.name, est - true)
        assert abs(est[2] - true[2]) < 0.003
        assert task.perception.last is not None and task.perception.last.axis[2] > 0.9  # upright part
    assert seen == {"gear", "shaft", "housing"}


def test_obs_other_than_the_part_pose_is_the_state_obs(cfg_factory, pointcloud_task):
    """Same noise streams for every other sensor: a pointcloud trial pairs with its state trial."""
    state = AssemblyTask(cfg_factory("sim", []))
    assert state.perception is None
    s = state.layout.slices()
    a, _ = state.reset(4)
    b, _ = pointcloud_task.reset(4)
    for k in ("q", "qd", "f_ext", "tactile", "tcp_pos", "target_pos", "part_extent"):
        np.testing.assert_array_equal(a[s[k]], b[s[k]])
    true = pointcloud_task.data.xpos[pointcloud_task.ids.part_body]
    np.testing.assert_allclose(b[s["part_pos"]], true, atol=0.005)  # the camera's estimate of the same part
    np.testing.assert_allclose(a[s["part_pos"]], true, atol=0.01)  # the noisy true pose (std 2 mm)


def test_in_hand_fit_recovers_an_offset_prior(pointcloud_task):
    task = pointcloud_task
    task.reset(1)
    per, true = task.perception, task.data.xpos[task.ids.part_body].copy()
    frame = per.frames.make(task.data)
    prior = true + [0.008, -0.006, 0.0]
    xy = fit_held_xy(frame, prior, per.radius, per.height)
    assert xy is not None and np.linalg.norm(xy - true[:2]) < 0.002


def test_tracker_rules():
    tr = PartTracker(visible_frac=0.8, gain=0.5)
    tcp = np.array([0.0, 0.0, 0.3])

    def est(x, n):
        return Estimate(np.array([x, 0.0, 0.0]), 0.0, np.array([0.0, 0.0, 1.0]), n)

    assert tr.update(est(0.1, 100), tcp, held=False)[0][0] == 0.1
    assert tr.update(est(0.2, 50), tcp, held=False)[0][0] == 0.1  # half hidden: keep the last estimate
    assert tr.update(est(0.12, 90), tcp, held=False)[0][0] == 0.12
    assert tr.update(None, tcp, held=True)[0][0] == 0.12  # grasped: carried with the tool from here
    moved = tcp + [0.05, 0.0, 0.1]
    np.testing.assert_allclose(tr.update(None, moved, held=True)[0], [0.17, 0.0, 0.1])
    tr.correct(np.array([0.19, 0.0]), slice(0, 2), moved)
    np.testing.assert_allclose(tr.pos[:2], [0.18, 0.0])
    tr.correct(np.array([0.08]), slice(2, 3), moved)  # the height: the same low-pass
    np.testing.assert_allclose(tr.pos, [0.18, 0.0, 0.09])


def test_occlusion_loses_rectangles_and_the_estimate_survives(cfg_factory):
    task = AssemblyTask(cfg_factory("sim", [*POINTCLOUD, "noise.occlusion=1.0"]))
    obs, _ = task.reset(0)
    assert np.isfinite(obs).all()
    frame = task.perception.frames.make(task.data)
    assert 0.05 < frame.lost.mean() < 0.3 and not frame.part[frame.lost].any()
    task.perception.frames.camera.close()


def test_missing_gl_context_is_one_clear_error(monkeypatch):
    def no_gl(*_):
        raise RuntimeError("eglInitialize failed")

    monkeypatch.setattr(camera_mod.mujoco, "GLContext", no_gl)
    with pytest.raises(UserError, match="libegl1 libegl-mesa0 libgl1-mesa-dri"):
        camera_mod.gl_context(64, 48)


@pytest.mark.skipif(ctypes.util.find_library("OSMesa") is not None, reason="OSMesa is installed here")
def test_missing_gl_library_names_the_packages():
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}  # mujoco set it for EGL in this process
    env["MUJOCO_GL"] = "osmesa"
    code = "from nasra.perception.camera import gl_context; gl_context(8, 8)"  # PyOpenGL < 4 fails at import, >= 4 here
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode != 0 and "libosmesa6" in out.stderr.strip().splitlines()[-1]


def test_bad_perception_settings_are_config_errors(cfg_factory):
    with pytest.raises(ConfigError, match="pointcloud"):
        cfg_factory("sim", ["perception.kind=lidar"])
    with pytest.raises(ConfigError, match="noise.occlusion"):
        cfg_factory("sim", [*POINTCLOUD, "noise.occlusion=1.5"])
    from nasra.config import train_hparams

    with pytest.raises(ConfigError, match="env_threads=1"):  # rendering: one thread per process
        train_hparams(cfg_factory("train", [*POINTCLOUD, "collector=local"]))
    with pytest.raises(ConfigError, match="env_threads=1"):
        train_hparams(cfg_factory("train", [*POINTCLOUD, "controller.hparams.collector.env_threads=2"]))
    assert train_hparams(cfg_factory("train", [*POINTCLOUD, "collector=local", "controller.hparams.env_threads=1", "controller.hparams.env_workers=2"])).env_workers == 2
    assert train_hparams(cfg_factory("train", POINTCLOUD)).collector.env_threads == 1  # the default: processes of one thread
    with pytest.raises(ConfigError, match="leave env_workers at 1"):
        train_hparams(cfg_factory("train", ["controller.hparams.env_workers=2"]))


def test_eval_pid_rigid_with_pointcloud_runs(tmp_path):
    run_dir = tmp_path / "pc"
    main(["eval", "controller=pid_rigid", *POINTCLOUD, "eval.trials=2", "eval.workers=1", "cell.horizon_s=0.8",
          f"hydra.run.dir={run_dir}", f"logger.tracking_uri=sqlite:///{tmp_path / 'mlflow.db'}"])  # fmt: skip
    df = pd.read_parquet(run_dir / TRIALS_FILE)
    assert list(df["trial"]) == [0, 1] and (df["steps"] == 20).all() and np.isfinite(df["return"]).all()


needs_torchvision = pytest.mark.skipif(importlib.util.find_spec("torchvision") is None, reason="needs nasra[vision] (torchvision)")


@needs_torchvision
def test_resnet50_latent_of_a_rendered_frame_and_local_weights(cfg_factory, tmp_path):
    import torch

    from nasra.perception.encoders import ResNet50Encoder, import_torchvision

    task = AssemblyTask(cfg_factory("sim", ["perception=resnet50", "perception.pretrained=false"]))
    obs, _ = task.reset(0)
    s = task.layout.slices()
    assert obs.shape == (task.layout.dim,) and s["latent"].stop - s["latent"].start == 2048
    latent = obs[s["latent"]]
    assert np.isfinite(latent).all() and latent.std() > 0
    assert not obs[s["part_pos"]].any()  # no privileged pose with an image latent
    # a local state dict (torchvision's format) loads: the same seeded weights give the same latent
    torch.manual_seed(0)
    path = tmp_path / "resnet50.pth"
    torch.save(import_torchvision().models.resnet50(weights=None).state_dict(), path)
    enc = ResNet50Encoder(weights=str(path), pretrained=True)
    assert enc.source == str(path)
    rgb, depth = task.perception.camera.render_rgbd(task.data)
    np.testing.assert_allclose(enc.encode(rgb, depth), task.perception.encoder.encode(rgb, depth), rtol=1e-4, atol=1e-4)


@needs_torchvision
def test_missing_resnet50_weights_are_one_clear_error(tmp_path, monkeypatch, capsys):
    from nasra.perception.encoders import ResNet50Encoder

    monkeypatch.setenv("TORCH_HOME", str(tmp_path))  # an empty torch hub cache
    with pytest.raises(UserError, match="perception.pretrained=false"):
        ResNet50Encoder(pretrained=True)
    with pytest.raises(SystemExit) as exc:
        main(["eval", "perception=resnet50", f"perception.weights={tmp_path / 'nope.pth'}", "eval.trials=1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code == 2 and len(err) == 1 and "perception.weights: no such file" in err[0]


def test_cnn_pixels_show_the_part_and_the_encoder_trains_with_the_policy(cfg_factory):
    """perception=cnn: the observation ends with the (4, H, W) RGB-D frame in [0, 1]; lifting the part
    5 cm changes only a few depth pixels, the part's top 5 cm nearer; the fused actor's gradient reaches the CNN, and
    a checkpoint state with latent_shape rebuilds the same actor for evaluation."""
    import torch
    from tensordict import TensorDict
    from torch import nn
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from nasra.perception import latent_shape
    from nasra.perception.encoders import DEPTH_RANGE
    from nasra.rl.models import FusedInput, make_actor
    from nasra.rl.policy import PPOController

    cfg = cfg_factory("sim", ["perception=cnn", "noise=off"])
    task = AssemblyTask(cfg)
    obs, _ = task.reset(0)
    s, shape = task.layout.slices(), latent_shape(cfg)
    assert shape == (4, 64, 64) and s["latent"].stop == obs.shape[0] == task.layout.dim
    img = obs[s["latent"]].reshape(shape)
    assert img.min() >= 0.0 and img.max() <= 1.0 and img[:3].std() > 0.01
    assert not obs[s["part_pos"]].any()  # no privileged pose with an image latent
    task.data.qpos[task.ids.part_qpos + 2] += 0.05
    mujoco.mj_forward(task.model, task.data)
    lifted = task._observe()[s["latent"]].reshape(shape)
    changed = np.abs(lifted[3] - img[3]) > 1e-3
    assert 0 < changed.sum() < 0.05 * changed.size
    near, far = DEPTH_RANGE  # the part's top is 5 cm nearer: its brightest depth pixel by 0.05 / (far - near)
    np.testing.assert_allclose(lifted[3][changed].max() - img[3][changed].max(), 0.05 / (far - near), rtol=0.1)

    actor = make_actor(task.layout.dim, task.n_action, [32], -1.0, latent=shape)
    fused = next(m for m in actor.modules() if isinstance(m, FusedInput))
    conv = next(m for m in fused.modules() if isinstance(m, nn.Conv2d))
    td = TensorDict({"observation": torch.as_tensor(np.stack([obs, task._observe()]))}, batch_size=[2])
    actor(td.clone())["loc"].square().sum().backward()
    assert conv.weight.grad is not None and conv.weight.grad.abs().sum() > 0
    state = {"actor": actor.state_dict(), "obs_loc": torch.zeros(task.layout.dim), "obs_scale": torch.ones(task.layout.dim),
             "obs_dim": task.layout.dim, "latent_shape": list(shape), "act_dim": task.n_action, "hidden": [32], "init_log_std": -1.0}  # fmt: skip
    ctrl = PPOController.from_state(state)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        np.testing.assert_allclose(ctrl.action(obs), actor(td[:1].clone())["action"][0].numpy(), atol=1e-5)


def test_teacher_sees_the_state_view_of_a_pointcloud_step(cfg_factory):
    """demos.expert=teacher: under pointcloud, task.privileged_obs is exactly what perception=state observes
    at the same step of the same trial, and the teacher's label is the state policy's action on it."""
    from nasra.rl.demos import TeacherExpert
    from nasra.rl.policy import PPOController

    paper = ["experiment=paper_mdp"]  # the teacher was trained under the paper's MDP
    state = AssemblyTask(cfg_factory("sim", paper))
    pointcloud_task = AssemblyTask(cfg_factory("sim", [*POINTCLOUD, *paper]))
    try:
        s = state.layout.slices()
        a, _ = state.reset(4)
        b, _ = pointcloud_task.reset(4)
        teacher = TeacherExpert("reports/policy/ppo_bc_w2c.pt", 0.5)
        teacher.reset(pointcloud_task, b)
        same = PPOController(checkpoint="reports/policy/ppo_bc_w2c.pt")
        same.reset(state, a)
        for _ in range(5):
            np.testing.assert_array_equal(pointcloud_task.privileged_obs, a)
            assert np.abs(b[s["part_pos"]] - a[s["part_pos"]]).max() > 0  # the student's own view differs
            label = teacher.action(b, {})
            np.testing.assert_array_equal(label, same.action(a))
            a, *_ = state.step(state.command_from_action(label * same.scale))
            b, *_ = pointcloud_task.step(pointcloud_task.command_from_action(label * same.scale))
    finally:
        pointcloud_task.perception.frames.camera.close()


@pytest.mark.parametrize("held_z", [True, False])
def test_a_held_part_that_slipped_is_found_at_its_new_height(pointcloud_task, held_z):
    """A held housing whose carried estimate is 12 mm too high (it slipped down in the grip): its top face,
    seen past the palm, pulls the estimate back within 3 mm in a few frames; without held_z it stays off."""
    task = pointcloud_task
    task.perception.held_z = held_z
    task.reset(0, start="in_hand")
    assert task.cell.part.name == "housing"
    still = task.command_from_action(np.array([0.0] * 6 + [1.0]))
    obs, *_ = task.step(still)
    assert task.held and task.perception.tracker.offset is not None
    tracker = task.perception.tracker  # (an in-hand start never saw the part unheld: set its estimate)
    tracker.offset[2] = task.data.xpos[task.ids.part_body][2] + 0.012 - obs[task.layout.slices()["tcp_pos"]][2]
    for _ in range(6):
        obs, *_ = task.step(still)
    err = obs[task.layout.slices()["part_pos"]][2] - task.data.xpos[task.ids.part_body][2]
    assert task.held
    assert (abs(err) < 0.003) if held_z else (err > 0.010), err
