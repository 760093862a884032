"""Policies: what turns a scene into a :class:`genlfd.pipeline.Plan` for the executor.

:class:`CameraPolicy` is the robot: it sees only a :class:`genlfd.Observation` (RGB, depth, camera)
and plans with an image task model, so nothing of the simulator's truth can steer it.
:class:`LeadPosePolicy` runs the same kind of model on lead poses it is handed: the oracle (poses
from the simulator's truth, to measure what localisation costs) and known-frame models.
:class:`FixedPathPolicy` replays the mean demonstrated path whatever the scene: the baseline a
task-parametrised model must beat.
"""

from __future__ import annotations

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.observation import Observation
from genlfd.pipeline import FoundFrames, Plan, plan, plan_from_leads
from genlfd.task_model import TaskModel


class CameraPolicy:
    """The test-time policy: :meth:`plan` takes an :class:`~genlfd.Observation` and nothing else.

    Parameters
    ----------
    task_model : TaskModel
        Trained with image frames (``genlfd train DIR``).
    """

    def __init__(self, task_model: TaskModel):
        if not isinstance(task_model, TaskModel):
            raise InvalidInput(f"CameraPolicy needs a genlfd TaskModel, got {type(task_model).__name__}")
        if task_model.source != "image":
            raise InvalidInput("CameraPolicy needs a task model that finds its frames in images (--frames image)")
        self.task_model = task_model

    def plan(self, observation: Observation) -> Plan:
        """Find the frames in the observation and regress the path (raises FrameNotFound)."""
        if not isinstance(observation, Observation):
            raise InvalidInput(f"CameraPolicy.plan takes a genlfd.Observation only, got {type(observation).__name__}")
        return plan(self.task_model, observation)


class LeadPosePolicy:
    """A task model run on lead poses it is given, (P, 3) rows x, y, angle in model frame order."""

    def __init__(self, task_model: TaskModel):
        self.task_model = task_model

    def plan(self, lead_poses, obstacles=None) -> Plan:
        """``obstacles``: the model's obstacles' lead poses (K, 3), NaN rows where absent."""
        return plan_from_leads(self.task_model, lead_poses, obstacles)


class FixedPathPolicy:
    """The mean of the demonstrated paths (columns t, x, y, z, g), replayed unchanged; executed at
    the home yaw (a 9 cm opening grasps the cube at any yaw)."""

    def __init__(self, paths):
        arr = np.asarray([np.asarray(p, float)[:, :5] for p in paths])
        if arr.ndim != 3 or arr.shape[2] != 5:
            raise InvalidInput(f"demonstrated paths must be M arrays of shape (T, >= 5), got {arr.shape}")
        self.path_ = arr.mean(axis=0)

    def plan(self) -> Plan:
        return Plan(self.path_.copy(), FoundFrames(np.zeros((0, 3)), np.zeros(0, bool)), None)


__all__ = ["CameraPolicy", "LeadPosePolicy", "FixedPathPolicy"]
