"""The workcell's fixed geometry: the task objects' sizes, the box, where the overhead camera
looks from, and planar object poses (metres, degrees, radians).

Kept apart from :mod:`genlfd.sim.scene` so that what is laid out in the workcell
(:mod:`genlfd.sim.distractors`) and the PyBullet world built from it do not import each other.
"""

from __future__ import annotations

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
    """Planar pose of an object on the table: centre x, y (metres) and yaw (radians)."""

    x: float
    y: float
    yaw: float


__all__ = ["BOX_FLOOR", "BOX_HEIGHT", "BOX_INNER", "BOX_WALL", "CAMERA_EYE", "CAMERA_FAR", "CAMERA_FOV_DEG",
           "CAMERA_NEAR", "CAMERA_TARGET", "CAMERA_UP", "CUBE_MASS", "CUBE_SIZE", "ObjectPose"]
