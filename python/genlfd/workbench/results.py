"""What the page shows after training and after a test: pictures, words and tables built from
the pipeline's summary, the trained model and a trial's outcome."""

from __future__ import annotations

import re
from typing import Optional

import numpy as np

from genlfd.workbench import overlays


def training_pictures(model, summary: dict, ds) -> dict[int, bytes]:
    """One PNG per training demonstration (:func:`overlays.training_picture`), by its number."""
    from genlfd.observation import Observation
    from genlfd.pipeline import FoundFrames, regress
    from genlfd.sim.frames import located_frames

    pictures = {}
    groups = getattr(model.image, "groups", None)
    cand = getattr(groups, "frames", None)
    used = [s.group for s in model.frames if s.kind == "group"]
    leads = groups.lead_poses(used) if groups is not None and used else None
    for m, index in enumerate(summary.get("training", [])):
        pos = ds.indices.index(index)
        image, path = ds.images[pos], np.asarray(ds.paths[pos], float)[:, :5]
        frames, reproduced = [], None
        if leads is not None and len(used) == len(model.frames) and m < len(leads):
            depth = ds.depth[pos]
            obs = None if depth is None else Observation(np.ascontiguousarray(image[:, :, ::-1]), depth, ds.camera)
            frames = located_frames(model, FoundFrames(leads[m], np.ones(len(used), bool)), obs)
            reproduced = regress(model, leads[m])
        pictures[int(index)] = overlays.encode(overlays.training_picture(
            image, ds.camera, keypoints=None if cand is None else cand.pixels[m],
            group_of=None if groups is None else groups.group_of, frames=frames, demonstrated=path,
            reproduced=reproduced))
    return pictures


def training_result(summary: Optional[dict], pictures: dict) -> Optional[dict]:
    if summary is None:
        return None
    from genlfd.workbench.explain import explain_training

    return {"summary": jsonable(summary), "explanation": explain_training(summary), "pictures": sorted(pictures),
            "loo": loo_rows(summary)}


def loo_rows(s: dict) -> list:
    """The leave-one-out errors training weighed, best first."""
    rows = s.get("frame_choice") or s.get("orientation_choice") or []
    return [{"frames": r.get("frames", [f["frame"] for f in s.get("relevant", [])]),
             "orientation_less": r.get("orientation_less", []), "error_mm": round(r["loo_cost_m"] * 1000, 1)}
            for r in sorted(rows, key=lambda r: r["loo_cost_m"]) if "loo_cost_m" in r]


def expected_places(model, message: str) -> list:
    """Where training saw the groups a FrameNotFound message names ("group 3 ..."), on average:
    (frame name, world point) pairs to mark on the picture."""
    groups = getattr(model.image, "groups", None)
    named = {int(g) for g in re.findall(r"\bgroup (\d+)", message)}
    out = []
    for spec in model.frames:
        if spec.kind == "group" and groups is not None and spec.group in named:
            lead = groups.lead_poses([spec.group]).mean(axis=0)[0]
            out.append((spec.name, np.array([lead[0], lead[1], 0.0])))
    return out


def sim_test(model, task, camera, run: dict) -> dict:
    """The page's view of a test in the workcell (:meth:`Workcell.run_test`), in plain words."""
    out = run["outcome"]
    path = None if out.path is None else np.asarray(out.path, float)
    if out.success:
        words = f"Success: the {task.pick} is at rest in the {task.place}."
    elif out.failure == "object_not_found":
        words = f"The robot did not move: {out.detail}"
    else:
        words = f"It did not work ({out.failure.replace('_', ' ')}): {out.detail}."
    expected = expected_places(model, out.detail or "") if out.failure == "object_not_found" else []
    pictures = {"before": overlays.encode(overlays.scene_picture(run["before"].bgr, camera, out.frames or [], path,
                                                                 "frames found and the path planned",
                                                                 expected=expected)),
                "after": overlays.encode(overlays.scene_picture(run["after"].bgr, camera, (), None, words,
                                                                ok=out.success))}
    return {"where": "simulator", "success": bool(out.success), "words": words, "failure": out.failure,
            "path": path, "columns": plan_columns(path), "pictures": pictures, "film": run["film"],
            "frames": [f.name for f in (out.frames or [])]}


def photo_test(model, image: np.ndarray, camera) -> dict:
    """Find the model's frames in a photo and plan the path there; a missing object is named."""
    from genlfd.errors import FrameNotFound
    from genlfd.pipeline import find_frames, regress
    from genlfd.sim.frames import located_frames

    path, frames, expected = None, [], []
    try:
        found = find_frames(model, image=image)
        path = regress(model, found.poses)
        frames = located_frames(model, found)
        words, ok = f"Found {', '.join(found.names)}; the path is drawn over the photo.", True
    except FrameNotFound as error:
        words, ok = f"Not found: {error}", False
        expected = expected_places(model, str(error))
    pictures = {"before": overlays.encode(overlays.scene_picture(image, camera, frames, path, words, ok=ok,
                                                                 expected=expected))}
    return {"where": "photo", "success": ok, "words": words, "failure": None if ok else "object_not_found",
            "path": path, "columns": plan_columns(path), "pictures": pictures, "film": [],
            "frames": [f.name for f in frames]}


def public_test(t: Optional[dict]) -> Optional[dict]:
    """A test result without its arrays and pictures (those have their own addresses)."""
    if t is None:
        return None
    return {k: v for k, v in t.items() if k not in ("path", "pictures", "film")} | {
        "film": len(t["film"]), "pictures": [k for k in ("before", "after") if k in t["pictures"]],
        "has_path": t["path"] is not None}


def plan_columns(path) -> list:
    if path is None:
        return []
    return ["t", "x", "y", "z", "g", "yaw"][: np.asarray(path).shape[1]]


def jsonable(value):
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


__all__ = ["training_pictures", "training_result", "expected_places", "sim_test", "photo_test", "public_test"]
