"""``genlfd evaluate --task T --trials N --seed S [--jobs J] [--json]``: success rate in new scenes.

Teaches M demonstrations (``--demos M``, as ``teach`` and ``demo`` count them; or reads a
recorded folder with ``--from DIR``), trains the TP-GMM, runs it in N new
random scenes and judges each from the simulator's ground truth, with the failure breakdown of
thesis Table 3.4 and the fixed-path baseline (the mean demonstrated path replayed) on the same scenes.
``--task all`` does so for each task of the thesis and prints one table.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from genlfd._arguments import positive, seed
from genlfd.report.table import emit_json


def register(subparsers) -> None:
    from genlfd.sim.run import ALL_TASKS
    from genlfd.sim.tasks import TASKS

    parser = subparsers.add_parser(
        "evaluate",
        help="success rate of the learnt task in new simulated scenes, beside the oracle and the fixed-path baseline",
        description="Teach (or read) demonstrations, train, and test in new simulated scenes. The model sees only the "
        "camera; the oracle is the same model given the true frame poses; the baseline replays the mean path.",
    )
    parser.add_argument("--task", default="pick-and-place",
                        help=f"task name (known: {', '.join(sorted(TASKS))}), or all: {', '.join(ALL_TASKS)}")
    parser.add_argument("--trials", type=int, default=100, help="new scenes to test in (default: %(default)s)")
    parser.add_argument("--seed", type=seed, default=0, help="seed of demonstrations, model and scenes (default: %(default)s)")
    parser.add_argument("--demos", type=int, default=5,
                        help="training demonstrations to teach, as in teach and demo (default: %(default)s)")
    parser.add_argument("--from", dest="folder", type=Path, default=None, metavar="DIR",
                        help="train on this demonstration folder recorded for --task (its training split) instead of teaching")
    parser.add_argument("--components", type=positive, default=None,
                        help="TP-GMM components K (default: chosen on held-out demonstrations, as genlfd train does)")
    parser.add_argument("--model", choices=("tpgmm", "ring"), default=None,
                        help="tpgmm: TP-GMM whose orientation-less frames are chosen leave-one-out; ring: RingTPGMM "
                        "(ring Gaussians around orientation-less leads, GENLFD.md 5-7) (default: chosen on held-out "
                        "demonstrations, as genlfd train does)")
    parser.add_argument("--frames", choices=("image", "known"), default="image",
                        help="image: frames found in the camera image (the robot's only sensor); known: the objects' "
                        "true poses, for comparison (default: %(default)s)")
    parser.add_argument("--jobs", type=int, default=None,
                        help="processes testing scenes in parallel; the results equal a serial run's "
                        "(default: the cores, %(default)s = all)")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    parser.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from genlfd.errors import InvalidInput
    from genlfd.sim.run import ALL_TASKS, all_tasks_table, default_jobs, model_name, print_evaluation_summary, run_evaluate
    from genlfd.sim.tasks import get_task

    names = ALL_TASKS if args.task == "all" else (args.task,)
    for name in names:
        get_task(name)  # an unknown name fails before anything is built
    if args.trials < 1:
        raise InvalidInput(f"--trials must be at least 1, got {args.trials}")
    if args.jobs is not None and args.jobs < 1:
        raise InvalidInput(f"--jobs must be at least 1, got {args.jobs}")
    if args.folder is not None and len(names) > 1:
        raise InvalidInput("--from holds one task's demonstrations; give --task with it, not all")
    if args.demos < 2:
        raise InvalidInput(f"--demos must be at least 2 (a model learns from how demonstrations differ), got {args.demos}")
    if isinstance(args.components, int) and args.components < 1:  # before the demonstrations are taught
        raise InvalidInput(f"--components must be a positive integer, got {args.components}")
    jobs = args.jobs or default_jobs()
    results = {}
    for name in names:
        result = run_evaluate(name, args.trials, args.seed, demos_folder=args.folder, n_demos=args.demos,
                              n_components=args.components, show_progress=sys.stderr.isatty() or not args.json,
                              model=args.model, frames=args.frames, jobs=jobs)
        print(f"{result['task']}: {result['n_trials']} new scenes, seed {result['seed']}, {model_name(result)} "
              f"on {result['n_demos']} demonstrations")
        print_evaluation_summary(result)
        print()
        results[name] = result
    if len(names) > 1:
        print(all_tasks_table(results))
    if args.json:
        emit_json({"tasks": results} if len(names) > 1 else results[names[0]])
    return 0
