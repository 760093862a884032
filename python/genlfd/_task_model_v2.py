"""Version 1 and 2 task model files (one JSON plus a ``.frames.npz`` sidecar): read only, so
``genlfd upgrade`` and :meth:`genlfd.TaskModel.load` can turn them into the one-file version 3
(docs/task-model-format.md, "Older versions"). New files are written by the core only.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from genlfd.errors import InvalidInput, ModelFormatError
from genlfd.frame_spec import COLUMNS, YAW_COLUMNS, FrameSpec, ImageFrames, get_key as _get

FORMAT = "genlfd-task-model"
SOURCES = ("known", "image")
KINDS = ("tpgmm", "ring")

LAST_VERSION = 2


def load(path) -> dict:
    """Read a version 1 or 2 task model (JSON + NPZ sidecar): the keyword arguments of
    :class:`genlfd.TaskModel`. Every problem raises ModelFormatError naming the file."""
    path = Path(path)
    if not path.is_file():
        raise InvalidInput(f"model file {path} does not exist (train one with 'genlfd train DIR -o {path}')")
    try:
        doc = json.loads(path.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ModelFormatError(f"{path}: not a JSON task model ({e})") from None
    except RecursionError:
        raise ModelFormatError(f"{path}: nested too deeply to be a task model") from None
    if not isinstance(doc, dict):
        raise ModelFormatError(f"{path}: top level must be a JSON object")
    fmt = doc.get("format")
    if fmt != FORMAT:
        hint = " (a bare TP-GMM: load it with genlfd.TPGMM.load)" if fmt == "genlfd-tpgmm" else ""
        raise ModelFormatError(f"{path}: format is {fmt!r}, expected {FORMAT!r}{hint}")
    version = doc.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise ModelFormatError(f"{path}: version must be a positive integer, got {version!r}")
    if version > LAST_VERSION:
        raise ModelFormatError(f"{path}: a JSON task model of version {version}; JSON versions end at {LAST_VERSION}")
    where = str(path)
    columns = _get(doc, "columns", list, where)
    yaw_order = _get(doc, "yaw_order", int, where) if version >= 2 else 0
    if not 0 <= yaw_order <= 12:
        raise ModelFormatError(f"{where}.yaw_order: expected an integer 0-12, got {yaw_order}")
    expected = list(COLUMNS + (YAW_COLUMNS if yaw_order else ()))
    if columns != expected:
        raise ModelFormatError(f"{where}.columns: expected {expected}, got {columns}")
    frames_doc = _get(doc, "frames", dict, where)
    source = _get(frames_doc, "source", str, where + ".frames")
    if source not in SOURCES:
        raise ModelFormatError(f"{where}.frames.source: expected one of {SOURCES}, got {source!r}")
    specs = [FrameSpec.from_dict(d, f"{where}.frames.list[{i}]")
             for i, d in enumerate(_get(frames_doc, "list", list, where + ".frames"))]
    if not specs:
        raise ModelFormatError(f"{where}.frames.list: empty")
    model_doc = _get(doc, "model", dict, where)
    kind = _get(model_doc, "kind", str, where + ".model")
    if kind not in KINDS:
        raise ModelFormatError(f"{where}.model.kind: expected one of {KINDS}, got {kind!r}")
    model = _load_core(kind, _get(model_doc, "json", dict, where + ".model"), path)
    image = None
    if source == "image":
        image = _load_image(_get(doc, "image", dict, where), path, specs)
    info = doc.get("training", {})
    return dict(model=model, frames=specs, source=source, image=image, info=info if isinstance(info, dict) else {},
                name=str(doc.get("name", "")), yaw_order=yaw_order, yaw_fusion="with-position")  # as reproduced then


def _npz_path(path: Path) -> Path:
    return path.with_name(path.stem + ".frames.npz")


def _load_core(kind: str, doc: dict, path: Path):
    from genlfd.rings import RingTPGMM
    from genlfd.tpgmm import TPGMM

    fd, tmp = tempfile.mkstemp(suffix=".core.json")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(doc, f)
        try:
            return (RingTPGMM if kind == "ring" else TPGMM).load(tmp)
        except ModelFormatError as e:
            raise ModelFormatError(f"{path}: model.json: {str(e).replace(tmp, 'model')}") from None
    finally:
        os.unlink(tmp)


def _load_image(meta: dict, path: Path, specs: Sequence[FrameSpec]) -> ImageFrames:
    from genlfd import _genlfd
    from genlfd.camera import Camera
    from genlfd.frames_from_images import CandidateFrames, FrameGroups

    where = f"{path}.image"
    name = _get(meta, "arrays", str, where)
    npz = path.with_name(name)
    if Path(name).name != name or not npz.is_file():
        raise ModelFormatError(f"{where}.arrays: {npz} is missing (keep it beside {path.name})")
    data = npz.read_bytes()
    if hashlib.sha256(data).hexdigest() != _get(meta, "sha256", str, where):
        raise ModelFormatError(f"{npz}: does not belong to {path.name} (checksum differs); retrain or copy both files")
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            a = {k: z[k] for k in z.files}
    except Exception as e:  # a corrupt NPZ raises zipfile/ValueError
        raise ModelFormatError(f"{npz}: unreadable ({e})") from None
    needed = ("keypoint_index", "pixels", "angles_deg", "responses", "descriptors", "positions", "angles",
              "matches_per_image", "keypoints_per_image", "group_of", "leads", "member_counts", "members",
              "offsets", "offset_spread_m")
    missing = [k for k in needed if k not in a]
    if missing:
        raise ModelFormatError(f"{npz}: missing arrays {missing}")
    camera = Camera.from_dict(_get(meta, "camera", dict, where), where=f"{where}.camera")
    detector = _get(meta, "detector", str, where)
    try:
        M, n = a["keypoint_index"].shape
        if a["pixels"].shape != (M, n, 2) or a["positions"].shape != (M, n, 2) or a["angles"].shape != (M, n):
            raise ValueError("pixels/positions/angles do not match keypoint_index")
        for k in ("pixels", "angles_deg", "responses", "positions", "angles", "offsets", "offset_spread_m"):
            if not np.isfinite(a[k]).all():
                raise ValueError(f"{k} holds non-finite values")
        cpp = _genlfd.vision.restore_candidate_frames(
            a["keypoint_index"].astype(np.int32), [np.ascontiguousarray(p) for p in a["pixels"]], a["angles_deg"],
            a["responses"], [np.ascontiguousarray(d) for d in a["descriptors"]], a["matches_per_image"].tolist(),
            a["keypoints_per_image"].tolist(), _get(meta, "reference", int, where), detector, camera.width,
            camera.height)
        counts = a["member_counts"].astype(int)
        if counts.sum() != len(a["members"]) or len(a["offsets"]) != len(a["members"]):
            raise ValueError("group members and offsets disagree")
        cuts = np.cumsum(counts)[:-1]
        members = [m.astype(int).tolist() for m in np.split(a["members"], cuts)]
        gcpp = _genlfd.vision.restore_frame_groups(
            members, a["leads"].astype(int).tolist(), a["group_of"].astype(np.int32),
            [np.ascontiguousarray(o) for o in np.split(a["offsets"], cuts)],
            [np.ascontiguousarray(s) for s in np.split(a["offset_spread_m"], cuts)],
            _get(meta, "rule", str, where), float(meta.get("epsilon", 0.0)), bool(meta.get("truncated", False)),
            int(meta.get("n_groups_found", len(counts))))
    except (ValueError, TypeError, RuntimeError) as e:
        raise ModelFormatError(f"{npz}: inconsistent image frames ({e})") from None
    frames = CandidateFrames(cpp, camera, detector, int(meta.get("max_keypoints", 0)), float(_get(meta, "z", float, where)))
    frames.positions = a["positions"]
    frames.angles = a["angles"]
    groups = FrameGroups(gcpp, frames)
    for s in specs:
        if s.kind == "group" and not 0 <= s.group < groups.n_groups:
            raise ModelFormatError(f"{path}: frame {s.name!r} names group {s.group}, the file has {groups.n_groups}")
    options = meta.get("localiser", {})
    if not isinstance(options, dict):
        raise ModelFormatError(f"{where}.localiser: expected an object")
    return ImageFrames(groups, options, groups.rule, bool(meta.get("use_depth", False)))
