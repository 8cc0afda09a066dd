"""Gymnasium adapter `nasra/Assembly-v0` over the shared task code.

`env.unwrapped.model` / `.data` expose the MjModel/MjData as Gymnasium's MuJoCo envs do (the model is
rebuilt per episode, since the part and its randomized size change). `render_mode="rgb_array"`
renders the overhead camera headless (MUJOCO_GL=egl or osmesa).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from nasra import names
from nasra.config import NasraConfig, load
from nasra.task.assembly import AssemblyTask, action_dim


def default_config(overrides: list[str] | None = None) -> NasraConfig:
    """The composed default config (conf/sim.yaml) with Hydra-style overrides."""
    from nasra.cli import compose_config

    return compose_config("sim", overrides or [])


class AssemblyEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, cfg: NasraConfig | dict | None = None, overrides: list[str] | None = None, render_mode: str | None = None,
                 width: int = 320, height: int = 240):  # fmt: skip
        if cfg is None:
            cfg = default_config(overrides)
        elif isinstance(cfg, dict):
            cfg = load(cfg)
        self.cfg = cfg
        self.task = AssemblyTask(cfg)
        n = action_dim(cfg)
        low = np.array([-1.0] * 6 + [0.0] * (n - 6), dtype=np.float32)
        self.action_space = gym.spaces.Box(low, np.ones(n, dtype=np.float32), dtype=np.float32)
        dim = self.task.layout.dim
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(dim,), dtype=np.float32)
        self.render_mode = render_mode
        self.width, self.height = width, height
        self._renderer: mujoco.Renderer | None = None

    @property
    def model(self) -> mujoco.MjModel:
        return self.task.model

    @property
    def data(self) -> mujoco.MjData:
        return self.task.data

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        trial_seed = seed if seed is not None else int(self.np_random.integers(2**31))
        obs, info = self.task.reset(trial_seed)
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        return obs, info

    def step(self, action):
        return self.task.step(self.task.command_from_action(action))

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:  # one renderer per episode model (the model is rebuilt at reset)
            self._renderer = mujoco.Renderer(self.model, self.height, self.width)
        self._renderer.update_scene(self.data, camera=names.OVERHEAD_CAMERA)
        return self._renderer.render()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
