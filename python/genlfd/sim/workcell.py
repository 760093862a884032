"""The workcell's fixed geometry: every kind of task object (:data:`BODIES`), where the overhead
camera looks from, and planar object poses (metres, degrees, radians).

Kept apart from :mod:`genlfd.sim.scene` so that what is laid out in the workcell
(:mod:`genlfd.sim.distractors`) and the PyBullet world built from it do not import each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

CUBE_SIZE = 0.05
CUBE_MASS = 0.1
BOX_INNER = 0.14  # inner footprint side, metres
BOX_WALL = 0.01
BOX_HEIGHT = 0.07  # wall height above the table
BOX_FLOOR = 0.01

# Overhead camera (metres, degrees).
CAMERA_EYE = (0.45, 0.0, 1.0)
CAMERA_TARGET = (0.45, 0.0, 0.0)
CAMERA_UP = (1.0, 0.0, 0.0)
CAMERA_FOV_DEG = 45.0
CAMERA_NEAR = 0.1
CAMERA_FAR = 2.0


@dataclass(frozen=True)
class ObjectPose:
    """Planar pose of an object on the table: centre x, y (metres) and yaw (radians); ``shape``
    the posture of an object that has one (the hand: its fingers' and thumb's turns, radians)."""

    x: float
    y: float
    yaw: float
    shape: tuple = ()



@dataclass(frozen=True)
class Body:
    """One kind of task object, as boxes in the body's frame (its origin on the table under its
    centre, x along its length).

    Attributes
    ----------
    parts : tuple of ((hx, hy, hz), (cx, cy, cz)[, yaw])
        Half extents, centre and turn about the vertical (radians, 0 if absent) of every box the
        body is made of (collision and look alike).
    mass : float
        Kilograms; 0 for a fixture (static: containers, the book, obstacles, the hand).
    look : str
        Its texture, a key of :data:`genlfd.sim.assets.PART_LOOKS`.
    top : float
        Height of its top face (a container: of its rim) above the table.
    footprint : (float, float)
        Half length and half width of its outline on the table.
    inner : float
        A container's inner half side (0 for anything else): where something put into it must lie.
    base_z : float
        Height of the simulator's base origin when placed. Movable bodies keep their base at
        their centre, where their mass is (the cube's grasp physics were measured so).
    """

    parts: tuple
    mass: float
    look: str
    top: float
    footprint: tuple
    inner: float = 0.0
    base_z: float = 0.0


def _block(size, mass: float, look: str, z_origin: float = 0.0) -> Body:
    """A solid block of ``size`` (x, y, z); ``z_origin`` the height of its base origin."""
    h = tuple(v / 2 for v in size)
    centre = (0.0, 0.0, h[2] - z_origin)
    return Body(((h, centre),), mass, look, size[2], (h[0], h[1]), base_z=z_origin)


def _container(inner: float, height: float, look: str) -> Body:
    """An open square container: floor and four walls of :data:`BOX_WALL`."""
    half_in = inner / 2
    out = half_in + BOX_WALL
    parts = [((out, out, BOX_FLOOR / 2), (0.0, 0.0, BOX_FLOOR / 2))]
    for sx, sy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        if sx:
            parts.append(((BOX_WALL / 2, out, height / 2), (sx * (half_in + BOX_WALL / 2), 0.0, height / 2)))
        else:
            parts.append(((half_in, BOX_WALL / 2, height / 2), (0.0, sy * (half_in + BOX_WALL / 2), height / 2)))
    return Body(tuple(parts), 0.0, look, height, (out, out), inner=half_in)


# Sizes (metres). Boards are grasped across their width: 45-50 mm, as the cube; their length
# exceeds the 90 mm opening of the gripper, so a grasp at the wrong yaw fails.
BOARD_SMALL = (0.11, 0.045, 0.03)
BOARD_LARGE = (0.16, 0.05, 0.03)
BIN_INNER = 0.16  # the sorting containers: a 110 mm board fits at any yaw
BOOK = (0.22, 0.15, 0.035)  # its spine is the long edge at y = -BOOK[1] / 2
OBSTACLE = (0.06, 0.06, 0.28)  # as tall as the carried cube and the fingers: a path must go round it
HAND_PALM = (0.09, 0.085, 0.03)
HAND_FINGER = (0.075, 0.017, 0.02)  # four, along the palm's +x side
HAND_THUMB = (0.06, 0.02, 0.02)  # along the palm's +y side, turned outwards


def hand(shape: tuple = ()) -> Body:
    """An open right hand lying palm up: palm, four fingers and the thumb (skin look). ``shape``:
    the four fingers' and the thumb's turns about their roots (radians, 0 = straight out); a
    person's hand is never twice in one posture, so its outline is no rigid object to match."""
    turns = tuple(shape) + (0.0,) * (5 - len(shape))
    px, py, pz = (v / 2 for v in HAND_PALM)
    parts = [((px, py, pz), (0.0, 0.0, pz), 0.0)]
    fx, fy, fz = (v / 2 for v in HAND_FINGER)
    for k in range(4):
        root = (px, -py + fy + k * (2 * py - 2 * fy) / 3)
        a = turns[k]
        parts.append(((fx, fy * 0.9, fz), (root[0] + fx * math.cos(a), root[1] + fx * math.sin(a), fz), a))
    tx, ty, tz = (v / 2 for v in HAND_THUMB)
    a = math.pi / 2 + turns[4]
    root = (px * 0.2, py)
    parts.append(((tx, ty, tz), (root[0] + tx * 0.8 * math.cos(a), root[1] + tx * 0.8 * math.sin(a), tz), a))
    return Body(tuple(parts), 0.0, "hand", HAND_PALM[2], (px + 2 * fx, py + tx * 1.6))


BODIES: dict[str, Body] = {
    "cube": _block((CUBE_SIZE,) * 3, CUBE_MASS, "cube", z_origin=CUBE_SIZE / 2),
    "box": _container(BOX_INNER, BOX_HEIGHT, "box"),
    "small_board": _block(BOARD_SMALL, 0.08, "small_board", z_origin=BOARD_SMALL[2] / 2),
    "large_board": _block(BOARD_LARGE, 0.12, "large_board", z_origin=BOARD_LARGE[2] / 2),
    "green_bin": _container(BIN_INNER, BOX_HEIGHT, "green_bin"),
    "blue_bin": _container(BIN_INNER, BOX_HEIGHT, "blue_bin"),
    "book": _block(BOOK, 0.0, "book"),
    "obstacle": _block(OBSTACLE, 0.0, "obstacle"),
    "obstacle2": _block(OBSTACLE, 0.0, "obstacle2"),
    "hand": hand(),
}


def body(name: str) -> Body:
    """The :class:`Body` of a task object (a key of :data:`BODIES`)."""
    from genlfd.errors import InvalidInput

    try:
        return BODIES[name]
    except KeyError:
        raise InvalidInput(f"unknown task object {name!r}; the workcell knows {sorted(BODIES)}") from None


def to_world(pose: ObjectPose, local) -> tuple:
    """A point (x, y) of an object's frame in world metres."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return (pose.x + c * local[0] - s * local[1], pose.y + s * local[0] + c * local[1])


__all__ = ["BODIES", "Body", "body", "to_world", "BOX_FLOOR", "BOX_HEIGHT", "BOX_INNER", "BOX_WALL", "CAMERA_EYE", "CAMERA_FAR", "CAMERA_FOV_DEG",
           "CAMERA_NEAR", "CAMERA_TARGET", "CAMERA_UP", "CUBE_MASS", "CUBE_SIZE", "ObjectPose"]
