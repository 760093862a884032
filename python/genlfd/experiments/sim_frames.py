"""``genlfd experiment sim-frames``: which frames training chooses in the simulated workcell.

Per run (seed s = ``--seed`` + run index): the scripted teacher records 5 pick-and-place
demonstrations in random scenes with 2-4 distractors each (``genlfd.sim.teacher``), and
``genlfd.pipeline.train`` learns from the images alone which lead frames are relevant, which are
orientation-less (with their anchors) and the gripper yaw's symmetry order. The simulator's truth
(``genlfd.sim.scoring.FrameTruth``) then says which object each chosen frame sits on. Issue 8's
goal: no distractor chosen in at least 19 of 20 runs.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

DESCRIPTION = "simulated workcell: frames chosen from the camera images over seeded teach-and-train runs"


def add_arguments(parser) -> None:
    from genlfd._arguments import seed

    parser.add_argument("--runs", type=int, default=20, help="teach-and-train runs (default %(default)s)")
    parser.add_argument("--seed", type=seed, default=0, help="seed of the first run (default %(default)s)")
    parser.add_argument("--task", default="pick-and-place", help="simulated task (default %(default)s)")


def run_one(task, seed: int, scene) -> dict:
    from genlfd.sim.run import train_contenders
    from genlfd.sim.teacher import record_demonstrations

    with tempfile.TemporaryDirectory(prefix="genlfd-sim-frames-") as tmp:
        folder = Path(tmp) / "demos"
        start = time.perf_counter()
        record_demonstrations(task, folder, 5, seed, scene=scene)
        taught = time.perf_counter()
        task_model, summary, truth, _ = train_contenders(folder, task, "image", seed=seed)
        trained = time.perf_counter()
    owners = truth.describe()
    return {"seed": seed, "frames": {n: owners[n] for n in task_model.frame_names},
            "orientation_less": {owners[s.name]: not s.oriented for s in task_model.frames},
            "anchor_mm": {owners[s.name]: round(1e3 * float(np.hypot(*s.anchor)), 1) for s in task_model.frames},
            "yaw_order": task_model.yaw_order, "leads": len(summary.get("leads", [])),
            "distractor_chosen": truth.distractor_relevant, "teach_s": taught - start, "train_s": trained - taught}


def run(args) -> dict:
    from genlfd.report.table import format_table
    from genlfd.sim.scene import Scene
    from genlfd.sim.tasks import get_task

    if args.runs < 1:
        raise SystemExit("--runs must be at least 1")
    task = get_task(args.task)
    start = time.perf_counter()
    with Scene(objects=task.bodies) as scene:
        rows = [run_one(task, args.seed + r, scene) for r in range(args.runs)]
    total = time.perf_counter() - start

    def flags(r):
        return ", ".join(f"{o} {'OLF' if f else 'OF'}" for o, f in r["orientation_less"].items())

    print(f"{args.task}: frames chosen from the camera images, {args.runs} teach-and-train runs with distractors")
    print(format_table(["seed", "leads", "chosen frames on", "orientation", "anchor mm", "yaw order", "train s"],
                       [[r["seed"], r["leads"], ", ".join(sorted(r["frames"].values())), flags(r),
                         ", ".join(f"{o} {a}" for o, a in r["anchor_mm"].items()), r["yaw_order"],
                         f"{r['train_s']:.1f}"] for r in rows]))
    clean = sum(not r["distractor_chosen"] for r in rows)
    task_objects = sum(sorted(r["frames"].values()) == sorted(task.objects) for r in rows)
    print(f"no distractor chosen in {clean} of {len(rows)} runs (goal: >= 19 of 20); "
          f"exactly the task objects chosen in {task_objects}; total {total:.0f} s")
    return {"runs": rows, "no_distractor_runs": clean, "task_objects_runs": task_objects, "n_runs": len(rows),
            "total_seconds": total}
