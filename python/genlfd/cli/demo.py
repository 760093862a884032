"""``genlfd demo``: the end-to-end example.

By default the simulated UR5 workcell (:func:`run_simulated`): record 5 demonstrations with the
scripted teacher, train, test in 20 new scenes beside the fixed-path baseline, print the success
rate and path metrics and write a report folder with an index.html. ``--synthetic`` runs the
synthetic two-frame task instead (:func:`run_synthetic`): generate demonstrations, train a TP-GMM,
reproduce paths for new frame poses, print the errors against the noise-free ground truth and
write a PNG plot.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from genlfd._arguments import seed
from genlfd.report.table import format_table


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "demo",
        help="run the end-to-end example and write its report",
        description="Train on demonstrations, reproduce for new scenes, print errors and write a plot.",
    )
    parser.add_argument("--synthetic", action="store_true", help="the synthetic two-frame slit task instead of the simulated workcell")
    parser.add_argument("-o", "--output", type=Path, default=Path("genlfd-report"), help="report folder (default: %(default)s)")
    parser.add_argument("--seed", type=seed, default=0, help="seed of the data and the model (default: %(default)s)")
    parser.add_argument("--demos", type=_at_least(2), default=5, help="training demonstrations M (default: %(default)s)")
    parser.add_argument("--scenes", type=_at_least(1), default=None,
                        help="held-out scenes to reproduce (default: 20 simulated, 5 synthetic)")
    parser.add_argument("--task", default="pick-and-place", help="simulated task (default: %(default)s)")
    parser.add_argument("--model", choices=("tpgmm", "ring"), default=None,
                        help="simulated run: TP-GMM (orientation-less frames chosen leave-one-out) or RingTPGMM "
                        "(default: chosen on held-out demonstrations, as genlfd train does)")
    parser.add_argument("--frames", choices=("image", "known"), default="image",
                        help="simulated run: frames found in the camera image, or the objects' true poses "
                        "(default: %(default)s)")
    parser.set_defaults(func=main)


def _at_least(low: int):
    def parse(text: str) -> int:
        value = int(text)
        if value < low:
            raise argparse.ArgumentTypeError(f"must be an integer >= {low}, got {text}")
        return value

    return parse


def main(args: argparse.Namespace) -> int:
    from genlfd._arguments import output_folder

    output_folder(args.output)  # a file, the root or a name too long: refused before any work
    if args.synthetic:
        if args.scenes is None:
            args.scenes = 5
        return run_synthetic(args)
    return run_simulated(args)


def run_simulated(args: argparse.Namespace) -> int:
    """The simulated workcell end to end (genlfd.sim.run.run_demo); returns the exit code."""
    from genlfd.sim.run import print_demo_summary, run_demo

    summary = run_demo(args.output, seed=args.seed, n_demos=args.demos, n_scenes=args.scenes or 20, task_name=args.task,
                       model=args.model, frames=args.frames)
    print_demo_summary(summary)
    return 0


def run_synthetic(args: argparse.Namespace) -> int:
    """Synthetic OF-OF two-frame task end to end; returns the exit code."""
    import genlfd
    from genlfd.datasets import make_frames, make_two_frame_task
    from genlfd.report.plot import GREY, PALETTE, Canvas, bounds_of, save_png

    start = time.perf_counter()
    task = make_two_frame_task("OF-OF", n_demos=args.demos, random_state=args.seed)
    model = genlfd.TPGMM(n_components=4, random_state=args.seed).fit(task.demonstrations, layout=task.layout)
    print(f"trained TP-GMM: K=4, P={task.n_frames}, M={task.n_demos}, T={task.t.size}; "
          f"EM {model.n_iter_} iterations, converged {model.converged_}")

    rng = np.random.default_rng(args.seed + 1000)
    scenes, rows = [], []
    for i in range(args.scenes):
        A, b, truth = task.scene_arrays(task.sample_poses(rng))
        means, _ = model.reproduce(make_frames(A, b), t=task.t)
        err = np.linalg.norm(means[:, :2] - truth[:, 1:3], axis=1)
        scenes.append((A, b, truth, means))
        rows.append([i, err.mean(), err[0], err[-1], err.max()])
    bound = 3 * task.noise + 0.01 * task.distance
    d_total = float(np.mean([r[1] for r in rows]))
    mean = ["mean", d_total, np.mean([r[2] for r in rows]), np.mean([r[3] for r in rows]), np.max([r[4] for r in rows])]
    print()
    # Millimetres, as every command's tables (the distances are metres in the model and its files).
    print("held-out scenes inside the training range: x-y error to the noise-free path")
    print(format_table(["scene", "d_total mm", "d_start mm", "d_end mm", "max mm"],
                       [[r[0]] + [round(float(v) * 1000, 1) for v in r[1:]] for r in rows + [mean]]))
    print(f"mean d_total {d_total * 1000:.1f} mm; bound 3 sigma + 1% of the frame distance = {bound * 1000:.1f} mm: "
          f"{'within' if d_total <= bound else 'OUTSIDE'}")

    args.output.mkdir(parents=True, exist_ok=True)
    model_path = args.output / "synthetic-model.json"
    model.save(str(model_path))

    everything = [task.paths[:, :, 1:3], task.frame_origins] + [s[2][:, 1:3] for s in scenes]
    bounds = bounds_of(*everything)
    left = Canvas(bounds, title=f"{task.n_demos} demonstrations (OF-OF slit task)")
    for m in range(task.n_demos):
        left.polyline(task.paths[m][:, 1:3], PALETTE[m % len(PALETTE)], label="demonstrations" if m == 0 else None)
        for p in range(2):
            left.frame(task.frame_matrices[m, p], task.frame_origins[m, p], label=f"{p + 1}" if m == 0 else None)
    right = Canvas(bounds, title="new frame poses: reproduction vs ground truth")
    for i, (A, b, truth, means) in enumerate(scenes):
        colour = PALETTE[i % len(PALETTE)]
        right.polyline(truth[:, 1:3], GREY, 3, label="ground truth")
        right.polyline(means[:, :2], colour, 2, label="TP-GMR" if i == 0 else None)
        for p in range(2):
            right.frame(A[p], b[p])
    plot_path = save_png(args.output / "synthetic.png", [left.finish(), right.finish()])
    print(f"wrote {plot_path} and {model_path} in {time.perf_counter() - start:.1f} s")
    return 0
