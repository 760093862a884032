"""The parts of a task model that say how its frames are found: :class:`FrameSpec` (one model
frame) and :class:`ImageFrames` (the training images' candidate frames and groups).

The C++ twin of both is ``genlfd::FrameSpec`` / ``genlfd::ImageFrameSet`` (genlfd/task_model.hpp);
these are their Python faces, converted when a :class:`genlfd.TaskModel` hands itself to the core.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from genlfd import _genlfd
from genlfd.errors import ModelFormatError

COLUMNS = ("t", "x", "y", "z", "g")
#: A model that learnt the gripper's yaw also regresses (cos n yaw, sin n yaw): see
#: :attr:`genlfd.TaskModel.yaw_order`.
YAW_COLUMNS = ("yaw_cos", "yaw_sin")
KINDS = ("known", "group", "hand")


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

    def to_core(self):
        """The C++ ``genlfd::FrameSpec``."""
        return _genlfd.vision.FrameSpec(self.name, self.kind, bool(self.oriented), int(self.group),
                                        [float(v) for v in self.anchor])

    @classmethod
    def from_core(cls, core) -> "FrameSpec":
        return cls(core.name, core.kind, bool(core.oriented), int(core.group), tuple(float(v) for v in core.anchor))

    def origin(self, pose) -> tuple:
        """The model frame's (x, y, angle) for a lead pose (x, y metres, angle rad): the anchor
        composed with the lead, and the lead's angle, or 0 for an orientation-less frame."""
        return tuple(float(v) for v in self.to_core().origin([float(v) for v in pose]))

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
        name, kind = get_key(d, "name", str, where), get_key(d, "kind", str, where)
        if kind not in KINDS:
            raise ModelFormatError(f"{where}.kind: expected 'known', 'group' or 'hand', got {kind!r}")
        group = get_key(d, "group", int, where) if kind == "group" else -1
        anchor = d.get("anchor", [0.0, 0.0])  # version 1 files have none: the lead itself
        if not (isinstance(anchor, list) and len(anchor) == 2 and all(_is_number(v) for v in anchor)):
            raise ModelFormatError(f"{where}.anchor: expected 2 numbers (metres), got {anchor!r}")
        return cls(name, kind, bool(get_key(d, "oriented", bool, where)), group, tuple(float(v) for v in anchor))


@dataclass(frozen=True)
class Obstacle:
    """An object the paths keep out of (``genlfd::Obstacle``, genlfd/keep_out.hpp): found in a new
    scene like a model frame, but no frame of the TP-GMM, so it shapes a path only where it stands
    in the way. :func:`genlfd.pipeline.train` finds obstacles among the candidate frames.

    Attributes
    ----------
    frame : FrameSpec
        How it is found (a group of an image model, a name of a known-frame model).
    centre : (float, float)
        The keep-out's centre in the lead frame, metres (the object's centre).
    radius : float
        Metres: the clearance the demonstrations kept from the centre where it was in their way.
    top : float
        World height of the object's top, metres (inf: unknown, as without depth); the keep-out
        acts on path samples below ``top + radius``.
    side : (float, float)
        The world direction from the centre the demonstrations went round on (zero: none learnt,
        the shorter way round).
    """

    frame: FrameSpec
    centre: tuple
    radius: float
    top: float = float("inf")
    side: tuple = (0.0, 0.0)

    def to_core(self):
        """The C++ ``genlfd::Obstacle``."""
        return _genlfd.vision.Obstacle(self.frame.to_core(), _genlfd.keep_out.KeepOut(
            [float(v) for v in self.centre], float(self.radius), float(self.top), [float(v) for v in self.side]))

    @classmethod
    def from_core(cls, core) -> "Obstacle":
        k = core.keep_out
        return cls(FrameSpec.from_core(core.frame), tuple(float(v) for v in k.centre), float(k.radius), float(k.top),
                   tuple(float(v) for v in k.side))

    def to_dict(self) -> dict:
        return {"frame": self.frame.name, "centre_m": [float(v) for v in self.centre], "radius_m": float(self.radius),
                "top_m": float(self.top) if math.isfinite(self.top) else None,
                "side": [float(v) for v in self.side]}


@dataclass
class ImageFrames:
    """What finds the image frames again: the training frames, their groups and the camera.

    Attributes
    ----------
    groups : FrameGroups
        Groups of the training images' candidate frames (``groups.frames`` carries the frames,
        descriptors and camera).
    localiser_options : dict
        Keyword arguments of :class:`genlfd.Localiser` that differ from its defaults.
    rule : str
        Grouping rule used.
    use_depth : bool
        Keypoints were placed at their measured depth (the folder had depth images).
    """

    groups: Any
    localiser_options: dict = field(default_factory=dict)
    rule: str = "tolerance"
    use_depth: bool = False

    def to_core(self):
        """The C++ ``genlfd::ImageFrameSet``."""
        import json

        f = self.groups.frames
        options = _genlfd.vision.LocaliserOptions()
        for k, v in self.localiser_options.items():
            setattr(options, k, v)
        return _genlfd.vision.ImageFrameSet(f.core, self.groups.core, f.planar_poses(), json.dumps(f.camera.to_dict()),
                                            float(f.z), int(f.max_keypoints), bool(self.use_depth), options)

    @classmethod
    def from_core(cls, core) -> "ImageFrames":
        import json

        import numpy as np

        from genlfd.camera import Camera
        from genlfd.frames_from_images import CandidateFrames, FrameGroups

        camera = Camera.from_dict(json.loads(core.camera_json), where="task model image.camera")
        cpp = core.frames
        frames = CandidateFrames(cpp, camera, _genlfd.vision.detector_name(cpp.detector), int(core.max_keypoints),
                                 float(core.z))
        poses = core.poses
        frames.positions = np.stack([np.asarray(poses.x), np.asarray(poses.y)], axis=-1)
        frames.angles = np.asarray(poses.theta)
        groups = FrameGroups(core.groups, frames)
        defaults, given = _genlfd.vision.LocaliserOptions(), core.localiser
        options = {k: getattr(given, k) for k in ("ratio", "max_members_per_group", "inlier_distance_m",
                                                  "inlier_angle_deg", "min_inliers", "use_flann", "seed")
                   if getattr(given, k) != getattr(defaults, k)}
        return cls(groups, options, groups.rule, bool(core.use_depth))


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def get_key(d: dict, key: str, kind: type, where: str):
    """``d[key]`` of type ``kind``, or ModelFormatError naming ``where.key``."""
    if key not in d:
        raise ModelFormatError(f"{where}: missing key {key!r}")
    v = d[key]
    ok = isinstance(v, kind) and not (kind is int and isinstance(v, bool))
    if not ok:
        raise ModelFormatError(f"{where}.{key}: expected {kind.__name__}, got {type(v).__name__}")
    return v


__all__ = ["FrameSpec", "Obstacle", "ImageFrames", "COLUMNS", "YAW_COLUMNS"]
