"""The ``genlfd`` command line.

Every module in this package that defines ``register(subparsers)`` adds one command; the command's
parser stores its handler in ``func`` (called with the parsed arguments, returning an exit code).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from genlfd.errors import GenlfdError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="genlfd",
        description="Teach a robot a task from a few demonstrations (TP-GMM with frames found in images).",
    )
    from genlfd import __version__

    parser.add_argument("--version", action="version", version=f"genlfd {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except GenlfdError as error:
        # Errors the user can fix are printed as one line, without a traceback.
        print(f"genlfd {args.command}: {type(error).__name__}: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"genlfd {args.command}: interrupted", file=sys.stderr)
        return 130
