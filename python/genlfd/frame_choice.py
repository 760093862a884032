"""The frames a task model is trained on, from the demonstration images: candidate frames and
their groups (:func:`image_candidates`), the leads of the groups large enough to be found again
(:func:`image_leads`, the smallest group size chosen by :func:`choose_leads`), the hand, and
the relevant frames among them (:func:`relevant_frames`: GENLFD.md section 8, then
:func:`genlfd.orientation.choose_frames` on held-out demonstrations).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb
from typing import Optional

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.fitting import demonstrations
from genlfd.frame_spec import FrameSpec
from genlfd.held_out import AS_REGRESSED, Scoring
from genlfd.orientation import MAX_JOINT_SUBSETS, choose_frames

MAX_LEADS = 25
DEFAULT_RELEVANT = 2  # most relevant frames chosen when n_relevant is not given
# A lone keypoint is fragile in a new image (one missed match loses the object; nothing to infer it
# from): measured on handover, the search picked a singleton that the validation image did not show.
# So groups of two or more are preferred (genlfd.model_choice.GROUP_SIZES), and singletons are used
# when they clearly help on held-out demonstrations or when there is nothing else (the simulated
# workcell's small box yields only singleton groups).


def max_missing(n_images: int) -> int:
    """Training images a candidate frame may be missing from: a quarter of them (rounded down).
    An object at the image's edge, or hidden, in a few demonstrations can then still be an
    obstacle; the relevant frames are chosen among the frames seen in every image."""
    return n_images // 4


def image_candidates(tr, detector: str = "sift", rule: str = "tolerance", keypoints=None):
    """Candidate frames and groups of a training set (frames missing from up to
    :func:`max_missing` images among them); keypoints at their depth when every image has one.
    ``keypoints``: the images' keypoints when already detected (one per image of ``tr``).
    Returns (frames, groups, use_depth, heights): heights (M, n) is each keypoint's world z with
    depth (NaN where not seen), None without."""
    from genlfd.frames_from_images import CandidateFrames

    frames = CandidateFrames.from_images(tr.images, tr.camera, detector, max_missing=max_missing(len(tr)),
                                         keypoints=keypoints)
    use_depth = tr.depth is not None and all(d is not None for d in tr.depth)
    heights = None
    if use_depth:
        heights = np.full(frames.angles.shape, np.nan)
        for m, depth in enumerate(tr.depth):
            s = frames.seen[m]
            kf = tr.camera.keypoint_frames(frames.pixels[m][s], frames.keypoint_angles_deg[m][s], depth_image=depth)
            frames.positions[m][s] = kf[:, :2]
            heights[m][s] = kf[:, 2]
            frames.angles[m][s] = kf[:, 3]
    return frames, frames.group(rule, parallax=not use_depth), use_depth, heights


def hand_frame_poses(tr) -> Optional[np.ndarray]:
    """The hand's pose (x, y metres, angle rad) in each image of the training set ``tr``
    (:func:`genlfd.hands.hand_frames`), (M, 3); None when a hand is missing from one."""
    try:
        from genlfd.hands import hand_frames
    except ImportError:  # a build without genlfd::vision
        return None
    found = hand_frames(tr.images, tr.camera)
    if any(f is None for f in found):
        return None
    return np.array([[f[0], f[1], f[3]] for f in found])


@dataclass
class FrameChoice:
    """The relevant frames of one candidate lead set: their specs and poses (M x (P, 3)), whether
    their orientations were chosen with them, the summary entries, and the held-out (cost, standard
    error) of the choice in metres when it was judged leave-one-out."""

    specs: list
    poses: list
    decided: bool
    info: dict
    score: Optional[tuple] = None


def relevant_frames(paths, all_poses, specs, k, frame_model: str, n_components: int, seed: int,
                     memo: Optional[dict] = None, scoring: Scoring = AS_REGRESSED) -> FrameChoice:
    """The relevant frames among ``specs`` (GENLFD.md 8 and :func:`genlfd.orientation.choose_frames`).

    ``k``: None (one or :data:`DEFAULT_RELEVANT`, leave-one-out), an integer, or "auto" (the
    in-sample search decides). Held-out judgement needs the plain model and >= 3 demonstrations."""
    info: dict = {}
    if k is not None and k != "auto" and k > len(specs):
        raise InvalidInput(f"n_relevant {k} is more than the {len(specs)} candidate frames found "
                           f"({', '.join(s.name for s in specs)}); ask for at most {len(specs)} or 'auto'")
    demos = demonstrations(paths, all_poses, specs)
    decided, score = False, None  # orientations chosen together with the relevant frames
    chosen_k = k is None  # how many frames is chosen too: one or two, leave-one-out
    if chosen_k:
        k = min(DEFAULT_RELEVANT, len(specs))
    if k == "auto" or k < len(specs) or chosen_k:
        pool = None
        joint = frame_model == "tpgmm" and k != "auto" and len(paths) >= 3
        if not (joint and comb(len(specs), k) <= MAX_JOINT_SUBSETS):
            pool = _in_sample_search(demos, specs, k, n_components, seed, info, widen=joint)
            if not joint:
                specs, all_poses = [specs[i] for i in pool], [p[pool] for p in all_poses]
                info["relevant"] = [{"frame": s.name} for s in specs]
        if joint:
            rel, specs, table = choose_frames(np.stack(paths), np.stack(all_poses), specs,
                                              ("at most", k) if chosen_k else k, n_components, seed, candidates=pool,
                                              memo=memo, scoring=scoring)
            all_poses = [p[rel] for p in all_poses]
            info["frame_choice"] = table
            info["relevant"] = [{"frame": s.name} for s in specs]
            decided = True
            names = [s.name for s in specs]
            row = next(r for r in table if r["frames"] == names)
            if np.isfinite(row["loo_cost_m"]):
                score = (row["loo_cost_m"], row["loo_se_m"])
    return FrameChoice(list(specs), list(all_poses), decided, info, score)


def kept_groups(cand, groups, min_group_size: int, complete: bool = True) -> list:
    """The groups of >= ``min_group_size`` members whose leads are candidates, at most
    :data:`MAX_LEADS`, strongest lead first: those seen in every image (``complete``, the
    candidates for the relevant frames) or those that are not (candidates for obstacles only)."""
    keep = [g for g in range(groups.n_groups) if groups.sizes[g] >= min_group_size and groups.complete[g] == complete]
    return sorted(keep, key=lambda g: -cand.mean_responses[groups.leads[g]])[:MAX_LEADS]


def image_leads(cand, groups, min_group_size: int, hand_poses) -> Optional[tuple]:
    """The lead frames (specs, M x (P, 3) poses) of the groups of >= ``min_group_size`` members,
    at most :data:`MAX_LEADS` by response, plus the hand; None when no group is that large."""
    keep = kept_groups(cand, groups, min_group_size)
    if not keep:
        return None
    lead_poses = groups.lead_poses(keep)  # (M, G, 3)
    specs = [FrameSpec(f"g{g}", "group", group=g) for g in keep]
    all_poses = [lead_poses[m] for m in range(lead_poses.shape[0])]
    if hand_poses is not None:
        specs.append(FrameSpec("hand", "hand", oriented=True))
        all_poses = [np.vstack([p, h[None]]) for p, h in zip(all_poses, hand_poses)]
    return specs, all_poses


def choose_leads(cand, groups, hand_poses, requested: Optional[int], judge, folder) -> tuple:
    """The smallest group a lead may come from: ``requested``, or each of
    :data:`genlfd.model_choice.GROUP_SIZES` whose leads differ, judged by the held-out error of the
    relevant frames ``judge(specs, poses)`` chooses among them (one-standard-error rule towards
    larger groups). Returns (the chosen :class:`FrameChoice`, its leads' specs, the choice)."""
    from genlfd.model_choice import GROUP_SIZES, choose_group_size

    sizes = [int(requested)] if requested is not None else list(GROUP_SIZES)
    options = []
    for size in sizes:
        leads = image_leads(cand, groups, size, hand_poses)
        if leads is not None and not (options and [s.name for s in leads[0]] == [s.name for s in options[-1][1]]):
            options.append((size, *leads))
    if not options:
        raise InvalidInput(f"{folder}: no object found in the training images ({cand.n_frames} candidate frames, "
                           f"none in a group of >= {min(sizes)}); are the demonstration images of one scene?")
    rows, judged = [], []
    for size, specs, poses in options:
        try:
            result = judge(specs, poses)
        except InvalidInput as e:  # e.g. fewer leads than --n-relevant asks for: that size is out
            if len(options) == 1:
                raise
            rows.append({"min_group_size": size, "leads": len(specs), "loo_cost_m": None, "loo_se_m": None,
                         "error": str(e)})
            continue
        cost, se = result.score if result.score is not None else (None, None)
        rows.append({"min_group_size": size, "leads": len(specs), "relevant": [s.name for s in result.specs],
                     "loo_cost_m": cost, "loo_se_m": se})
        judged.append((size, specs, result))
        if result.score is None:  # not judged held out (n_relevant "auto" or all leads, < 3 demos): nothing to compare
            break
    if not judged:
        raise InvalidInput(rows[-1]["error"])
    by, why = "option", f"--min-group-size {requested}"
    if requested is None:
        if len(options) == 1:
            by = "default"
            why = (f"every group has at least {options[0][0]} members" if options[0][0] == sizes[0] else
                   f"no group has {sizes[0]} or more members") + ", so the leads are the same either way"
        elif judged[0][2].score is None:
            by, why = "default", "the relevant frames were not judged on held-out demonstrations"
        elif len(judged) == 1:
            by, why = "default", f"only groups of >= {judged[0][0]} give enough leads ({rows[0].get('error', '')})"
        elif all(j[2].score is not None for j in judged):
            best = choose_group_size([r for r in rows if r["loo_cost_m"] is not None])
            by = "leave-one-out"
            why = ("held-out error of the relevant frames chosen among each size's leads; the largest groups "
                   f"within one standard error of the best: {best['min_group_size']}")
            judged = [j for j in judged if j[0] == best["min_group_size"]]
        else:
            by, why = "default", "the relevant frames were not judged on held-out demonstrations"
    size, specs, result = judged[0]
    return result, specs, {"value": int(size), "by": by, "why": why, "table": rows}


def _in_sample_search(demos, specs, k, n_components: int, seed: int, summary: dict, widen: bool) -> list:
    """The relevant-frame search of GENLFD.md section 8 on the training demonstrations. Returns
    its choice, widened by the two next-best frames when the leave-one-out choice follows
    (:func:`genlfd.orientation.choose_frames` then decides among them)."""
    import genlfd
    from genlfd.relevance import RelevantFrameSearch, SubsetReproducer

    full = genlfd.TPGMM(n_components=n_components, random_state=seed).fit(
        demos, genlfd.DataLayout.planar(extra=("z", "g")))
    method = _search_method(len(specs), k, len(demos))
    search = RelevantFrameSearch(n_relevant=k, method=method, random_state=seed).fit(full, demos)
    rep = SubsetReproducer(full, demos)
    rel = sorted(int(i) for i in search.relevant_)
    summary["relevance_method"] = method
    summary["all_frames_cost"] = float(rep.mean_cost(list(range(len(specs)))))
    summary["relevant_search"] = [{"frame": specs[i].name, "policy": float(search.policy_[i]),
                                   "cost_alone": float(rep.mean_cost([i]))} for i in rel]
    summary["relevant_cost"] = float(search.cost_)
    if search.n_relevant_costs_ is not None:
        summary["n_relevant_costs"] = [float(c) for c in search.n_relevant_costs_]
    if not widen:
        return rel
    score = np.asarray(search.policy_, float)
    order = np.argsort(score if method == "exhaustive" else -score, kind="stable")  # exhaustive: a cost
    extra = [int(i) for i in order if int(i) not in rel][:2]
    return sorted(rel + extra) if len(specs) > k else rel


def _search_method(n_frames: int, n_relevant, n_demos: int) -> str:
    """The exact search when it costs no more reproductions than the RL search's budget
    (GENLFD.md section 8: 10 P nbRelev iterations of one reproduction each; the exhaustive search
    reproduces every demonstration for each of C(P, nbRelev) subsets), else RL. With a few leads
    the RL policy barely moves from uniform in its budget, so its choice is a coin toss there."""
    k = 3 if n_relevant == "auto" else int(n_relevant)
    return "exhaustive" if comb(n_frames, k) * n_demos <= 10 * n_frames * k else "rl"


__all__ = ["DEFAULT_RELEVANT", "FrameChoice", "MAX_LEADS", "choose_leads", "hand_frame_poses", "image_candidates",
           "image_leads", "kept_groups", "max_missing", "relevant_frames"]
