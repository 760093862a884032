"""Paths the way a person made them in the original tool: waypoints clicked on the table, each with
a gripper state, joined by straight lines at constant speed and resampled to 200 samples
``t = 0.01 .. 2.00``. A waypoint may be held (the speed there is zero), as where the gripper
closes before the arm lifts, so the regressed gripper channel really crosses 0.5 there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from genlfd.errors import InvalidInput

N_SAMPLES = 200
T_FIRST, T_LAST = 0.01, 2.00


@dataclass(frozen=True)
class Waypoint:
    """A clicked point (world metres) and the gripper state chosen there (0 open, 1 closed)."""

    position: tuple[float, float, float]
    gripper: float
    hold: int = 0  # samples spent standing still at the waypoint after arriving


def interpolate(waypoints: list[Waypoint], n_samples: int = N_SAMPLES) -> np.ndarray:
    """Constant-speed straight-line path through ``waypoints``, with their holds.

    Returns
    -------
    path : ndarray, shape (n_samples, 5)
        Columns t (s), x, y, z (m), g. A moving sample carries the gripper state of the waypoint
        its segment starts at; the samples of a hold carry the state of the waypoint held.
    """
    if len(waypoints) < 2:
        raise InvalidInput("a path needs at least 2 waypoints")
    pts = np.array([w.position for w in waypoints], float)
    holds = sum(w.hold for w in waypoints[1:]) + waypoints[0].hold
    n_move = n_samples - 1 - holds
    lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if n_move < len(lengths) or lengths.sum() <= 0:
        raise InvalidInput(f"{n_samples} samples cannot hold {len(lengths)} segments and {holds} waiting samples")
    # Samples per segment proportional to its length (largest remainders), at least one each.
    share = lengths / lengths.sum() * n_move
    counts = np.maximum(np.floor(share).astype(int), 1)
    while counts.sum() < n_move:
        counts[np.argmax(share - counts)] += 1
    while counts.sum() > n_move:
        counts[np.argmax(counts - share)] -= 1
    rows = [(*pts[0], waypoints[0].gripper)] * (1 + waypoints[0].hold)
    for i, n in enumerate(counts):
        g = waypoints[i].gripper
        for j in range(1, n + 1):
            rows.append((*(pts[i] + (pts[i + 1] - pts[i]) * j / n), g))
        rows.extend([(*pts[i + 1], waypoints[i + 1].gripper)] * waypoints[i + 1].hold)
    xyzg = np.array(rows, float)
    t = np.round(np.linspace(T_FIRST, T_LAST, n_samples), 10)
    return np.column_stack([t, xyzg])


def grasp_index(path: np.ndarray) -> int:
    """Index of the first sample whose gripper channel closes (g >= 0.5); the last sample if none."""
    closed = np.flatnonzero(np.asarray(path)[:, 4] >= 0.5)
    return int(closed[0]) if len(closed) else len(path) - 1


__all__ = ["N_SAMPLES", "T_FIRST", "T_LAST", "Waypoint", "grasp_index", "interpolate"]
