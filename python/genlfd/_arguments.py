"""Argument types shared by the commands, bench and experiment: each refuses a bad value by name before any work."""

from __future__ import annotations

import argparse

MAX_SEED = 2**32 - 1  # numpy's generators and the core's engines take any seed in this range


def seed(text: str) -> int:
    """A seed: an integer 0 .. 2**32 - 1 (argparse names the option in its error)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer from 0 to {MAX_SEED}, got {text!r}") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be an integer from 0 to {MAX_SEED}, got {text}")
    return value


def positive(text: str) -> int:
    """A positive integer (argparse names the option in its error)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def output_folder(path) -> "Path":
    """An output folder the command may create or fill: refused by name before any work when it
    is an existing file, the file system's root or the home folder itself, or a name too long."""
    import os
    from pathlib import Path

    from genlfd.errors import InvalidInput

    def exists(p: Path) -> bool:
        try:
            return p.exists()
        except OSError:  # a name too long to stat
            return False

    path = Path(path)
    existing = next((p for p in path.parents if exists(p)), Path("."))
    limit = os.pathconf(existing, "PC_NAME_MAX")
    long = [part for part in path.parts if len(os.fsencode(part)) > limit]
    if long:
        raise InvalidInput(f"{path}: the name {long[0][:40]}... is {len(long[0])} characters, at most {limit} fit")
    if path.exists() and not path.is_dir():
        raise InvalidInput(f"{path} is a file; give a folder to write into (it is created if needed)")
    resolved = path.resolve()
    if resolved == Path(resolved.anchor) or resolved == Path.home().resolve():
        raise InvalidInput(f"{path} is {resolved}; give a folder of its own (e.g. {path / 'genlfd-out'})")
    return path


def output_file(text: str) -> "Path":
    """A file to write, as given on the command line: a name ending in '/' means a folder (pathlib
    would drop the slash and write a file of that name), and '-' is kept for commands that print."""
    import os
    from pathlib import Path

    if text.endswith(os.sep) or (os.altsep and text.endswith(os.altsep)):
        raise argparse.ArgumentTypeError(f"{text!r} names a folder; give a file name such as {text}task.model")
    return Path(text)


def description(doc: str) -> str:
    """A command's ``--help`` description: the first paragraph of its module docstring, with the
    reStructuredText markup the docs need (double backticks, ``:func:`~genlfd.x```) taken out, so
    a terminal shows plain words."""
    import re

    text = doc.strip().split("\n\n")[0]
    text = re.sub(r":[a-z]+:`~?([^`]+)`", lambda m: m.group(1).split(".")[-1] if "~" in m.group(0) else m.group(1), text)
    return text.replace("``", "")
