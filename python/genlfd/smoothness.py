"""How smoothly the demonstrations move, and the path that GMR's per-step Gaussians and that
smoothness agree on (C++ ``genlfd/smoothness.hpp``; the maths and why are documented there and
in docs/rings.md, "Smoothness").

- :func:`estimate_smoothness`: the demonstrations' white noise and the intensity of their white
  acceleration, by restricted maximum likelihood over every demonstration and coordinate.
- :func:`smooth_path`: the most probable path under per-step Gaussians and a smoothness.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from genlfd import _genlfd
from genlfd.errors import InvalidInput

Smoothness = _genlfd.smoothness.Smoothness


def estimate_smoothness(paths: Sequence, layout=None) -> Optional[Smoothness]:
    """The smoothness of recorded paths, or None when they show none to learn.

    Parameters
    ----------
    paths : sequence of (T_m, 1 + D) arrays (time in seconds, then positions in metres), or of
        :class:`genlfd.Demonstration` with ``layout`` naming the time and spatial columns
    layout : genlfd.DataLayout, optional
        With demonstrations: its time column and its spatial columns are used (the gripper's
        open-close steps and other outputs are not positions).
    """
    arrays = []
    for i, p in enumerate(paths):
        path = np.asarray(getattr(p, "path", p), float)
        if path.ndim != 2:
            raise InvalidInput(f"path {i} must be a (T, 1 + D) array, got shape {path.shape}")
        if layout is not None:
            names = list(layout.names)
            path = path[:, [names.index(layout.time)] + [names.index(s) for s in layout.spatial]]
        arrays.append(np.ascontiguousarray(path))
    return _genlfd.smoothness.estimate_smoothness(arrays)


def smooth_path(means, covariances, t, smoothness: Smoothness) -> np.ndarray:
    """The most probable path under per-step Gaussians ``means`` (T, D), ``covariances``
    (T, D, D) at times ``t`` (T) and ``smoothness``: (T, D)."""
    means = np.asarray(means, float)
    covariances = np.asarray(covariances, float)
    if means.ndim != 2 or covariances.shape != means.shape + means.shape[1:]:
        raise InvalidInput(f"means must be (T, D) and covariances (T, D, D), got {means.shape} and {covariances.shape}")
    T = means.shape[0]
    flat = np.ascontiguousarray(covariances.transpose(0, 2, 1).reshape(T, -1).T)
    return _genlfd.smoothness.smooth_path(np.ascontiguousarray(means.T), flat, np.asarray(t, float), smoothness).T


__all__ = ["Smoothness", "estimate_smoothness", "smooth_path"]
