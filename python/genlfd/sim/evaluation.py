"""Evaluation: run policies in new random scenes, judge each episode from ground truth, and say why
failures failed (the categories of thesis Table 3.4), every contender on the same scenes.

The contenders of :func:`evaluate`: the model as the robot runs it (a
:class:`~genlfd.sim.policy.CameraPolicy`, which sees only the camera's :class:`genlfd.Observation`),
the oracle (the same model with every lead pose taken from the simulator's truth: the difference
is what localisation costs) and the fixed-path baseline. The truth scores; it never steers the
camera policy.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from genlfd.errors import FrameNotFound, InvalidInput
from genlfd.sim.executor import ExecutionResult, Executor, executable_yaw
from genlfd.sim.frames import angle_error, located_frames
from genlfd.sim.scene import Scene
from genlfd.sim.tasks import FAILURES, Task
from genlfd.sim.teacher import ScriptedTeacher
from genlfd.sim.waypoints import grasp_index
WRONG_FRAME_TOLERANCE = 0.02  # metres between a found lead and its true pose
EVAL_SCENE_OFFSET = 1_000_000  # evaluation scenes never coincide with teaching scenes of one seed
COVER_MARGIN = 0.004  # metres of card beyond an occluded lead keypoint


@dataclass
class TrialOutcome:
    """One episode. ``failure`` is None on success, else one of :data:`FAILURES`."""

    scene_index: int
    poses: dict
    success: bool
    failure: Optional[str] = None
    detail: str = ""
    path: Optional[np.ndarray] = None
    frames: list = field(default_factory=list)
    metrics: dict = field(default_factory=dict)
    localisation: list = field(default_factory=list)
    execution: Optional[ExecutionResult] = None
    image: Optional[np.ndarray] = None


def evaluation_poses(task: Task, seed: int, k: int) -> dict:
    return task.sample(np.random.default_rng([int(seed), EVAL_SCENE_OFFSET + int(k)]))


def path_metrics(path: np.ndarray, truth: np.ndarray, poses: dict, task: Task) -> dict:
    """Distances (metres, x-y unless named _xyz) of a path to the ground-truth path, and the task's own.

    ``d_start``/``d_end``/``d_total``: first, last and mean point distance to the teacher's path
    for this scene at equal t; ``efficiency``: straight start-to-end distance over the x-y path
    length (dimensionless, 1 is best); then :meth:`Task.path_metrics` (pick-and-place:
    ``d_grasp``, ``z_grasp``, ``d_drop``; glue-spine: ``spine_coverage``, ``d_spine``).
    """
    from genlfd import metrics

    xy, true_xy = path[:, 1:3], truth[:, 1:3]
    return {
        # a path that does not move has no efficiency (the core refuses it): NaN, not a score
        "efficiency": metrics.efficiency(xy) if metrics.path_length(xy) > 0 else float("nan"),
        "d_start": metrics.d_start(xy, true_xy),
        "d_end": metrics.d_end(xy, true_xy),
        "d_total": metrics.d_total(xy, true_xy),
        "d_start_xyz": metrics.d_start(path[:, 1:4], truth[:, 1:4], dims=3),
        "d_end_xyz": metrics.d_end(path[:, 1:4], truth[:, 1:4], dims=3),
        **task.path_metrics(path, poses),
    }


def run_trial(scene: Scene, task: Task, decide: Callable, executor: Executor, poses: dict, scene_index: int = 0,
              truth=None, keep_image: bool = False, task_model=None, cover: Optional[tuple] = None) -> TrialOutcome:
    """Place the objects, look, plan with ``decide(observation) -> Plan``, execute, judge.

    ``truth`` (:class:`~genlfd.sim.scoring.FrameTruth`) scores the found frames; ``task_model``
    names them for the report; ``cover`` (object, fraction, side) lays an occluding card
    (:meth:`Scene.cover`) before the camera looks.
    """
    scene.place(poses)
    if cover is not None:
        scene.cover(*cover)
    scene.step(5)
    obs = scene.observe()
    out = TrialOutcome(scene_index, poses, False, image=obs.rgb if keep_image else None)
    try:
        plan = decide(obs)
    except FrameNotFound as error:
        out.failure, out.detail = "object_not_found", str(error)
        return out
    path = np.asarray(plan.path, float)
    out.path = path
    if task_model is not None and len(plan.found.poses):
        out.frames = located_frames(task_model, plan.found, obs)
    teacher = ScriptedTeacher(task)
    truth_path = teacher.path(poses)
    yaw = executable_yaw(path, plan.yaw_period)
    if np.isfinite(path).all():
        out.metrics = path_metrics(path, truth_path, poses, task)
        if task.pick_symmetry is not None:
            g = grasp_index(path)
            out.metrics["grasp_yaw_error"] = float(angle_error(yaw[g], teacher.yaw(poses), task.pick_symmetry))
    if truth is not None and len(plan.found.poses):
        out.localisation = truth.localisation(plan.found.poses, scene)
    failed_frame = next((r for r in out.localisation if r["position_m"] > WRONG_FRAME_TOLERANCE), None)
    try:
        result = executor.execute(path[:, :5], yaw=yaw)
    except InvalidInput as error:
        out.failure, out.detail = "path_misses_target", f"refused by the executor: {error}"
        _blame_frames(out, truth, failed_frame)
        return out
    out.execution = result
    verdict = task.judge(scene, poses, result)
    out.success, out.failure, out.detail = verdict.success, verdict.failure, verdict.detail
    if not out.success:
        _blame_frames(out, truth, failed_frame)
    return out


def _blame_frames(out: TrialOutcome, truth, failed_frame) -> None:
    """A failed episode whose model used a distractor, or found a lead far from its object, is
    counted under that cause (the path failed because of the frames, not the model)."""
    if truth is not None and truth.distractor_relevant:
        out.failure, out.detail = "distractor_relevant", f"a distractor was chosen as relevant ({out.detail})"
    elif failed_frame is not None:
        out.failure = "wrong_frame"
        out.detail = (f"frame {failed_frame['frame']!r} found {failed_frame['position_m'] * 1000:.0f} mm from its "
                      f"place on the {failed_frame['object']} ({out.detail})")


def occluder(task: Task, truth, poses: dict, seed: int, k: int) -> Optional[tuple]:
    """The card of test scene ``k`` of an occluding task: (object, fraction, side) for
    :meth:`Scene.cover`, or None.

    The card comes from the side where the lead keypoint of the model frame on the object sits
    (known from the training scenes' truth, :class:`~genlfd.sim.scoring.FrameTruth`), and covers
    the smallest share of the face, at least a third, that hides that keypoint with
    :data:`COVER_MARGIN` to spare; without such a frame, from a side drawn from the scene's seed.
    """
    from genlfd.sim.distractors import card_geometry, half_extents

    if task.occlude is None:
        return None
    name = task.occlude
    lead = next((o.offset for o in (truth.owners if truth is not None else []) if o.object == name), None)
    if lead is None or np.hypot(lead[0], lead[1]) < 1e-6:
        side = float(np.random.default_rng([int(seed), EVAL_SCENE_OFFSET + int(k), 1]).uniform(-np.pi, np.pi))
        return name, 1.0 / 3.0, side
    side = float(np.arctan2(lead[1], lead[0]))
    along = float(np.hypot(lead[0], lead[1]))
    hx, hy = half_extents(name)
    for fraction in np.linspace(1.0 / 3.0, 1.0, 15):
        (cx, cy), (depth, _) = card_geometry(hx, hy, float(fraction), side)
        if np.hypot(cx, cy) - depth / 2 <= along - COVER_MARGIN:  # the card's inner edge is short of the lead
            return name, float(fraction), side
    return name, 1.0, side


def trial_outcomes(task: Task, contenders: dict, indices, seed: int, scene: Scene, *, truth=None, task_model=None,
                   progress: Optional[Callable[[], None]] = None, keep_images: bool = False) -> dict:
    """Every contender's :class:`TrialOutcome` in the test scenes ``indices`` of ``seed``, in order.

    Every scene starts in a world made anew (:meth:`Scene.rebuild`), whatever ran before it, so
    any split of the indices between processes gives the outcomes of one serial run.
    """
    executor = Executor(scene)
    outcomes = {name: [] for name in contenders}
    for k in indices:
        scene.rebuild()
        poses = evaluation_poses(task, seed, k)
        cover = occluder(task, truth, poses, seed, k)
        for i, (name, make) in enumerate(contenders.items()):
            scored = name != "fixed_path"
            outcomes[name].append(run_trial(scene, task, make(scene), executor, poses, k, truth if scored else None,
                                            keep_images and i == 0, task_model if scored else None, cover))
            if progress:
                progress()
    return outcomes


def evaluate(task: Task, contenders: dict, trials: int = 100, seed: int = 0, *, scene: Optional[Scene] = None,
             truth=None, task_model=None, progress: Optional[Callable[[], None]] = None,
             keep_images: bool = False) -> dict:
    """Success rates of every contender over ``trials`` new scenes, the same scenes for each.

    Parameters
    ----------
    contenders : dict of str to callable(scene) -> callable(observation) -> Plan
        Named planners; each is made per scene (so the oracle can read that scene's truth) and
        then given the observation. The first is the model reported as ``success_rate``.
    truth : FrameTruth, optional
        Scores found frames (localisation, wrong frame, distractor chosen).

    Returns
    -------
    dict
        Per contender name: the :func:`summarise` of its outcomes; ``"trials"`` under each.
    """
    if int(trials) < 1:
        raise InvalidInput(f"trials must be at least 1, got {trials}")
    own = scene is None
    scene = scene or Scene(objects=task.bodies)
    try:
        outcomes = trial_outcomes(task, contenders, range(int(trials)), seed, scene, truth=truth, task_model=task_model,
                                  progress=progress, keep_images=keep_images)
        return {name: summarise(outs) for name, outs in outcomes.items()}
    finally:
        if own:
            scene.close()


def summarise(outcomes: list) -> dict:
    """Success rate, failure counts, mean path metrics and localisation figures of one contender."""
    failures = {name: 0 for name in FAILURES}
    for o in outcomes:
        if o.failure:
            failures[o.failure] += 1
    with_metrics = [o.metrics for o in outcomes if o.metrics]
    keys = [k for k in (with_metrics[0] if with_metrics else {}) if k not in ("efficiency", "grasp_yaw_error")]
    metrics = {k: float(np.nanmean([m[k] for m in with_metrics])) for k in keys
               if np.isfinite([m[k] for m in with_metrics]).any()}
    effs = [m["efficiency"] for m in with_metrics if np.isfinite(m["efficiency"])]
    if effs:
        metrics["efficiency"] = float(np.mean(effs))
    tracking = [o.execution.tracking_error for o in outcomes if o.execution is not None]
    if tracking:
        metrics["tracking_error_max"] = float(np.max(tracking))
    result = {"n_trials": len(outcomes), "success_rate": sum(o.success for o in outcomes) / len(outcomes),
              "failures": failures, "metrics": metrics, "trials": outcomes,
              "failed": [{"scene": o.scene_index, "failure": o.failure, "detail": o.detail}
                         for o in outcomes if not o.success]}
    rows = [r for o in outcomes for r in o.localisation]
    grasp = [m["grasp_yaw_error"] for m in with_metrics if "grasp_yaw_error" in m]
    if rows or grasp:
        pos = np.array([r["position_m"] for r in rows]) if rows else np.zeros(0)
        yaw = np.degrees([r["yaw_rad"] for r in rows]) if rows else np.zeros(0)
        result["localisation"] = {
            "median_m": float(np.median(pos)) if rows else None,
            "p95_m": float(np.percentile(pos, 95)) if rows else None,
            "yaw_median_deg": float(np.median(yaw)) if rows else None,
            "grasp_yaw_median_deg": float(np.degrees(np.median(grasp))) if grasp else None,
            "n_frames": len(rows),
        }
    return result


__all__ = ["FAILURES", "TrialOutcome", "evaluate", "evaluation_poses", "occluder", "path_metrics", "run_trial", "summarise",
           "trial_outcomes"]
