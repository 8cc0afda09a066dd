"""The work cell: table, UR5e with the soft-rigid gripper, fixture with one seat per kind, one part,
overhead RGB-D camera and a side camera, all composed with MjSpec from config."""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np

from nasra import names
from nasra.config import CellConfig, GripperConfig, PartConfig, RobotConfig
from nasra.sim import arm, gripper, parts
from nasra.task.metrics import add_force_sensors


@dataclass(frozen=True)
class BuiltCell:
    model: mujoco.MjModel
    part: PartConfig
    geometry: parts.PartGeometry
    seat_pos: np.ndarray  # world position of the seated part's base centre


def seat_position(cell: CellConfig, seat: str) -> np.ndarray:
    offset = np.asarray(cell.seat_offsets[seat], dtype=float)
    return np.array([cell.fixture_pos[0] + offset[0], cell.fixture_pos[1] + offset[1], cell.fixture_height])


def shuffled_seats(cell: CellConfig, rng: np.random.Generator) -> CellConfig:
    """cell.seat_layout=shuffle: `cell` with its seats dealt to the corners of cell.seat_offsets in an order drawn from rng."""
    seats = list(cell.seat_offsets)
    corners = [cell.seat_offsets[seats[i]] for i in rng.permutation(len(seats))]
    return replace(cell, seat_offsets=dict(zip(seats, corners, strict=True)))


def build_spec(cell: CellConfig, robot: RobotConfig, grip: GripperConfig, part: PartConfig) -> tuple[mujoco.MjSpec, parts.PartGeometry]:
    spec = mujoco.MjSpec()
    spec.modelname = f"nasra_cell_{part.name}"
    spec.compiler.degree = False  # every angle in this project is in radians
    opt = spec.option
    opt.timestep = cell.timestep
    opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{cell.integrator.upper()}")
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.impratio = cell.impratio
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    wb = spec.worldbody
    wb.add_light(pos=[0.4, 0.0, 2.0], dir=[0, 0, -1], diffuse=[0.8, 0.8, 0.8])

    # table (top at z = 0)
    half = np.asarray(cell.table_half_size)
    table = wb.add_body(name=names.TABLE)
    table.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=half.tolist(),
        pos=[cell.table_center[0], cell.table_center[1], -half[2]],
        rgba=[0.82, 0.8, 0.76, 1],
        friction=[cell.table_friction, 0.005, 0.0001],
        contype=names.WORLD_CONTYPE,
        conaffinity=names.WORLD_CONAFFINITY,
    )

    # arm on the table, gripper on its flange
    base = wb.add_body(name=names.ARM_BASE, pos=list(robot.base_pos))
    flange = arm.build_arm(base, robot)
    gripper.build_gripper(flange, grip)
    arm.add_arm_actuators(spec, robot)
    gripper.add_gripper_actuators_and_sensors(spec, grip)
    spec.add_exclude(bodyname1=names.TABLE, bodyname2=names.ARM_LINKS[0])

    # fixture plate and seats
    kind = parts.KINDS[part.kind]
    fx = wb.add_body(name=names.FIXTURE)
    fx.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[*cell.fixture_half_size, cell.fixture_height / 2],
        pos=[cell.fixture_pos[0], cell.fixture_pos[1], cell.fixture_height / 2],
        rgba=[0.4, 0.4, 0.42, 1],
        contype=names.WORLD_CONTYPE,
        conaffinity=names.WORLD_CONAFFINITY,
    )
    for seat in parts.SEATS:
        pos = seat_position(cell, seat)
        dims = dict(part.dims) if seat == kind.seat else dict(cell.seat_nominal[seat])
        _seat_builder(seat)(fx, pos, dims, cell.seat_clearance)
        wb.add_site(name=names.seat_site(seat), pos=pos.tolist(), size=[0.004, 0, 0], rgba=[0, 1, 0, 0.4])

    # the part, resting on the table in the pick region (reset places it)
    body = wb.add_body(name=names.PART, pos=[*cell.pick_center, 0.0])
    body.add_freejoint(name=names.PART_JOINT)
    geometry = kind.build(body, dict(part.dims))
    for g in body.geoms:
        g.friction = [part.friction, 0.005, 0.0001]
        g.condim = 4

    add_force_sensors(spec)

    # cameras
    wb.add_camera(
        name=names.OVERHEAD_CAMERA,
        pos=[cell.pick_center[0], 0.0, cell.camera_height],
        quat=[1, 0, 0, 0],  # a MuJoCo camera looks along its -z: straight down
        fovy=cell.camera_fovy,
    )
    wb.add_camera(name=names.SIDE_CAMERA, pos=[1.5, -0.9, 0.7], xyaxes=[0.52, 0.85, 0, -0.25, 0.15, 0.96], fovy=45)
    return spec, geometry


def _seat_builder(seat: str):
    for k in parts.KINDS.values():
        if k.seat == seat:
            return k.build_seat
    raise KeyError(seat)


def build_cell(cell: CellConfig, robot: RobotConfig, grip: GripperConfig, part: PartConfig) -> BuiltCell:
    """Compile the cell for one part; the part mass is set so the configured mass holds exactly."""
    spec, geometry = build_spec(cell, robot, grip, part)
    model = spec.compile()
    bid = model.body(names.PART).id
    if part.mass is not None:
        scale = part.mass / model.body_mass[bid]
        model.body_mass[bid] *= scale
        model.body_inertia[bid] *= scale
    seat = parts.KINDS[part.kind].seat
    return BuiltCell(model, part, geometry, seat_position(cell, seat))
