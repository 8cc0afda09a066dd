"""Sensor noise, random external pushes on arm links, and domain randomization of the part.

Every random draw of a trial comes from generators spawned from the trial seed, one stream per source
(scene, noise, perturbation), so switching one source off leaves the others' draws unchanged."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nasra.config import NasraConfig, PartConfig, PerturbationConfig


def trial_streams(seed: int) -> tuple[np.random.Generator, np.random.Generator, np.random.Generator]:
    scene, noise, push = np.random.SeedSequence(seed).spawn(3)
    return np.random.default_rng(scene), np.random.default_rng(noise), np.random.default_rng(push)


def randomize_part(cfg: NasraConfig, part: PartConfig, rng: np.random.Generator) -> PartConfig:
    """Scaled copy of a part: dimensions by size_scale, mass by mass_scale (times size^3), friction."""
    r = cfg.randomization
    if not cfg.randomization_enabled:
        return part
    s = rng.uniform(r.size_scale[0], r.size_scale[1])
    dims = {k: (v * s if isinstance(v, float) else v) for k, v in part.dims.items()}
    mass = None if part.mass is None else part.mass * rng.uniform(r.mass_scale[0], r.mass_scale[1]) * s**3
    return replace(part, dims=dims, mass=mass, friction=part.friction * rng.uniform(r.friction_scale[0], r.friction_scale[1]))


class PushSchedule:
    """Poisson-timed pushes: each picks a link, a random direction and a magnitude, for a duration."""

    def __init__(self, cfg: PerturbationConfig, enabled: bool, horizon_s: float, rng: np.random.Generator, link_ids: dict[str, int]):
        self.events: list[tuple[float, float, int, np.ndarray]] = []
        if not enabled or cfg.rate_hz <= 0:
            return
        t = rng.exponential(1.0 / cfg.rate_hz)
        while t < horizon_s:
            direction = rng.normal(size=3)
            direction /= np.linalg.norm(direction)
            link = link_ids[cfg.links[rng.integers(len(cfg.links))]]
            self.events.append((t, t + cfg.duration_s, link, direction * rng.uniform(cfg.force_n[0], cfg.force_n[1])))
            t += rng.exponential(1.0 / cfg.rate_hz)

    def apply(self, xfrc_applied: np.ndarray, t: float) -> None:
        xfrc_applied[:] = 0.0
        for start, end, link, force in self.events:
            if start <= t < end:
                xfrc_applied[link, :3] += force
