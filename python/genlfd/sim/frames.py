"""Frames as the report draws them, and the gripper yaw a person picks.

A :class:`LocatedFrame` is one model frame in one scene, as the model used it: its origin (the
lead composed with its learnt anchor), its axes' angle, whether it is orientation-less, whether
its lead was seen in the image or inferred through its group, and which group it came from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class LocatedFrame:
    """One model frame in one scene.

    Attributes
    ----------
    name : str
        The model's frame label (``g3``, ``hand``, or a known object's name).
    x, y, z : float
        The model frame's origin in world metres (z: the height it is drawn at).
    angle : float
        Its axes' angle, radians (the lead's angle; drawn as a tick on a ring when orientation-less).
    oriented : bool
    seen : bool
        The lead's own keypoint was matched (False: inferred through its redundant group).
    group : int
        The group the lead came from (-1 for known and hand frames).
    lead : (float, float)
        The lead keypoint's own x, y (metres).
    """

    name: str
    x: float
    y: float
    z: float
    angle: float
    oriented: bool = True
    seen: bool = True
    group: int = -1
    lead: tuple = (0.0, 0.0)


def located_frames(task_model, found, observation=None) -> list[LocatedFrame]:
    """The model frames of a plan's found leads (:class:`genlfd.pipeline.FoundFrames`), each at
    the height the observation's depth image shows under its lead (the table without one)."""
    out = []
    for spec, pose, seen in zip(task_model.frames, found.poses, found.seen):
        x, y, _ = spec.origin(pose)
        z = _surface_height(observation, pose[0], pose[1]) if observation is not None else 0.0
        out.append(LocatedFrame(spec.name, float(x), float(y), z, float(pose[2]), bool(spec.oriented),
                                bool(seen), int(spec.group), (float(pose[0]), float(pose[1]))))
    return out


def training_frames(task_model, demos) -> list[list[LocatedFrame]]:
    """Per training demonstration, the model frames training found in its image (for the report);
    empty lists unless the model found its frames in images, all as groups, one image per
    demonstration. ``demos`` as the teacher returns them (dicts, with ``observation`` if kept)."""
    from genlfd.pipeline import FoundFrames

    out = [[] for _ in demos]
    if task_model is None or task_model.source != "image":
        return out
    if not all(s.kind == "group" for s in task_model.frames):
        return out
    groups = [s.group for s in task_model.frames]
    leads = task_model.image.groups.lead_poses(groups)
    for m in range(len(leads) if len(leads) == len(demos) else 0):  # one image per demonstration
        out[m] = located_frames(task_model, FoundFrames(leads[m], np.ones(len(groups), bool)),
                                demos[m].get("observation"))
    return out


def _surface_height(observation, x: float, y: float, guess: float = 0.05) -> float:
    """Height of the surface the camera sees at world (x, y): one fixed-point step from a guess
    (the pixel of (x, y, guess), its depth back to the world), good to a millimetre on flat tops."""
    cam = observation.camera
    if observation.depth is None:
        return 0.0
    px = cam.world_to_pixel(np.array([[x, y, guess]]))
    inside = 0 <= px[0, 0] < cam.width and 0 <= px[0, 1] < cam.height
    if not inside:
        return 0.0
    return float(cam.pixel_to_world(px, cam.sample_depth(observation.depth, px))[0, 2])


def gripper_yaw(angle: float, symmetry: float = math.pi / 2, home: float = -math.pi / 2) -> float:
    """Gripper yaw for an object whose frame angle is ``angle`` and which looks the same every
    ``symmetry`` radians: the equivalent yaw closest to ``home`` (within ± symmetry/2), so the wrist
    never turns far from its home posture."""
    k = np.round((home - angle) / symmetry)
    yaw = angle + k * symmetry
    # Ties go to the lower side, [home - s/2, home + s/2).
    if yaw >= home + symmetry / 2 - 1e-12:
        yaw -= symmetry
    return float(yaw)


def angle_error(a, b, symmetry: float = 2 * math.pi) -> np.ndarray:
    """|a - b| modulo ``symmetry``, folded into [0, symmetry / 2] (radians)."""
    d = np.mod(np.asarray(a, float) - np.asarray(b, float) + symmetry / 2, symmetry) - symmetry / 2
    return np.abs(d)


__all__ = ["LocatedFrame", "located_frames", "training_frames", "gripper_yaw", "angle_error"]
