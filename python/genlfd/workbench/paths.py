"""Paths from what a person clicks: waypoints in the workcell, strokes on a photo.

Both give the folder format's columns ``t, x, y, z, g`` (seconds, world metres, gripper 0 open ..
1 closed) at :data:`N_SAMPLES` samples ``t = 0.01 .. 2.00``, the same as the scripted teacher, so
every demonstration of a folder has the same length whatever was clicked.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.sim.waypoints import N_SAMPLES, T_FIRST, T_LAST, Waypoint, interpolate

#: Samples spent where the gripper changes, so the regressed gripper channel crosses 0.5 there
#: (the scripted teacher's grasp and drop holds).
CHANGE_HOLD = 10
LAST_HOLD = 12
MAX_WAYPOINTS = 50
MAX_STROKE_POINTS = 5000


def number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise InvalidInput(f"{what} must be a finite number, got {value!r}")
    return float(value)


def waypoint_path(points: Sequence[Sequence[float]], grippers: Sequence[float]) -> np.ndarray:
    """The constant-speed path (N_SAMPLES, 5) through world points (n, 3) with a gripper state each.

    A waypoint where the gripper changes holds still for :data:`CHANGE_HOLD` samples in its new
    state; the last waypoint holds :data:`LAST_HOLD` samples.
    """
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
        raise InvalidInput(f"a path needs at least 2 waypoints, got {len(pts)}")
    if len(pts) > MAX_WAYPOINTS:
        raise InvalidInput(f"a path takes at most {MAX_WAYPOINTS} waypoints, got {len(pts)}")
    if not np.all(np.isfinite(pts)):
        raise InvalidInput("a waypoint is not a finite point")
    g = [1.0 if number(v, "gripper") >= 0.5 else 0.0 for v in grippers]
    if len(g) != len(pts):
        raise InvalidInput(f"{len(pts)} waypoints but {len(g)} gripper states")
    wps = []
    for i, (p, gi) in enumerate(zip(pts, g)):
        hold = CHANGE_HOLD if i > 0 and gi != g[i - 1] else 0
        if i == len(pts) - 1:
            hold = max(hold, LAST_HOLD)
        wps.append(Waypoint(tuple(float(v) for v in p), gi, hold))
    if np.all(np.linalg.norm(np.diff(pts, axis=0), axis=1) == 0):
        raise InvalidInput("the waypoints are all at one place; click where the gripper should go")
    return interpolate(wps, N_SAMPLES)


def stroke_path(points: Sequence[Sequence[float]], plane_z: float) -> np.ndarray:
    """A 2-D path drawn on a photo: world points (n, 2) on the work plane resampled at constant
    speed to (N_SAMPLES, 5); z is the work plane, g is 0 (a photo shows neither height nor gripper)."""
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
        raise InvalidInput(f"draw a path of at least 2 points on the photo, got {len(pts)}")
    if len(pts) > MAX_STROKE_POINTS:
        raise InvalidInput(f"a drawn path takes at most {MAX_STROKE_POINTS} points, got {len(pts)}")
    if not np.all(np.isfinite(pts)):
        raise InvalidInput("a drawn point is not a finite point")
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    if arc[-1] <= 0:
        raise InvalidInput("the drawn path has no length; drag across the photo")
    s = np.linspace(0.0, arc[-1], N_SAMPLES)
    xy = np.column_stack([np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])])
    t = np.round(np.linspace(T_FIRST, T_LAST, N_SAMPLES), 10)
    return np.column_stack([t, xy, np.full(N_SAMPLES, float(plane_z)), np.zeros(N_SAMPLES)])


def path_table(path: np.ndarray, columns: Sequence[str]) -> tuple[list[str], list[str]]:
    """Column names with units and CSV lines of a path, for the export."""
    units = {"t": "s", "x": "m", "y": "m", "z": "m", "g": "0 open .. 1 closed", "yaw": "rad"}
    header = [f"{c} [{units.get(c, '')}]" if c in units else c for c in columns]
    lines = [",".join(repr(float(v)) for v in row) for row in np.asarray(path, float)]
    return header, lines


__all__ = ["waypoint_path", "stroke_path", "path_table", "N_SAMPLES"]
