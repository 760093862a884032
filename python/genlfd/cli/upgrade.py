"""``genlfd upgrade MODEL [-o OUT]``: rewrite a version 1-2 task model as one version 3 file.

Versions 1 and 2 were a JSON file plus a ``.frames.npz`` beside it; version 3 is one file that
the C++ library reads too (docs/task-model-format.md). Without ``-o`` the model is replaced in
place by one rename; the old ``.frames.npz`` is then no longer read and can be deleted.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from genlfd._arguments import description, output_file


def register(subparsers) -> None:
    p = subparsers.add_parser("upgrade", help="rewrite an old task model file as one version 3 file",
                              description=description(__doc__))
    p.add_argument("model", type=Path, help="task model file (any version)")
    p.add_argument("-o", "--output", type=output_file, help="where to write the upgraded model (default: in place)")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from genlfd.task_model import VERSION, TaskModel, check_output

    output = args.output or args.model
    check_output(output)
    with warnings.catch_warnings(record=True) as old:
        warnings.simplefilter("always")
        model = TaskModel.load(args.model)
    if not old and output == args.model:
        print(f"{args.model}: already version {VERSION}; nothing to do")
        return 0
    model.save(output)
    sidecar = args.model.with_name(args.model.stem + ".frames.npz")
    print(f"wrote {output} (version {VERSION}, one file)")
    if old and sidecar.is_file():
        print(f"{sidecar} is no longer needed by {output}")
    return 0
