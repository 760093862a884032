"""What every task is made of: its objects and where they may be, a scripted teacher's waypoints,
and a success check on the simulator's truth after an episode.

A task never moves the robot and never steers the model: it samples a scene, says what a person
would have clicked there, and judges what the executor did. Nothing in it says which objects
matter or which frames are orientation-less: the model learns both from the demonstrations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.sim.workcell import ObjectPose, body

# The failure causes of thesis Table 3.4 (and the distractor a model may wrongly rely on).
SCENE_TRIES = 50  # draws of a scene before a task is declared impossible to arrange
FAILURES = ("object_not_found", "distractor_relevant", "wrong_frame", "path_misses_target", "grasp_lost", "collision")


@dataclass(frozen=True)
class Region:
    """Axis-aligned rectangle of the table (metres) an object's centre is drawn from, uniformly."""

    x: tuple[float, float]
    y: tuple[float, float]

    def overlaps(self, other: "Region") -> bool:
        return self.x[0] < other.x[1] and other.x[0] < self.x[1] and self.y[0] < other.y[1] and other.y[0] < self.y[1]


@dataclass(frozen=True)
class ObjectSpec:
    """Where one object goes: a region and a yaw range ``[low, high)`` in radians, or a fixed pose
    (a fixture that stands in the same place in every scene, as a container bolted to the cell),
    or neither: the task places it relative to the others (:meth:`Task.arrange`)."""

    region: Optional[Region] = None
    yaw: tuple[float, float] = (-math.pi, math.pi)
    fixed: Optional[ObjectPose] = None


@dataclass(frozen=True)
class Verdict:
    """How an episode ended: ``failure`` is None on success, else one of :data:`FAILURES`."""

    success: bool
    failure: Optional[str] = None
    detail: str = ""


@dataclass(frozen=True)
class Task:
    """A task of the workcell. Subclasses give the teacher's waypoints and the success check.

    Attributes
    ----------
    name, description : str
    objects : dict of str to ObjectSpec
        The task's objects (keys of :data:`genlfd.sim.workcell.BODIES`) and their ranges.
    distractors : (int, int)
        Every scene also holds between these many textured distractors (inclusive), placed at
        random, that the teacher ignores.
    occlude : str, optional
        In test scenes only, a card covers part (at least a third) of this object's top face,
        over the lead keypoint of the model frame on it (:func:`genlfd.sim.evaluation.occluder`).
    pick_symmetry : float, optional
        The picked object looks the same every this many radians; scores a grasp's yaw against
        the teacher's (None: the task grasps nothing).
    """

    name: str
    description: str
    objects: dict = field(default_factory=dict)
    distractors: tuple = (2, 4)
    occlude: Optional[str] = None
    pick_symmetry: Optional[float] = None

    # ------------------------------------------------------------------------------------------
    # what a scene holds
    @property
    def bodies(self) -> tuple:
        """The task objects the workcell must build (:class:`genlfd.sim.scene.Scene` ``objects``)."""
        return tuple(self.objects)

    def sample(self, rng: np.random.Generator) -> dict[str, ObjectPose]:
        """Draw one scene's object poses (every movable object independently, uniformly over its
        ranges; fixtures where they stand), then its distractors
        (:func:`genlfd.sim.distractors.sample_distractors`)."""
        from genlfd.sim.distractors import sample_distractors

        for _ in range(SCENE_TRIES):  # arrange() returns None when the draw leaves it no room
            poses = {}
            for name, spec in self.objects.items():
                if spec.fixed is not None:
                    poses[name] = spec.fixed
                    continue
                if spec.region is None:  # placed by arrange()
                    continue
                x = rng.uniform(*spec.region.x)
                y = rng.uniform(*spec.region.y)
                yaw = rng.uniform(*spec.yaw) if spec.yaw[1] > spec.yaw[0] else spec.yaw[0]
                poses[name] = ObjectPose(float(x), float(y), float(yaw))
            arranged = self.arrange(poses, rng)
            if arranged is not None:
                break
        else:
            raise InvalidInput(f"task {self.name!r}: no scene could be arranged in {SCENE_TRIES} draws")
        poses = arranged
        if set(poses) != set(self.objects):
            raise InvalidInput(f"task {self.name!r} placed {sorted(poses)}, not its objects {sorted(self.objects)}")
        if self.distractors[1] > 0:
            poses.update(sample_distractors(rng, poses, n=self.distractors, pick=self.path_ends[0],
                                            place=self.path_ends[1]))
        return poses

    def arrange(self, poses: dict, rng: np.random.Generator) -> Optional[dict]:
        """Adjust the independent draw where objects depend on each other (default: unchanged);
        None when this draw leaves no room (the scene is drawn again, from the same generator)."""
        return poses

    def scene_poses(self, seed: int, n: int) -> list[dict[str, ObjectPose]]:
        """``n`` scenes drawn from one seed (scene k is the same whatever n is)."""
        return [self.sample(np.random.default_rng([int(seed), k])) for k in range(n)]

    @property
    def path_ends(self) -> tuple:
        """The objects the path runs between (distractors are put near the line joining them at times)."""
        names = tuple(self.objects)
        return (names[0], names[-1]) if names else (None, None)

    # ------------------------------------------------------------------------------------------
    # the teacher and the judge
    def waypoints(self, poses: dict, grasp_hold: int, drop_hold: int) -> list:
        """The waypoints (:class:`genlfd.sim.waypoints.Waypoint`) a person clicks in this scene."""
        raise NotImplementedError

    def teacher_yaw(self, poses: dict) -> float:
        """The gripper yaw a person chooses, held for the whole motion (radians)."""
        from genlfd.sim.scene import HOME_YAW

        return HOME_YAW

    def judge(self, scene, poses: dict, result) -> Verdict:
        """The episode's outcome from the simulator's truth after ``Executor.execute`` returned
        ``result`` (:class:`genlfd.sim.executor.ExecutionResult`)."""
        raise NotImplementedError

    def path_metrics(self, path: np.ndarray, poses: dict) -> dict:
        """Task-specific distances of a path to its targets (metres), beside the generic ones."""
        return {}


def validate_task(task: Task) -> Task:
    """Check a task's ranges: every region at least 0.20 x 0.20 m (so a fixed path fails most of
    the time), no two regions overlapping, fixtures and regions given by known objects."""
    regions = []
    for name, spec in task.objects.items():
        body(name)
        if spec.region is not None and spec.fixed is not None:
            raise InvalidInput(f"task {task.name!r}: object {name!r} has a region and a fixed pose; give one")
        if spec.region is not None:
            regions.append(spec.region)
    for i, a in enumerate(regions):
        if (a.x[1] - a.x[0]) < 0.2 - 1e-9 or (a.y[1] - a.y[0]) < 0.2 - 1e-9:
            raise InvalidInput(f"task {task.name!r}: every region must be at least 0.20 x 0.20 m")
        for b in regions[i + 1:]:
            if a.overlaps(b):
                raise InvalidInput(f"task {task.name!r}: object regions overlap")
    if task.occlude is not None and task.occlude not in task.objects:
        raise InvalidInput(f"task {task.name!r}: occluded object {task.occlude!r} is not one of its objects")
    return task


def local_pose(scene, name: str, of: str) -> tuple:
    """Where object ``name``'s base is in object ``of``'s frame (x, y, z metres), and its velocity."""
    c = scene.client
    pos, orn = c.getBasePositionAndOrientation(scene.objects[name])
    ref_pos, ref_orn = c.getBasePositionAndOrientation(scene.objects[of])
    inv_pos, inv_orn = c.invertTransform(ref_pos, ref_orn)
    local, _ = c.multiplyTransforms(inv_pos, inv_orn, pos, orn)
    lin, ang = c.getBaseVelocity(scene.objects[name])
    return tuple(float(v) for v in local), float(np.linalg.norm(lin)), float(np.linalg.norm(ang))


__all__ = ["FAILURES", "ObjectSpec", "Region", "Task", "Verdict", "local_pose", "validate_task"]
