"""``genlfd validate DIR MODEL [--json]``: reproduce a folder's validation demonstrations.

Frames come from the model's own source (localised in each validation image for image models,
the folder's known frames otherwise). Prints d_total, d_start, d_end (x-y) per demonstration and
their mean in millimetres, as every command's tables do; ``--json`` gives them in metres, as every
machine-read output does.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from genlfd._arguments import description
from genlfd.report.table import emit_json, format_table


def register(subparsers) -> None:
    p = subparsers.add_parser("validate", help="reproduce the validation demonstrations and measure the error",
                              description=description(__doc__))
    p.add_argument("folder", type=Path, help="demonstration folder")
    p.add_argument("model", type=Path, help="task model file written by 'genlfd train'")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from genlfd.pipeline import validate
    from genlfd.task_model import TaskModel

    model = TaskModel.load(args.model)
    result = validate(args.folder, model)
    print(f"{result['task']}: {result['model']} with {result['source']} frames {', '.join(result['frames'])}")
    fmt = lambda v: "not found" if v is None else f"{v * 1000:.1f}"  # noqa: E731  (metres -> mm)
    rows = [[r["demo"], fmt(r["d_total"]), fmt(r["d_start"]), fmt(r["d_end"]), ",".join(r["inferred"]) or "-"]
            for r in result["rows"]]
    m = result["mean"]
    rows.append(["mean", fmt(m["d_total"]), fmt(m["d_start"]), fmt(m["d_end"]), ""])
    print(format_table(["demo", "d_total mm", "d_start mm", "d_end mm", "inferred frames"], rows))
    for r in result["rows"]:
        if "not_found" in r:
            print(f"demo {r['demo']}: {r['not_found']}")
    if args.json:
        emit_json(result)
    if result["not_found"] == len(result["rows"]):
        # Nothing was validated: a script that checks the exit code must not read this as a pass.
        print(f"genlfd validate: no validation demonstration could be reproduced ({result['not_found']} of "
              f"{len(result['rows'])} not found)", file=sys.stderr)
        return 1
    return 0
