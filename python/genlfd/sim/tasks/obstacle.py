"""Pick-and-place with obstacles (thesis section 5.3): tall blocks that stand at times in the way
between the picked object and the container, and at times beside it.

The teacher goes round an obstacle in the way at :data:`SAFE_DISTANCE` from its centre and
ignores one beside the path. Nothing declares which object is the obstacle: the model must learn
from the demonstrations that the path keeps its distance from it, and only when it is in the way.
Success: placed, and nothing (the robot or the object it carries) touched an obstacle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from genlfd.sim.tasks.base import Verdict
from genlfd.sim.tasks.pick_and_place import MIDWAY_HEIGHT, PickAndPlace
from genlfd.sim.waypoints import Waypoint
from genlfd.sim.workcell import OBSTACLE, ObjectPose

# Centre to carried-object distance the teacher keeps: the obstacle's half diagonal (42 mm), the
# held cube's half diagonal or the closed fingers' reach (35 mm), and 53 mm to spare for the fingers' width
# and the lag of the arm (measured: 110 mm touched in 1 of 20 replays).
SAFE_DISTANCE = 0.13
IN_WAY_PROBABILITY = 0.5
BESIDE_OFFSET = (0.17, 0.22)  # an obstacle beside the path stands this far from the straight line,
# on the side away from the robot's base
CLEAR_OF_ENDS = 0.18  # and at least this far from the picked object's and the container's centres
OBSTACLE_SPACING = 0.12  # between two obstacles' centres
_TRIES = 200


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Distance from point p to segment a-b and the position along it (0 at a, 1 at b)."""
    d = b - a
    s = float(np.clip((p - a) @ d / (d @ d), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + s * d))), s


@dataclass(frozen=True)
class AroundObstacles(PickAndPlace):
    """Pick-and-place past the obstacles ``obstacles``, each in the way or beside at random."""

    obstacles: tuple = ("obstacle",)

    def arrange(self, poses: dict, rng: np.random.Generator) -> dict:
        """Put every obstacle on the straight line between the objects (in the way, probability
        :data:`IN_WAY_PROBABILITY`) or beside it on the side away from the robot, clear of both
        ends and of each other."""
        a, b, u, n, away = self._line(poses)
        out = dict(poses)
        placed = []
        for name in self.obstacles:
            in_way = rng.random() < IN_WAY_PROBABILITY
            for attempt in range(_TRIES):
                if attempt == _TRIES // 2:
                    in_way = not in_way  # a short line holds one obstacle in the way at most
                on = a + rng.uniform(0.2, 0.8) * (b - a)
                off = rng.uniform(-0.02, 0.02) if in_way else away * rng.uniform(*BESIDE_OFFSET)
                p = on + off * n
                if (np.linalg.norm(p - a) >= CLEAR_OF_ENDS and np.linalg.norm(p - b) >= CLEAR_OF_ENDS
                        and all(np.linalg.norm(p - q) >= OBSTACLE_SPACING for q in placed)):
                    break
            else:
                return None  # no room between these objects: Task.sample draws the scene again
            placed.append(p)
            out[name] = ObjectPose(float(p[0]), float(p[1]), float(rng.uniform(-np.pi, np.pi)))
        return out

    def _line(self, poses: dict) -> tuple:
        """The straight line's ends a, b, its direction u, its normal n and the sign of n that
        points away from the robot's base (+1 or -1)."""
        a = np.array([poses[self.pick].x, poses[self.pick].y])
        b = np.array([poses[self.place].x, poses[self.place].y])
        u = (b - a) / np.linalg.norm(b - a)
        n = np.array([-u[1], u[0]])
        mid = (a + b) / 2
        return a, b, u, n, (1.0 if n @ mid > 0 else -1.0)

    def in_the_way(self, poses: dict) -> list:
        """The obstacles closer than :data:`SAFE_DISTANCE` to the straight pick-to-place line."""
        a, b, *_ = self._line(poses)
        return [name for name in self.obstacles
                if _segment_distance(np.array([poses[name].x, poses[name].y]), a, b)[0] < SAFE_DISTANCE]

    def midway(self, poses: dict) -> list:
        """Half-way at the carrying height; with obstacles in the way, round all of them at once on
        the robot's side of the line (obstacles beside the path stand on the other), through two
        points :data:`SAFE_DISTANCE` off the nearest one's outline."""
        ways = self.in_the_way(poses)
        if not ways:
            return super().midway(poses)
        a, b, u, n, away = self._line(poses)
        side = -away
        centres = np.array([[poses[name].x, poses[name].y] for name in ways]) - a
        along, across = centres @ u, centres @ n
        offset = float(np.max(side * across)) + SAFE_DISTANCE
        first = a + (along.min() - 0.7 * SAFE_DISTANCE) * u + side * offset * n
        last = a + (along.max() + 0.7 * SAFE_DISTANCE) * u + side * offset * n
        return [Waypoint((float(q[0]), float(q[1]), MIDWAY_HEIGHT), 1.0) for q in (first, last)]

    def judge(self, scene, poses: dict, result) -> Verdict:
        return super().judge(scene, poses, result)  # an obstacle is a fixture: any contact is a collision

    def path_metrics(self, path: np.ndarray, poses: dict) -> dict:
        """Beside pick-and-place's: ``clearance_min``, the least x-y distance from the path to an
        obstacle's outline while the path is below its top plus the hand's height (metres), and
        ``length_ratio``, the x-y length of the path over the teacher's path in the same scene
        without obstacles; that ratio again as ``length_ratio_beside`` in the scenes with no
        obstacle in the way (NaN in the others, so the mean is over those scenes) and
        ``length_ratio_in_way`` in the rest, and ``extra_turns_beside``, the path's turns sharper
        than 0.5 rad (between steps of 1 mm or more) less the obstacle-free teacher's, in the scenes
        with none in the way (the issue's "as smooth and short as without it")."""
        from genlfd import metrics
        from genlfd.sim.waypoints import interpolate

        out = super().path_metrics(path, poses)
        low = path[:, 3] < OBSTACLE[2] + 0.1
        clear = []
        for name in self.obstacles:
            o = poses[name]
            local = path[low, 1:3] - (o.x, o.y)
            c, s = np.cos(o.yaw), np.sin(o.yaw)
            lx, ly = np.abs(local @ np.array([c, s])), np.abs(local @ np.array([-s, c]))
            gap = np.hypot(np.maximum(lx - OBSTACLE[0] / 2, 0), np.maximum(ly - OBSTACLE[1] / 2, 0))
            clear.append(float(gap.min()) if len(gap) else float("inf"))
        free = interpolate(PickAndPlace.waypoints(self.without_obstacles(), poses, 10, 12))
        out["clearance_min"] = min(clear)
        ratio = metrics.path_length(path[:, 1:3]) / metrics.path_length(free[:, 1:3])
        beside = not self.in_the_way(poses)
        out["length_ratio"] = ratio
        out["length_ratio_beside"] = ratio if beside else float("nan")
        out["length_ratio_in_way"] = float("nan") if beside else ratio
        # Steps under 1 mm are not counted: in a lift or a descent the x-y direction of a
        # reproduced path's sub-millimetre drift is noise, not a turn.
        turns = [metrics.turning_count(p[:, 1:3], min_segment=1e-3) for p in (path, free)]
        out["extra_turns_beside"] = float(turns[0] - turns[1]) if beside else float("nan")
        return out

    def without_obstacles(self) -> PickAndPlace:
        """The same pick-and-place with no obstacle (the teacher goes straight)."""
        return PickAndPlace(name=f"{self.name}-free", description="", objects={k: v for k, v in self.objects.items()
                                                                               if k not in self.obstacles},
                            pick=self.pick, place=self.place, pick_symmetry=self.pick_symmetry)


__all__ = ["AroundObstacles", "SAFE_DISTANCE"]
