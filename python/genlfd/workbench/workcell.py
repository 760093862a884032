"""The simulated workcell as the workbench uses it: one scene, shuffled between demonstrations,
clicks turned into world points by the camera model and the depth image, the arm posed at a point,
and a test run filmed by the workcell camera.

PyBullet is not thread-safe, so every use of the scene holds :attr:`Workcell.lock`.
"""

from __future__ import annotations

import threading
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.workbench import overlays, paths

#: Simulation steps (1/240 s) between two pictures of the arm while it executes a test: 30 path
#: samples of the executor's 12 steps each, 8 pictures over a 240-sample motion.
FILM_EVERY_STEPS = 360
#: Heights a clicked point may be given, metres above the table.
HEIGHT_RANGE = (-0.05, 1.0)


class _Filmed:
    """The scene as the executor sees it: its client takes a camera picture every ``every``
    simulation steps, so the page can show the arm executing (IK and contact queries, which do not
    step, are not filmed)."""

    def __init__(self, scene, every: int):
        self._scene = scene
        self.frames: list[bytes] = []
        self.client = _SteppingCamera(scene, every, self.frames)

    def __getattr__(self, name):
        return getattr(self._scene, name)


class _SteppingCamera:
    def __init__(self, scene, every: int, frames: list):
        self._scene, self._every, self._frames, self._steps = scene, every, frames, 0

    def __getattr__(self, name):
        return getattr(self._scene.client, name)

    def stepSimulation(self, *args, **kwargs):  # noqa: N802 (pybullet's name)
        out = self._scene.client.stepSimulation(*args, **kwargs)
        self._steps += 1
        if self._steps % self._every == 0:
            self._frames.append(overlays.encode(self._scene.observe().bgr, ".jpg"))
        return out


class Workcell:
    """One simulated task and its scene.

    Parameters
    ----------
    task : str
        A task of :mod:`genlfd.sim.tasks`.
    image_size : (int, int), optional
        The camera's (width, height); default the simulator's.
    seed : int
        Seed of the shuffled object poses.

    Attributes
    ----------
    scene, task, poses, observation
        The scene, the task, the current object poses and what the camera saw of them.
    version : int
        Counts the scenes shown (the page reloads the image when it changes).
    """

    def __init__(self, task: str, image_size: Optional[tuple] = None, seed: int = 0):
        from genlfd.sim.scene import DEFAULT_IMAGE_SIZE, Scene
        from genlfd.sim.tasks import get_task

        self.task = get_task(task)
        self.lock = threading.RLock()
        self._rng = np.random.default_rng(seed)
        self.scene = Scene(image_size=tuple(image_size or DEFAULT_IMAGE_SIZE), objects=self.task.bodies)
        self.poses = self.observation = None
        self.version = 0
        self._jpeg = b""
        self.shuffle()

    def shuffle(self) -> None:
        """New random object poses of the task; the camera image is taken at once."""
        with self.lock:
            self.poses = self.task.sample(self._rng)
            self.scene.place(self.poses)
            self.scene.step(5)
            self.observation = self.scene.observe()
            self._jpeg = overlays.encode(self.observation.bgr, ".jpg")
            self.version += 1

    def info(self) -> dict:
        cam = self.scene.camera
        return {"task": self.task.name, "description": self.task.description, "width": cam.width,
                "height": cam.height, "version": self.version}

    def image(self) -> bytes:
        """The current scene as the camera saw it (JPEG)."""
        return self._jpeg

    def surface_point(self, u: Any, v: Any) -> np.ndarray:
        """The world point (3,) seen at pixel (u, v) of the current scene (the depth image's)."""
        cam, obs = self.scene.camera, self.observation
        u, v = paths.number(u, "u"), paths.number(v, "v")
        if not (0 <= u <= cam.width - 1 and 0 <= v <= cam.height - 1):
            raise InvalidInput(f"pixel ({u:g}, {v:g}) is outside the {cam.width} x {cam.height} camera image")
        return cam.pixel_to_world([u, v], cam.sample_depth(obs.depth, [u, v]))

    def points(self, waypoints: Sequence[Mapping[str, Any]]) -> tuple[np.ndarray, list]:
        """Waypoints ``{u, v, z, g}`` (pixel, height above the table in metres, gripper) -> world
        points (n, 3) and gripper states."""
        if not isinstance(waypoints, list):
            raise InvalidInput("waypoints must be a list of {u, v, z, g}")
        pts, g = [], []
        for k, w in enumerate(waypoints):
            if not isinstance(w, Mapping):
                raise InvalidInput(f"waypoint {k + 1} must be an object with u, v, z, g")
            p = self.surface_point(w.get("u"), w.get("v"))
            z = paths.number(w.get("z"), f"waypoint {k + 1} height")
            if not HEIGHT_RANGE[0] <= z <= HEIGHT_RANGE[1]:
                raise InvalidInput(f"waypoint {k + 1}: height {z * 100:.1f} cm is outside "
                                   f"{HEIGHT_RANGE[0] * 100:g} .. {HEIGHT_RANGE[1] * 100:g} cm above the table")
            pts.append((p[0], p[1], z))
            g.append(paths.number(w.get("g", 0), f"waypoint {k + 1} gripper"))
        return np.array(pts, float).reshape(-1, 3), g

    def path(self, waypoints) -> np.ndarray:
        """The demonstration path (200, 5) through the clicked waypoints."""
        return paths.waypoint_path(*self.points(waypoints))

    def preview(self, waypoints) -> dict:
        """The path through the waypoints, projected into the image: pixels and gripper per sample."""
        path = self.path(waypoints)
        uv = self.scene.camera.world_to_pixel(path[:, 1:4])
        return {"pixels": np.round(uv, 1).tolist(), "gripper": path[:, 4].tolist(), "samples": len(path)}

    def arm_view(self, waypoints, k) -> bytes:
        """The camera image with the arm posed at waypoint ``k`` (0-based) and its gripper state,
        reached through the waypoints before it (IK, gripper pointing down at the home yaw, as the
        executor moves); the arm goes back home afterwards and nothing in the scene moves."""
        from genlfd.sim import assets
        from genlfd.sim.executor import Executor
        from genlfd.sim.scene import HOME_YAW

        n = len(waypoints) if isinstance(waypoints, list) else 0
        if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k < n:
            raise InvalidInput(f"point {k!r} is not one of the {n} points")
        pts, g = self.points(waypoints[: k + 1])
        with self.lock:
            scene, c = self.scene, self.scene.client
            try:
                q = Executor(scene).check_reach(pts, HOME_YAW)[-1]
            except InvalidInput as error:
                raise InvalidInput(f"the arm cannot get to point {k + 1}: {error}") from None
            try:
                for j, v in zip(scene.movable_joints, q):
                    c.resetJointState(scene.robot, j, v)
                for j in scene.finger_joints:
                    c.resetJointState(scene.robot, j, 0.0 if g[-1] >= 0.5 else assets.FINGER_TRAVEL)
                image = scene.observe().bgr
            finally:
                scene.reset_robot()
        return overlays.encode(image, ".jpg")

    def true_frames(self) -> dict:
        """The task objects' true poses (x, y, top height, yaw): the folder's known frames."""
        return {n: (self.poses[n].x, self.poses[n].y, self.scene.object_top_height(n), self.poses[n].yaw)
                for n in self.task.objects}

    def run_test(self, model) -> dict:
        """Find the frames in the current scene, plan, execute (``genlfd.sim.evaluation.run_trial``).

        Returns the trial outcome, the observations before and after, and the pictures filmed.
        """
        from genlfd.sim.evaluation import run_trial
        from genlfd.sim.executor import Executor
        from genlfd.sim.policy import CameraPolicy

        policy = CameraPolicy(model)
        with self.lock:
            before = self.observation
            filmed = _Filmed(self.scene, FILM_EVERY_STEPS)
            out = run_trial(self.scene, self.task, policy.plan, Executor(filmed), self.poses, keep_image=True,
                            task_model=model)
            after = self.scene.observe()
        return {"outcome": out, "before": before, "after": after, "film": filmed.frames}

    def close(self) -> None:
        self.scene.close()


__all__ = ["Workcell", "FILM_EVERY_STEPS"]
