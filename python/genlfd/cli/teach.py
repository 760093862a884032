"""``genlfd teach --task T -o DIR --demos N --seed S``: record demonstrations in the simulator.

The scripted teacher demonstrates in random scenes; each demonstration that succeeds when executed
is written to the folder at once (task.json with the camera, demo_N.jpg, demo_N.csv, depth and the
true frames), so the usual training commands can read it. ``--demos N`` records N training
demonstrations and one more kept for validation (as the thesis data do), so ``genlfd validate``
works on a fresh recording. A recording that was stopped goes on where it stopped when the same
command is run again; ``--overwrite`` records a new set and replaces the old one only once the new
one is complete.
"""

from __future__ import annotations

import argparse
import json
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
    parser.add_argument("--demos", type=int, default=5,
                        help="training demonstrations to record, plus one for validation (default: %(default)s)")
    parser.add_argument("--seed", type=seed, default=0, help="seed of the scenes (default: %(default)s)")
    parser.add_argument("--gui", action="store_true", help="show the PyBullet window")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace an existing demonstration set (once the new one is complete); without it, "
                             "a stopped recording goes on")
    parser.set_defaults(func=main)


def _check_before_recording(args: argparse.Namespace, task) -> None:
    """What the recorder would refuse once the simulator runs, refused before it starts: a count
    below one, and a folder holding a set this command cannot go on with."""
    from genlfd.errors import InvalidInput

    if args.demos < 1:
        raise InvalidInput(f"--demos must be at least 1, got {args.demos}")
    index = args.output / "task.json"
    if args.overwrite or not index.is_file():
        return
    try:
        data = json.loads(index.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return  # the recorder names what is wrong with it
    source = data.get("source") if isinstance(data, dict) else None
    if not isinstance(source, dict):
        raise InvalidInput(f"{args.output} already holds a demonstration set that 'genlfd teach' did not record "
                           f"({index}); give --overwrite to replace it, or another -o folder")
    if source.get("task") != task.name or source.get("seed") != int(args.seed):
        raise InvalidInput(f"{args.output} holds demonstrations of task {source.get('task')!r} with seed "
                           f"{source.get('seed')!r}; give --task {source.get('task')} --seed {source.get('seed')} "
                           "to go on with it, or --overwrite to replace it")


def main(args: argparse.Namespace) -> int:
    from genlfd.sim.progress import ProgressBar
    from genlfd.sim.scene import Scene
    from genlfd.sim.tasks import get_task
    from genlfd.demos import load_demonstrations
    from genlfd.sim.teacher import record_demonstrations

    from genlfd._arguments import output_folder

    task = get_task(args.task)
    output_folder(args.output)  # before the simulator starts
    _check_before_recording(args, task)
    start = time.perf_counter()
    bar = ProgressBar(args.demos + 1)
    bar.set_stage(f"teaching {task.name}")
    with Scene(gui=args.gui, objects=task.bodies) as scene:
        try:
            demos = record_demonstrations(task, args.output, args.demos, args.seed, scene=scene, overwrite=args.overwrite,
                                          n_validation=1, resume=not args.overwrite,
                                          progress=lambda d, n: bar.advance(1))
        finally:
            bar.close()
    ds = load_demonstrations(args.output)
    print(f"wrote {len(demos)} demonstrations of {task.name} to {args.output} in {time.perf_counter() - start:.1f} s; "
          f"it holds {len(ds.training)} for training {ds.training} and {len(ds.validation)} for validation "
          f"{ds.validation}")
    return 0
