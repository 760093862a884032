"""``genlfd teach --task T -o DIR --demos N --seed S``: record demonstrations in the simulator.

The scripted teacher demonstrates in random scenes; each demonstration that succeeds when executed
is written to the folder at once (task.json with the camera, demo_N.jpg, demo_N.csv, depth and the
true frames), so the usual training commands can read it.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from genlfd._arguments import seed


def register(subparsers) -> None:
    from genlfd.sim.tasks import TASKS

    parser = subparsers.add_parser(
        "teach",
        help="record demonstrations with the scripted teacher in the simulated workcell",
        description="Record demonstrations with the scripted teacher in the simulated UR5 workcell.",
    )
    parser.add_argument("--task", default="pick-and-place", help=f"task name (known: {', '.join(sorted(TASKS))})")
    parser.add_argument("-o", "--output", type=Path, required=True, help="demonstration folder to create")
    parser.add_argument("--demos", type=int, default=5, help="demonstrations to record (default: %(default)s)")
    parser.add_argument("--seed", type=seed, default=0, help="seed of the scenes (default: %(default)s)")
    parser.add_argument("--gui", action="store_true", help="show the PyBullet window")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing demonstration folder")
    parser.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from genlfd.sim.progress import ProgressBar
    from genlfd.sim.scene import Scene
    from genlfd.sim.tasks import get_task
    from genlfd.sim.teacher import record_demonstrations

    from genlfd._arguments import output_folder

    task = get_task(args.task)
    output_folder(args.output)  # before the simulator starts
    start = time.perf_counter()
    bar = ProgressBar(args.demos)
    bar.set_stage(f"teaching {task.name}")
    with Scene(gui=args.gui) as scene:
        try:
            demos = record_demonstrations(task, args.output, args.demos, args.seed, scene=scene, overwrite=args.overwrite,
                                          progress=lambda d, n: bar.advance(1))
        finally:
            bar.close()
    tried = demos[-1]["scene_index"] + 1
    print(f"wrote {len(demos)} demonstrations of {task.name} to {args.output} "
          f"({len(demos)} of {tried} scenes succeeded) in {time.perf_counter() - start:.1f} s")
    return 0
