"""Which frames keep their rotation, and how the gripper's yaw relates to them: both chosen from
the demonstrations.

**Orientation-less frames.** A frame whose object may be turned freely without changing the path
(a cube grasped from above, a square box entered from above) must be seen with world-aligned
axes; otherwise every test scene whose object is turned beyond what the demonstrations covered
rotates the path with it. GENLFD.md section 5 classifies frames from the eigen-structure of a
smoothed fit; measured, that verdict is unstable with five demonstrations (issue 3's notes).
Here the question is asked of the task itself: which choice reproduces a demonstration the model
has not seen? Every combination of oriented / orientation-less over the relevant frames is fitted
leave-one-out (2^P x M small fits, P <= 4), and the lowest mean reproduction error wins; on a
tie the frame is orientation-less (fewer assumptions about the scene). An orientation-less frame
sits at its anchor (:func:`genlfd.orientation_free_anchor`), the point of its object the path
relates to; a ring centred on the keypoint would put the grasp on a circle around it instead.

**Gripper yaw.** The recorded yaw enters the model as (cos n yaw, sin n yaw) expressed in every
frame by n times the frame's angle, so wrap-around never splits a component. n is the smallest
order for which the demonstrated yaw is consistent (circular spread within
:data:`YAW_SPREAD_DEG`) relative to some frame at some time: a cube grasped at any of its four
sides gives n = 4, an object grasped one way only n = 1.
"""

from __future__ import annotations

import itertools
from typing import Optional, Sequence

import numpy as np

from genlfd.anchor import orientation_free_anchor
from genlfd.errors import InvalidInput
from genlfd.held_out import AS_REGRESSED, Scoring, each_fold, one_standard_error

MAX_EXHAUSTIVE = 4  # frames; beyond, each frame is decided alone against the others oriented
YAW_ORDERS = (1, 2, 3, 4, 5, 6)
YAW_SPREAD_DEG = 10.0  # circular standard deviation that still counts as one yaw


def anchors(paths_xy: np.ndarray, lead_poses: np.ndarray) -> np.ndarray:
    """Anchor (P, 2) of every frame: ``paths_xy`` (M, T, 2), ``lead_poses`` (M, P, 3)."""
    return np.array([orientation_free_anchor(paths_xy, lead_poses[:, p]) for p in range(lead_poses.shape[1])])


def leave_one_out_costs(paths: np.ndarray, lead_poses: np.ndarray, specs: Sequence, n_components: int,
                        seed: int, scoring: Scoring = AS_REGRESSED) -> np.ndarray:
    """Per held-out demonstration (M,), the mean x-y distance (metres) between it and its
    reproduction by a TP-GMM fitted on the others, frames built from ``specs`` (FrameSpec) at
    ``lead_poses`` (M, P, 3), the reproduction timed as ``scoring`` says."""
    held = held_out_reproductions(paths, lead_poses, specs, n_components, seed, scoring)
    return np.array([scoring.cost(r, p) for r, p in zip(held, np.asarray(paths, float))])


def held_out_reproductions(paths: np.ndarray, lead_poses: np.ndarray, specs: Sequence, n_components: int,
                           seed: int, scoring: Scoring = AS_REGRESSED) -> list:
    """Per demonstration, its reproduction as regressed (T, D - 1: the means at its times) by the
    TP-GMM of :func:`leave_one_out_costs` fitted on the others; from ``scoring``'s cache when it was
    judged before."""
    from genlfd.fitting import fit_pipeline_tpgmm
    from genlfd.task_model import model_frames, model_layout

    paths, lead_poses = np.asarray(paths, float), np.asarray(lead_poses, float)
    M = len(paths)

    def reproductions():
        frames = [model_frames(specs, 0, lead_poses[m]) for m in range(M)]

        def held_out(held):
            rest = [m for m in range(M) if m != held]
            fitted = fit_pipeline_tpgmm([paths[m] for m in rest], [frames[m] for m in rest], model_layout(0),
                                        n_components, seed)
            return np.asarray(fitted.reproduce(frames[held], t=paths[held][:, 0])[0])

        return each_fold(held_out, M)

    return scoring.reproductions(reproductions, "tpgmm", paths, lead_poses, list(specs), n_components, seed)


def leave_one_out_cost(paths: np.ndarray, lead_poses: np.ndarray, specs: Sequence, n_components: int,
                       seed: int, scoring: Scoring = AS_REGRESSED) -> float:
    """The mean of :func:`leave_one_out_costs` (metres)."""
    return float(np.mean(leave_one_out_costs(paths, lead_poses, specs, n_components, seed, scoring)))


def choose_orientations(paths: np.ndarray, lead_poses: np.ndarray, specs: Sequence, n_components: int,
                        seed: int = 0, scoring: Scoring = AS_REGRESSED) -> tuple:
    """Decide, per frame, oriented or orientation-less (at its anchor).

    Parameters
    ----------
    paths : ndarray (M, T, 5)
        Columns t, x, y, z, g.
    lead_poses : ndarray (M, P, 3)
        Lead frame poses (x, y metres, angle rad) per demonstration.
    specs : sequence of FrameSpec
        The P frames (their ``oriented``/``anchor`` are replaced).
    n_components : int
    seed : int
    scoring : Scoring
        How the held-out reproductions are timed and scored (:class:`genlfd.held_out.Scoring`).

    Returns
    -------
    specs : list of FrameSpec
        With the chosen ``oriented`` and ``anchor``.
    table : list of dict
        Every combination tried: ``orientation_less`` (frame names), ``loo_cost_m`` and its
        standard error over the held-out demonstrations, ``loo_se_m``.
    """
    from dataclasses import replace

    paths = np.asarray(paths, float)
    lead_poses = np.asarray(lead_poses, float)
    M, P = lead_poses.shape[:2]
    if M < 3:  # leave-one-out needs at least two demonstrations to fit on
        return [replace(s, oriented=True, anchor=(0.0, 0.0)) for s in specs], []
    anchor = anchors(paths[:, :, 1:3], lead_poses)

    def with_flags(olf):
        return [replace(s, oriented=not f, anchor=tuple(anchor[p]) if f else (0.0, 0.0))
                for p, (s, f) in enumerate(zip(specs, olf))]

    if P <= MAX_EXHAUSTIVE:
        candidates = list(itertools.product((True, False), repeat=P))  # all-OLF first: ties go to OLF
    else:
        candidates = [tuple(q == p for q in range(P)) for p in range(P)] + [(False,) * P]
    table = []
    for olf in candidates:
        folds = leave_one_out_costs(paths, lead_poses, with_flags(olf), n_components, seed, scoring)
        table.append({"orientation_less": [s.name for s, f in zip(specs, olf) if f], "loo_cost_m": float(folds.mean()),
                      "loo_se_m": float(folds.std(ddof=1) / np.sqrt(len(folds))),
                      "folds_m": [float(f) for f in folds], "flags": olf})
    if P <= MAX_EXHAUSTIVE:
        best = min(table, key=lambda r: r["loo_cost_m"])["flags"]
    else:  # a frame is orientation-less when that alone beats all oriented
        base = table[-1]["loo_cost_m"]
        best = tuple(table[p]["loo_cost_m"] <= base for p in range(P))
    for r in table:
        del r["flags"]
    return with_flags(best), table


MAX_JOINT_SUBSETS = 15  # subsets of leads judged leave-one-out together with their orientations


def choose_frames(paths: np.ndarray, lead_poses: np.ndarray, specs: Sequence, n_relevant, n_components: int,
                  seed: int = 0, candidates: Optional[Sequence[int]] = None, memo: Optional[dict] = None,
                  scoring: Scoring = AS_REGRESSED) -> tuple:
    """The relevant frames and their orientations chosen together, leave-one-out.

    Every subset among ``candidates`` (default: all frames; at most :data:`MAX_JOINT_SUBSETS`
    subsets of a size) is judged with its best orientation choice (:func:`choose_orientations`).
    Judging on held-out demonstrations matters: on its own training demonstrations, a static
    frame plus the container explains the path about as well as the picked object does (measured
    in the workcell), because five demonstrations can be fitted by any frames; a held-out one
    cannot.

    ``n_relevant`` an integer: subsets of that size, the lowest leave-one-out cost wins.
    ``n_relevant`` ``("at most", k)``: subsets of 1 to k frames, and the fewest frames whose cost
    is within one standard error of the best subset's wins (the one-standard-error rule,
    :func:`genlfd.held_out.one_standard_error`, paired over the held-out demonstrations as every
    choice of ``train``). A frame the path does not depend on then stays out: with five
    demonstrations it lowers the held-out cost by noise only (measured on glue-spine: a distractor
    beside the book, 0.3 mm against the book alone), and in a new scene it must be found for
    nothing. Paired, because the folds differ far more from each other than the subsets do on one:
    thesis cubeinbox3OFOF, held out 4, the cube and the tray cost 71.4, 13.1, 13.0 and 7.9 mm on the
    four inner folds and the cube alone 58.6, 36.3, 41.2 and 19.5; the best's standard error
    (15.1 mm, from the first fold) put the cube alone within it, which then missed the tray by
    20 cm on demonstration 4 (d_total 74.5 mm), although the pair is 12.6 +- 9.2 mm better fold by fold.

    ``memo``: a dict kept between calls on the same paths, frame poses (by frame name), K and seed,
    so a subset judged once is not fitted again (the pipeline judges two overlapping lead sets);
    ``scoring`` as :func:`choose_orientations`.

    Returns
    -------
    chosen : list of int
        Frame indices, ascending.
    specs : list of FrameSpec
        The chosen frames with their orientations and anchors.
    table : list of dict
        Per subset: ``frames``, ``orientation_less``, ``loo_cost_m``, ``loo_se_m`` and ``folds_m`` of
        its best choice.
    """
    from math import comb

    P = lead_poses.shape[1]
    pool = list(range(P)) if candidates is None else sorted(int(c) for c in candidates)
    at_most = isinstance(n_relevant, tuple)
    k = min(int(n_relevant[1] if at_most else n_relevant), len(pool))
    sizes = range(1, k + 1) if at_most else (k,)
    for size in sizes:
        if comb(len(pool), size) > MAX_JOINT_SUBSETS:
            raise InvalidInput(f"{comb(len(pool), size)} subsets of {len(pool)} frames is too many to judge "
                               f"leave-one-out (at most {MAX_JOINT_SUBSETS}); shortlist candidates first")
    judged, table = [], []
    for size in sizes:
        for subset in itertools.combinations(pool, size):
            key = (scoring.timing,) + tuple(specs[i].name for i in subset)
            if memo is not None and key in memo:
                chosen, rows = memo[key]
            else:
                chosen, rows = choose_orientations(paths, lead_poses[:, list(subset)], [specs[i] for i in subset],
                                                   n_components, seed, scoring)
                if memo is not None:
                    memo[key] = (chosen, rows)
            row = min(rows, key=lambda r: r["loo_cost_m"]) if rows else {"loo_cost_m": float("nan"), "loo_se_m": 0.0}
            olf = [s.name for s in chosen if not s.oriented]
            entry = {"frames": [specs[i].name for i in subset], "orientation_less": olf,
                     "loo_cost_m": row["loo_cost_m"], "loo_se_m": row["loo_se_m"]}
            if "folds_m" in row:
                entry["folds_m"] = row["folds_m"]
            table.append(entry)
            judged.append((entry, list(subset), chosen))
    if not at_most:
        best = min(judged, key=lambda j: j[0]["loo_cost_m"])
    elif all(not np.isfinite(j[0]["loo_cost_m"]) for j in judged):  # nothing judged (too few demonstrations)
        best = min(judged, key=lambda j: len(j[1]))
    else:
        pick = one_standard_error([j[0] for j in judged], lambda r: (len(r["frames"]),))
        best = next(j for j in judged if j[0] is pick)
    return best[1], best[2], table


def yaw_order(yaw: np.ndarray, frame_angles: np.ndarray) -> int:
    """The symmetry order n of the demonstrated yaw.

    Parameters
    ----------
    yaw : ndarray (M, T)
        Gripper yaw per demonstration and time, radians.
    frame_angles : ndarray (M, P)
        Angle of every frame per demonstration, radians; the world (angle 0) is tried too.

    Returns
    -------
    int
        The smallest n in :data:`YAW_ORDERS` for which ``yaw - angle``, taken modulo 2 pi / n,
        has a circular spread within :data:`YAW_SPREAD_DEG` across demonstrations, for some frame
        at some time; 1 if none has (the yaw is then learnt as it is).
    """
    yaw = np.asarray(yaw, float)
    angles = np.asarray(frame_angles, float)
    if yaw.ndim != 2 or angles.ndim != 2 or len(yaw) != len(angles):
        raise InvalidInput(f"yaw (M, T) and frame_angles (M, P) must agree, got {yaw.shape} and {angles.shape}")
    refs = np.column_stack([angles, np.zeros(len(angles))])  # (M, P + 1)
    for n in YAW_ORDERS:
        rel = n * (yaw[:, :, None] - refs[:, None, :])  # (M, T, P + 1)
        length = np.abs(np.exp(1j * rel).mean(axis=0))
        # The spread is judged on the yaw itself: n (yaw - angle) spreads n times as much.
        if length.max() >= np.exp(-(n * np.radians(YAW_SPREAD_DEG)) ** 2 / 2):
            return n
    return 1


__all__ = ["anchors", "choose_frames", "choose_orientations", "held_out_reproductions", "leave_one_out_cost", "leave_one_out_costs", "yaw_order", "YAW_ORDERS", "YAW_SPREAD_DEG"]
