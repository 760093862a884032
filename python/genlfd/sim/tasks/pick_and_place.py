"""Pick an object and put it down in a target: into a container (pick-and-place, sorting), or onto
a human hand (handover).

The teacher clicks four waypoints as a person did in the original tool: pre-grasp above the
object, the grasp (the gripper closes and waits), a midway point, and the drop above the target
(the gripper opens and waits there), with the gripper square to the object.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from genlfd.pose import Pose2
from genlfd.sim.tasks.base import Task, Verdict, local_pose
from genlfd.sim.waypoints import Waypoint
from genlfd.sim.workcell import HAND_PALM, body

# Heights used by the teacher and by the path metrics (metres, TCP = fingertip plane).
# Fingertips 20 mm above the table: the cube is held over its upper 30 mm, and a reproduced path
# whose regressed height dips a centimetre below the demonstrations still clears the table.
# Objects lower than 40 mm are held over their upper half.
GRASP_HEIGHT = 0.020
PRE_GRASP_CLEARANCE = 0.10  # over the object's top face
DROP_CLEARANCE = 0.10  # over a container's rim
MIDWAY_HEIGHT = 0.25
# The half-way point stays this far from the robot's base axis: nearer, the arm cannot reach
# (genlfd.sim.executor.REACH_RADIUS starts at 0.15 m). Sorting's green bin stands beside the
# base, and a board on the far side put the half-way point at 0.149 m (seed 2024, scene 62).
MIDWAY_BASE_CLEARANCE = 0.20
HANDOVER_GAP = 0.015  # the held object's underside over the palm where it is let go
HANDOVER_TOLERANCE = 0.03  # success: released at most this far above the palm, over it
PALM_MARGIN = 0.01  # ... with its centre within the palm's outline grown by this


def grasp_height(name: str) -> float:
    """TCP height at which the teacher grasps object ``name``."""
    return min(GRASP_HEIGHT, body(name).top / 2)


@dataclass(frozen=True)
class PickAndPlace(Task):
    """Pick ``pick`` and put it at rest inside the container ``place``.

    Attributes
    ----------
    pick, place : str
        The picked object and the container (or, for :class:`Handover`, the hand).
    pick_symmetry : float
        The picked object looks the same every this many radians (the cube: 90 degrees, a board:
        180). Only the teacher's grasp and its scoring use it; the model learns its own.
    """

    pick: str = "cube"
    place: str = "box"
    pick_symmetry: float = math.pi / 2

    @property
    def path_ends(self) -> tuple:
        return (self.pick, self.place)

    def drop_point(self, poses: dict) -> tuple:
        """Where the teacher opens the gripper (TCP, world metres)."""
        target = poses[self.place]
        return (target.x, target.y, body(self.place).top + DROP_CLEARANCE)

    def midway(self, poses: dict) -> list:
        """Waypoints between the grasp and the drop (default: one, half-way, at the carrying height,
        moved out to :data:`MIDWAY_BASE_CLEARANCE` from the robot's base where it falls nearer)."""
        a, b = poses[self.pick], poses[self.place]
        mid = np.array([(a.x + b.x) / 2, (a.y + b.y) / 2])
        r = float(np.hypot(*mid))
        if 0 < r < MIDWAY_BASE_CLEARANCE:
            mid *= MIDWAY_BASE_CLEARANCE / r
        return [Waypoint((float(mid[0]), float(mid[1]), MIDWAY_HEIGHT), 1.0)]

    def waypoints(self, poses: dict, grasp_hold: int, drop_hold: int) -> list:
        obj = poses[self.pick]
        pre = (obj.x, obj.y, body(self.pick).top + PRE_GRASP_CLEARANCE)
        grasp = (obj.x, obj.y, grasp_height(self.pick))
        return [Waypoint(pre, 0.0), Waypoint(grasp, 1.0, grasp_hold), *self.midway(poses),
                Waypoint(self.drop_point(poses), 0.0, drop_hold)]

    def teacher_yaw(self, poses: dict) -> float:
        """Square to the picked object, closing across its narrower side, the turn nearest the
        wrist's home (:func:`genlfd.sim.frames.gripper_yaw`). The fingers close along the
        gripper's x axis, which points along the yaw."""
        from genlfd.sim.frames import gripper_yaw

        length, width = body(self.pick).footprint
        across = math.pi / 2 if width < length else 0.0
        return gripper_yaw(poses[self.pick].yaw + across, self.pick_symmetry)

    # ------------------------------------------------------------------------------------------
    def placed(self, scene, poses: dict, result) -> tuple:
        """(done, dropped_off_target): the picked object at rest inside the container."""
        local, v, w = local_pose(scene, self.pick, self.place)
        half = body(self.place).inner
        inside = abs(local[0]) < half and abs(local[1]) < half and 0.0 < local[2] < body(self.place).top
        return inside and v < 0.01 and w < 0.1, self._off_target(poses, result)

    def _off_target(self, poses: dict, result) -> bool:
        """The gripper opened outside the target's outline (from the path it executed)."""
        target = poses[self.place]
        end = result.tcp[-1, :2]
        off = np.abs(Pose2(target.x, target.y, target.yaw).inverse() * end)
        return bool(off.max() > (body(self.place).inner or max(body(self.place).footprint)))

    def judge(self, scene, poses: dict, result) -> Verdict:
        if result.collided:
            hits = ", ".join(f"{k} {v}" for k, v in result.collisions.items() if v)
            return Verdict(False, "collision", f"robot touched: {hits}")
        if not result.held:
            return Verdict(False, "path_misses_target", f"the {self.pick} was never lifted between the fingers")
        if result.lost:
            return Verdict(False, "grasp_lost", f"the {self.pick} left the fingers before the gripper opened")
        done, off_target = self.placed(scene, poses, result)
        if done:
            return Verdict(True)
        if off_target:
            return Verdict(False, "path_misses_target", f"dropped outside the {self.place}")
        return Verdict(False, "grasp_lost", f"released over the {self.place} but it did not come to rest there")

    def path_metrics(self, path: np.ndarray, poses: dict) -> dict:
        """``d_grasp``: where the path closes the gripper to the picked object's centre (x-y);
        ``z_grasp``: its height there; ``d_drop``: the last point to the target's centre (x-y)."""
        from genlfd.sim.waypoints import grasp_index

        g = grasp_index(path)
        pick, place = poses[self.pick], poses[self.place]
        return {"d_grasp": float(np.hypot(path[g, 1] - pick.x, path[g, 2] - pick.y)), "z_grasp": float(path[g, 3]),
                "d_drop": float(np.hypot(path[-1, 1] - place.x, path[-1, 2] - place.y))}


@dataclass(frozen=True)
class Handover(PickAndPlace):
    """Pick ``pick`` and hand it to the human hand ``place`` (an open hand lying palm up): success
    when it is let go at most :data:`HANDOVER_TOLERANCE` above the palm, over it."""

    place: str = "hand"
    pick_symmetry: float = math.pi

    def arrange(self, poses: dict, rng) -> dict:
        """The hand in a posture of its own in every scene: each finger turned by up to 0.2 rad,
        the thumb by up to 0.35 (so no keypoint on its outline stays where it was)."""
        from dataclasses import replace

        turns = tuple(float(v) for v in rng.uniform(-0.2, 0.2, 4)) + (float(rng.uniform(-0.35, 0.35)),)
        return {**poses, self.place: replace(poses[self.place], shape=turns)}

    def drop_point(self, poses: dict) -> tuple:
        hand = poses[self.place]
        below_tcp = grasp_height(self.pick)  # the held object's underside under the fingertips
        return (hand.x, hand.y, HAND_PALM[2] + HANDOVER_GAP + below_tcp)

    def placed(self, scene, poses: dict, result) -> tuple:
        """(released over the palm within the tolerance, let go outside the palm's outline)."""
        if result.release is None:
            return False, True
        hand = poses[self.place]
        local = Pose2(hand.x, hand.y, hand.yaw).inverse() * result.release[:2]
        over = abs(local[0]) <= HAND_PALM[0] / 2 + PALM_MARGIN and abs(local[1]) <= HAND_PALM[1] / 2 + PALM_MARGIN
        underside = result.release[2] - body(self.pick).base_z
        return over and 0.0 <= underside - HAND_PALM[2] <= HANDOVER_TOLERANCE, not over


__all__ = ["DROP_CLEARANCE", "GRASP_HEIGHT", "Handover", "MIDWAY_HEIGHT", "PRE_GRASP_CLEARANCE", "PickAndPlace",
           "grasp_height"]
