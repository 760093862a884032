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
