"""``genlfd experiment obstacle-beside``: is a path as short and smooth with an obstacle beside it
as without one (issue 11's obstacle goal: path length within 5 %, no more sharp turns)?

The scripted teacher records the obstacle task's demonstrations (the obstacle in the way of some,
beside the others). Their obstacle-free counterpart is the same folder, images included, with
each path replaced by the teacher's path in the same scene without the obstacle. Both are
trained with the defaults (``genlfd.pipeline.train``). In each new scene (seed ``--seed``) with no
obstacle in the way the camera image is taken and both models plan from it alone; the figures are
the x-y path length of the obstacle model's plan over the obstacle-free model's, scene by scene,
and the difference of their turns sharper than 0.5 rad (steps under 1 mm skipped). Only the plans
are compared, nothing is executed: ``genlfd evaluate --task obstacle`` judges the execution.
"""

from __future__ import annotations

import json
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

DESCRIPTION = "simulated workcell: path length and turns with the obstacle beside the path, against the obstacle-free model"


def add_arguments(parser) -> None:
    from genlfd._arguments import positive, seed

    parser.add_argument("--trials", type=positive, default=100, help="new scenes to draw (default %(default)s); "
                        "those with an obstacle in the way are skipped")
    parser.add_argument("--seed", type=seed, default=1, help="seed of demonstrations, models and scenes (default %(default)s)")
    parser.add_argument("--task", default="obstacle", help="simulated task with obstacles (default %(default)s)")


def obstacle_free_copy(task, folder: Path, out: Path) -> None:
    """``folder`` with each path replaced by the teacher's path in the same scene (the known
    frames' true poses) without the task's obstacles; images and depth stay."""
    from genlfd.demos import load_demonstrations
    from genlfd.sim.teacher import ScriptedTeacher
    from genlfd.sim.workcell import ObjectPose

    shutil.copytree(folder, out)
    meta = json.loads((folder / "task.json").read_text())
    known = load_demonstrations(folder).training_set().known_frames
    teacher = ScriptedTeacher(task.without_obstacles())
    columns = meta["path_columns"]
    for m, demo in enumerate(meta["demonstrations"]):
        poses = {n: ObjectPose(float(known[n][m][0]), float(known[n][m][1]), float(known[n][m][3])) for n in known}
        np.savetxt(out / demo["path"], teacher.path(poses), delimiter=",", header=",".join(columns), comments="")


def _turns(path) -> int:
    from genlfd import metrics

    return metrics.turning_count(np.asarray(path)[:, 1:3], min_segment=1e-3)


def run(args) -> dict:
    from genlfd import metrics
    from genlfd.errors import FrameNotFound
    from genlfd.pipeline import train
    from genlfd.report.table import format_table
    from genlfd.sim.evaluation import evaluation_poses
    from genlfd.sim.policy import CameraPolicy
    from genlfd.sim.scene import Scene
    from genlfd.sim.tasks import get_task
    from genlfd.sim.teacher import record_demonstrations

    task = get_task(args.task)
    if not getattr(task, "obstacles", ()):
        raise SystemExit(f"--task {args.task} has no obstacles; give obstacle or two-obstacles")
    start = time.perf_counter()
    rows, skipped = [], 0
    with tempfile.TemporaryDirectory(prefix="genlfd-obstacle-beside-") as tmp, Scene(objects=task.bodies) as scene:
        demos, free_demos = Path(tmp) / "demos", Path(tmp) / "free"
        record_demonstrations(task, demos, 5, args.seed, scene=scene)
        obstacle_free_copy(task, demos, free_demos)
        models, summaries = {}, {}
        for name, folder in (("obstacle", demos), ("free", free_demos)):
            models[name], summaries[name] = train(folder, seed=args.seed)
        policies = {name: CameraPolicy(m) for name, m in models.items()}
        for k in range(args.trials):
            poses = evaluation_poses(task, args.seed, k)
            if task.in_the_way(poses):
                skipped += 1
                continue
            scene.place(poses)
            scene.step(5)
            obs = scene.observe()
            plans = {}
            for name, policy in policies.items():
                try:
                    plans[name] = np.asarray(policy.plan(obs).path, float)
                except FrameNotFound as error:  # a row of its own, not the end of the experiment
                    plans[name] = str(error)
            if any(isinstance(p, str) for p in plans.values()):
                rows.append({"scene": k, "failed": {n: p for n, p in plans.items() if isinstance(p, str)}})
                continue
            lengths = {n: metrics.path_length(p[:, 1:3]) for n, p in plans.items()}
            rows.append({"scene": k, "length_ratio": lengths["obstacle"] / lengths["free"],
                         "extra_turns": _turns(plans["obstacle"]) - _turns(plans["free"])})
    ok = [r for r in rows if "length_ratio" in r]
    ratios = np.array([r["length_ratio"] for r in ok])
    turns = np.array([r["extra_turns"] for r in ok])
    kept = [o.frame.name for o in models["obstacle"].obstacles]
    out = {"task": task.name, "seed": int(args.seed), "n_scenes": len(ok), "in_the_way_skipped": skipped,
           "not_planned": [r for r in rows if "failed" in r],
           "obstacles_kept": kept, "straightened": summaries["obstacle"].get("straightened", []),
           "length_ratio_mean": float(ratios.mean()) if len(ok) else None,
           "length_ratio_median": float(np.median(ratios)) if len(ok) else None,
           "length_ratio_p90": float(np.percentile(ratios, 90)) if len(ok) else None,
           "within_5_percent": int((ratios <= 1.05).sum()),
           "extra_turns_mean": float(turns.mean()) if len(ok) else None,
           "more_turns_scenes": int((turns > 0).sum()), "total_seconds": time.perf_counter() - start}
    print(f"{task.name}: {len(ok)} of {args.trials} scenes (seed {args.seed}) with no obstacle in the way; "
          f"kept out of {', '.join(kept) or 'nothing'}; trained on demonstrations with "
          f"{len(out['straightened'])} detours straightened")
    if ok:
        print(format_table(["figure", "obstacle model / obstacle-free model"], [
            ["x-y path length, mean", f"{out['length_ratio_mean']:.3f}"],
            ["x-y path length, median", f"{out['length_ratio_median']:.3f}"],
            ["x-y path length, 90th percentile", f"{out['length_ratio_p90']:.3f}"],
            ["scenes within 5 %", f"{out['within_5_percent']} of {len(ok)}"],
            ["extra sharp turns, mean", f"{out['extra_turns_mean']:+.2f}"],
            ["scenes with more sharp turns", f"{out['more_turns_scenes']} of {len(ok)}"]]))
    if out["not_planned"]:
        print(f"not planned (a frame not found): {len(out['not_planned'])} scenes")
    print(f"total {out['total_seconds']:.0f} s")
    return out
