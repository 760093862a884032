"""Anchors of orientation-less frames (the C++ ``genlfd/anchor.hpp``).

An orientation-less frame is carried by a keypoint whose angle says nothing about its object's
turn; its model frame sits at its anchor, the point of the object the demonstrations' paths turn
around, fixed in the lead's local coordinates.
"""

from __future__ import annotations

import numpy as np

from genlfd import _genlfd


def orientation_free_anchor(paths_xy, lead_poses, *, floor: float = 1e-6, turn: float = 0.0872664626):
    """The anchor (cx, cy) metres of an orientation-less frame in its lead's local coordinates,
    from paths (M, T, 2) and lead poses (M, 3); ``floor`` (m^2) and ``turn`` (rad, the rms turn
    below which the demonstrations say little about the anchor) as in cpp/include/genlfd/anchor.hpp."""
    return _genlfd.orientation_free_anchor(np.ascontiguousarray(paths_xy, float),
                                           np.ascontiguousarray(lead_poses, float), float(floor), float(turn))


__all__ = ["orientation_free_anchor"]
