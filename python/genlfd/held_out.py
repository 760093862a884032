"""Choosing among candidates judged on held-out demonstrations (leave-one-out): the rules that
every choice ``genlfd train`` makes from the demonstrations shares (the relevant frames,
:func:`genlfd.orientation.choose_frames`; the model, K and group size, :mod:`genlfd.model_choice`).

A row is a candidate's judgement: ``loo_cost_m`` (the mean held-out x-y distance, metres),
``loo_se_m`` (its standard error over the folds) and, where known, ``folds_m`` (the cost of each
held-out demonstration).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np

from genlfd.errors import InvalidInput


@dataclass(frozen=True)
class Scoring:
    """How a held-out reproduction is scored against the demonstration it left out: the mean x-y
    distance at equal t, the reproduction first timed as ``timing`` (``genlfd::Timing``:
    "as-regressed" or "constant-speed", :func:`genlfd.model_choice.choose_timing`), as the model
    will time its path. ``train`` judges every choice under each timing its demonstrations allow.

    ``cache``: a dict that keeps every candidate's held-out reproductions by content (the paths,
    the frames, K, the seed), so a candidate judged under another timing is not fitted again."""

    timing: str = "as-regressed"
    cache: Optional[dict] = field(default=None, compare=False, repr=False)

    def cost(self, means: np.ndarray, path: np.ndarray) -> float:
        """``means`` (T, >= 3: x, y, z, ...) of a held-out reproduction at the times of ``path``
        (T, >= 3: t, x, y, ...), the demonstration it left out; metres."""
        from genlfd import _genlfd

        xy = np.asarray(means, float)[:, :3]
        if self.timing != "as-regressed":
            xy = _genlfd.timing.retime_constant_speed(np.ascontiguousarray(xy), np.asarray(path, float)[:, 0])
        return float(np.linalg.norm(xy[:, :2] - np.asarray(path, float)[:, 1:3], axis=1).mean())

    def reproductions(self, compute: Callable[[], list], *key) -> list:
        """``compute()`` (the held-out reproductions of a candidate named by ``key``), from the cache
        when it was computed before."""
        if self.cache is None:
            return compute()
        digest = hashlib.sha1()
        for part in key:
            digest.update(np.ascontiguousarray(part).tobytes() if isinstance(part, np.ndarray) else repr(part).encode())
        name = digest.hexdigest()
        if name not in self.cache:
            self.cache[name] = compute()
        return self.cache[name]


AS_REGRESSED = Scoring()


def each_fold(reproduce: Callable[[int], np.ndarray], n_folds: int) -> list:
    """``[reproduce(m) for m in range(n_folds)]``, the folds spread over the machine's cores: each
    fits its own model, and the core's EM lets go of the GIL (the TPGMM and RingTPGMM bindings),
    so two cores fit two folds at once. The results come in fold order and are the same as one
    after another (each fold's fit is seeded by itself)."""
    import os
    from concurrent.futures import ThreadPoolExecutor

    workers = min(n_folds, os.cpu_count() or 1)
    if workers <= 1:
        return [reproduce(m) for m in range(n_folds)]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(reproduce, range(n_folds)))


def one_standard_error(rows: Sequence[dict], simplicity: Callable[[dict], tuple]) -> dict:
    """The simplest row (lowest ``simplicity(row)``) whose ``loo_cost_m`` is within one standard
    error of the lowest cost; rows without a cost (None, NaN) never win.

    Rows judged on the same folds (``folds_m``, the per-demonstration costs) are compared paired:
    within when the mean of its fold-by-fold excess over the best is at most that excess's
    standard error. The folds differ far more from each other than the candidates do on one fold
    (a demonstration with an obstacle in its way is hard for every K), so the unpaired standard
    error of the best hid consistent losses: on the workcell's obstacle task it let K = 4 in
    (5.2 +- 1.6 cm against 4.6 cm at K = 12), and success over 20 scenes fell from 1.00 to 0.70.
    Rows without folds use the best's ``loo_se_m``."""
    scored = [r for r in rows if r.get("loo_cost_m") is not None and np.isfinite(r["loo_cost_m"])]
    if not scored:
        raise InvalidInput("no candidate could be judged on held-out demonstrations (every fit failed)")
    best = min(scored, key=lambda r: r["loo_cost_m"])

    def within(r: dict) -> bool:
        a, b = r.get("folds_m"), best.get("folds_m")
        if a is None or b is None or len(a) != len(b) or len(a) < 2:
            return r["loo_cost_m"] <= best["loo_cost_m"] + best["loo_se_m"]
        excess = np.asarray(a, float) - np.asarray(b, float)
        return excess.mean() <= excess.std(ddof=1) / np.sqrt(len(excess))

    return min((r for r in scored if within(r)), key=lambda r: (simplicity(r), r["loo_cost_m"]))


def least_error(rows: Sequence[dict]) -> dict:
    """The row of least ``loo_cost_m`` (the first of equals). K is chosen so: the held-out error is
    a mean x-y distance over the whole path and does not see where the path must be precise, such
    as the grasp. Fewer components within one standard error of the best lost grasps: in the
    workcell, K = 6 on the obstacle task let 4 of 20 cubes slip past the fingers, against none at
    K = 10-12 (evaluate --task all --trials 20 --seed 1)."""
    scored = [r for r in rows if r.get("loo_cost_m") is not None and np.isfinite(r["loo_cost_m"])]
    if not scored:
        raise InvalidInput("no candidate could be judged on held-out demonstrations (every fit failed)")
    return min(scored, key=lambda r: r["loo_cost_m"])


__all__ = ["AS_REGRESSED", "Scoring", "each_fold", "least_error", "one_standard_error"]
