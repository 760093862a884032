"""Task model files: what ``genlfd train`` writes and ``genlfd reproduce`` reads.

A :class:`TaskModel` is a fitted TP-GMM (or ring TP-GMM) together with how to find each of its
frames in a new scene: ``known`` frames by name (a simulator's object poses) or ``image`` frames
(lead frames of redundant-frame groups, found by a :class:`genlfd.Localiser`; optionally the hand
frame). On disk it is one JSON file (``genlfd-task-model`` version 1, docs/task-model-format.md)
holding the core's own model JSON, plus, for image frames, an NPZ file of the arrays the
localiser needs. Both are written atomically and validated on load.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from genlfd._atomic import atomic_write
from genlfd.errors import InvalidInput, ModelFormatError

FORMAT = "genlfd-task-model"
VERSION = 2
COLUMNS = ("t", "x", "y", "z", "g")
#: A model that learnt the gripper's yaw also regresses (cos n yaw, sin n yaw): see
#: :attr:`TaskModel.yaw_order`.
YAW_COLUMNS = ("yaw_cos", "yaw_sin")
SOURCES = ("known", "image")
KINDS = ("tpgmm", "ring")


@dataclass(frozen=True)
class FrameSpec:
    """How to find one model frame in a new scene, and how the model sees it.

    Attributes
    ----------
    name : str
        ``known``: the frame's name in the scene (e.g. ``"cube"``); ``image``: a label
        (``"g3"`` for group 3, ``"hand"``).
    kind : {"known", "group", "hand"}
    oriented : bool
        Whether the path's position is expressed in the frame's rotation. False: an
        orientation-less frame, seen with world-aligned axes at its anchor.
    group : int
        ``kind == "group"``: the redundant-frame group whose lead this is (-1 otherwise).
    anchor : (float, float)
        Where the model frame's origin sits in the lead frame's local coordinates, metres
        (:func:`genlfd.orientation_free_anchor`; zero for oriented frames). Learnt from the
        demonstrations: the point of the object the path relates to whatever its turn.
    """

    name: str
    kind: str
    oriented: bool = True
    group: int = -1
    anchor: tuple = (0.0, 0.0)

    def to_dict(self) -> dict:
        d = {"name": self.name, "kind": self.kind, "oriented": bool(self.oriented),
             "anchor": [float(v) for v in self.anchor]}
        if self.kind == "group":
            d["group"] = int(self.group)
        return d

    @classmethod
    def from_dict(cls, d: Any, where: str) -> "FrameSpec":
        if not isinstance(d, dict):
            raise ModelFormatError(f"{where}: expected an object, got {type(d).__name__}")
        name, kind = _get(d, "name", str, where), _get(d, "kind", str, where)
        if kind not in ("known", "group", "hand"):
            raise ModelFormatError(f"{where}.kind: expected 'known', 'group' or 'hand', got {kind!r}")
        group = _get(d, "group", int, where) if kind == "group" else -1
        anchor = d.get("anchor", [0.0, 0.0])  # version 1 files have none: the lead itself
        if not (isinstance(anchor, list) and len(anchor) == 2 and all(_is_number(v) for v in anchor)):
            raise ModelFormatError(f"{where}.anchor: expected 2 numbers (metres), got {anchor!r}")
        return cls(name, kind, bool(_get(d, "oriented", bool, where)), group, tuple(float(v) for v in anchor))

    def origin(self, pose) -> tuple:
        """The model frame's (x, y, angle) for a lead pose (x, y metres, angle rad): the anchor
        composed with the lead, and the lead's angle, or 0 for an orientation-less frame."""
        x, y, a = (float(v) for v in pose)
        c, s = np.cos(a), np.sin(a)
        ax, ay = self.anchor
        return (x + c * ax - s * ay, y + s * ax + c * ay, a if self.oriented else 0.0)


@dataclass
class ImageFrames:
    """What finds the image frames again: the training frames, their groups and the camera.

    Attributes
    ----------
    groups : FrameGroups
        Groups of the training images' candidate frames (``groups.frames`` carries the frames,
        descriptors and camera).
    localiser_options : dict
        Keyword arguments of :class:`genlfd.Localiser`.
    rule : str
        Grouping rule used.
    use_depth : bool
        Keypoints were placed at their measured depth (the folder had depth images).
    """

    groups: Any
    localiser_options: dict = field(default_factory=dict)
    rule: str = "tolerance"
    use_depth: bool = False


class TaskModel:
    """A trained task: model + frame specifications (+ image frames).

    Parameters
    ----------
    model : TPGMM or RingTPGMM
        Fitted on paths ``t, x, y, z, g`` with one frame per entry of ``frames``.
    frames : sequence of FrameSpec
    source : {"known", "image"}
    image : ImageFrames, optional
        Required when ``source == "image"``.
    info : dict, optional
        Training summary (JSON-able) kept in the file.
    yaw_order : int, default 0
        0: the model has no yaw. n >= 1: it regresses the gripper's yaw as the unit vector
        (cos n yaw, sin n yaw), expressed in every frame by that frame's angle times n. n is the
        rotational symmetry the demonstrations show (a cube grasped every 90 degrees: n = 4), so
        the wrap-around and the symmetry are both absorbed; a path's yaw is known modulo 2 pi / n.
    """

    def __init__(self, model, frames: Sequence[FrameSpec], source: str, image: Optional[ImageFrames] = None,
                 info: Optional[dict] = None, name: str = "", yaw_order: int = 0):
        if source not in SOURCES:
            raise InvalidInput(f"source must be one of {SOURCES}, got {source!r}")
        if source == "image" and image is None:
            raise InvalidInput("an image task model needs its ImageFrames")
        self.model = model
        self.frames = list(frames)
        self.source = source
        self.image = image
        self.info = dict(info or {})
        self.name = name
        if isinstance(yaw_order, bool) or not isinstance(yaw_order, (int, np.integer)) or yaw_order < 0:
            raise InvalidInput(f"yaw_order must be a non-negative integer, got {yaw_order!r}")
        self.yaw_order = int(yaw_order)
        if int(model.n_frames_) != len(self.frames):
            raise InvalidInput(f"the model has {model.n_frames_} frames but {len(self.frames)} frame specifications")

    @property
    def kind(self) -> str:
        from genlfd.rings import RingTPGMM

        return "ring" if isinstance(self.model, RingTPGMM) else "tpgmm"

    @property
    def frame_names(self) -> list:
        return [f.name for f in self.frames]

    @property
    def columns(self) -> tuple:
        """The model's data columns: t, x, y, z, g, then (yaw_cos, yaw_sin) when it learnt the yaw."""
        return COLUMNS + (YAW_COLUMNS if self.yaw_order else ())

    def task_parameters(self, lead_poses) -> list:
        """The core frames for lead poses (P, 3: x, y metres, angle rad); see :func:`model_frames`."""
        return model_frames(self.frames, self.yaw_order, lead_poses)

    def layout(self):
        """The core DataLayout of :attr:`columns`."""
        return model_layout(self.yaw_order)

    @property
    def relevant_groups(self) -> list:
        """Group ids of the image frames, in model frame order."""
        return [f.group for f in self.frames if f.kind == "group"]

    # --- files -------------------------------------------------------------------------------
    def save(self, path) -> None:
        """Write ``path`` (JSON) and, for image frames, ``path`` with suffix ``.npz``; atomically."""
        path = Path(path)
        if path.is_dir():
            raise InvalidInput(f"{path} is a folder; give a model file name such as {path / 'model.json'}")
        if not path.parent.exists():
            raise InvalidInput(f"cannot write {path}: folder {path.parent} does not exist")
        doc = {"format": FORMAT, "version": VERSION, "name": self.name, "columns": list(self.columns),
               "yaw_order": self.yaw_order,
               "frames": {"source": self.source, "list": [f.to_dict() for f in self.frames]},
               "model": {"kind": self.kind, "json": _core_json(self.model, path.parent)},
               "training": self.info}
        if self.source == "image":
            arrays, meta = _image_arrays(self.image)
            buf = io.BytesIO()
            np.savez_compressed(buf, **arrays)
            data = buf.getvalue()
            npz = _npz_path(path)
            atomic_write(npz, data)
            meta.update(arrays=npz.name, sha256=hashlib.sha256(data).hexdigest())
            doc["image"] = meta
        atomic_write(path, (json.dumps(doc, indent=1, allow_nan=False) + "\n").encode())

    @classmethod
    def load(cls, path) -> "TaskModel":
        """Read a task model; every problem raises ModelFormatError naming the file."""
        path = Path(path)
        if not path.is_file():
            raise InvalidInput(f"model file {path} does not exist (train one with 'genlfd train DIR -o {path}')")
        try:
            doc = json.loads(path.read_text())
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise ModelFormatError(f"{path}: not a JSON task model ({e})") from None
        if not isinstance(doc, dict):
            raise ModelFormatError(f"{path}: top level must be a JSON object")
        fmt = doc.get("format")
        if fmt != FORMAT:
            hint = " (a bare TP-GMM: load it with genlfd.TPGMM.load)" if fmt == "genlfd-tpgmm" else ""
            raise ModelFormatError(f"{path}: format is {fmt!r}, expected {FORMAT!r}{hint}")
        version = doc.get("version")
        if not isinstance(version, int) or isinstance(version, bool) or version < 1:
            raise ModelFormatError(f"{path}: version must be a positive integer, got {version!r}")
        if version > VERSION:
            raise ModelFormatError(f"{path}: version {version} is newer than this genlfd supports ({VERSION}); "
                                   "upgrade genlfd")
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
        try:
            return cls(model, specs, source, image, info if isinstance(info, dict) else {}, str(doc.get("name", "")),
                       yaw_order=yaw_order)
        except InvalidInput as e:
            raise ModelFormatError(f"{path}: {e}") from None

    def localiser(self):
        """A :class:`genlfd.Localiser` for this model's image frames (its relevant groups)."""
        from genlfd.frames_from_images import Localiser

        if self.source != "image":
            raise InvalidInput("this task model uses known frames; it has no localiser")
        return Localiser(self.image.groups, self.relevant_groups, **self.image.localiser_options)

    def __repr__(self) -> str:
        return f"TaskModel({self.kind}, source={self.source!r}, frames={self.frame_names})"


def model_frames(specs: Sequence[FrameSpec], yaw_order: int, lead_poses) -> list:
    """The core frames for lead poses (P, 3: x, y metres, angle rad), one per spec.

    Position axes: the lead's rotation (oriented frames) or the world's (orientation-less, at the
    anchor). Yaw axes, when ``yaw_order`` > 0: the lead's angle times ``yaw_order`` for every
    frame (a grasp turns with its object even where the position does not).
    """
    from genlfd.frame import Frame

    poses = np.asarray(lead_poses, float).reshape(-1, 3)
    if len(poses) != len(specs):
        raise InvalidInput(f"expected {len(specs)} frame poses, got {len(poses)}")
    out = []
    for spec, pose in zip(specs, poses):
        x, y, a = spec.origin(pose)
        if not yaw_order:
            out.append(Frame.planar(x, y, a))
            continue
        A = np.zeros((4, 4))
        A[:2, :2] = _rotation(a)
        A[2:, 2:] = _rotation(yaw_order * pose[2])
        out.append(Frame(A, np.array([x, y, 0.0, 0.0])))
    return out


def model_layout(yaw_order: int):
    """The core DataLayout: (t, x, y, z, g), with (yaw_cos, yaw_sin) spatial too when the yaw is learnt."""
    from genlfd.layout import DataLayout

    if not yaw_order:
        return DataLayout.planar(extra=("z", "g"))
    return DataLayout(names=COLUMNS + YAW_COLUMNS, time="t", spatial=("x", "y") + YAW_COLUMNS)


# --- helpers ---------------------------------------------------------------------------------
def _rotation(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s], [s, c]])


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)


def _get(d: dict, key: str, kind: type, where: str):
    if key not in d:
        raise ModelFormatError(f"{where}: missing key {key!r}")
    v = d[key]
    ok = isinstance(v, kind) and not (kind is int and isinstance(v, bool))
    if not ok:
        raise ModelFormatError(f"{where}.{key}: expected {kind.__name__}, got {type(v).__name__}")
    return v


def _npz_path(path: Path) -> Path:
    return path.with_name(path.stem + ".frames.npz")


def _core_json(model, folder: Path) -> dict:
    """The core's own model JSON (docs/model-format.md) as an object."""
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".core.json")
    os.close(fd)
    try:
        model.save(tmp)
        return json.loads(Path(tmp).read_text())
    finally:
        os.unlink(tmp)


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


def _image_arrays(image: ImageFrames):
    g = image.groups
    f = g.frames
    cpp = f._cpp
    arrays = {
        "keypoint_index": np.asarray(cpp.keypoint_index, np.int32),
        "pixels": f.pixels.astype(np.float64),
        "angles_deg": f.keypoint_angles_deg.astype(np.float64),
        "responses": f.responses.astype(np.float64),
        "descriptors": np.stack([np.asarray(d) for d in f.descriptors]),
        "positions": f.positions.astype(np.float64),
        "angles": f.angles.astype(np.float64),
        "matches_per_image": np.asarray(f.matches_per_image, np.int64),
        "keypoints_per_image": np.asarray(f.keypoints_per_image, np.int64),
        "group_of": g.group_of.astype(np.int32),
        "leads": g.leads.astype(np.int64),
        "member_counts": g.sizes.astype(np.int64),
        "members": np.concatenate(g.members).astype(np.int64) if g.members else np.zeros(0, np.int64),
        "offsets": np.concatenate(g.offsets) if g.offsets else np.zeros((0, 3)),
        "offset_spread_m": np.concatenate(g.offset_spread_m) if g.offset_spread_m else np.zeros(0),
    }
    meta = {"camera": f.camera.to_dict(), "detector": f.detector, "max_keypoints": int(f.max_keypoints),
            "z": float(f.z), "reference": int(cpp.reference), "rule": g.rule, "epsilon": float(g.epsilon),
            "truncated": bool(g.truncated), "n_groups_found": int(g.n_groups_found),
            "use_depth": bool(image.use_depth), "localiser": dict(image.localiser_options)}
    return arrays, meta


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


__all__ = ["TaskModel", "FrameSpec", "ImageFrames", "FORMAT", "VERSION", "COLUMNS", "YAW_COLUMNS", "model_frames", "model_layout"]
