"""Redundant-frame groups (GENLFD.md 2) and the task parameters of their leads."""

from __future__ import annotations

from typing import Any, Iterable, Optional

import numpy as np

from genlfd.errors import InvalidInput


class FrameGroups:
    """Groups of frames fixed to one rigid object; the lead represents each.

    Attributes
    ----------
    frames : CandidateFrames
        The frames grouped.
    members : list of ndarray (k_g,) int
        Frame ids of each group, lead first, then by decreasing response.
    leads : ndarray (G,) int
        Lead frame id of each group. Groups are ordered by their lead's response.
    group_of : ndarray (n,) int
        Group of each frame (-1: dropped by the thesis rule's truncation, or a partly seen frame
        on an object that has a complete group).
    offsets : list of ndarray (k_g, 3)
        Each member's pose in its lead's frame: dx, dy (metres), dtheta (radians), averaged
        over the demonstrations.
    offset_spread_m : list of ndarray (k_g,)
        RMS scatter of each member's offset over the demonstrations (metres).
    heights_m : ndarray (n,)
        Each frame's height above the plane relative to its lead, fitted from parallax where a
        group needed it (``genlfd/groups.hpp``); 0 elsewhere.
    rule : str
    epsilon : float
        Thesis rule: the epsilon used.
    truncated : bool
        Thesis rule: more than ``max_leads`` groups remained at ``eps_max``; the strongest were kept.
    n_groups_found : int
        Groups before truncation.
    """

    def __init__(self, cpp: Any, frames):
        self._cpp = cpp
        self.frames = frames
        self.members = [np.asarray(m, dtype=int) for m in cpp.members]
        self.leads = np.asarray(cpp.leads, dtype=int)
        self.group_of = np.asarray(cpp.group_of, dtype=int).reshape(-1)
        self.offsets = [np.asarray(o).reshape(-1, 3) for o in cpp.offsets]
        self.offset_spread_m = [np.asarray(s).reshape(-1) for s in cpp.offset_spread_m]
        heights = np.asarray(cpp.heights_m, float).reshape(-1)  # empty for groups restored from a version 2 file
        self.heights_m = heights if heights.size else np.zeros(self.group_of.size)
        self.rule = "thesis" if str(cpp.rule).endswith("THESIS") else "tolerance"
        self.epsilon = float(cpp.epsilon)
        self.truncated = bool(cpp.truncated)
        self.n_groups_found = int(cpp.n_groups_found)

    @property
    def core(self):
        """The C++ ``genlfd::vision::FrameGroups`` (for the task model and the localiser)."""
        return self._cpp

    @property
    def n_groups(self) -> int:
        return int(self.leads.shape[0])

    @property
    def complete(self) -> np.ndarray:
        """(G,) bool: the group's frames are seen in every image. Groups of partly seen frames
        (``genlfd/groups.hpp``) follow the complete ones; their lead poses are NaN where no member
        is seen."""
        return self.frames.complete[self.leads] if self.n_groups else np.zeros(0, bool)

    @property
    def sizes(self) -> np.ndarray:
        return np.array([len(m) for m in self.members], dtype=int)

    def _groups(self, groups: Optional[Iterable[int]]) -> np.ndarray:
        ids = np.arange(self.n_groups) if groups is None else np.asarray(list(groups), dtype=int)
        if ids.size and (ids.min() < 0 or ids.max() >= self.n_groups):
            raise InvalidInput(f"group ids must be in [0, {self.n_groups}), got {ids.tolist()}")
        return ids

    def lead_poses(self, groups: Optional[Iterable[int]] = None) -> np.ndarray:
        """World poses of the leads, (M, G, 3): x, y (metres), yaw (radians), each the rigid fit of
        its group's members in that image (``fitted_lead_poses`` in ``genlfd/groups.hpp``: the
        frame the localiser finds in a new image, without one keypoint's angle noise)."""
        from genlfd._genlfd import vision as _vision

        ids = self._groups(groups)
        poses = self.frames.planar_poses()
        if not len(ids):
            return np.zeros((self.frames.positions.shape[0], 0, 3))
        return np.stack([np.asarray(_vision.fitted_lead_poses(self._cpp, poses, int(g))) for g in ids], axis=1)

    def express(self, points: Any, group: int) -> np.ndarray:
        """Points of each demonstration in the lead frame of ``group``.

        Parameters
        ----------
        points : array_like, shape (M, 2) or (M, T, 2)
            World x, y (metres), one point or one path per demonstration.

        Returns
        -------
        ndarray of the same shape: coordinates in the lead's frame, metres.
        """
        pts = np.asarray(points, dtype=float)
        M = self.frames.n_images
        if pts.shape[0] != M or pts.shape[-1] != 2 or pts.ndim not in (2, 3):
            raise InvalidInput(f"points must have shape ({M}, 2) or ({M}, T, 2), got {pts.shape}")
        from genlfd.pose import Pose2

        leads = [Pose2(*p).inverse() for p in self.lead_poses([group])[:, 0]]
        local = [lead.transform(np.ascontiguousarray(p.reshape(-1, 2))) for lead, p in zip(leads, pts)]
        return np.stack(local).reshape(pts.shape)

    def task_parameters(self, groups: Optional[Iterable[int]] = None) -> list:
        """The leads as :class:`genlfd.Frame` task parameters: a list (M) of lists (G) of frames."""
        from genlfd.frame import Frame

        poses = self.lead_poses(groups)
        return [[Frame.planar(float(x), float(y), float(a)) for x, y, a in demo] for demo in poses]

    def __repr__(self) -> str:
        extra = f", epsilon={self.epsilon:.2f}, truncated={self.truncated}" if self.rule == "thesis" else ""
        return f"FrameGroups({self.n_groups} groups of {self.frames.n_frames} frames, rule={self.rule!r}{extra})"
