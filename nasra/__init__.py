"""NASRA: Neuro-Adaptive Soft-Rigid Architecture, in MuJoCo."""

import gymnasium as gym

__version__ = "0.1.0"

if "nasra/Assembly-v0" not in gym.registry:
    gym.register(id="nasra/Assembly-v0", entry_point="nasra.envs.gym_env:AssemblyEnv")
