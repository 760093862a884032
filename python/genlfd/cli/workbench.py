"""``genlfd workbench [DIR] [--task T] [--port P]``: a browser workbench over a demonstration folder.

Record demonstrations by clicking waypoints in the simulated workcell (``--task``) or by drawing on
photos, train, inspect what training chose, test on a new scene and export the task model and the
path. Listens on 127.0.0.1 only; the first line printed is the address with its access token.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from genlfd._arguments import description


def _size(text: str) -> tuple:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"image size must be WIDTHxHEIGHT, e.g. 960x720, got {text!r}") from None
    if w < 64 or h < 64:
        raise argparse.ArgumentTypeError(f"image size must be at least 64x64, got {text!r}")
    return w, h


def _megabytes(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--max-upload-mb must be a number, got {text!r}") from None
    if not 0 < v <= 4096:
        raise argparse.ArgumentTypeError(f"--max-upload-mb must be in (0, 4096], got {text!r}")
    return v


def register(subparsers) -> None:
    from genlfd.sim.tasks import TASKS

    p = subparsers.add_parser("workbench", help="a browser workbench: record, train, inspect and test",
                              description=description(__doc__))
    p.add_argument("folder", nargs="?", type=Path, default=Path("demos"),
                   help="demonstration folder (created on the first save; default: ./demos)")
    p.add_argument("--task", default=None,
                   help=f"start the simulated workcell with this task (known: {', '.join(sorted(TASKS))})")
    p.add_argument("--port", type=int, default=8765, help="port on 127.0.0.1; 0 picks a free one (default: 8765)")
    p.add_argument("--max-upload-mb", type=_megabytes, default=50.0, help="largest photo accepted (default: 50)")
    p.add_argument("--image-size", type=_size, default=None,
                   help="the workcell camera's WIDTHxHEIGHT (default: the simulator's, 960x720)")
    p.add_argument("--seed", type=int, default=0, help="seed of the shuffled scenes (default: 0)")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from genlfd.errors import InvalidInput
    from genlfd.workbench.server import serve
    from genlfd.workbench.session import Workbench

    if not 0 <= args.port <= 65535:
        raise InvalidInput(f"--port must be 0 .. 65535, got {args.port}")
    bench = Workbench(args.folder, task=args.task, image_size=args.image_size, seed=args.seed)
    serve(bench, port=args.port, max_upload_mb=args.max_upload_mb)
    return 0
