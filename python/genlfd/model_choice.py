"""What ``genlfd train`` chooses from the demonstrations instead of asking the user: plain or ring
TP-GMM, the number of components K, the smallest redundant-frame group a lead may come from, and
how the reproduced path is timed.

Every choice is judged as the relevant frames are (:func:`genlfd.orientation.choose_frames`): fit
on all training demonstrations but one, reproduce the one left out from its own frame poses, and
average the x-y distance over the held-out demonstrations. Five demonstrations can be fitted by
almost any model; a held-out one tells a model that generalises from one that memorises. Among
the candidates, the *simplest* whose held-out error lies within one standard error of the best
wins (the one-standard-error rule): a plain TP-GMM before a ring model, larger groups before
smaller. K, where a ring model's rings sit and how it takes the direction in which a path leaves
an orientation-less frame take the least held-out error (:func:`genlfd.held_out.least_error`). A
more complex choice must earn its place by more than the noise of five folds.

The fits are the core's (``genlfd.TPGMM`` through :func:`genlfd.fitting.fit_pipeline_tpgmm`,
``genlfd.RingTPGMM``); this module only decides which to keep.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Optional, Sequence

import numpy as np

from genlfd.errors import GenlfdError, InvalidInput
from genlfd.held_out import AS_REGRESSED, Scoring, each_fold, least_error, one_standard_error
from genlfd.rings import DIRECTION_ESTIMATES  # the core's, its default first

KINDS = ("tpgmm", "ring")  # simplest first
COMPONENT_GRID = (4, 6, 8, 10, 12)  # K tried; 8-12 measured alike on the ends (genlfd.fitting)
GROUP_SIZES = (2, 1)  # smallest group of a lead, simplest (fewest, sturdiest leads) first


def ring_specs(specs: Sequence, anchored: Sequence[str] = ()) -> list:
    """``specs`` as a ring model sees its frames: every frame with its rotation, the ring model
    deciding by itself which are orientation-less (GENLFD.md 5-7); each at its lead, except the
    frames named in ``anchored``, which sit at the anchor the plain model's held-out choice found
    for them (:func:`genlfd.orientation.choose_orientations`).

    A ring is a distance from its frame's origin: a keypoint beside the grasp point puts the grasp
    on a ring of the keypoint's offset, and the side of it the path comes down on is then left to
    the other frames (thesis handover, demonstration 6: 11.7 mm round the board's lead, 6.3 mm
    round its anchor). But an anchor is the point about which the path looks alike in world axes,
    not one it keeps its distance from, and for a frame the path never touches it is found from
    noise (a target approached from any side, anchored 12 cm off). So :func:`choose_model` judges
    each frame's anchor, as it judges K. For an oriented frame the origin changes nothing: its
    Gaussians move with it."""
    names = {s.name for s in specs}
    unknown = [a for a in anchored if a not in names]
    if unknown:
        raise InvalidInput(f"anchored names {unknown} are not among the frames {sorted(names)}")
    return [replace(s, oriented=True, anchor=tuple(s.anchor) if s.name in anchored else (0.0, 0.0)) for s in specs]


def ring_leave_one_out_costs(paths: np.ndarray, lead_poses: np.ndarray, specs: Sequence, n_components: int,
                             seed: int, ring_rule: Optional[str] = None, scoring: Scoring = AS_REGRESSED,
                             direction_estimate: str = DIRECTION_ESTIMATES[0]) -> np.ndarray:
    """Per held-out demonstration (M,), the mean x-y distance (metres) between it and its
    reproduction by a ring TP-GMM fitted on the others (frames from ``specs`` at ``lead_poses``
    (M, P, 3)), rings included; ``ring_rule`` as :class:`genlfd.RingTPGMM` (None: its default),
    ``direction_estimate`` as its ``direction_estimate``; ``scoring`` as
    :func:`genlfd.orientation.leave_one_out_costs`."""
    held = ring_held_out_reproductions(paths, lead_poses, specs, n_components, seed, ring_rule, scoring,
                                       direction_estimate)
    return np.array([scoring.cost(r, p) for r, p in zip(held, np.asarray(paths, float))])


def ring_held_out_reproductions(paths: np.ndarray, lead_poses: np.ndarray, specs: Sequence, n_components: int,
                                seed: int, ring_rule: Optional[str] = None, scoring: Scoring = AS_REGRESSED,
                                direction_estimate: str = DIRECTION_ESTIMATES[0]) -> list:
    """Per demonstration, its reproduction as regressed (T, D - 1) by the ring TP-GMM of
    :func:`ring_leave_one_out_costs` fitted on the others; from ``scoring``'s cache when it was
    judged before. Each fold's fit is reproduced under every direction estimate at once (the
    estimate changes the reproduction, not the fit), so judging the other costs no fit."""
    import genlfd
    from genlfd.task_model import model_frames, model_layout

    if direction_estimate not in DIRECTION_ESTIMATES:
        raise InvalidInput(f"direction_estimate must be one of {DIRECTION_ESTIMATES}, got {direction_estimate!r}")
    paths, lead_poses = np.asarray(paths, float), np.asarray(lead_poses, float)
    M = len(paths)

    def reproductions():
        frames = [model_frames(specs, 0, lead_poses[m]) for m in range(M)]
        options = {} if ring_rule is None else {"ring_rule": ring_rule}

        def held_out(held):
            demos = [genlfd.Demonstration(np.ascontiguousarray(paths[m]), frames[m]) for m in range(M) if m != held]
            fitted = genlfd.RingTPGMM(n_components=n_components, random_state=seed, **options).fit(demos,
                                                                                                   model_layout(0))
            out = {}
            for estimate in DIRECTION_ESTIMATES:
                fitted.set_params(direction_estimate=estimate)
                out[estimate] = np.asarray(fitted.reproduce(frames[held], t=paths[held][:, 0])[0])
            return out

        folds = each_fold(held_out, M)
        return {estimate: [f[estimate] for f in folds] for estimate in DIRECTION_ESTIMATES}

    return scoring.reproductions(reproductions, "ring", ring_rule, paths, lead_poses, list(specs), n_components,
                                 seed)[direction_estimate]


def _row(kind: str, k: int, folds: Optional[np.ndarray], error: Optional[str] = None) -> dict:
    if folds is None:
        return {"model": kind, "n_components": int(k), "loo_cost_m": None, "loo_se_m": None, "error": error}
    return {"model": kind, "n_components": int(k), "loo_cost_m": float(folds.mean()),
            "loo_se_m": float(folds.std(ddof=1) / np.sqrt(len(folds))), "folds_m": [float(f) for f in folds]}


def choose_model(paths: np.ndarray, lead_poses: np.ndarray, specs: Sequence, seed: int = 0,
                 kinds: Sequence[str] = KINDS, components: Sequence[int] = COMPONENT_GRID,
                 scoring: Scoring = AS_REGRESSED) -> tuple:
    """K, then plain or ring TP-GMM, chosen leave-one-out on the relevant frames.

    K is judged on the plain TP-GMM over ``components`` (the least held-out error, not the
    one-standard-error rule: see :func:`least_error`); a ring model's reproduction is that TP-GMM with rings on top, and its fit costs
    about ten plain ones (a smoothed classifying fit and a radius GMM per frame besides), so the
    ring model is judged at that K only: with its frames at their leads, then with each frame the
    plain choice anchored moved to its anchor in turn, kept there when that lowers the held-out
    error (:func:`ring_specs`; the least error, as for K), then with its direction chance-corrected
    (``genlfd.RingTPGMM(direction_estimate=...)``), kept when that lowers the error: a few
    teachers who leave a frame towards one side by chance and ones who prefer that side look
    alike, and only a demonstration left out tells which generalises (docs/rings.md "Chance
    agreement"). Then the ring model must beat the plain one by more than one standard error to
    be chosen.

    Parameters
    ----------
    paths : ndarray (M, T, 5)
        Columns t, x, y, z, g; M >= 3 (each fold fits on at least two).
    lead_poses : ndarray (M, P, 3)
        The relevant frames' lead poses (x, y metres, angle rad).
    specs : sequence of FrameSpec
        The relevant frames as the plain model uses them (orientations and anchors chosen); the
        ring model gets :func:`ring_specs` of them.
    seed : int
    kinds : sequence of {"tpgmm", "ring"}
        The model kinds to choose from (one: only K is chosen, on the plain model as above).
    components : sequence of int
        The K to try (one: only the kind is chosen).
    scoring : Scoring
        How the held-out reproductions are timed and scored (:class:`genlfd.held_out.Scoring`).

    Returns
    -------
    kind : str
    n_components : int
    anchored : list of str
        The frames the ring model puts at their anchors (:func:`ring_specs`); empty when it was
        not judged.
    direction_estimate : str
        The ring model's (one of :data:`DIRECTION_ESTIMATES`; the first when it was not judged).
    table : list of dict
        Per candidate: ``model``, ``n_components``, ``loo_cost_m`` and ``loo_se_m`` (metres; None
        with an ``error`` when the fit failed), in the order tried; ring rows also ``anchored``
        and ``direction_estimate``.
    """
    from genlfd.orientation import leave_one_out_costs

    paths = np.asarray(paths, float)
    lead_poses = np.asarray(lead_poses, float)
    if len(paths) < 3:
        raise InvalidInput(f"choosing a model leave-one-out needs at least 3 demonstrations, got {len(paths)}")
    kinds, components = list(kinds), [int(k) for k in components]
    if not kinds or any(k not in KINDS for k in kinds) or not components or min(components) < 1:
        raise InvalidInput(f"kinds must be among {KINDS} and components positive, got {kinds} and {components}")

    def judged(kind: str, k: int, anchored: Sequence[str] = (), estimate: str = DIRECTION_ESTIMATES[0]) -> dict:
        try:
            if kind == "tpgmm":
                return _row(kind, k, leave_one_out_costs(paths, lead_poses, specs, k, seed, scoring))
            row = _row(kind, k, ring_leave_one_out_costs(paths, lead_poses, ring_specs(specs, anchored), k, seed,
                                                         scoring=scoring, direction_estimate=estimate))
        except GenlfdError as e:  # e.g. too few samples for K components: that candidate is out
            row = _row(kind, k, None, f"{type(e).__name__}: {e}")
        if kind == "ring":
            row.update(anchored=list(anchored), direction_estimate=estimate)
        return row

    def lower(trial: dict, than: dict) -> bool:
        return trial["loo_cost_m"] is not None and (than["loo_cost_m"] is None or trial["loo_cost_m"] < than["loo_cost_m"])

    table: list = []
    if len(components) > 1:
        table = [judged("tpgmm", k) for k in components]
        k_best = least_error(table)["n_components"]
    else:
        k_best = components[0]
    if len(kinds) == 1:
        return kinds[0], k_best, [], DIRECTION_ESTIMATES[0], table
    plain = next((r for r in table if r["n_components"] == k_best), None)
    if plain is None:
        plain = judged("tpgmm", k_best)
        table.append(plain)
    ring = judged("ring", k_best)
    table.append(ring)
    for s in specs:  # each anchored frame's ring moves to its anchor where that lowers the error
        if s.oriented or tuple(s.anchor) == (0.0, 0.0):
            continue
        trial = judged("ring", k_best, ring["anchored"] + [s.name])
        table.append(trial)
        if lower(trial, ring):
            ring = trial
    for estimate in DIRECTION_ESTIMATES[1:]:  # the same fits, reproduced with the direction so taken
        trial = judged("ring", k_best, ring["anchored"], estimate)
        table.append(trial)
        if lower(trial, ring):
            ring = trial
    best = one_standard_error([plain, ring], lambda r: (KINDS.index(r["model"]),))
    return best["model"], k_best, ring["anchored"], ring["direction_estimate"], table


def still_steps(paths: Sequence[np.ndarray]) -> int:
    """How many steps of the demonstrations (each (T, >= 4): t, x, y, z, ...) do not move: a
    teacher's holds, which a path re-timed at constant speed would not keep."""
    return sum(int((np.linalg.norm(np.diff(np.asarray(p, float)[:, 1:4], axis=0), axis=1) <= 1e-12).sum())
               for p in paths)


def choose_timing(paths: np.ndarray, held_out: dict) -> dict:
    """How the model's path is timed (``genlfd::Timing``): as regressed, or re-timed to constant
    speed (``genlfd::retime_constant_speed``), together with the timing the other choices are
    judged under; the simplest within one standard error of the best on the held-out
    demonstrations.

    A teacher who moves at constant speed spends a share of the time on each part of the path
    that depends on the whole path's length (the original tool densifies every demonstration to
    200 steps of equal length: on thesis cubeinbox3OFOF the grasp is left at sample 48 to 78), so
    demonstrations at equal t are at different points of their way and TP-GMR mixes them. The
    held-out reproductions tell whether timing the regressed shape at constant speed brings it
    closer to the teacher. The other choices (frames, K, model) are judged under each timing
    (:class:`genlfd.held_out.Scoring`), since which frames explain the held-out demonstrations can
    depend on it. Candidates, simplest first: the choices judged as regressed, reproduced as
    regressed, then at constant speed; the choices judged at constant speed, reproduced so (not
    as regressed: choices judged at one timing and reproduced at another won by chance, e.g. on
    the slide task of tests/python/test_model_choice.py). Demonstrations that hold still (a step that does not move, as the workcell's
    teacher does while the gripper closes: :func:`still_steps`) are not judged: re-timed at
    constant speed the path would not stop there, so they keep the regression's timing.

    Parameters
    ----------
    paths : ndarray (M, T, >= 4)
        Columns t, x, y, z (then any).
    held_out : dict
        {the timing the choices were judged under ("as-regressed" at least): per demonstration,
        the held-out reproduction (T, >= 4: t, x, y, z, ...) by the model so chosen, fitted
        without it, as regressed, at its times}.

    Returns
    -------
    dict
        ``value`` (the timing to reproduce with), ``judged`` (the timing whose choices are kept),
        ``by``, ``why`` and, when judged, ``table``: per candidate ``timing``, ``judged``,
        ``loo_cost_m``, ``loo_se_m``, ``folds_m``.
    """
    from genlfd import _genlfd

    timings = tuple(_genlfd.timing.TIMINGS)
    if timings[0] not in held_out or any(t not in timings for t in held_out):
        raise InvalidInput(f"held_out must map timings among {timings}, {timings[0]!r} included, to held-out "
                           f"reproductions; got {sorted(held_out)}")
    for held in held_out.values():
        if len(held) != len(paths) or len(paths) < 2:
            raise InvalidInput(f"choosing the timing needs one held-out reproduction per demonstration (at least 2), "
                               f"got {len(held)} for {len(paths)}")
    still = still_steps(paths)
    if still:
        return {"value": timings[0], "judged": timings[0], "by": "default", "why": f"the demonstrations hold still "
                f"({still} steps), which a path re-timed at constant speed would not"}
    rows = [dict(timing_row(timing, paths, held), judged=judged) for judged, held in held_out.items()
            for timing in (timings if judged == timings[0] else (judged,))]
    best = one_standard_error(rows, lambda r: (timings.index(r["judged"]), timings.index(r["timing"])))
    return {"value": best["timing"], "judged": best["judged"], "by": "leave-one-out", "why": "constant speed only when "
            "the held-out demonstrations are closer to it by more than one standard error; the frames, K and model "
            f"judged {'at constant speed' if best['judged'] != timings[0] else 'as regressed'}", "table": rows}


def timing_row(timing: str, paths: Sequence[np.ndarray], held_out: Sequence[np.ndarray]) -> dict:
    """The held-out judgement (``timing``, ``loo_cost_m``, ``loo_se_m``, ``folds_m``) of
    reproductions ``held_out`` (each (T, >= 4): t, x, y, z, ...) timed as ``timing``."""
    scoring = Scoring(timing)
    folds = np.array([scoring.cost(np.asarray(h, float)[:, 1:], p) for p, h in zip(paths, held_out)])
    return {"timing": timing, "loo_cost_m": float(folds.mean()),
            "loo_se_m": float(folds.std(ddof=1) / np.sqrt(len(folds))), "folds_m": [float(f) for f in folds]}


def choose_group_size(rows: Sequence[dict]) -> dict:
    """The smallest-group choice among ``rows`` (each ``min_group_size``, ``loo_cost_m``,
    ``loo_se_m`` of its best relevant frames): the largest size within one standard error."""
    return one_standard_error(rows, lambda r: -r["min_group_size"])


__all__ = ["COMPONENT_GRID", "GROUP_SIZES", "KINDS", "choose_group_size", "choose_model", "choose_timing",
           "ring_held_out_reproductions", "ring_leave_one_out_costs", "ring_specs", "still_steps", "timing_row"]
