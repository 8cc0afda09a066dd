"""Parts and their fixture seats, made procedurally from config entries.

Every part body has its frame at the centre of its base (the face that rests on the table or seat),
z up, so "seated" means: base centre on the seat point, base at the seat height, z axis vertical.
A part kind is a builder for the part and one for its seat; a user adds a part by config alone
(a new entry with an existing kind and its dimensions), or a kind by adding one builder pair here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from nasra import names

BOX, CYL, CAPSULE, SPHERE = (
    mujoco.mjtGeom.mjGEOM_BOX,
    mujoco.mjtGeom.mjGEOM_CYLINDER,
    mujoco.mjtGeom.mjGEOM_CAPSULE,
    mujoco.mjtGeom.mjGEOM_SPHERE,
)
PART_RGBA = [0.2, 0.45, 0.8, 1]
SEAT_RGBA = [0.55, 0.5, 0.42, 1]


@dataclass(frozen=True)
class PartGeometry:
    """What the task needs to know of a built part (all in metres)."""

    radius: float  # footprint radius (perception extent)
    height: float
    grasp_height: float  # height of the grasp point above the base
    symmetric: bool  # tilt is meaningless (sphere)


def _ring(body: mujoco.MjsBody, r_in: float, r_out: float, z0: float, z1: float, n: int, **geom) -> None:
    """A hollow ring of n boxes (polygonal annulus) between radii r_in and r_out, heights z0..z1."""
    half_t = r_out * np.tan(np.pi / n) * 1.02
    for k in range(n):
        a = 2 * np.pi * k / n
        rm = (r_in + r_out) / 2
        body.add_geom(
            type=BOX,
            size=[(r_out - r_in) / 2, half_t, (z1 - z0) / 2],
            pos=[rm * np.cos(a), rm * np.sin(a), (z0 + z1) / 2],
            quat=[np.cos(a / 2), 0, 0, np.sin(a / 2)],
            **geom,
        )


def _part_geom(**kw) -> dict:
    return dict(contype=names.WORLD_CONTYPE, conaffinity=names.WORLD_CONAFFINITY, rgba=PART_RGBA, **kw)


def _seat_geom() -> dict:
    return dict(contype=names.WORLD_CONTYPE, conaffinity=names.WORLD_CONAFFINITY, rgba=SEAT_RGBA)


# --- part builders: (body, dims) -> geometry ---------------------------------------------------


def gear(body: mujoco.MjsBody, d: dict) -> PartGeometry:
    """Toothed disc with a centre bore: a polygonal hub ring plus rectangular teeth."""
    r_tip, r_root, r_bore, t = d["tip_radius"], d["root_radius"], d["bore_radius"], d["thickness"]
    _ring(body, r_bore, r_root, 0.0, t, int(d.get("hub_segments", 10)), **_part_geom())
    n_teeth = int(d["teeth"])
    for k in range(n_teeth):
        a = 2 * np.pi * (k + 0.5) / n_teeth
        rm = (r_root + r_tip) / 2
        body.add_geom(
            type=BOX,
            size=[(r_tip - r_root) / 2 + 0.001, d.get("tooth_half_width", 0.004), t / 2],
            pos=[rm * np.cos(a), rm * np.sin(a), t / 2],
            quat=[np.cos(a / 2), 0, 0, np.sin(a / 2)],
            **_part_geom(),
        )
    return PartGeometry(r_tip, t, t / 2, False)


def shaft(body: mujoco.MjsBody, d: dict) -> PartGeometry:
    r, h = d["radius"], d["length"]
    body.add_geom(type=CYL, size=[r, h / 2, 0], pos=[0, 0, h / 2], **_part_geom())
    return PartGeometry(r, h, h - d.get("grasp_from_top", 0.025), False)


def housing(body: mujoco.MjsBody, d: dict) -> PartGeometry:
    """Hollow cup, opening down: a top disc and a polygonal wall."""
    r_out, r_in, h, top = d["outer_radius"], d["inner_radius"], d["height"], d["top_thickness"]
    body.add_geom(type=CYL, size=[r_out, top / 2, 0], pos=[0, 0, h - top / 2], **_part_geom())
    _ring(body, r_in, r_out, 0.0, h - top, int(d.get("wall_segments", 12)), **_part_geom())
    return PartGeometry(r_out, h, h / 2, False)


def cylinder(body: mujoco.MjsBody, d: dict) -> PartGeometry:
    r, h = d["radius"], d["height"]
    body.add_geom(type=CYL, size=[r, h / 2, 0], pos=[0, 0, h / 2], **_part_geom())
    return PartGeometry(r, h, h / 2, False)


def sphere(body: mujoco.MjsBody, d: dict) -> PartGeometry:
    r = d["radius"]
    body.add_geom(type=SPHERE, size=[r, 0, 0], pos=[0, 0, r], **_part_geom())
    return PartGeometry(r, 2 * r, r, True)


# --- seat builders: (fixture body, seat position, part dims, clearance) --------------------------


def pin_seat(fx: mujoco.MjsBody, pos: np.ndarray, d: dict, clearance: float) -> None:
    """A pin through the gear's bore, rounded tip as lead-in."""
    r = d["bore_radius"] - clearance
    h = d.get("pin_height", 0.035)
    fx.add_geom(type=CAPSULE, size=[r, 0, 0], fromto=[*pos, pos[0], pos[1], pos[2] + h - r], **_seat_geom())


def bore_seat(fx: mujoco.MjsBody, pos: np.ndarray, d: dict, clearance: float) -> None:
    """A sleeve (bore) the shaft drops into."""
    r_in = d["radius"] + clearance
    sleeve = fx.add_body(pos=pos.tolist())
    _ring(sleeve, r_in, r_in + 0.012, 0.0, d.get("bore_depth", 0.03), 12, **_seat_geom())


def boss_seat(fx: mujoco.MjsBody, pos: np.ndarray, d: dict, clearance: float) -> None:
    """A locating boss the housing's open end slides over."""
    r = d["inner_radius"] - clearance
    h = d.get("boss_height", 0.015)
    fx.add_geom(type=CYL, size=[r, h / 2, 0], pos=[pos[0], pos[1], pos[2] + h / 2], **_seat_geom())


def cradle_seat(fx: mujoco.MjsBody, pos: np.ndarray, d: dict, clearance: float) -> None:
    """A ring-shaped cradle sized for the largest unseen shape."""
    r_in = d.get("cradle_radius", 0.045)
    ring = fx.add_body(pos=pos.tolist())
    _ring(ring, r_in, r_in + 0.01, 0.0, d.get("cradle_height", 0.015), 16, **_seat_geom())


@dataclass(frozen=True)
class Kind:
    build: Callable[[mujoco.MjsBody, dict], PartGeometry]
    seat: str  # which fixture seat receives it
    build_seat: Callable[[mujoco.MjsBody, np.ndarray, dict, float], None]


KINDS: dict[str, Kind] = {
    "gear": Kind(gear, "pin", pin_seat),
    "shaft": Kind(shaft, "bore", bore_seat),
    "housing": Kind(housing, "boss", boss_seat),
    "cylinder": Kind(cylinder, "cradle", cradle_seat),
    "sphere": Kind(sphere, "cradle", cradle_seat),
}
SEATS = ("pin", "bore", "boss", "cradle")
