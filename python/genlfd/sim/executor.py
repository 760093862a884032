"""The executor: follows a path (t, x, y, z, g) with inverse kinematics and joint position control.

The gripper closes while g >= 0.5 and opens below it. The grasp is physical: friction (with
friction anchors) between fingers and object, the fingers coupled by a gear constraint; nothing is
attached or teleported. Contacts of the robot with the table, with a fixture (a container, the
book, an obstacle, the hand) and of its arm with any other object are recorded as collisions.

The gripper points straight down; its yaw about the vertical is given per sample (the learnt yaw
of the plan, see :func:`executable_yaw`) or once for the whole path.
"""

from __future__ import annotations

import math
from typing import Optional
from dataclasses import dataclass, field

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.sim.scene import HOME_YAW, Scene

STEPS_PER_SAMPLE = 12  # below 12 the tracking error of a full demonstration exceeds 2 mm
APPROACH_SAMPLES = 40  # home -> first path point
SETTLE_STEPS = 60  # after the last sample, so a dropped object comes to rest
CONTACT_EVERY = 3  # steps between contact queries

# Reach of the UR5 with this gripper pointing down (metres, TCP in the fingertip plane).
REACH_RADIUS = (0.15, 0.75)  # horizontal distance from the base axis
REACH_Z = (0.0, 0.60)  # TCP height above the table
IK_TOLERANCE = 0.002  # a pose IK cannot reach within this is refused


@dataclass
class ExecutionResult:
    """What happened while a path was executed.

    Attributes
    ----------
    tcp : ndarray, shape (T, 3)
        The TCP position reached at the end of each sample's interval, metres.
    tracking_error : float
        Largest distance between commanded and reached TCP positions over the path, metres.
    collisions : dict of str to int
        Contact queries that found the robot touching the ``table``, each fixture (by its name:
        ``box``, ``hand``, ...) or, with its arm, ``objects`` it may move.
    held : bool
        Both fingers touched an object while the gripper was closed and the object was lifted.
    lost : bool
        An object held that way left the fingers while the gripper was still commanded closed.
    release : ndarray (3,) or None
        Where the held object's base was when the gripper was first commanded open after holding
        it (world metres); None if nothing was held then.
    yaw : ndarray (T,)
        Gripper yaw used per path sample, radians.
    """

    tcp: np.ndarray
    tracking_error: float
    collisions: dict = field(default_factory=dict)
    held: bool = False
    lost: bool = False
    yaw: np.ndarray = None
    release: Optional[np.ndarray] = None

    @property
    def collided(self) -> bool:
        return any(v > 0 for v in self.collisions.values())


def validate_path(path) -> np.ndarray:
    """Check a path (T, 5) with columns t, x, y, z, g: finite and g within [0, 1]. Returns it as float."""
    arr = np.asarray(path, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 5 or arr.shape[0] < 2:
        raise InvalidInput(f"path must have shape (T, 5) with columns t, x, y, z, g and T >= 2, got {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise InvalidInput(f"path has a non-finite value (NaN or inf) at sample {row}, column {'txyzg'[col]}; refusing to move")
    g = arr[:, 4]
    if g.min() < 0.0 or g.max() > 1.0:
        k = int(np.argmax((g < 0) | (g > 1)))
        raise InvalidInput(
            f"gripper channel g must lie in [0, 1], got {g[k]:g} at sample {k}; clip a regressed g first"
        )
    return arr


class Executor:
    """Runs paths on a :class:`Scene`'s arm.

    Parameters
    ----------
    scene : Scene
    steps_per_sample : int
        Simulation steps (1/240 s each) spent per path sample.
    """

    def __init__(self, scene: Scene, steps_per_sample: int = STEPS_PER_SAMPLE):
        if steps_per_sample < 1:
            raise InvalidInput(f"steps_per_sample must be >= 1, got {steps_per_sample}")
        self.scene = scene
        self.steps_per_sample = int(steps_per_sample)

    # ----------------------------------------------------------------------------------------------
    def _ik(self, position, orientation, current):
        c = self.scene.client
        q = c.calculateInverseKinematics(
            self.scene.robot, self.scene.tcp_link, list(position), orientation,
            jointDamping=[0.01] * len(self.scene.movable_joints), currentPositions=list(current),
            maxNumIterations=20, residualThreshold=1e-5,
        )
        return list(q)

    def check_reach(self, points: np.ndarray, yaw) -> list[list[float]]:
        """Solve IK for every point (N, 3) before anything moves; refuse an unreachable one.

        Returns the joint solutions (movable-joint order). Raises :class:`InvalidInput` naming the
        first unreachable sample.
        """
        r = np.hypot(points[:, 0], points[:, 1])
        outside = (r < REACH_RADIUS[0]) | (r > REACH_RADIUS[1]) | (points[:, 2] < REACH_Z[0]) | (points[:, 2] > REACH_Z[1])
        if outside.any():
            k = int(np.argmax(outside))
            raise InvalidInput(
                f"path sample {k} at ({points[k, 0]:.3f}, {points[k, 1]:.3f}, {points[k, 2]:.3f}) m is outside the "
                f"arm's reach (horizontal distance {REACH_RADIUS[0]}-{REACH_RADIUS[1]} m from the base, height "
                f"{REACH_Z[0]}-{REACH_Z[1]} m); refusing to move"
            )
        s = self.scene
        c = s.client
        saved = s.joint_positions()
        yaws = np.broadcast_to(np.asarray(yaw, float), (len(points),))
        solutions = []
        current = saved
        try:
            for k, point in enumerate(points):
                orn = c.getQuaternionFromEuler((math.pi, 0.0, float(yaws[k])))
                q = self._ik(point, orn, current)
                for j, v in zip(s.movable_joints, q):
                    c.resetJointState(s.robot, j, v)
                err = float(np.linalg.norm(s.tcp_position() - point))
                if err > IK_TOLERANCE:
                    q = self._ik(point, orn, q)  # a second pass from the first answer
                    for j, v in zip(s.movable_joints, q):
                        c.resetJointState(s.robot, j, v)
                    err = float(np.linalg.norm(s.tcp_position() - point))
                if err > IK_TOLERANCE:
                    raise InvalidInput(
                        f"path sample {k} at ({point[0]:.3f}, {point[1]:.3f}, {point[2]:.3f}) m cannot be reached "
                        f"with the gripper pointing down (IK error {err * 1000:.1f} mm); refusing to move"
                    )
                solutions.append(q)
                current = q
        finally:
            for j, v in zip(s.movable_joints, saved):
                c.resetJointState(s.robot, j, v)
        return solutions

    # ----------------------------------------------------------------------------------------------
    def execute(self, path, yaw=HOME_YAW) -> ExecutionResult:
        """Move from the current posture to the path's start, then follow it sample by sample.

        Parameters
        ----------
        path : array_like, shape (T, 5)
            Columns t, x, y, z (metres, world frame, TCP = fingertip plane), g (0 open .. 1 closed).
        yaw : float or array_like, shape (T,)
            Gripper yaw about the vertical, radians (home is -pi/2), for the whole path or per
            sample; the approach from the current posture turns from the home yaw to the first.

        Raises
        ------
        InvalidInput
            A NaN/inf, a g outside [0, 1] or an unreachable pose; nothing has moved then.
        """
        arr = validate_path(path)
        yaws = np.asarray(yaw, float)
        if yaws.ndim == 0:
            yaws = np.full(len(arr), float(yaws))
        if yaws.shape != (len(arr),) or not np.isfinite(yaws).all():
            raise InvalidInput(f"yaw must be one finite angle or one per path sample ({len(arr)}), got shape "
                               f"{yaws.shape}" + ("" if np.isfinite(yaws).all() else " with non-finite values"))
        s = self.scene
        start = s.tcp_position()
        k = np.linspace(0.0, 1.0, APPROACH_SAMPLES + 1)[1:, None]
        approach = approach_from_above(start, arr[0, 1:4], k)
        targets = np.vstack([approach, arr[:, 1:4]])
        closed = np.concatenate([np.full(APPROACH_SAMPLES, arr[0, 4] >= 0.5), arr[:, 4] >= 0.5])
        turn = HOME_YAW + (yaws[0] - HOME_YAW) * (k[:, 0] * k[:, 0] * (3 - 2 * k[:, 0]))
        solutions = self.check_reach(targets, np.concatenate([turn, yaws]))

        c = s.client
        others = [b for b in s.objects.values()]
        fixtures = {s.objects[name]: name for name in s.fixtures}
        collisions = {"table": 0, **{name: 0 for name in fixtures.values()}, "objects": 0}
        reached = []
        held_body = release = None
        held = lost = False
        lift_ref = {b: c.getBasePositionAndOrientation(b)[0][2] for b in others}
        step = 0
        for i, (q, close) in enumerate(zip(solutions, closed)):
            if held and not close and release is None:  # the gripper is about to open on what it holds
                release = np.array(c.getBasePositionAndOrientation(held_body)[0])
            s.command_arm([q[d] for d in s.arm_dof])
            s.command_gripper(bool(close))
            for _ in range(self.steps_per_sample):
                c.stepSimulation()
                step += 1
                if step % CONTACT_EVERY == 0:
                    held_body, held, lost = self._contacts(collisions, others, fixtures, close, held_body, held, lost,
                                                           lift_ref)
            reached.append(s.tcp_position())
        s.step(SETTLE_STEPS)
        reached = np.array(reached)
        errors = np.linalg.norm(reached[APPROACH_SAMPLES:] - arr[:, 1:4], axis=1)
        return ExecutionResult(
            tcp=reached[APPROACH_SAMPLES:], tracking_error=float(errors.max()), collisions=collisions,
            held=held, lost=lost, yaw=yaws.copy(), release=release,
        )

    def _contacts(self, collisions, others, fixtures, close, held_body, held, lost, lift_ref):
        s = self.scene
        c = s.client
        if c.getContactPoints(s.robot, s.table):
            collisions["table"] += 1
        gripper = set(s.gripper_links)
        for body in others:
            contacts = c.getContactPoints(s.robot, body)
            if body in fixtures:
                collisions[fixtures[body]] += bool(contacts)
                continue
            if not contacts:
                continue
            links = {pt[3] for pt in contacts}
            if links - gripper:
                collisions["objects"] += 1  # the arm itself touched an object
            if close and all(f in links for f in s.finger_links):
                if c.getBasePositionAndOrientation(body)[0][2] > lift_ref[body] + 0.01:
                    held, held_body = True, body
        if held and close:  # what the gripper carries must not touch a fixture either (an obstacle)
            for body, name in fixtures.items():
                if c.getContactPoints(held_body, body):
                    collisions[name] += 1
        if held and close and not lost:
            # Lost: the held object is no longer between the fingertips (3 cm from the TCP).
            pos = np.array(c.getBasePositionAndOrientation(held_body)[0])
            if np.linalg.norm(pos - s.tcp_position()) > 0.03 + 0.025:
                lost = True
        return held_body, held, lost


def approach_from_above(start: np.ndarray, goal: np.ndarray, k: np.ndarray) -> np.ndarray:
    """TCP targets (len(k), 3) from ``start`` to ``goal`` at the fractions ``k`` (0..1, (n, 1)):
    across at the higher of the two heights, then straight down (or up) to the goal, each leg
    eased in and out. The path a model plans begins where the demonstrations began; the way there
    from home is the robot's, and a straight diagonal from home cut through tall objects between
    (measured: a 28 cm obstacle beside the picked cube was hit before the path began)."""
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    high = max(start[2], goal[2])
    across = np.array([goal[0], goal[1], high]) - np.array([start[0], start[1], start[2]])
    legs = (np.linalg.norm(across), abs(high - goal[2]))
    split = legs[0] / sum(legs) if sum(legs) > 0 else 1.0
    out = np.empty((len(k), 3))
    for i, f in enumerate(np.asarray(k, float).reshape(-1)):
        if f <= split and split > 0:
            u = f / split
            out[i] = start + across * (u * u * (3 - 2 * u))
        else:
            u = (f - split) / (1 - split) if split < 1 else 1.0
            out[i] = np.array([goal[0], goal[1], high + (goal[2] - high) * (u * u * (3 - 2 * u))])
    return out


def executable_yaw(path: np.ndarray, period: Optional[float], home: float = HOME_YAW) -> np.ndarray:
    """The gripper yaw (T,) to execute a plan's path with.

    A plan's yaw column is known modulo ``period`` (2 pi / its yaw order); the parallel-jaw
    gripper itself looks the same every half turn. So the yaw is unwrapped along the path with
    the smaller of the two periods and shifted by whole periods until the yaw where the gripper
    first closes lies within half a period of ``home``, keeping the wrist near its home posture.
    A path without a yaw column (or ``period`` None) is executed at ``home``.
    """
    arr = np.asarray(path, float)
    if period is None or arr.shape[1] < 6:
        return np.full(len(arr), float(home))
    period = min(float(period), math.pi)
    yaw = np.unwrap(arr[:, 5], period=period)
    closed = np.flatnonzero(arr[:, 4] >= 0.5)
    at = int(closed[0]) if len(closed) else 0
    shift = np.round((home - yaw[at]) / period) * period
    return yaw + shift
