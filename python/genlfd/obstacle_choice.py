"""Obstacles found in the demonstrations: the objects their paths kept out of, judged on
held-out reproductions (``genlfd::judge_keep_out``), and the demonstrations with their detours
round them straightened, so that the model learns the way without them and the keep-outs alone
bend its path.
"""

from __future__ import annotations

import numpy as np

from genlfd import _genlfd
from genlfd.frame_choice import kept_groups
from genlfd.frame_spec import FrameSpec, Obstacle


def known_candidates(tr, specs) -> list:
    """Every known frame of the training set ``tr`` that is not among ``specs``, as a candidate of
    :func:`find_obstacles` (a point: centre at its origin, no top, no extent)."""
    others = [FrameSpec(n, "known") for n in tr.known_frames if n not in {s.name for s in specs}]
    return [(o, (0.0, 0.0), np.array([np.asarray(tr.known_frames[o.name][m], float)[[0, 1, 3]] for m in range(len(tr))]),
             float("inf"), 0.0) for o in others]


def group_candidates(cand, groups, heights, specs, min_group_size: int) -> list:
    """Every group of >= ``min_group_size`` members whose lead is not among ``specs``, as a
    candidate of :func:`find_obstacles`, also one on an object missing from some training images
    (at the image's edge): those scenes are left out of its judgement."""
    used = {s.group for s in specs if s.kind == "group"}
    others = [g for g in kept_groups(cand, groups, min_group_size) + kept_groups(cand, groups, min_group_size,
                                                                                complete=False) if g not in used]
    out = []
    for g in others:
        offsets = np.asarray(groups.offsets[g])[:, :2]
        centre = offsets.mean(axis=0)
        out.append((FrameSpec(f"g{g}", "group", group=g), centre, groups.lead_poses([g])[:, 0],
                    _top(heights, groups.members[g]), float(np.linalg.norm(offsets - centre, axis=1).max())))
    return out


def find_obstacles(paths, poses, specs, held_out, candidates) -> tuple:
    """The candidates the demonstrations kept out of (``genlfd::judge_keep_out``): each
    demonstration is reproduced by the model fitted without it, and a candidate whose circle two
    of those held-out paths enter, wider than the object's own keypoints, and whose keep-out does
    not make them measurably worse becomes an :class:`Obstacle` (the rule: keep_out.hpp). A
    candidate that stood beside every path is kept out like such an obstacle where the teacher's
    way round it would meet it (``genlfd::clearance_like``; ``like`` in its table row).

    ``held_out``: the held-out reproductions (:func:`genlfd.pipeline.train`'s held-out reproductions, timed as the model is).
    ``candidates``: (FrameSpec, centre in the lead frame, lead poses (M, 3) with NaN rows where it is
    not seen, top, extent: how far its keypoints reach from the centre) each. Returns
    (obstacles, a table of every candidate's evidence for the summary, the detours to look for:
    (demonstration index, a kept obstacle's world centre there, its radius, its top))."""
    if not candidates:
        return [], [], []
    K = _genlfd.keep_out
    held = [np.ascontiguousarray(h[:, 1:4]) for h in held_out]
    demos = [np.ascontiguousarray(p[:, 1:4]) for p in paths]
    judged, table, detours = [], [], []
    for spec, centre, leads, top, extent in candidates:
        origin = K.KeepOut([float(v) for v in centre], 0.0)
        centres = [origin.world_centre(lead) if np.all(np.isfinite(lead)) else np.full(2, np.nan) for lead in leads]
        e = K.judge_keep_out(demos, held, centres, top, extent)
        judged.append(e)
        table.append({"frame": spec.name, "kept": bool(e.kept), "clearance_m": float(e.clearance),
                      "extent_m": float(extent), "seen_in": int(np.isfinite(leads[:, 0]).sum()),
                      "top_m": float(top) if np.isfinite(top) else None, "in_the_way": list(e.in_the_way),
                      "held_out_d_total": float(e.mean_without), "with_keep_out": float(e.mean_with),
                      "held_out_standard_error": float(e.standard_error), "like": None})
        if e.kept:
            detours += [(m, centres[m], float(e.clearance), float(top)) for m in range(len(paths))]
    found = []
    for (spec, centre, _, top, _), e, row in zip(candidates, judged, table):
        if e.kept:
            found.append(Obstacle(spec, tuple(float(v) for v in centre), float(e.clearance), float(top),
                                  tuple(float(v) for v in e.side)))
            continue
        # Beside every path, so judged on no evidence: kept out like the obstacle that asks the
        # most room of it, if any does (genlfd::clearance_like).
        like = max(((K.clearance_like(e, o), i) for i, o in enumerate(judged)), default=(0.0, -1))
        if like[0] > 0:
            o = judged[like[1]]
            row.update(kept=True, clearance_m=float(like[0]), like=table[like[1]]["frame"])
            found.append(Obstacle(spec, tuple(float(v) for v in centre), float(like[0]), float(top),
                                  tuple(float(v) for v in o.side)))
    return found, table, detours


def _top(heights, members) -> float:
    """An object's top: the median over the images it is seen in of its highest keypoint
    (``heights`` (M, n) with NaN where a keypoint is not seen; None without depth: unknown, inf)."""
    if heights is None:
        return float("inf")
    h = heights[:, members]
    seen = np.isfinite(h).any(axis=1)
    return float(np.median(np.nanmax(h[seen], axis=1)))


def without_detours(paths, detours) -> list:
    """Copies of ``paths`` (t, x, y, z, then any columns) whose detours round the kept obstacles
    are straightened (``genlfd::straighten_detour``; ``detours`` as :func:`find_obstacles`
    returns them) and timed as the teacher would have timed the straight path
    (``genlfd::retime_reshaped``), and the indices of the paths that had one."""
    out = [np.array(p, float) for p in paths]
    moved = set()
    for m, centre, radius, top in detours:
        if not np.all(np.isfinite(centre)):  # the obstacle was not seen in that scene
            continue
        out[m][:, 1:4], n = _genlfd.keep_out.straighten_detour(np.ascontiguousarray(out[m][:, 1:4]), centre, radius,
                                                               top)
        if n:
            moved.add(m)
    for m in moved:
        out[m][:, 1:] = _genlfd.timing.retime_reshaped(np.ascontiguousarray(paths[m][:, 1:4], float),
                                                             np.ascontiguousarray(out[m][:, 1:]))
    return out, sorted(moved)


__all__ = ["find_obstacles", "group_candidates", "known_candidates", "without_detours"]
