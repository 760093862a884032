"""The workcell's tasks, each a small declarative definition: which objects, where they may be, the
teacher's waypoints and the success check (:mod:`genlfd.sim.tasks.base`). Every task is taught,
trained and tested with the same commands and the same generic model; none adds code to the
model, the pipeline or the executor.

The tasks of the thesis (Table 3.4 and chapter 5): ``pick-and-place``, ``sorting``,
``handover``, ``glue-spine``, ``obstacle`` and ``occlusion`` (pick-and-place with a card over
part of the cube in the test scenes).
"""

from __future__ import annotations

import math

from genlfd.errors import InvalidInput
from genlfd.sim.tasks.base import FAILURES, ObjectSpec, Region, Task, Verdict, validate_task
from genlfd.sim.tasks.glue_spine import GlueSpine
from genlfd.sim.tasks.obstacle import AroundObstacles
from genlfd.sim.tasks.pick_and_place import (DROP_CLEARANCE, GRASP_HEIGHT, MIDWAY_HEIGHT, PRE_GRASP_CLEARANCE, Handover,
                                             PickAndPlace)
from genlfd.sim.workcell import ObjectPose

_CUBE_REGION = Region(x=(0.35, 0.55), y=(-0.35, -0.15))
_BOX_REGION = Region(x=(0.35, 0.55), y=(0.15, 0.35))
_PICK_AND_PLACE = {"cube": ObjectSpec(_CUBE_REGION), "box": ObjectSpec(_BOX_REGION)}
# Sorting: the green bin stands behind the camera's view (beside the robot's base), so the path
# reaches it through a fixed frame; the blue one stands in view. Neither moves.
_GREEN_BIN = ObjectPose(-0.10, -0.45, 0.0)
_BLUE_BIN = ObjectPose(0.74, 0.0, 0.0)

TASKS: dict[str, Task] = {
    t.name: validate_task(t)
    for t in (
        PickAndPlace(
            name="pick-and-place",
            description="pick the cube and put it in the open box; positions and yaws of both random",
            objects=_PICK_AND_PLACE,
        ),
        PickAndPlace(
            name="pick-and-place-fixed-yaw",
            description="as pick-and-place, but cube and box keep yaw 0 (only positions vary)",
            objects={"cube": ObjectSpec(_CUBE_REGION, yaw=(0.0, 0.0)), "box": ObjectSpec(_BOX_REGION, yaw=(0.0, 0.0))},
        ),
        PickAndPlace(
            name="occlusion",
            description="pick-and-place; in the test scenes a card covers at least a third of the cube, over "
                        "the keypoint the model found it by (thesis 5.2)",
            objects=_PICK_AND_PLACE, occlude="cube",
        ),
        PickAndPlace(
            name="sorting",
            description="two circuit boards of different sizes at random; put the small one in the green bin, "
                        "which stands outside the camera's view (thesis Table 3.4)",
            objects={"small_board": ObjectSpec(Region(x=(0.35, 0.55), y=(0.08, 0.30))),
                     "large_board": ObjectSpec(Region(x=(0.35, 0.55), y=(-0.30, -0.08))),
                     "blue_bin": ObjectSpec(fixed=_BLUE_BIN), "green_bin": ObjectSpec(fixed=_GREEN_BIN)},
            pick="small_board", place="green_bin", pick_symmetry=math.pi,
        ),
        Handover(
            name="handover",
            description="pick the circuit board and hand it to a human hand lying open, palm up, whose position "
                        "and turn vary (thesis Table 3.4)",
            objects={"small_board": ObjectSpec(Region(x=(0.35, 0.55), y=(-0.35, -0.15))),
                     "hand": ObjectSpec(Region(x=(0.45, 0.65), y=(0.05, 0.28)), yaw=(math.pi - 0.6, math.pi + 0.6))},
            pick="small_board", place="hand",
        ),
        AroundObstacles(
            name="obstacle",
            description="pick-and-place past a tall obstacle that stands in the way half of the time and beside "
                        "the path otherwise (thesis 5.3)",
            objects={**_PICK_AND_PLACE, "obstacle": ObjectSpec()},
        ),
        AroundObstacles(
            name="two-obstacles",
            description="as obstacle, with two obstacles, each in the way or beside at random",
            objects={**_PICK_AND_PLACE, "obstacle": ObjectSpec(), "obstacle2": ObjectSpec()},
            obstacles=("obstacle", "obstacle2"),
        ),
        GlueSpine(
            name="glue-spine",
            description="with the gripper closed as a tool, trace the spine of a book lying in any pose "
                        "(thesis Table 3.4)",
            objects={"book": ObjectSpec(Region(x=(0.38, 0.60), y=(-0.20, 0.20)))},
        ),
    )
}


def get_task(name: str) -> Task:
    """The task called ``name``; an unknown name raises :class:`InvalidInput` listing the known ones."""
    try:
        return TASKS[name]
    except KeyError:
        raise InvalidInput(f"unknown task {name!r}; known tasks: {', '.join(sorted(TASKS))}") from None


__all__ = ["AroundObstacles", "DROP_CLEARANCE", "FAILURES", "GRASP_HEIGHT", "GlueSpine", "Handover", "MIDWAY_HEIGHT", "ObjectSpec",
           "PRE_GRASP_CLEARANCE", "PickAndPlace", "Region", "TASKS", "Task", "Verdict", "get_task"]
