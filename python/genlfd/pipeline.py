"""The end-to-end pipeline: demonstration folder -> task model -> paths in new scenes.

Composes the pieces (demonstration folders, candidate frames, groups, hand frames, TP-GMM, ring
TP-GMM, relevant-frame search, localiser); the CLI commands ``genlfd train``, ``reproduce`` and
``validate`` are thin wrappers over :func:`train`, :func:`reproduce` and :func:`validate`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Optional, Sequence, Union

import numpy as np

from genlfd import _genlfd
from genlfd.errors import FrameNotFound, InvalidInput
from genlfd.fitting import demonstrations, fit
from genlfd.frame_choice import choose_leads, hand_frame_poses, image_candidates, relevant_frames
from genlfd.frame_spec import COLUMNS, FrameSpec, ImageFrames
from genlfd.held_out import Scoring
from genlfd.obstacle_choice import find_obstacles, group_candidates, known_candidates, without_detours
from genlfd.orientation import choose_orientations, yaw_order as choose_yaw_order
from genlfd.smoothness import estimate_smoothness
from genlfd.task_model import TaskModel

# K when it is not chosen (fewer than 3 training demonstrations) and while the relevant frames are
# judged; with the ends held (genlfd.fitting): 8-12 all give d_start ~1 mm or less.
DEFAULT_COMPONENTS = 10


@dataclass
class FoundFrames:
    """Frames of one scene in model order.

    Attributes
    ----------
    poses : ndarray (P, 3)
        x, y (metres), angle (radians) of each model frame as the model uses it.
    seen : ndarray (P,) bool
        Found directly (image frames: the lead's own keypoint matched; known frames: True).
    names : list of str
    obstacles : ndarray (K, 3)
        Lead poses of the model's obstacles, a NaN row for one not in the scene.
    """

    poses: np.ndarray
    seen: np.ndarray
    names: list = field(default_factory=list)
    obstacles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    @property
    def inferred(self) -> np.ndarray:
        return ~self.seen


@dataclass
class Plan:
    """What the policy does in one scene.

    Attributes
    ----------
    path : ndarray (T, 5) or (T, 6)
        t, x, y, z (metres), g in [0, 1]; then the gripper yaw (radians) when the model learnt it,
        one representative of the yaw modulo :attr:`yaw_period`.
    found : FoundFrames
        The lead frames found (or given), in model order.
    yaw_period : float or None
        2 pi / yaw_order: every yaw plus a multiple of it grasps the same (None: no yaw learnt).
    """

    path: np.ndarray
    found: "FoundFrames"
    yaw_period: Optional[float] = None


def _path_columns(ds) -> list:
    cols = list(ds.columns)
    return [cols.index(c) for c in COLUMNS]


def _training(ds, folder):
    tr = ds.training_set()
    if len(tr) < 2:
        raise InvalidInput(f"{folder}: needs at least 2 training demonstrations, it lists {len(tr)} "
                           "(task.json 'training')")
    return tr


def train(folder, *, frames: Optional[str] = None, model: Optional[str] = None, n_components: Optional[int] = None,
          n_relevant: Union[int, str, None] = None, seed: int = 0, detector: str = "sift", rule: str = "tolerance",
          hand: Optional[bool] = None, drop_inconsistent: bool = True,
          min_group_size: Optional[int] = None, timing: Optional[str] = None) -> tuple:
    """Train a task model on the training demonstrations of a folder.

    Parameters
    ----------
    folder : path
        A demonstration folder (``genlfd-demos/1`` or ``genlfd-thesis-task/1``).
    frames : {"image", "known"}, optional
        ``image`` (default): frames found in the demonstration images. ``known``: the known frames a
        simulator recorded with the folder.
    model : {"tpgmm", "ring"}, optional
        None (default): chosen leave-one-out (:func:`genlfd.model_choice.choose_model`: the ring
        model only when it beats the plain one by more than one standard error; never when the
        demonstrations carry a gripper yaw, which only the plain model learns).
    n_components : int, optional
        Components K. None (default): chosen leave-one-out on the relevant frames among
        :data:`genlfd.model_choice.COMPONENT_GRID`, the fewest within one standard error of the best.
    n_relevant : int, "auto" or None
        Relevant frames among the leads (section 8). None (default): one or
        :data:`DEFAULT_RELEVANT`, whichever the leave-one-out choice of
        :func:`genlfd.orientation.choose_frames` prefers (the fewest frames within one standard
        error of the best); an integer: exactly that many; "auto": the in-sample search's choice.
    seed : int
        Seeds EM initialisation and the relevant-frame search.
    hand : bool, optional
        Image frames: add the hand frame (default: when a hand is found in every training image).
    min_group_size : int, optional
        Image frames: smallest group whose lead is a candidate for the relevant frames. None
        (default): 2 (a lone keypoint is fragile in a new image), or 1 when the relevant frames
        chosen among all groups beat those among groups of two or more by more than one standard
        error on the held-out demonstrations, or when no group has two members.
    timing : {"as-regressed", "constant-speed"}, optional
        How the reproduced path is timed (``genlfd::Timing``). None (default): chosen leave-one-out
        (:func:`genlfd.model_choice.choose_timing`; constant speed only when it brings the held-out
        demonstrations closer by more than one standard error, never for demonstrations that hold
        still).
    drop_inconsistent : bool, default True
        Image frames: leave out training demonstrations whose image and path disagree
        (:func:`genlfd.check_consistency` over all the folder's demonstrations, needs >= 3).

    Returns
    -------
    task_model : TaskModel
    summary : dict
        JSON-able: frames found, groups, leads, relevant frames and costs, OLF flags, training
        d_total; ``choices``: per automatic setting (``min_group_size``, ``model``,
        ``n_components``) the value, ``by`` ("option", "leave-one-out" or "default") and why.
    """
    from genlfd import metrics
    from genlfd.demos import load_demonstrations

    if model not in (None, "tpgmm", "ring"):
        raise InvalidInput(f"model must be 'tpgmm', 'ring' or None (chosen), got {model!r}")
    if n_components is not None and (isinstance(n_components, bool) or not isinstance(n_components, (int, np.integer))
                                     or n_components < 1):
        raise InvalidInput(f"components must be a positive integer or None (chosen), got {n_components!r}")
    k = n_relevant
    if k is not None and k != "auto" and (isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1):
        raise InvalidInput(f"n_relevant must be a positive integer, 'auto' or None (chosen), got {k!r}")
    if min_group_size is not None and (isinstance(min_group_size, bool) or not isinstance(min_group_size, (int, np.integer))
                                       or min_group_size < 1):
        raise InvalidInput(f"min_group_size must be a positive integer (1 = any group) or None (chosen), "
                           f"got {min_group_size!r}")
    ds = load_demonstrations(folder)
    tr = _training(ds, folder)
    if frames is None:
        frames = "image"
    if frames not in ("known", "image"):
        raise InvalidInput(f"frames must be 'known' or 'image', got {frames!r}")
    detected: dict = {}  # demonstration index -> its image's keypoints, detected once for both uses below

    def keypoints(subset) -> list:
        from genlfd.frames_from_images.candidates import detect_keypoints

        for index, image in zip(subset.indices, subset.images):
            if index not in detected:
                detected[index] = detect_keypoints(image, detector)
        return [detected[index] for index in subset.indices]

    dropped = {}
    if frames == "image" and drop_inconsistent and len(ds) >= 3:
        from genlfd.frames_from_images import CandidateFrames, check_consistency

        every_image = CandidateFrames.from_images(ds.images, ds.camera, detector, keypoints=keypoints(ds)).group()
        report = check_consistency(ds, every_image, detector=detector)
        dropped = {int(i): why for i, why in report.reasons.items() if i in tr.indices}
        if dropped and len(tr) - len(dropped) >= 2:
            tr = ds.select([i for i in tr.indices if i not in dropped])
        else:
            dropped = {}
    cols = _path_columns(tr)
    paths = [np.asarray(p, float)[:, cols] for p in tr.paths]
    _refuse_identical(paths, tr, folder)
    for index, p in zip(tr.indices, paths):  # the held-out judgements measure paths of 3 samples or more
        if len(p) < 3:
            raise InvalidInput(f"{folder}: demonstration {index} has {len(p)} sample{'' if len(p) == 1 else 's'}; "
                               "a demonstrated path needs at least 3 (record it again)")
    summary: dict = {"folder": str(folder), "task": ds.name, "frames": frames, "model": model,
                     "n_components": n_components, "training": list(tr.indices), "seed": int(seed),
                     "dropped_inconsistent": dropped,
                     # 2-D paths drawn on photos: these columns were not taught (genlfd.demos.thesis)
                     "planar_paths": list(ds.metadata.get("planar_paths", []))}
    choices: dict = {}
    # The relevant frames are judged with the plain model unless rings were asked for (GENLFD.md 5-7
    # then decide the orientations), at the default K until K is chosen on the frames kept.
    frame_model = "ring" if model == "ring" else "tpgmm"
    k_frames = DEFAULT_COMPONENTS if n_components is None else int(n_components)

    # Every choice is judged under each timing the model may reproduce with (genlfd.held_out.Scoring):
    # as regressed, and at constant speed unless the teacher held still (then it is never chosen)
    # or a timing was given. The relevant frames a timing is judged with are part of the choice: a
    # fold of thesis cubeinbox3OFOF kept the cube alone as regressed (40.2 mm), and the cube and
    # the tray at constant speed (11.2 mm).
    timings = _timings_to_judge(paths, timing)
    cache: dict = {}  # held-out reproductions by content: a second timing refits only what it judges anew
    memo: dict = {}  # subsets judged leave-one-out, shared by the group sizes' lead sets and the timings
    has_yaw = "yaw" in tr.columns
    image = None
    if frames == "known":
        if tr.known_frames is None:
            raise InvalidInput(f"{folder}: no known frames in this folder; use --frames image")
        known = [FrameSpec(n, "known") for n in tr.known_frames]
        known_poses = [np.array([[tr.known_frames[s.name][m][c] for c in (0, 1, 3)] for s in known])
                       for m in range(len(tr))]
        summary["known_frames"] = [s.name for s in known]
    else:
        cand, groups, use_depth, heights = image_candidates(tr, detector, rule, keypoints(tr))
        hand_poses = hand_frame_poses(tr) if hand is not False else None
        if hand and hand_poses is None:
            raise InvalidInput(f"{folder}: no hand found in every training image, so there is no hand frame")
        summary.update(candidate_frames=int(cand.n_frames), groups=int(groups.n_groups),
                       matches_per_image=list(cand.matches_per_image), depth=bool(use_depth),
                       hand=hand_poses is not None)
        image = ImageFrames(groups, {}, rule, use_depth)

    def settings(scoring: Scoring) -> dict:
        """The group size, relevant frames, orientations, model and K, judged under ``scoring``."""
        out: dict = {"scoring": scoring, "choices": {}, "info": {}}

        def judge(specs, all_poses):
            return relevant_frames(paths, all_poses, specs, k, frame_model, k_frames, seed, memo, scoring)

        if frames == "known":
            chosen = judge(known, known_poses)
        else:
            chosen, leads, out["choices"]["min_group_size"] = choose_leads(cand, groups, hand_poses,
                                                                                 min_group_size, judge, folder)
            out["info"].update(leads=[s.name for s in leads], min_group_size=out["choices"]["min_group_size"]["value"])
        out["info"].update(chosen.info)
        specs, poses = chosen.specs, np.stack(chosen.poses)  # (M, P, 3)
        if model != "ring" and not chosen.decided:  # orientations are the plain model's (a ring model decides its own)
            specs, out["info"]["orientation_choice"] = choose_orientations(np.stack(paths), poses, specs, k_frames,
                                                                           seed, scoring)
        kind, n, specs, model_choices = _choose_model(np.stack(paths), poses, specs, model, n_components, seed,
                                                      has_yaw, scoring)
        out["choices"].update(model_choices)
        estimate = model_choices.get("direction_estimate", {}).get("value")
        out.update(specs=specs, poses=poses, model=kind, n_components=n, direction_estimate=estimate)
        # The held-out reproductions of the model chosen: its timing is judged on them, then its
        # obstacles (:func:`genlfd.obstacle_choice.find_obstacles`).
        out["held"] = _held_out(kind, paths, poses, specs, n, seed, scoring, estimate) if len(tr) >= 3 else None
        return out

    passes = {t: settings(Scoring(t, cache)) for t in timings}
    choices["timing"] = _choose_timing(paths, {t: p["held"] for t, p in passes.items()}, timing)
    chosen_pass = passes[choices["timing"].get("judged", timings[0])]
    choices.update(chosen_pass["choices"])
    summary.update(chosen_pass["info"])
    specs, poses = chosen_pass["specs"], chosen_pass["poses"]
    model, n_components = chosen_pass["model"], chosen_pass["n_components"]
    direction_estimate = chosen_pass["direction_estimate"]
    summary.update(model=model, n_components=int(n_components), choices=choices)
    yaw_order = 0
    if model == "tpgmm" and has_yaw:
        yaw = np.stack([np.asarray(p, float)[:, tr.column("yaw")] for p in tr.paths])
        yaw_order = choose_yaw_order(yaw, poses[:, :, 2])
        summary["yaw_order"] = yaw_order
    model_paths = [_with_yaw(p, y, yaw_order) for p, y in zip(paths, yaw)] if yaw_order else paths
    demos = demonstrations(model_paths, poses, specs, yaw_order)
    fitted = fit(model, demos, n_components, seed, yaw_order, direction_estimate)
    if model == "ring":  # which frames the ring model itself found orientation-less (GENLFD.md 5), and by which test
        summary["olf_flags"] = {s.name: bool(f) for s, f in zip(specs, fitted.olf_flags_)}
        turns = fitted.olf_turns_ or [None] * len(specs)
        summary["olf_tests"] = {s.name: {"thesis_criteria": bool(d["olf"]),
                                         "turns_gain_nats": None if t is None else float(t["gain"])}
                                for s, d, t in zip(specs, fitted.olf_diagnostics_, turns)}
    held = chosen_pass["held"]
    if held is not None and choices["timing"]["value"] != "as-regressed":  # as TaskModel::reproduce times them
        held = [np.column_stack([h[:, 0], _genlfd.timing.retime_constant_speed(np.ascontiguousarray(h[:, 1:]), h[:, 0])])
                for h in held]
    obstacles = []
    if len(tr) >= 3:
        if frames == "known":
            candidates = known_candidates(tr, specs)
        else:
            candidates = group_candidates(cand, groups, heights, specs, choices["min_group_size"]["value"])
        obstacles, summary["obstacle_choice"], detours = find_obstacles(paths, poses, specs, held, candidates)
        if detours:
            # The keep-outs explain the detours, so the model learns the paths without them and
            # the keep-outs alone bend its path, only where an obstacle stands in the way
            # (genlfd::straighten_detour). Fitted without the samples near an obstacle instead,
            # it learnt the straight path from the two beside-demonstrations left there, and
            # wandered (30 workcell scenes: success 0.93 against 0.97).
            data = [_with_yaw(p, y, yaw_order) for p, y in zip(paths, yaw)] if yaw_order else paths
            model_paths, summary["straightened"] = without_detours(data, detours)
            fitted = fit(model, demonstrations(model_paths, poses, specs, yaw_order), n_components, seed, yaw_order,
                         direction_estimate)
    summary["obstacles"] = [o.to_dict() for o in obstacles]
    # How smoothly the teacher moved, from the paths the model learns (t, x, y, z): the reproduction
    # is the most probable path under it and GMR's per-step Gaussians (genlfd/smoothness.hpp).
    smoothness = estimate_smoothness([np.asarray(p, float)[:, :4] for p in model_paths])
    summary["smoothness"] = None if smoothness is None else {
        "noise_sd_m": smoothness.noise_sd, "acceleration_rate_m2_s3": smoothness.acceleration_rate}
    xyz = np.concatenate([p[:, 1:4] for p in paths])
    task_model = TaskModel(fitted, specs, frames, image, name=ds.name, yaw_order=yaw_order,
                           workspace=(xyz.min(axis=0), xyz.max(axis=0)), obstacles=obstacles,
                           timing=choices["timing"]["value"], smoothness=smoothness)
    summary["orientation_less"] = {s.name: not s.oriented for s in specs}
    summary["anchors_m"] = {s.name: [float(v) for v in s.anchor] for s in specs if not s.oriented}
    d = []
    for path, pose in zip(paths, poses):
        d.append(metrics.d_total(regress(task_model, pose)[:, 1:3], path[:, 1:3]))
    summary["training_d_total"] = float(np.mean(d))
    summary["frames_used"] = [s.to_dict() for s in specs]
    task_model.info = {k: v for k, v in summary.items() if k != "frames_used"}
    return task_model, summary


def _held_out(kind: str, paths, poses, specs, n_components: int, seed: int, scoring: Scoring,
              direction_estimate: Optional[str] = None) -> list:
    """Per demonstration, its reproduction (T, >= 4: t, x, y, z, ...) by the model fitted on the
    others, as regressed: the ones ``kind``'s choice judged (a ring model's with
    ``direction_estimate``, None: the default), from ``scoring``'s cache. Positions
    only: frames given by pose (no localiser), and no yaw, whose rotated axes couple into x-y
    through the covariances (held out, 0.09-0.12 m off with the yaw against 0.01-0.07 m without,
    measured on the obstacle task)."""
    from genlfd.model_choice import ring_held_out_reproductions
    from genlfd.orientation import held_out_reproductions

    paths = np.stack(paths)
    if kind == "ring":
        held = ring_held_out_reproductions(paths, poses, specs, n_components, seed, scoring=scoring,
                                           **({} if direction_estimate is None else
                                              {"direction_estimate": direction_estimate}))
    else:
        held = held_out_reproductions(paths, poses, specs, n_components, seed, scoring=scoring)
    return [np.column_stack([p[:, 0], r]) for p, r in zip(paths, held)]


def _timings_to_judge(paths, timing: Optional[str]) -> list:
    """The timings every choice is judged under: the one given, else as regressed and, when no
    demonstration holds still and one can be held out, constant speed (:func:`genlfd.model_choice.choose_timing`)."""
    from genlfd.model_choice import still_steps
    from genlfd.task_model import TIMINGS

    if timing is not None:
        if timing not in TIMINGS:
            raise InvalidInput(f"timing must be one of {TIMINGS} or None (chosen), got {timing!r}")
        return [timing]
    return list(TIMINGS) if len(paths) >= 3 and not still_steps(paths) else [TIMINGS[0]]


def _choose_timing(paths, held_out: dict, timing: Optional[str]) -> dict:
    """:func:`genlfd.model_choice.choose_timing` over ``held_out`` ({timing judged under: the held-out
    reproductions of the model chosen so}) unless ``timing`` is given."""
    from genlfd.model_choice import choose_timing

    if timing is not None:
        return {"value": timing, "judged": timing, "by": "option", "why": f"--timing {timing}"}
    if any(h is None for h in held_out.values()):
        return {"value": "as-regressed", "judged": "as-regressed", "by": "default",
                "why": f"{len(paths)} training demonstrations: too few to hold one out"}
    return choose_timing(np.stack(paths), held_out)


def _refuse_identical(paths, tr, folder) -> None:
    """Demonstrations that repeat one path in one scene teach nothing about how the path depends
    on the scene; a model fitted to them looks perfect and fails everywhere else."""
    first = paths[0]
    same = [i for i, p in zip(tr.indices, paths) if p.shape == first.shape and np.allclose(p, first, rtol=0, atol=1e-9)]
    if len(same) == len(paths):
        raise InvalidInput(f"{folder}: the {len(paths)} training demonstrations {list(tr.indices)} are all the same "
                           "path; record each one in a scene with the objects moved")


def _choose_model(paths: np.ndarray, poses: np.ndarray, specs, model: Optional[str], n_components: Optional[int],
                  seed: int, has_yaw: bool, scoring: Scoring) -> tuple:
    """Plain or ring model and K (:func:`genlfd.model_choice.choose_model`, held-out reproductions
    scored by ``scoring``) for the relevant frames, unless both are given. Returns (model, K, the
    specs the model uses, the choices)."""
    from genlfd.model_choice import COMPONENT_GRID, choose_model, ring_specs

    kinds = [model] if model is not None else (["tpgmm"] if has_yaw else ["tpgmm", "ring"])
    grid = [int(n_components)] if n_components is not None else list(COMPONENT_GRID)
    out = {}
    if model is not None:
        out["model"] = {"value": model, "by": "option", "why": f"--model {model}"}
    elif has_yaw:
        out["model"] = {"value": "tpgmm", "by": "default", "why": "the demonstrations carry a gripper yaw, which only "
                        "the plain TP-GMM learns"}
    if n_components is not None:
        out["n_components"] = {"value": int(n_components), "by": "option", "why": f"--components {n_components}"}
    if len(kinds) == 1 and len(grid) == 1:
        return kinds[0], grid[0], specs, out
    if len(paths) < 3:  # leave-one-out needs two demonstrations to fit on
        why = f"{len(paths)} training demonstrations: none to hold out"
        out.setdefault("model", {"value": "tpgmm", "by": "default", "why": why})
        out.setdefault("n_components", {"value": DEFAULT_COMPONENTS, "by": "default", "why": why})
        kind, k = out["model"]["value"], out["n_components"]["value"]
        return kind, k, ring_specs(specs) if kind == "ring" else specs, out
    kind, k, anchored, estimate, table = choose_model(paths, poses, specs, seed, kinds, grid, scoring)
    if "n_components" not in out:
        out["n_components"] = {"value": int(k), "by": "leave-one-out", "why": "the least held-out error (plain "
                               "TP-GMM; a mean over the path, which does not see the grasp, so no simpler K "
                               "is preferred)", "table":
                               [r for r in table if r["model"] == "tpgmm"]}
    if "model" not in out:
        why = (f"at K={k}, the ring model is chosen only when its held-out error is more than one standard error "
               "below the plain one's")
        if any(r.get("anchored") for r in table):
            why += ("; its rings round the anchor of " + ", ".join(anchored) if anchored else
                    "; its rings round the leads") + " (each anchor tried: the least held-out error)"
        out["model"] = {"value": kind, "by": "leave-one-out", "why": why, "table":
                        [r for r in table if r["n_components"] == k]}
    if kind == "ring":
        out["direction_estimate"] = {"value": estimate, "by": "leave-one-out", "why": (
            "the lower held-out error of the ring model taking the direction in which a path leaves an orientation-less "
            "frame as the demonstrations show it, or chance-corrected (a few teachers can agree on a side by chance)"),
            "table": [r for r in table if r["model"] == "ring" and r["anchored"] == list(anchored)]}
    return kind, int(k), ring_specs(specs, anchored) if kind == "ring" else specs, out


def _with_yaw(path: np.ndarray, yaw, yaw_order: int) -> np.ndarray:
    """The model's data for one path: t, x, y, z, g, then (cos n yaw, sin n yaw)."""
    return np.column_stack([path, np.cos(yaw_order * yaw), np.sin(yaw_order * yaw)])


def regress(task_model: TaskModel, lead_poses, t=None, obstacles=None) -> np.ndarray:
    """TP-GMR path (``genlfd::TaskModel::reproduce``) for the lead poses (P, 3: x, y metres,
    angle rad) of the model's frames: (T, 5: t, x, y, z, g), g clipped to [0, 1], and a 6th
    column, the gripper yaw in (-pi/n, pi/n] radians, when the model learnt it (yaw order n: the
    yaw is known modulo 2 pi / n). ``t``: query times inside the trained range (default its grid).
    ``obstacles``: lead poses (K, 3) of the model's obstacles (NaN rows: not in the scene), which
    the path then keeps out of; None: none looked for."""
    poses = np.ascontiguousarray(np.asarray(lead_poses, float).reshape(-1, 3))
    if obstacles is not None:
        obstacles = np.ascontiguousarray(np.asarray(obstacles, float).reshape(-1, 3))
    located = _genlfd.vision.LocatedFrames(task_model.frame_names, poses, [True] * len(poses), obstacles)
    times = None if t is None else np.asarray(t, float).reshape(-1)
    return np.asarray(task_model.core.reproduce(located, times).values)


def find_frames(task_model: TaskModel, *, image: Optional[np.ndarray] = None, depth: Optional[np.ndarray] = None,
                known: Optional[Mapping[str, Sequence[float]]] = None) -> FoundFrames:
    """The model's frames in one scene: from ``known`` poses {name: (x, y, angle)} or from ``image``
    (``genlfd::TaskModel::locate``: keypoints at ``depth`` when the model was trained with depth).

    Raises
    ------
    FrameNotFound
        An object (a relevant group, the hand) is not visible; a known frame is not given.
    InvalidInput
        A known frame name the model does not use; an image for a known-frame model or the
        reverse; depth for a model that does not use it.
    """
    core = task_model.core
    if task_model.source == "known":
        if known is None:
            raise InvalidInput(f"this model uses known frames {task_model.frame_names}: give each as NAME=x,y,angle")
        if image is not None or depth is not None:
            raise InvalidInput("this model uses known frames; it reads no image or depth")
        found = core.given({str(n): [float(v) for v in pose][:3] for n, pose in known.items()})
    else:
        if image is None:
            raise InvalidInput("this model finds its frames in an image: give the new scene's image")
        if depth is not None and not task_model.image.use_depth:
            raise InvalidInput("this model was trained without depth images, so it places keypoints on the table "
                               "plane; leave the depth out")
        from genlfd.frames_from_images.candidates import check_image

        found = core.locate(check_image(image, "image"), None if depth is None else np.asarray(depth, float))
    return FoundFrames(np.asarray(found.poses).reshape(-1, 3), np.asarray(found.seen, bool), list(found.names),
                       np.asarray(found.obstacles).reshape(-1, 3))


def reproduce(task_model: TaskModel, **kwargs) -> tuple:
    """Find the frames (see :func:`find_frames`) and regress the path; returns (path (T, 5), FoundFrames)."""
    found = find_frames(task_model, **kwargs)
    return regress(task_model, found.poses, obstacles=found.obstacles), found


def plan(task_model: TaskModel, observation) -> Plan:
    """The test-time policy: an :class:`~genlfd.observation.Observation` in, a :class:`Plan` out.

    Only the camera's images and model reach the model (an image task model finds its frames
    there); a known-frame model cannot plan from an observation, since its frames would have to
    come from elsewhere. Raises FrameNotFound naming a missing object.
    """
    from genlfd.observation import Observation

    if not isinstance(observation, Observation):
        raise InvalidInput(f"a policy plans from a genlfd.Observation (RGB, depth, camera) only, got "
                           f"{type(observation).__name__}")
    if task_model.source != "image":
        raise InvalidInput("this task model uses known frames; only an image task model plans from a camera "
                           "observation (train with --frames image)")
    depth = observation.depth if task_model.image.use_depth else None
    path, found = reproduce(task_model, image=observation.bgr, depth=depth)
    return Plan(path, found, yaw_period(task_model))


def plan_from_leads(task_model: TaskModel, lead_poses, obstacles=None) -> Plan:
    """The same model with the lead frames' poses (P, 3) given (known frames, or an oracle), and
    its obstacles' (K, 3; NaN rows: not in the scene; None: none)."""
    poses = np.asarray(lead_poses, float).reshape(-1, 3)
    obs = np.zeros((0, 3)) if obstacles is None else np.asarray(obstacles, float).reshape(-1, 3)
    found = FoundFrames(poses, np.ones(len(poses), bool), task_model.frame_names, obs)
    return Plan(regress(task_model, poses, obstacles=obstacles), found, yaw_period(task_model))


def yaw_period(task_model: TaskModel) -> Optional[float]:
    """2 pi / yaw_order, or None for a model without yaw."""
    return 2 * np.pi / task_model.yaw_order if task_model.yaw_order else None


def validate(folder, task_model: TaskModel) -> dict:
    """Reproduce every validation demonstration of ``folder`` with frames from the model's source.

    Returns a dict with ``rows`` (per demonstration: index, d_total, d_start, d_end in metres, and
    which frames were inferred) and ``mean`` of each distance.
    """
    from genlfd import metrics
    from genlfd.demos import load_demonstrations

    ds = load_demonstrations(folder)
    val = ds.validation_set()
    if len(val) == 0:
        raise InvalidInput(f"{folder}: lists no validation demonstrations (task.json 'validation')")
    cols = _path_columns(val)
    rows = []
    for pos, index in enumerate(val.indices):
        truth = np.asarray(val.paths[pos], float)[:, cols]
        if task_model.source == "known":
            if val.known_frames is None:
                raise InvalidInput(f"{folder}: the model uses known frames but the folder has none")
            known = {n: (val.known_frames[n][pos][0], val.known_frames[n][pos][1], val.known_frames[n][pos][3])
                     for n in task_model.frame_names if n in val.known_frames}
            path, found = reproduce(task_model, known=known)
        else:
            depth = val.depth[pos] if val.depth is not None else None
            try:
                path, found = reproduce(task_model, image=val.images[pos],
                                        depth=depth if task_model.image.use_depth else None)
            except FrameNotFound as e:  # one scene without the object must not hide the others' figures
                rows.append({"demo": int(index), "d_total": None, "d_start": None, "d_end": None,
                             "inferred": [], "not_found": str(e)})
                continue
        if len(path) != len(truth):
            raise InvalidInput(f"{folder}: demonstration {index} has {len(truth)} samples, the model {len(path)}")
        rows.append({"demo": int(index), "d_total": metrics.d_total(path[:, 1:3], truth[:, 1:3]),
                     "d_start": metrics.d_start(path[:, 1:3], truth[:, 1:3]),
                     "d_end": metrics.d_end(path[:, 1:3], truth[:, 1:3]),
                     "inferred": [n for n, i in zip(found.names, found.inferred) if i]})
    done = [r for r in rows if r["d_total"] is not None]
    mean = {k: float(np.mean([r[k] for r in done])) if done else None for k in ("d_total", "d_start", "d_end")}
    return {"folder": str(folder), "task": ds.name, "source": task_model.source, "model": task_model.kind,
            "frames": task_model.frame_names, "rows": rows, "mean": mean,
            "not_found": sum(1 for r in rows if r["d_total"] is None)}


__all__ = ["FoundFrames", "Plan", "train", "reproduce", "regress", "find_frames", "validate", "plan",
           "plan_from_leads", "yaw_period"]
