"""NASRA: Neuro-Adaptive Soft-Rigid Architecture, in MuJoCo."""

import os

# headless rendering by default (set MUJOCO_GL=glfw for a window, osmesa for software GL); read by mujoco at import
os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402

__version__ = "0.1.0"

if "nasra/Assembly-v0" not in gym.registry:
    gym.register(id="nasra/Assembly-v0", entry_point="nasra.envs.gym_env:AssemblyEnv")
