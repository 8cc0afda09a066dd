"""NASRA: Neuro-Adaptive Soft-Rigid Architecture, in MuJoCo."""

import os

# headless rendering by default (set MUJOCO_GL=glfw for a window, osmesa for software GL); read by mujoco at import
os.environ.setdefault("MUJOCO_GL", "egl")
# OpenMP threads sleep at a barrier instead of spinning (read by libgomp when torch is first imported). Spinning
# saves ~0.3 ms a 2-thread minibatch step on idle cores and costs everything on busy ones: beside two evals a
# 2-thread PPO update took ~46 s instead of ~2 s (reports/README.md, sessions 29-30). Import nasra before torch.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
GL_HELP = "MUJOCO_GL=egl needs the Debian packages libegl1 libegl-mesa0 libgl1-mesa-dri; MUJOCO_GL=osmesa needs libosmesa6"

try:  # mujoco loads the MUJOCO_GL library when imported: say which packages are missing, not PyOpenGL's internals
    import mujoco  # noqa: E402, F401
except (ImportError, AttributeError, RuntimeError, OSError) as e:
    raise ImportError(f"mujoco could not load MUJOCO_GL={os.environ['MUJOCO_GL']} ({type(e).__name__}: {e}); {GL_HELP}") from None

import gymnasium as gym  # noqa: E402

__version__ = "0.1.0"

if "nasra/Assembly-v0" not in gym.registry:
    gym.register(id="nasra/Assembly-v0", entry_point="nasra.envs.gym_env:AssemblyEnv")
