"""Shared plumbing of ``bench`` and ``experiment``: one module per named run."""

from __future__ import annotations

import argparse
import importlib
import pkgutil
from types import ModuleType

from genlfd.report.table import emit_json


def discover(package: ModuleType) -> dict[str, ModuleType]:
    """Map each run's command name (module name with ``-`` for ``_``) to its module."""
    runs = {}
    for info in pkgutil.iter_modules(package.__path__):
        if not info.name.startswith("_"):
            runs[info.name.replace("_", "-")] = importlib.import_module(f"{package.__name__}.{info.name}")
    return dict(sorted(runs.items()))


def register_group(subparsers, command: str, package: ModuleType, help_text: str) -> None:
    parser = subparsers.add_parser(command, help=help_text, description=help_text)
    names = parser.add_subparsers(dest="name", metavar="NAME", required=True)
    for name, module in discover(package).items():
        run_parser = names.add_parser(name, help=getattr(module, "DESCRIPTION", None))
        run_parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
        if hasattr(module, "add_arguments"):
            module.add_arguments(run_parser)
        run_parser.set_defaults(func=_runner(module))


def _runner(module: ModuleType):
    def run(args: argparse.Namespace) -> int:
        result = module.run(args)
        if args.json:
            emit_json(result)
        return 0

    return run
