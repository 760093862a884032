"""The scripted teacher: demonstrates a task the way a person did in the original tool, by clicking
the waypoints the task names (:meth:`genlfd.sim.tasks.Task.waypoints`) on the table; the path
runs through them at constant speed (:func:`genlfd.sim.waypoints.interpolate`), with the
gripper's yaw in a sixth column.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.sim.tasks import Task
from genlfd.sim.waypoints import Waypoint, interpolate
from genlfd.sim.workcell import ObjectPose


class ScriptedTeacher:
    """Demonstrates a task in a scene from the objects' true poses (a person sees the table).

    Parameters
    ----------
    task : Task
    grasp_hold, drop_hold : int
        Samples spent closing the gripper at the grasp and holding it open at the drop.
    """

    def __init__(self, task: Task, grasp_hold: int = 10, drop_hold: int = 12):
        if drop_hold < 10:
            raise InvalidInput(f"drop_hold must be at least 10 samples, got {drop_hold}")
        self.task = task
        self.grasp_hold = grasp_hold
        self.drop_hold = drop_hold

    def waypoints(self, poses: dict[str, ObjectPose]) -> list[Waypoint]:
        return self.task.waypoints(poses, self.grasp_hold, self.drop_hold)

    def yaw(self, poses: dict[str, ObjectPose]) -> float:
        """The gripper yaw the task's person chooses, held for the whole motion (radians)."""
        return self.task.teacher_yaw(poses)

    def path(self, poses: dict[str, ObjectPose]) -> np.ndarray:
        """The demonstrated path (200, 6): t, x, y, z, g and the gripper yaw (radians)."""
        xyzg = interpolate(self.waypoints(poses))
        return np.column_stack([xyzg, np.full(len(xyzg), self.yaw(poses))])


def record_demonstrations(task: Task, folder, n_demos: int, seed: int = 0, *, scene=None, progress=None,
                          max_attempts: Optional[int] = None, overwrite: bool = False, n_validation: int = 0,
                          resume: bool = False) -> list[dict]:
    """Teach ``n_demos`` successful demonstrations in random scenes and write each one at once.

    A demonstration is kept only if executing it in the simulator succeeds (the task's
    :meth:`~genlfd.sim.tasks.Task.judge`); the camera image is taken before the motion. What a real recording
    holds is written: image, depth, camera, the path with the gripper's yaw and state. The
    objects' true poses go into the folder as known frames too, for scoring and for
    ``--frames known``; training on image frames never reads them.

    Parameters
    ----------
    task : Task
    folder : path or None
        Demonstration folder to create; None records in memory only.
    n_demos : int
        Training demonstrations.
    seed : int
        Scene k is drawn from ``numpy.random.default_rng([seed, k])``.
    scene : Scene, optional
        Reused if given (else one is created and closed).
    progress : callable(done, total), optional
    overwrite : bool
        Replace a demonstration set already at ``folder``. The new set is recorded beside it
        (``folder.new-PID``) and swapped in only when complete, so a kill never leaves neither.
    n_validation : int
        Further demonstrations kept for validation (task.json ``validation``), after the training ones.
    resume : bool
        Go on with a set already at ``folder`` (a recording that was stopped): keep its
        demonstrations and continue with the next scene of the same seed.

    Returns
    -------
    list of dict
        Per demonstration recorded by this call: ``path`` (200, 6: t, x, y, z, g, yaw), ``image``
        (RGB), ``poses`` (true object poses, distractors included), ``scene_index``.
    """
    import os
    import shutil
    from pathlib import Path

    from genlfd.sim.executor import Executor
    from genlfd.sim.recording import add_demonstration, open_folder
    from genlfd.sim.scene import Scene

    if int(n_demos) < 1 or int(n_validation) < 0:
        raise InvalidInput(f"n_demos must be at least 1 and n_validation at least 0, got {n_demos}, {n_validation}")
    total = int(n_demos) + int(n_validation)
    own = scene is None
    scene = scene or Scene(objects=task.bodies)
    staged = None
    try:
        writer, first = None, 0
        if folder is not None:
            folder = Path(folder)
            if (folder / "task.json").exists() and not (overwrite or resume):
                raise InvalidInput(f"{folder} already holds demonstrations: resume=True goes on with them, "
                                   "overwrite=True replaces them once the new set is complete")
            if overwrite and (folder / "task.json").exists():
                staged = folder.with_name(f"{folder.name}.new-{os.getpid()}")
                shutil.rmtree(staged, ignore_errors=True)
            writer = open_folder(staged or folder, task, scene.camera, seed, append=resume and staged is None)
            first = _resume_point(writer, task, seed, folder)
        teacher = ScriptedTeacher(task)
        executor = Executor(scene)
        kept: list[dict] = []
        done = len(writer.indices) if writer is not None else 0
        max_attempts = max_attempts or 3 * total + 5
        k = first
        for k in range(first, first + max_attempts):
            if done + len(kept) >= total:
                break
            poses = task.sample(np.random.default_rng([int(seed), k]))
            scene.place(poses)
            scene.step(5)
            obs = scene.observe()
            path = teacher.path(poses)
            try:
                result = executor.execute(path[:, :5], yaw=path[:, 5])
            except InvalidInput:  # beyond the arm's reach: a demonstration that did not succeed
                continue
            if not task.judge(scene, poses, result).success:
                continue
            if writer is not None:
                writer.metadata["source"]["scenes_tried"] = k + 1  # where a resumed recording goes on
                add_demonstration(writer, obs, path, poses, scene, task)
            kept.append({"path": path, "image": obs.rgb, "observation": obs, "poses": poses, "scene_index": k})
            if progress:
                progress(done + len(kept), total)
        if done + len(kept) < total:
            raise InvalidInput(f"only {done + len(kept)} of {total} demonstrations succeeded in {max_attempts} scenes")
        if writer is not None and n_validation:
            numbers = writer.indices
            writer.set_split(numbers[:int(n_demos)], numbers[int(n_demos):total])
        if staged is not None:  # the new set is complete: now it replaces the old one
            old = folder.with_name(f"{folder.name}.old-{os.getpid()}")
            os.rename(folder, old)
            os.rename(staged, folder)
            shutil.rmtree(old, ignore_errors=True)
            staged = None
        return kept
    finally:
        if staged is not None:  # stopped before the new set was complete: the old one stays
            shutil.rmtree(staged, ignore_errors=True)
        if own:
            scene.close()


def _resume_point(writer, task: Task, seed: int, folder) -> int:
    """The first scene index a recording into ``writer``'s folder goes on from (0 for a new one).
    A folder recorded for another task or seed is refused: its scenes would not continue."""
    if not writer.indices and not writer.previous_metadata:
        return 0
    source = writer.previous_metadata.get("source", {})
    if source.get("task") != task.name or source.get("seed") != int(seed):
        raise InvalidInput(f"{folder} holds demonstrations of task {source.get('task')!r} with seed "
                           f"{source.get('seed')!r}; give --task {source.get('task')} --seed {source.get('seed')} "
                           "to go on with it, or --overwrite to replace it")
    writer.metadata["source"] = dict(source)
    return int(source.get("scenes_tried", len(writer.indices)))
