"""Readable tables and the one-JSON-object-last convention shared by the commands, bench and experiment."""

from __future__ import annotations

import json
import math
from typing import Any, Iterable, Sequence

#: Path metrics that are ratios (dimensionless); every other path metric is a distance in metres.
#: Tables and pages show distances in millimetres; JSON keeps metres.
RATIO_METRICS = ("efficiency", "length_ratio", "length_ratio_beside", "length_ratio_in_way", "extra_turns_beside",
                 "spine_coverage")


def format_table(columns: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """Return ``rows`` as an aligned plain-text table with a header line."""
    cells = [[_cell(v) for v in row] for row in rows]
    widths = [len(c) for c in columns]
    for row in cells:
        for i, v in enumerate(row):
            widths[i] = max(widths[i], len(v))
    line = lambda vals: "  ".join(v.rjust(w) if i else v.ljust(w) for i, (v, w) in enumerate(zip(vals, widths)))
    out = [line(list(columns)), line(["-" * w for w in widths])]
    out += [line(row) for row in cells]
    return "\n".join(out)


def _cell(value: Any) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if value != 0 and (abs(value) >= 1e5 or abs(value) < 1e-3):
            return f"{value:.3e}"
        return f"{value:.4g}" if abs(value) < 100 else f"{value:.1f}"
    return str(value)


def emit_json(obj: dict[str, Any]) -> None:
    """Print ``obj`` as the last line of output: one JSON object, no NaN."""
    print(json.dumps(obj, sort_keys=True, allow_nan=False))
