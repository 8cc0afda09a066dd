"""MP4 of an episode: overhead and side views side by side, with alpha, closure and F_col beside them."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from nasra import names

PANEL_H, PANEL_W = 240, 320


class EpisodeRecorder:
    """`on_step` hook of run_episode: renders both cameras each control step (25 fps) and writes an MP4."""

    def __init__(self, path: Path):
        import imageio.v2 as imageio

        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self.writer = imageio.get_writer(str(path), fps=25, codec="libx264", quality=7, macro_block_size=8)
        self.renderer: mujoco.Renderer | None = None
        self.model: mujoco.MjModel | None = None

    def __call__(self, task, info: dict) -> None:
        if self.model is not task.model:
            if self.renderer is not None:
                self.renderer.close()
            self.renderer = mujoco.Renderer(task.model, PANEL_H, PANEL_W)
            self.model = task.model
        renderer = self.renderer
        assert renderer is not None
        views = []
        for cam in (names.OVERHEAD_CAMERA, names.SIDE_CAMERA):
            renderer.update_scene(task.data, camera=cam)
            views.append(renderer.render())
        frame = np.concatenate(views, axis=1)
        self.writer.append_data(_annotate(frame, info))

    def close(self) -> None:
        self.writer.close()
        if self.renderer is not None:
            self.renderer.close()


def _annotate(frame: np.ndarray, info: dict) -> np.ndarray:
    from PIL import Image, ImageDraw

    img = Image.fromarray(frame)
    draw = ImageDraw.Draw(img)
    text = (
        f"t={info['sim_time']:.2f}s  alpha={info['stiffness']:.2f}  c={info['closure']:.2f}  "
        f"F_col={info['collision_force']:.1f}N  phase={info['phase']}  part={info['part']}"
    )
    draw.rectangle([0, 0, frame.shape[1], 16], fill=(0, 0, 0))
    draw.text((4, 2), text, fill=(255, 255, 255))
    # alpha bar on the right edge: compliant (low) to jammed (high)
    h = int(info["stiffness"] * (frame.shape[0] - 20))
    draw.rectangle([frame.shape[1] - 8, frame.shape[0] - h, frame.shape[1], frame.shape[0]], fill=(240, 140, 40))
    return np.asarray(img)
