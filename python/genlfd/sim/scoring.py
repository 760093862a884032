"""The simulator's truth about a trained model's frames: for scoring an episode and for the
oracle, never for steering the robot.

From the training scenes' true object poses (stored in the demonstration folder) and the leads
the model found in the training images, :class:`FrameTruth` learns which object each model frame
sits on and where on it (the lead's pose in the object's frame, which is rigid there). In a test
scene it then gives each lead's true pose (the object's true pose composed with that offset), the
localisation error of a found lead, and whether a distractor was chosen as relevant.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from genlfd.pose import Pose2
from genlfd.sim.frames import angle_error

RIGID_SPREAD = 0.005  # metres: a lead moves with an object when its offset there varies less
STATIC_SPREAD = 0.002  # metres: a lead that moves less than this across scenes is on the workcell


@dataclass(frozen=True)
class FrameOwner:
    """Where one model frame's lead sits: on a task object (``object`` its name, ``offset`` the
    lead's (dx, dy, dangle) in the object's frame), on the static workcell (``object`` "static",
    ``offset`` its world pose), or on something else that moves (``object`` None: a distractor)."""

    name: str
    object: Optional[str]
    offset: tuple


class FrameTruth:
    """Ground truth of a task model's frames in the simulated workcell.

    Parameters
    ----------
    task : Task
    task_model : TaskModel
    folder : path
        The demonstration folder the model was trained on (its known frames are the truth).
    """

    def __init__(self, task, task_model, folder):
        from genlfd.demos import load_demonstrations

        ds = load_demonstrations(folder)
        tr = ds.select(list(task_model.info.get("training", ds.training)))
        self.task = task
        self.task_model = task_model
        if task_model.source == "image":
            groups = [s.group for s in task_model.frames if s.kind == "group"]
            leads = task_model.image.groups.lead_poses(groups)  # (M, G, 3)
        else:
            leads = np.stack([[tr.known_frames[s.name][m][[0, 1, 3]] for s in task_model.frames]
                              for m in range(len(tr))])
        self.owners = []
        g = 0
        for spec in task_model.frames:
            if spec.kind == "hand":
                self.owners.append(FrameOwner(spec.name, None, (0.0, 0.0, 0.0)))
                continue
            self.owners.append(self._owner(spec.name, leads[:, g], tr.known_frames or {}))
            g += 1
        self.obstacle_owners = []  # the same for the model's obstacles
        for o in task_model.obstacles:
            if o.frame.kind == "group":
                lead = task_model.image.groups.lead_poses([o.frame.group])[:, 0]
            else:
                lead = np.stack([np.asarray(tr.known_frames[o.frame.name][m], float)[[0, 1, 3]] for m in range(len(tr))])
            self.obstacle_owners.append(self._owner(o.frame.name, lead, tr.known_frames or {}))

    def _owner(self, name, lead, known) -> FrameOwner:
        best = None
        for obj in self.task.objects:
            if obj not in known:
                continue
            o = np.asarray(known[obj], float)  # (M, 4) x, y, z, yaw
            local = np.stack([(Pose2(o[m, 0], o[m, 1], o[m, 3]).inverse() * Pose2(*lead[m])).translation
                              for m in range(len(o))])
            spread = float(np.sqrt(((local - local.mean(0)) ** 2).sum(1).mean()))
            # Rigid with several objects (fixtures never move): the one whose centre is nearest.
            rank = (spread >= RIGID_SPREAD, float(np.hypot(*local.mean(0))) if spread < RIGID_SPREAD else spread)
            if best is None or rank < best[0]:
                da = float(np.angle(np.mean(np.exp(1j * (lead[:, 2] - o[:, 3])))))
                best = (rank, obj, (float(local[:, 0].mean()), float(local[:, 1].mean()), da))
        if best is not None and not best[0][0]:
            return FrameOwner(name, best[1], best[2])
        spread = float(np.sqrt(((lead[:, :2] - lead[:, :2].mean(0)) ** 2).sum(1).mean()))
        if spread < STATIC_SPREAD:
            mean = lead.mean(0)
            return FrameOwner(name, "static", (float(mean[0]), float(mean[1]),
                                               float(np.angle(np.mean(np.exp(1j * lead[:, 2]))))))
        return FrameOwner(name, None, (0.0, 0.0, 0.0))

    @property
    def distractor_relevant(self) -> bool:
        """A model frame sits on no task object and not on the workcell (a distractor)."""
        return any(o.object is None for o, s in zip(self.owners, self.task_model.frames) if s.kind != "hand")

    def true_leads(self, scene) -> np.ndarray:
        """True pose (P, 3) of every model frame's lead in the scene (NaN where unknown)."""
        return self._true(self.owners, scene)

    def true_obstacles(self, scene) -> np.ndarray:
        """True pose (K, 3) of every model obstacle's lead in the scene (NaN where unknown: the
        oracle then keeps out of nothing there)."""
        return self._true(self.obstacle_owners, scene)

    @staticmethod
    def _true(owners, scene) -> np.ndarray:
        out = np.full((len(owners), 3), np.nan)
        for p, o in enumerate(owners):
            if o.object == "static":
                out[p] = o.offset
            elif o.object is not None:
                pos, yaw = scene.object_pose(o.object)
                out[p] = (Pose2(pos[0], pos[1], yaw) * Pose2(*o.offset)).vector()
        return out

    def localisation(self, found_poses: np.ndarray, scene) -> list[dict]:
        """Per model frame on an object: position error (m) and yaw error (rad) of its found lead."""
        truth = self.true_leads(scene)
        rows = []
        for p, o in enumerate(self.owners):
            if o.object is None or o.object == "static" or not np.isfinite(truth[p]).all():
                continue
            rows.append({"frame": o.name, "object": o.object,
                         "position_m": float(np.hypot(*(found_poses[p, :2] - truth[p, :2]))),
                         "yaw_rad": float(angle_error(found_poses[p, 2], truth[p, 2]))})
        return rows

    def describe_obstacles(self) -> list:
        """The object each model obstacle sits on ('static', a task object, or 'distractor')."""
        return [o.object or "distractor" for o in self.obstacle_owners]

    def describe(self) -> dict:
        """{frame: object it sits on ('static', a task object, or 'distractor')} for the summary."""
        return {o.name: (o.object or ("hand" if s.kind == "hand" else "distractor"))
                for o, s in zip(self.owners, self.task_model.frames)}


__all__ = ["FrameTruth", "FrameOwner"]
