"""Tasks as small declarative definitions: which objects, where they may be, and what success is.

A task never moves the robot; it samples object poses for a scene and checks, from the
simulator's ground truth, whether an episode achieved the goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.sim.scene import BOX_HEIGHT, BOX_INNER, CUBE_SIZE, ObjectPose, Scene


@dataclass(frozen=True)
class Region:
    """Axis-aligned rectangle of the table (metres) an object's centre is drawn from, uniformly."""

    x: tuple[float, float]
    y: tuple[float, float]

    def overlaps(self, other: "Region") -> bool:
        return self.x[0] < other.x[1] and other.x[0] < self.x[1] and self.y[0] < other.y[1] and other.y[0] < self.y[1]


@dataclass(frozen=True)
class ObjectSpec:
    """Where one object goes: a region and a yaw range ``[low, high)`` in radians."""

    region: Region
    yaw: tuple[float, float] = (-math.pi, math.pi)


@dataclass(frozen=True)
class Task:
    """A pick-and-place task: pick ``pick`` and put it at rest inside ``place``.

    Attributes
    ----------
    name : str
    description : str
    objects : dict of str to ObjectSpec
        The scene's objects and their randomisation ranges.
    pick, place : str
        Names of the picked object and of the container.
    pick_symmetry : float
        The picked object looks the same every this many radians (the cube: 90 degrees). Used
        only to score a grasp's yaw against the teacher's; the model learns its own.
    distractors : (int, int)
        Every scene also holds between these many textured distractor objects (inclusive),
        placed at random, that the teacher ignores.

    Nothing here says which objects matter or which frames are orientation-less: the model
    learns both from the demonstrations.
    """

    name: str
    description: str
    objects: dict = field(default_factory=dict)
    pick: str = "cube"
    place: str = "box"
    pick_symmetry: float = math.pi / 2
    distractors: tuple = (2, 4)

    def sample(self, rng: np.random.Generator) -> dict[str, ObjectPose]:
        """Draw one scene's object poses (every object independently, uniformly over its ranges),
        then its distractors (:func:`genlfd.sim.distractors.sample_distractors`)."""
        from genlfd.sim.distractors import sample_distractors

        poses = {}
        for name, spec in self.objects.items():
            x = rng.uniform(*spec.region.x)
            y = rng.uniform(*spec.region.y)
            yaw = rng.uniform(*spec.yaw) if spec.yaw[1] > spec.yaw[0] else spec.yaw[0]
            poses[name] = ObjectPose(float(x), float(y), float(yaw))
        if self.distractors[1] > 0:
            poses.update(sample_distractors(rng, poses, n=self.distractors, pick=self.pick, place=self.place))
        return poses

    def scene_poses(self, seed: int, n: int) -> list[dict[str, ObjectPose]]:
        """``n`` scenes drawn from one seed (scene k is the same whatever n is)."""
        return [self.sample(np.random.default_rng([int(seed), k])) for k in range(n)]

    def cube_in_box(self, scene: Scene) -> dict:
        """Ground truth after an episode: where the picked object is relative to the container.

        Returns a dict with ``inside`` (centre within the inner walls, above the floor, below the
        rim), ``at_rest`` (|v| < 0.01 m/s, |w| < 0.1 rad/s) and ``local`` (centre in the box frame).
        """
        c = scene.client
        cube_pos, cube_orn = c.getBasePositionAndOrientation(scene.objects[self.pick])
        box_pos, box_orn = c.getBasePositionAndOrientation(scene.objects[self.place])
        inv_pos, inv_orn = c.invertTransform(box_pos, box_orn)
        local, _ = c.multiplyTransforms(inv_pos, inv_orn, cube_pos, cube_orn)
        lin, ang = c.getBaseVelocity(scene.objects[self.pick])
        half = BOX_INNER / 2
        inside = abs(local[0]) < half and abs(local[1]) < half and 0.0 < local[2] < BOX_HEIGHT
        at_rest = float(np.linalg.norm(lin)) < 0.01 and float(np.linalg.norm(ang)) < 0.1
        return {"inside": bool(inside), "at_rest": bool(at_rest), "local": tuple(float(v) for v in local)}

    def success(self, scene: Scene) -> bool:
        """True when the picked object is at rest inside the container."""
        state = self.cube_in_box(scene)
        return state["inside"] and state["at_rest"]


def _validate(task: Task) -> Task:
    regions = [spec.region for spec in task.objects.values()]
    for i, a in enumerate(regions):
        if (a.x[1] - a.x[0]) < 0.2 - 1e-9 or (a.y[1] - a.y[0]) < 0.2 - 1e-9:
            raise InvalidInput(f"task {task.name!r}: every region must be at least 0.20 x 0.20 m")
        for b in regions[i + 1 :]:
            if a.overlaps(b):
                raise InvalidInput(f"task {task.name!r}: object regions overlap")
    return task


_CUBE_REGION = Region(x=(0.35, 0.55), y=(-0.35, -0.15))
_BOX_REGION = Region(x=(0.35, 0.55), y=(0.15, 0.35))

TASKS: dict[str, Task] = {
    t.name: _validate(t)
    for t in (
        Task(
            name="pick-and-place",
            description="pick the cube and put it in the open box; positions and yaws of both random",
            objects={"cube": ObjectSpec(_CUBE_REGION), "box": ObjectSpec(_BOX_REGION)},
        ),
        Task(
            name="pick-and-place-fixed-yaw",
            description="as pick-and-place, but cube and box keep yaw 0 (only positions vary)",
            objects={"cube": ObjectSpec(_CUBE_REGION, yaw=(0.0, 0.0)), "box": ObjectSpec(_BOX_REGION, yaw=(0.0, 0.0))},
        ),
    )
}


def get_task(name: str) -> Task:
    """The task called ``name``; an unknown name raises :class:`InvalidInput` listing the known ones."""
    try:
        return TASKS[name]
    except KeyError:
        raise InvalidInput(f"unknown task {name!r}; known tasks: {', '.join(sorted(TASKS))}") from None


# Heights used by the teacher and by the path metrics (metres, TCP = fingertip plane).
# Fingertips 20 mm above the table: the cube is held over its upper 30 mm, and a reproduced path
# whose regressed height dips a centimetre below the demonstrations still clears the table.
GRASP_HEIGHT = 0.020
PRE_GRASP_CLEARANCE = 0.10  # over the cube's top face
DROP_CLEARANCE = 0.10  # over the box rim
MIDWAY_HEIGHT = 0.25
assert GRASP_HEIGHT < CUBE_SIZE
