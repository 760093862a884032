"""Task model files: what ``genlfd train`` writes and ``genlfd reproduce`` reads.

A :class:`TaskModel` is a fitted TP-GMM (or ring TP-GMM) together with how to find each of its
frames in a new scene: ``known`` frames by name (a simulator's object poses) or ``image`` frames
(lead frames of redundant-frame groups, found again in the image; optionally the hand frame).
It is the Python face of the C++ ``genlfd::TaskModel`` (genlfd/task_model.hpp), which does the
localisation, the regression and the file: one file (docs/task-model-format.md, version 3),
replaced by one rename, validated on load, read alike by a C++ controller. Version 1 and 2 files
(JSON plus a ``.frames.npz``) still load, with a warning to run ``genlfd upgrade``.
"""

from __future__ import annotations

import json
import os
import stat
import warnings
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from genlfd import _genlfd
from genlfd.errors import InvalidInput, ModelFormatError
from genlfd.frame_spec import COLUMNS, YAW_COLUMNS, FrameSpec, ImageFrames, Obstacle
from genlfd.smoothness import Smoothness

FORMAT = _genlfd.vision.TASK_MODEL_FORMAT
VERSION = _genlfd.vision.TASK_MODEL_VERSION
SOURCES = ("known", "image")
KINDS = ("tpgmm", "ring")
YAW_FUSIONS = ("apart", "with-position")
TIMINGS = tuple(_genlfd.timing.TIMINGS)  # ("as-regressed", "constant-speed"): genlfd::Timing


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
    workspace : (lo, hi), optional
        The box (world x, y, z metres) the demonstrated paths ran in; a reproduction that leaves
        it by more than its reach margin is refused (``genlfd::Workspace``). ``train`` sets it.
    obstacles : sequence of Obstacle, optional
        Objects every reproduction keeps out of; ``train`` finds them.
    yaw_fusion : {"apart", "with-position"}, default "apart"
        How the yaw is fused over the frames (``genlfd::YawFusion``): apart from the position, or
        in one product with it, as files written before the choice existed reproduce.
    timing : {"as-regressed", "constant-speed"}, default "as-regressed"
        How the regressed path is timed (``genlfd::Timing``): at the regression's times, or
        re-timed to move at constant speed, as the demonstrations' teacher did; ``train`` chooses
        it (:func:`genlfd.model_choice.choose_timing`).
    smoothness : genlfd.Smoothness, optional
        How smoothly the demonstrations moved (:func:`genlfd.estimate_smoothness`); the path is
        then the most probable one under GMR's per-step Gaussians and it
        (:func:`genlfd.smooth_path`). None: GMR's per-step means. ``train`` estimates it.
    """

    def __init__(self, model, frames: Sequence[FrameSpec], source: str, image: Optional[ImageFrames] = None,
                 info: Optional[dict] = None, name: str = "", yaw_order: int = 0, workspace=None,
                 obstacles: Sequence[Obstacle] = (), yaw_fusion: str = "apart", timing: str = "as-regressed",
                 smoothness: Optional[Smoothness] = None):
        if source not in SOURCES:
            raise InvalidInput(f"source must be one of {SOURCES}, got {source!r}")
        if source == "image" and image is None:
            raise InvalidInput("an image task model needs its ImageFrames")
        if isinstance(yaw_order, bool) or not isinstance(yaw_order, (int, np.integer)) or yaw_order < 0:
            raise InvalidInput(f"yaw_order must be a non-negative integer, got {yaw_order!r}")
        if yaw_fusion not in YAW_FUSIONS:
            raise InvalidInput(f"yaw_fusion must be one of {YAW_FUSIONS}, got {yaw_fusion!r}")
        if timing not in TIMINGS:
            raise InvalidInput(f"timing must be one of {TIMINGS}, got {timing!r}")
        if smoothness is not None and not isinstance(smoothness, Smoothness):
            raise InvalidInput(f"smoothness must be a genlfd.Smoothness or None, got {type(smoothness).__name__}")
        if int(model.n_frames_) != len(frames):
            raise InvalidInput(f"the model has {model.n_frames_} frames but {len(frames)} frame specifications")
        self.model = model
        self.frames = list(frames)
        self.source = source
        self.image = image
        self.info = dict(info or {})
        self.name = name
        self.yaw_order = int(yaw_order)
        self.workspace = None if workspace is None else tuple(np.asarray(v, float).reshape(3) for v in workspace)
        self.obstacles = list(obstacles)
        self.yaw_fusion = yaw_fusion
        self.timing = timing
        self.smoothness = smoothness
        self._core = None

    @property
    def core(self):
        """The C++ ``genlfd::TaskModel`` that locates, regresses and writes the file (built once;
        the model, frames and image frames are not changed after training)."""
        if self._core is None:
            self._core = self._build_core()
        return self._core

    def _build_core(self):
        image = self.image.to_core() if self.image is not None else None
        workspace = _genlfd.vision.Workspace(*self.workspace) if self.workspace is not None else None
        return _genlfd.vision.TaskModel(self.model.core_, [f.to_core() for f in self.frames], self.yaw_order, image,
                                        self.name, _info_json(self.info), workspace,
                                        [o.to_core() for o in self.obstacles], self.yaw_fusion, self.timing,
                                        self.smoothness)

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
        """Group ids of the image frames, in model order."""
        return [f.group for f in self.frames if f.kind == "group"]

    # --- files -------------------------------------------------------------------------------
    def save(self, path) -> None:
        """Write the one model file ``path``, replacing it by one rename (nothing half-written)."""
        path = Path(path)
        check_output(path)
        core = self._build_core()  # with the current info
        core.save(os.fspath(path))

    @classmethod
    def load(cls, path) -> "TaskModel":
        """Read a task model; every problem raises ModelFormatError (or InvalidInput for a path
        that is not a file) naming the file. Version 1-2 files load with a warning."""
        path = Path(path)
        try:
            st = path.stat()
        except OSError:
            raise InvalidInput(f"model file {path} does not exist (train one with 'genlfd train DIR -o {path}')") from None
        if not stat.S_ISREG(st.st_mode):
            raise InvalidInput(f"{path} is not a regular file (a folder, FIFO or device); give a model file")
        with open(path, "rb") as f:
            first = f.read(1)
        if first == b"{":
            from genlfd import _task_model_v2

            parts = _task_model_v2.load(path)
            warnings.warn(f"{path} is a version 1-2 task model (JSON + .frames.npz); rewrite it as one file with "
                          f"'genlfd upgrade {path}'", UserWarning, stacklevel=2)
            try:
                return cls(**parts)
            except InvalidInput as e:
                raise ModelFormatError(f"{path}: {e}") from None
        return cls.from_core(_genlfd.vision.TaskModel.load(os.fspath(path)))

    @classmethod
    def from_core(cls, core) -> "TaskModel":
        """A TaskModel over a C++ ``genlfd::TaskModel``."""
        from genlfd.rings import RingTPGMM
        from genlfd.tpgmm import TPGMM

        model = RingTPGMM.from_core(core.model) if core.ring else TPGMM.from_core(core.model)
        image = ImageFrames.from_core(core.image) if core.image is not None else None
        workspace = (core.workspace.lo, core.workspace.hi) if core.workspace is not None else None
        out = cls(model, [FrameSpec.from_core(f) for f in core.frames], "image" if image is not None else "known",
                  image, json.loads(core.info_json), core.name, core.yaw_order, workspace,
                  [Obstacle.from_core(o) for o in core.obstacles], core.yaw_fusion, core.timing, core.smoothness)
        out._core = core
        return out

    def localiser(self):
        """A :class:`genlfd.Localiser` for this model's image frames (its relevant groups), to
        inspect matches; :meth:`core` ``.locate`` is what reproduces."""
        from genlfd.frames_from_images import Localiser

        if self.source != "image":
            raise InvalidInput("this task model uses known frames; it has no localiser")
        return Localiser(self.image.groups, self.relevant_groups, **self.image.localiser_options)

    def __repr__(self) -> str:
        return f"TaskModel({self.kind}, source={self.source!r}, frames={self.frame_names})"


def model_frames(specs: Sequence[FrameSpec], yaw_order: int, lead_poses) -> list:
    """The core frames for lead poses (P, 3: x, y metres, angle rad), one per spec
    (``genlfd::task_parameters``): position axes rotated by the lead (oriented frames) or the
    world's (orientation-less, at the anchor); yaw axes, when ``yaw_order`` > 0, by the lead's
    angle times ``yaw_order`` for every frame."""
    poses = np.ascontiguousarray(np.asarray(lead_poses, float).reshape(-1, 3))
    return _genlfd.vision.task_parameters([s.to_core() for s in specs], int(yaw_order), poses)


def model_layout(yaw_order: int):
    """The core DataLayout: (t, x, y, z, g), with (yaw_cos, yaw_sin) spatial too when the yaw is learnt."""
    return _genlfd.vision.TaskModel.layout(int(yaw_order))


def check_output(path: Path) -> None:
    """Refuse a model output path before any work: a folder, a missing folder, a name too long."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InvalidInput(f"cannot write {path}: folder {parent} does not exist")
    limit = os.pathconf(parent, "PC_NAME_MAX")
    if len(os.fsencode(path.name)) + 24 > limit:  # + the temporary file's suffix (".tmp-" and 20 digits)
        raise InvalidInput(f"cannot write {path}: the file name is {len(path.name)} characters, at most "
                           f"{limit - 24} fit")
    if str(path).endswith(os.sep) or path.is_dir():
        raise InvalidInput(f"{path} is a folder; give a model file name such as {path / 'task.model'}")


def _info_json(info: dict) -> str:
    try:
        return json.dumps(info, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise InvalidInput(f"the training summary is not plain JSON ({e})") from None


__all__ = ["TaskModel", "FrameSpec", "ImageFrames", "FORMAT", "VERSION", "COLUMNS", "YAW_COLUMNS", "model_frames",
           "model_layout", "check_output"]
