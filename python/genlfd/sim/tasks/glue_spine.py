"""Glue a book's spine: with the gripper closed as a tool, trace the spine of a book lying in any
pose on the table, a glue bead's height above it.

Success is judged on the path the arm executed (the tool tip is the TCP): it stays within
:data:`SPINE_TOLERANCE` of the spine line (in x-y) over at least :data:`SPINE_COVERAGE` of the
spine's length, and touches nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from genlfd.sim.tasks.base import Task, Verdict
from genlfd.sim.waypoints import Waypoint
from genlfd.sim.workcell import BOOK, ObjectPose, body, to_world

BEAD_HEIGHT = 0.01  # tool tip over the spine while gluing
APPROACH_HEIGHT = 0.08  # over the book where the tool comes down and leaves
SPINE_TOLERANCE = 0.005
SPINE_COVERAGE = 0.90
TRACING_BAND = 0.01  # a sample counts as gluing when the tip is at most this above the bead height


def spine(pose: ObjectPose) -> tuple[np.ndarray, np.ndarray]:
    """World x-y of the spine's two ends: the book's long edge at local y = -width/2, from local
    -x to +x."""
    hx, hy = BOOK[0] / 2, BOOK[1] / 2
    return np.array(to_world(pose, (-hx, -hy))), np.array(to_world(pose, (hx, -hy)))


def spine_coverage(tcp: np.ndarray, pose: ObjectPose, tolerance: float = SPINE_TOLERANCE,
                   resolution: float = 0.001) -> float:
    """Share of the spine's length (0-1) over which the executed tool tip passed within
    ``tolerance`` (x-y) at gluing height: the spine is cut into ``resolution`` pieces, and a piece
    is covered when a tip sample at gluing height projects onto it from at most ``tolerance``
    away. Consecutive samples are joined by straight lines first, so speed does not matter."""
    tcp = np.asarray(tcp, float)
    top = body("book").top
    a, b = spine(pose)
    length = float(np.linalg.norm(b - a))
    u = (b - a) / length
    n = np.array([-u[1], u[0]])
    covered = np.zeros(int(np.ceil(length / resolution)), bool)
    low = np.abs(tcp[:, 2] - (top + BEAD_HEIGHT)) <= TRACING_BAND
    for k in range(len(tcp) - 1):
        if not (low[k] and low[k + 1]):
            continue
        for s in np.linspace(0.0, 1.0, 8):
            p = tcp[k, :2] + s * (tcp[k + 1, :2] - tcp[k, :2]) - a
            along, across = float(p @ u), float(p @ n)
            if abs(across) <= tolerance and 0.0 <= along < length:
                covered[int(along / resolution)] = True
    return float(covered.mean())


@dataclass(frozen=True)
class GlueSpine(Task):
    """Trace the spine of ``book`` with the closed gripper."""

    book: str = "book"

    @property
    def path_ends(self) -> tuple:
        return (self.book, self.book)

    def waypoints(self, poses: dict, grasp_hold: int, drop_hold: int) -> list:
        top = body(self.book).top
        a, b = spine(poses[self.book])
        above, bead = top + APPROACH_HEIGHT, top + BEAD_HEIGHT
        return [Waypoint((*a, above), 1.0), Waypoint((*a, bead), 1.0, grasp_hold // 2),
                Waypoint((*b, bead), 1.0), Waypoint((*b, above), 1.0, drop_hold)]

    def judge(self, scene, poses: dict, result) -> Verdict:
        if result.collided:
            hits = ", ".join(f"{k} {v}" for k, v in result.collisions.items() if v)
            return Verdict(False, "collision", f"robot touched: {hits}")
        cover = spine_coverage(result.tcp, poses[self.book])
        if cover >= SPINE_COVERAGE:
            return Verdict(True)
        return Verdict(False, "path_misses_target", f"the tool followed {cover:.0%} of the spine within "
                       f"{SPINE_TOLERANCE * 1000:.0f} mm (needs {SPINE_COVERAGE:.0%})")

    def path_metrics(self, path: np.ndarray, poses: dict) -> dict:
        """``spine_coverage`` of the planned path (0-1) and ``d_spine``: the mean x-y distance of
        its gluing samples to the spine line (metres)."""
        a, b = spine(poses[self.book])
        u = (b - a) / np.linalg.norm(b - a)
        xy = path[:, 1:3] - a
        low = np.abs(path[:, 3] - (body(self.book).top + BEAD_HEIGHT)) <= TRACING_BAND
        across = np.abs(xy @ np.array([-u[1], u[0]]))
        return {"spine_coverage": spine_coverage(path[:, 1:4], poses[self.book]),
                "d_spine": float(across[low].mean()) if low.any() else float("nan")}


__all__ = ["GlueSpine", "spine", "spine_coverage"]
