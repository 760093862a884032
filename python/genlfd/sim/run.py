"""The simulated jobs behind the command line: teach, evaluate, and the end-to-end demo.

The ``run_*`` functions return plain data and print nothing but their progress bar; the table
helpers at the end format those data for the CLI modules.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.sim.evaluation import FAILURES, evaluate
from genlfd.sim.progress import ProgressBar
from genlfd.sim.scene import Scene
from genlfd.sim.tasks import TASKS, get_task
from genlfd.sim.teacher import record_demonstrations

N_DEMOS = 5
FRAME_SOURCES = ("image", "known")
# Thesis Table 3.4: success over 100 random scenes of the original GenLfD (None: not measured there).
THESIS_SUCCESS = {"pick-and-place": 0.60, "sorting": 0.50, "handover": 0.82, "glue-spine": 0.81}
# The tasks `genlfd evaluate --task all` runs, in its table's order.
ALL_TASKS = ("pick-and-place", "sorting", "handover", "glue-spine", "obstacle", "occlusion")


def train_contenders(folder, task, frames: str = "image", n_components: Optional[int] = None, seed: int = 0,
                      model: Optional[str] = None):
    """Train on a recorded folder with the ordinary pipeline (model kind and K chosen there when
    None, as ``genlfd train`` chooses them); returns the task model, its training
    summary, the frames' ground truth (for scoring) and the contenders to evaluate
    (:func:`contenders`)."""
    from genlfd.pipeline import train

    if frames not in FRAME_SOURCES:
        raise InvalidInput(f"frames must be one of {FRAME_SOURCES}, got {frames!r}")
    task_model, summary = train(folder, frames=frames, model=model, n_components=n_components, seed=seed)
    truth, planners = contenders(task, task_model, folder)
    return task_model, summary, truth, planners


def contenders(task, task_model, folder) -> tuple:
    """The frames' ground truth and the planners to evaluate a trained model by.

    A model that finds its frames in images: the camera policy, the oracle (the same model on
    true lead poses) and the fixed-path baseline. A model given the task objects' true poses
    (``--frames known``): that model and the baseline.
    """
    from genlfd.demos import load_demonstrations
    from genlfd.sim.policy import CameraPolicy, FixedPathPolicy, LeadPosePolicy
    from genlfd.sim.scoring import FrameTruth

    truth = FrameTruth(task, task_model, folder)
    ds = load_demonstrations(folder).training_set()
    baseline = FixedPathPolicy(ds.paths)
    leads = LeadPosePolicy(task_model)
    planners = {}
    if task_model.source == "image":
        camera = CameraPolicy(task_model)
        planners["model"] = lambda scene: camera.plan
        planners["oracle"] = lambda scene: (lambda obs: leads.plan(_true_leads(truth, scene, obs),
                                                                   truth.true_obstacles(scene)))
    else:
        names = task_model.frame_names
        obstacles = [o.frame.name for o in task_model.obstacles]

        def known(scene):  # read when planning, after the scene is placed
            def pose(n):
                return (*scene.object_pose(n)[0][:2], scene.object_pose(n)[1])

            def plan(obs):
                return leads.plan([pose(n) for n in names], [pose(n) for n in obstacles])

            return plan

        planners["model"] = known
    planners["fixed_path"] = lambda scene: (lambda obs: baseline.plan())
    return truth, planners


def _true_leads(truth, scene, observation) -> np.ndarray:
    """The oracle's lead poses: the simulator's truth for frames on objects; a hand frame is what
    the hand detector makes of the image (it was trained so: the detection's centre, no angle,
    which no simulator truth defines); a frame on a distractor has none."""
    from genlfd.errors import FrameNotFound
    from genlfd.hands import hand_frame

    poses = truth.true_leads(scene)
    for p, spec in enumerate(truth.task_model.frames):
        if spec.kind == "hand":
            found = hand_frame(observation.bgr, observation.camera)
            if found is not None:
                poses[p] = (found[0], found[1], found[3])
    missing = [o.name for o, row in zip(truth.owners, poses) if not np.isfinite(row).all()]
    if missing:
        raise FrameNotFound(f"the oracle knows no true pose for frame(s) {', '.join(missing)}: they sit on no task object")
    return poses


def _share(job: tuple) -> dict:
    """One worker's share of a parallel evaluation: the outcomes of its test scenes."""
    from genlfd.sim.evaluation import trial_outcomes
    from genlfd.task_model import TaskModel

    task_name, folder, model_file, seed, indices = job
    task = get_task(task_name)
    task_model = TaskModel.load(model_file)
    truth, planners = contenders(task, task_model, folder)
    with Scene(objects=task.bodies) as scene:
        outcomes = trial_outcomes(task, planners, indices, seed, scene, truth=truth, task_model=task_model)
    for outs in outcomes.values():
        for o in outs:
            o.image = None
    return outcomes


def evaluate_parallel(task, task_model, folder, planners: dict, truth, trials: int, seed: int, jobs: int, scene=None,
                      progress=None) -> dict:
    """:func:`genlfd.sim.evaluation.evaluate` with the test scenes shared among ``jobs`` processes.

    Every scene starts in a world made anew, so the outcomes equal a serial run's (tested); the
    workers load the trained model from a file and rebuild the same contenders.
    ``jobs`` 1 runs serially in this process (on ``scene``).
    """
    import concurrent.futures
    import multiprocessing
    import tempfile

    from genlfd.sim.evaluation import summarise

    if int(jobs) <= 1 or int(trials) <= 1:
        return evaluate(task, planners, trials, seed, scene=scene, truth=truth, task_model=task_model,
                        progress=progress)
    per = max(1, min(5, -(-int(trials) // int(jobs))))
    shares = [list(range(k, min(k + per, int(trials)))) for k in range(0, int(trials), per)]
    outcomes = {name: [] for name in planners}
    with tempfile.TemporaryDirectory(prefix="genlfd-eval-") as tmp:
        model_file = Path(tmp) / "task.model"
        task_model.save(model_file)
        context = multiprocessing.get_context("spawn")  # a fresh interpreter: no forked simulator or thread pool
        with concurrent.futures.ProcessPoolExecutor(max_workers=int(jobs), mp_context=context) as pool:
            futures = [pool.submit(_share, (task.name, str(folder), str(model_file), int(seed), share))
                       for share in shares]
            for share, future in zip(shares, futures):
                for name, outs in future.result().items():
                    outcomes[name].extend(outs)
                if progress:
                    for _ in range(len(planners) * len(share)):
                        progress()
    return {name: summarise(sorted(outs, key=lambda o: o.scene_index)) for name, outs in outcomes.items()}


def default_jobs() -> int:
    """Worker processes of a parallel evaluation by default: the cores this process may use."""
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def figures(result: dict, summary: dict, truth) -> dict:
    """The JSON-able figures of an evaluation: the model's, then the oracle's and the baseline's."""
    model = result["model"]
    out = {k: v for k, v in model.items() if k != "trials"}
    for name in ("oracle", "fixed_path"):
        if name in result:
            out[f"{name}_success_rate"] = result[name]["success_rate"]
            out[f"{name}_failures"] = result[name]["failures"]
    out["oracle_failed"] = result.get("oracle", {}).get("failed", [])
    out["learnt"] = learnt(summary, truth)
    return out


def learnt(summary: dict, truth) -> dict:
    """What training chose from the demonstrations, in the summary's words."""
    return {"frames": [s["name"] for s in summary.get("frames_used", [])],
            "on": truth.describe(),
            "orientation_less": summary.get("orientation_less", {}),
            "anchors_m": summary.get("anchors_m", {}),
            "yaw_order": summary.get("yaw_order", 0),
            "obstacles": {o["frame"]: {"on": owner, "clearance_m": o["radius_m"]}
                          for o, owner in zip(summary.get("obstacles", []), truth.describe_obstacles())},
            "leads": len(summary.get("leads", [])) or None,
            "candidate_frames": summary.get("candidate_frames")}


def _contenders_total(frames: str) -> int:
    return 3 if frames == "image" else 2


def _check_folder_task(folder, task_name: str) -> None:
    """A recorded folder must hold demonstrations of the task its model is tested on: trained on
    pick-and-place demonstrations and tested on sorting scenes, every trial failed without a word
    of why."""
    from genlfd.demos import load_demonstrations

    name = load_demonstrations(folder).name
    if name != task_name:
        raise InvalidInput(f"{folder} holds demonstrations of {name!r}, not of {task_name!r}: "
                           + (f"give --task {name}" if name in TASKS else
                              "evaluate tests a task of the simulated workcell on demonstrations of that task"))


def run_evaluate(task_name: str, trials: int, seed: int, demos_folder=None, n_demos: int = N_DEMOS,
                 n_components: Optional[int] = None, show_progress: bool = True, model: Optional[str] = None,
                 frames: str = "image", jobs: int = 1) -> dict:
    """Teach (or load) demonstrations, train, and evaluate every contender over ``trials`` new
    scenes, in ``jobs`` processes (:func:`evaluate_parallel`)."""
    import tempfile

    task = get_task(task_name)
    if demos_folder is not None:  # before any progress line, so a wrong folder's message stands alone
        _check_folder_task(demos_folder, task_name)
    bar = ProgressBar((0 if demos_folder else n_demos) + 1 + _contenders_total(frames) * trials, enabled=show_progress)
    scene = Scene(objects=task.bodies)
    tmp = None
    try:
        if demos_folder is None:
            tmp = tempfile.TemporaryDirectory(prefix="genlfd-eval-")
            demos_folder = Path(tmp.name) / "demos"
            bar.set_stage("teaching")
            record_demonstrations(task, demos_folder, n_demos, seed, scene=scene, progress=lambda d, n: bar.advance(1))
        bar.set_stage("training")
        task_model, summary, truth, contenders = train_contenders(demos_folder, task, frames, n_components, seed, model)
        bar.advance(1, "testing")
        result = evaluate_parallel(task, task_model, demos_folder, contenders, truth, trials, seed, jobs, scene=scene,
                                   progress=lambda: bar.advance(1))
    finally:
        bar.close()
        scene.close()
        if tmp is not None:
            tmp.cleanup()
    out = figures(result, summary, truth)
    out.update(task=task.name, seed=int(seed), n_demos=len(summary["training"]), n_components=summary["n_components"],
               model=summary["model"], choices=summary.get("choices", {}), frames=frames, thesis_success_rate=THESIS_SUCCESS.get(task.name))
    return out


def run_demo(output, seed: int = 0, n_demos: int = N_DEMOS, n_scenes: int = 20, n_components: Optional[int] = None,
             task_name: str = "pick-and-place", show_progress: bool = True, model: Optional[str] = None,
             frames: str = "image") -> dict:
    """Record demonstrations, train, test on new scenes, write the report folder; return the figures."""
    from genlfd.report.sim_report import write_sim_report
    from genlfd.sim.frames import training_frames

    start = time.perf_counter()
    task = get_task(task_name)
    output = Path(output)
    bar = ProgressBar(n_demos + 2 + _contenders_total(frames) * n_scenes + 2, enabled=show_progress)
    scene = Scene(objects=task.bodies)
    try:
        bar.set_stage("recording demonstrations")
        demo_folder = output / "demonstrations"
        demos = record_demonstrations(task, demo_folder, n_demos, seed, scene=scene, progress=lambda d, n: bar.advance(1),
                                      overwrite=True)
        bar.set_stage("training")
        task_model, summary, truth, contenders = train_contenders(demo_folder, task, frames, n_components, seed, model)
        task_model.save(output / "task.model")
        bar.advance(2, f"testing on {n_scenes} new scenes")
        result = evaluate(task, contenders, n_scenes, seed, scene=scene, truth=truth, task_model=task_model,
                          progress=lambda: bar.advance(1), keep_images=True)
        bar.set_stage("writing the report")
        out = figures(result, summary, truth)
        out.update(task=task.name, seed=int(seed), n_demos=len(demos), n_components=summary["n_components"],
                   model=summary["model"], choices=summary.get("choices", {}),
                   demonstrations=str(demo_folder), model_file=str(output / "task.model"), frames=frames)
        index = write_sim_report(output, scene.camera, demos, result["model"]["trials"], out,
                                 train_frames=training_frames(task_model, demos))
        bar.advance(2, "done")
    finally:
        bar.close()
        scene.close()
    out["report"] = str(index)
    out["wall_time_s"] = time.perf_counter() - start
    return out


def all_tasks_table(results: dict) -> str:
    """One row per task of ``genlfd evaluate --task all``: success beside the oracle, the fixed
    path and the thesis's Table 3.4, and the failures by cause."""
    from genlfd.report.table import format_table

    rows = []
    for name, r in results.items():
        thesis = THESIS_SUCCESS.get(name)
        causes = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in r["failures"].items() if v) or "none"
        rows.append([name, r["n_trials"], f"{r['success_rate']:.2f}",
                     f"{r['oracle_success_rate']:.2f}" if "oracle_success_rate" in r else "",
                     f"{r['fixed_path_success_rate']:.2f}", f"{thesis:.2f}" if thesis is not None else "-", causes])
    return format_table(["task", "scenes", "success", "oracle", "fixed path", "thesis (Table 3.4)", "model failures"],
                        rows)


def model_name(result: dict) -> str:
    kind = "a ring TP-GMM" if result.get("model") == "ring" else "a TP-GMM"
    return f"{kind} (K={result['n_components']})"


def frames_line(result: dict) -> str:
    """Where the frames came from and what training chose, in plain words."""
    info = result.get("learnt", {})
    parts = []
    for name in info.get("frames", []):
        olf = info.get("orientation_less", {}).get(name)
        kind = "orientation-less" if olf else "oriented"
        anchor = info.get("anchors_m", {}).get(name)
        at = f", anchored {np.hypot(*anchor) * 1000:.0f} mm from its keypoint" if anchor else ""
        parts.append(f"{name} (on the {info.get('on', {}).get(name, '?')}; {kind}{at})")
    source = ("found in the camera image" if result.get("frames") == "image"
              else "given as the objects' true poses (--frames known)")
    yaw = info.get("yaw_order")
    yaw_text = f"; gripper yaw learnt, symmetric every {360 // yaw} degrees" if yaw else ""
    obstacles = "".join(f"; kept out of {name} (on the {o['on']}) by {o['clearance_m'] * 1000:.0f} mm"
                        for name, o in info.get("obstacles", {}).items())
    return f"frames {source}: {', '.join(parts)}{yaw_text}{obstacles}"


def failure_rows(result: dict) -> list[list]:
    """Rows (category, model, oracle, fixed path) of the failure counts, for a table."""
    rows = []
    for name in FAILURES:
        row = [name.replace("_", " "), result["failures"][name]]
        if "oracle_failures" in result:
            row.append(result["oracle_failures"][name])
        row.append(result.get("fixed_path_failures", {}).get(name, 0))
        rows.append(row)
    return rows


def failure_header(result: dict) -> list:
    return ["failure", "model"] + (["oracle"] if "oracle_failures" in result else []) + ["fixed path"]


def success_line(result: dict) -> str:
    oracle = f"   oracle (true frames) {result['oracle_success_rate']:.2f}" if "oracle_success_rate" in result else ""
    return (f"success rate {result['success_rate']:.2f}{oracle}   fixed-path baseline "
            f"{result['fixed_path_success_rate']:.2f}")


def localisation_line(result: dict) -> str:
    loc = result.get("localisation")
    if not loc or loc.get("median_m") is None:
        return ""
    grasp = loc.get("grasp_yaw_median_deg")  # None for a task that grasps nothing (glue-spine)
    return (f"localisation of {loc['n_frames']} lead frames against truth: median {loc['median_m'] * 1000:.2f} mm, "
            f"95th percentile {loc['p95_m'] * 1000:.2f} mm, yaw median {loc['yaw_median_deg']:.2f} deg"
            + (f"; grasp yaw error median {grasp:.2f} deg" if grasp is not None else ""))


def print_evaluation_summary(result: dict) -> None:
    """The figures of an evaluation or demo as the CLI prints them."""
    from genlfd.report.table import format_table

    print(frames_line(result))
    print(success_line(result))
    line = localisation_line(result)
    if line:
        print(line)
    print()
    print(format_table(failure_header(result), failure_rows(result)))
    if result["metrics"]:
        print()
        print(metrics_table(result["metrics"]))


def print_demo_summary(summary: dict) -> None:
    """The demo's figures: success rate beside the oracle and baseline, failures, path metrics, the report."""
    print(f"{summary['task']}: trained {model_name(summary)} on {summary['n_demos']} demonstrations, "
          f"tested in {summary['n_trials']} new scenes (seed {summary['seed']})")
    print_evaluation_summary(summary)
    print()
    print(f"report: {summary['report']}  (demonstrations in {summary['demonstrations']}, model {summary['model_file']}); "
          f"{summary['wall_time_s']:.1f} s")


def metrics_table(metrics: dict) -> str:
    """Path metrics as a table: distances in millimetres, the unitless ones (RATIO_METRICS) as they are."""
    from genlfd.report.table import RATIO_METRICS, format_table

    notes = {
        "d_start": "first point to the true pre-grasp point (x-y)", "d_end": "last point to the true drop point (x-y)",
        "d_total": "mean distance to the teacher's path at equal t (x-y)", "d_start_xyz": "d_start in x-y-z",
        "d_end_xyz": "d_end in x-y-z", "d_grasp": "gripper-closing point to the cube centre (x-y)",
        "d_drop": "last point to the box centre (x-y)", "z_grasp": "TCP height where the gripper closes",
        "tracking_error_max": "largest TCP tracking error of the arm",
    }
    notes.update({"clearance_min": "least x-y distance from the path to an obstacle's outline",
                  "d_spine": "mean x-y distance of the gluing samples to the spine line",
                  "length_ratio": "x-y path length / the teacher's path without obstacles",
                  "length_ratio_beside": "length_ratio in the scenes with no obstacle in the way",
                  "length_ratio_in_way": "length_ratio in the scenes with an obstacle in the way",
                  "extra_turns_beside": "turns > 0.5 rad beyond the obstacle-free teacher's, none in the way",
                  "spine_coverage": "share of the spine the planned path follows within 5 mm",
                  "efficiency": "start-to-end distance / path length (x-y; 1 is best)"})
    rows = []
    for k, v in metrics.items():
        if k in RATIO_METRICS:
            rows.append([k, "", f"{v:.3f}", notes.get(k, "")])
        else:
            rows.append([k, f"{v * 1000:.2f}", "", notes.get(k, "")])
    return format_table(["path metric (mean over scenes)", "mm", "ratio", "meaning"], rows)
