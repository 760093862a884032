"""The simulated UR5 workcell (PyBullet): scenes, tasks, the scripted teacher, the executor and the evaluation.

The robot's only sensor at test time is the overhead camera: a :class:`~genlfd.sim.policy.CameraPolicy`
plans from a :class:`genlfd.Observation` alone. The simulator's truth scores episodes
(:mod:`genlfd.sim.scoring`) and drives the oracle, never the camera policy.
"""

from genlfd.sim.camera import opengl_to_camera
from genlfd.sim.executor import ExecutionResult, Executor
from genlfd.sim.frames import LocatedFrame, gripper_yaw
from genlfd.sim.policy import CameraPolicy, FixedPathPolicy, LeadPosePolicy
from genlfd.sim.scene import ObjectPose, Scene
from genlfd.sim.tasks import TASKS, Task, get_task
from genlfd.sim.teacher import ScriptedTeacher

__all__ = [
    "CameraPolicy",
    "ExecutionResult",
    "Executor",
    "FixedPathPolicy",
    "LeadPosePolicy",
    "LocatedFrame",
    "ObjectPose",
    "Scene",
    "ScriptedTeacher",
    "TASKS",
    "Task",
    "get_task",
    "gripper_yaw",
    "opengl_to_camera",
]
