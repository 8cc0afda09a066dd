"""Names of MJCF elements and collision bits: one place, no string literals scattered in the code."""

ARM_LINKS = tuple(f"link{i}" for i in range(1, 7))
ARM_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
ARM_ACTUATORS = tuple(f"servo_{j}" for j in ARM_JOINTS)
ARM_BASE = "arm_base"
FLANGE = "flange"
FLANGE_SITE = "flange_site"

PALM = "palm"
TCP_SITE = "tcp"
N_FINGERS = 3


def finger_segment(finger: int, seg: int) -> str:
    return f"finger{finger}_seg{seg}"


def finger_joint(finger: int, seg: int) -> str:
    return f"finger{finger}_j{seg}"


def finger_pad(finger: int, seg: int) -> str:
    return f"finger{finger}_pad{seg}"


def finger_touch(finger: int, seg: int) -> str:
    return f"finger{finger}_touch{seg}"


def finger_root(finger: int) -> str:
    return f"finger{finger}_root"


def finger_tip_site(finger: int) -> str:
    return f"finger{finger}_tip"


PART = "part"
PART_JOINT = "part_free"
TABLE = "table"
FIXTURE = "fixture"
OVERHEAD_CAMERA = "overhead"
SIDE_CAMERA = "side"


def seat_site(kind: str) -> str:
    return f"seat_{kind}"


# Collision bits: robot geoms (contype 2) touch the world and parts (conaffinity 1), not each other;
# world and part geoms (contype 1) touch everything.
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 1
WORLD_CONTYPE, WORLD_CONAFFINITY = 1, 3
