"""Clutter the task never uses: flat textured distractors on the table, and an occluding card.

A real table holds more than the task's objects; their keypoints compete with the cube's and the
box's in every match. Every scene gets 2-4 of them (:func:`sample_distractors`), at random in the
camera view, clear of the task objects with margins the arm needs, and at times near the straight
line from the picked object to the container (where a careless path would go).

For partial-occlusion tests, :func:`card_geometry` sizes a thin card that hides a given fraction
of an object's top face from one side (:meth:`Scene.cover` lays it there).

Footprints are rectangles on the table: centre x, y and yaw from an
:class:`~genlfd.sim.workcell.ObjectPose`, half extents from the object's size.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.sim.workcell import BODIES, CAMERA_EYE, CAMERA_FOV_DEG, ObjectPose

# Size (x, y, z) in metres of each distractor body; at most 3 cm tall, so the arm, which carries
# the cube 10 cm over everything but its own take-off, passes above them.
DISTRACTORS: dict[str, tuple[float, float, float]] = {
    "distractor0": (0.10, 0.06, 0.020),  # a book-like box
    "distractor1": (0.08, 0.08, 0.008),  # a coaster
    "distractor2": (0.12, 0.045, 0.030),  # a long box
    "distractor3": (0.065, 0.04, 0.015),  # a small box
}
MAX_HEIGHT = max(s[2] for s in DISTRACTORS.values())

# Clearances (metres) from a distractor's footprint to the task objects' footprints.
# Cube: the open fingers reach 57 mm from its centre; lifting off towards the midway point the
# held cube's underside rises about 0.6 m per metre travelled, so it clears a 3 cm distractor
# only beyond ~10 cm from the cube's centre: 2.5 cm half side + 8.5 cm.
CUBE_CLEARANCE = 0.085  # around the picked object, whatever it is
BOX_CLEARANCE = 0.03  # around every other task object: the dropped cube falls inside the box, keep its walls free
BETWEEN_CLEARANCE = 0.01
ROBOT_BASE_HALF = 0.20  # a square around the base axis the arm's lower links sweep
VIEW_MARGIN = 0.03  # kept inside the image border (metres on the table)
NEAR_PATH_PROBABILITY = 0.5
NEAR_PATH_OFFSET = 0.03  # "near the path": centre at most this far from the pick-place line
_TRIES = 500
_NEAR_TRIES = 40



def view_bounds(aspect: float = 4.0 / 3.0, height: float = MAX_HEIGHT) -> tuple[tuple[float, float], tuple[float, float]]:
    """The table area (x range, y range, metres) the overhead camera sees at ``height`` above the
    table, shrunk by :data:`VIEW_MARGIN`; ``aspect`` is the image's width / height."""
    half_x = (CAMERA_EYE[2] - height) * math.tan(math.radians(CAMERA_FOV_DEG) / 2)  # image rows run along x
    half_y = half_x * aspect
    return ((CAMERA_EYE[0] - half_x + VIEW_MARGIN, CAMERA_EYE[0] + half_x - VIEW_MARGIN),
            (CAMERA_EYE[1] - half_y + VIEW_MARGIN, CAMERA_EYE[1] + half_y - VIEW_MARGIN))


def half_extents(name: str) -> tuple[float, float]:
    """Half length and half width (metres) of a task object's or distractor's footprint."""
    if name in DISTRACTORS:
        return DISTRACTORS[name][0] / 2, DISTRACTORS[name][1] / 2
    if name in BODIES:
        return BODIES[name].footprint
    raise InvalidInput(f"unknown object {name!r}: footprints are known for {sorted(BODIES) + sorted(DISTRACTORS)}")


def corners(name: str, pose: ObjectPose, grow: float = 0.0) -> np.ndarray:
    """The footprint's corners (4, 2), metres, its half extents grown by ``grow``."""
    hx, hy = half_extents(name)
    return _rect(pose, hx + grow, hy + grow)


def _rect(pose: ObjectPose, hx: float, hy: float) -> np.ndarray:
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    return local @ np.array([[c, s], [-s, c]]) + (pose.x, pose.y)


def _separated(a: np.ndarray, b: np.ndarray) -> bool:
    """Two convex polygons (k, 2) do not intersect (separating axis test on their edge normals)."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for nx, ny in np.column_stack([-edges[:, 1], edges[:, 0]]):
            pa, pb = a @ (nx, ny), b @ (nx, ny)
            if pa.max() <= pb.min() or pb.max() <= pa.min():
                return True
    return False


def _near_path(rng, start: ObjectPose, end: ObjectPose) -> ObjectPose:
    s = rng.uniform(0.35, 0.65)
    dx, dy = end.x - start.x, end.y - start.y
    length = math.hypot(dx, dy) or 1.0
    off = rng.uniform(-NEAR_PATH_OFFSET, NEAR_PATH_OFFSET)
    return ObjectPose(float(start.x + s * dx - off * dy / length), float(start.y + s * dy + off * dx / length),
                      float(rng.uniform(-math.pi, math.pi)))


def sample_distractors(rng: np.random.Generator, occupied: Mapping[str, ObjectPose], n: tuple[int, int] = (2, 4), *,
                       pick: str = "cube", place: str = "box", near_path_probability: float = NEAR_PATH_PROBABILITY,
                       aspect: float = 4.0 / 3.0) -> dict[str, ObjectPose]:
    """Poses of ``n[0]..n[1]`` distractors (a random choice of :data:`DISTRACTORS`) for one scene.

    Parameters
    ----------
    rng : numpy.random.Generator
        Draw the task's poses from it first, then the distractors: the task's scenes stay the same.
    occupied : mapping of str to ObjectPose
        The task objects' poses (a distractor name is kept clear of too).
    n : (int, int)
        Smallest and largest number of distractors, inclusive; at most ``len(DISTRACTORS)``.
    pick, place : str
        With probability ``near_path_probability`` the first distractor is put within
        :data:`NEAR_PATH_OFFSET` of the line between these two objects' centres, in its middle
        third, when the clearances leave room there.
    aspect : float
        Image width / height, for the camera's view.

    Returns
    -------
    dict of str to ObjectPose
        Distractor name -> pose (yaw radians, centre metres), ready for :meth:`Scene.place`.

    Raises
    ------
    InvalidInput
        Bad ``n``, an unknown name in ``occupied``, or no room left on the table.
    """
    lo, hi = (int(v) for v in n)
    if not 0 <= lo <= hi <= len(DISTRACTORS):
        raise InvalidInput(f"n must be (low, high) with 0 <= low <= high <= {len(DISTRACTORS)}, got {n}")
    if not 0.0 <= near_path_probability <= 1.0:
        raise InvalidInput(f"near_path_probability must lie in [0, 1], got {near_path_probability}")
    keep_out = [_rect(ObjectPose(0.0, 0.0, 0.0), ROBOT_BASE_HALF, ROBOT_BASE_HALF)]
    for name, pose in occupied.items():
        clearance = CUBE_CLEARANCE if name == pick else BOX_CLEARANCE if name in BODIES else BETWEEN_CLEARANCE
        keep_out.append(corners(name, pose, clearance))
    (x0, x1), (y0, y1) = view_bounds(aspect)
    names = sorted(str(v) for v in rng.choice(sorted(DISTRACTORS), size=int(rng.integers(lo, hi + 1)), replace=False))
    want_path = pick in occupied and place in occupied and rng.random() < near_path_probability
    out: dict[str, ObjectPose] = {}
    for i, name in enumerate(names):
        for attempt in range(_TRIES):
            if want_path and i == 0 and attempt < _NEAR_TRIES:
                pose = _near_path(rng, occupied[pick], occupied[place])
            else:
                pose = ObjectPose(float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)),
                                  float(rng.uniform(-math.pi, math.pi)))
            rect = corners(name, pose)
            inside = (rect[:, 0].min() >= x0 and rect[:, 0].max() <= x1 and rect[:, 1].min() >= y0
                      and rect[:, 1].max() <= y1)
            if inside and all(_separated(rect, other) for other in keep_out):
                out[name] = pose
                keep_out.append(corners(name, pose, BETWEEN_CLEARANCE))
                break
        else:
            raise InvalidInput(f"no room for {name} on the table clear of {sorted(occupied)} after {_TRIES} tries")
    return out


def _area_beyond(hx: float, hy: float, d: np.ndarray, cut: float) -> float:
    """Area of the rectangle (+-hx, +-hy) where ``p . d > cut`` (the polygon clipped by a half-plane)."""
    poly = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    kept = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        sa, sb = a @ d - cut, b @ d - cut
        if sa > 0:
            kept.append(a)
        if sa * sb < 0:
            kept.append(a + (b - a) * sa / (sa - sb))
    if len(kept) < 3:
        return 0.0
    x, y = np.array(kept).T
    return 0.5 * abs(float(x @ np.roll(y, -1) - y @ np.roll(x, -1)))


def card_geometry(hx: float, hy: float, fraction: float, side: float, overhang: float = 0.003):
    """A card covering ``fraction`` of a (2 hx x 2 hy) face from the side ``side`` points to.

    Parameters
    ----------
    hx, hy : float
        Half extents of the face, metres, in the object's frame.
    fraction : float
        Share of the face's area to hide, in (0, 1].
    side : float
        Direction (radians, object frame) of the covered side: 0 covers the +x side.
    overhang : float
        The card reaches this far past the face's edges, so no sliver of it shows.

    Returns
    -------
    centre : (float, float)
        Card centre in the object's frame, metres.
    size : (float, float)
        Card depth along ``side`` and width across it, metres.

    The card's inner edge is the line across the face beyond which ``fraction`` of its area lies
    (found by bisection); it is turned by ``side`` in the object's frame.
    """
    if not (0.0 < fraction <= 1.0) or not math.isfinite(side):
        raise InvalidInput(f"fraction must lie in (0, 1] and side be finite, got fraction={fraction}, side={side}")
    d = np.array([math.cos(side), math.sin(side)])
    reach = hx * abs(d[0]) + hy * abs(d[1])  # farthest face point along d
    across = hx * abs(d[1]) + hy * abs(d[0])
    target, lo, hi = fraction * 4 * hx * hy, -reach, reach
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _area_beyond(hx, hy, d, mid) > target else (lo, mid)
    cut = 0.5 * (lo + hi)
    depth = reach + overhang - cut
    centre = d * (cut + depth / 2)
    return (float(centre[0]), float(centre[1])), (float(depth), float(2 * (across + overhang)))


__all__ = ["DISTRACTORS", "card_geometry", "corners", "half_extents", "sample_distractors", "view_bounds"]
