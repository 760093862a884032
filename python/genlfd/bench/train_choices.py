"""``genlfd bench train-choices``: what it costs that ``genlfd train`` chooses its settings.

For every task under ../shared/data/thesis-tasks, ``genlfd train`` is run as a user runs it, in a
fresh process (import and all), two ways taking turns so that a load change on a shared machine
hits both alike:

* ``fixed``: the settings the choices replace, given as options (``--model tpgmm --components 10
  --min-group-size 2 --n-relevant auto --timing as-regressed``: the defaults of the ``genlfd
  train`` before the choices), or ``--baseline-source DIR``'s own ``genlfd train`` with no options (e.g. the
  main branch's python/ folder, to time the command as it was), or with those settings
  (``--baseline-fixed``: the command as it was, with the settings the choices replace);
* ``auto``: no options; the group size, relevant frames, model kind, K and the timing are chosen
  leave-one-out.

Per task: the median wall time of each, their ratio, and ``genlfd validate``'s d_total on the
folder's validation demonstration (demo 6) for both models. Target: auto <= 3 x fixed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

DESCRIPTION = "genlfd train with its settings chosen leave-one-out against fixed settings (time, demo 6 d_total)"
FIXED = ["--model", "tpgmm", "--components", "10", "--min-group-size", "2", "--n-relevant", "auto", "--timing",
         "as-regressed"]
TARGET_RATIO = 3.0


def add_arguments(parser) -> None:
    from genlfd.experiments.thesis_tasks import DATA

    parser.add_argument("--data", type=Path, default=DATA, help="folder of thesis tasks (default: ../shared/data/thesis-tasks)")
    parser.add_argument("--tasks", nargs="+", default=None, metavar="TASK", help="only these tasks")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs of each way per task (median; default 3)")
    parser.add_argument("--baseline-source", type=Path, default=None, metavar="DIR",
                        help="a python/ folder whose genlfd train (no options) is the baseline, instead of this "
                        "genlfd train with the fixed settings")
    parser.add_argument("--baseline-fixed", action="store_true",
                        help="give --baseline-source's genlfd train the fixed settings too: an earlier version "
                        "with the settings the choices replace, so that a speed-up both ways share (one "
                        "keypoint detection per image) does not read as a dearer choice")


def _genlfd(args: list, source: Path, ok=(0,)) -> tuple:
    """``python -m genlfd ARGS`` with ``source`` first on the path: (seconds, stdout)."""
    env = {**os.environ, "PYTHONPATH": str(source)}
    start = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "genlfd", *args], env=env, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if run.returncode not in ok:
        raise RuntimeError(f"genlfd {' '.join(args)} failed ({run.returncode}): {run.stderr.strip()[-2000:]}")
    return seconds, run.stdout


def _last_json(stdout: str) -> dict:
    return json.loads(stdout.strip().splitlines()[-1])


def _validate(folder: Path, model: Path, source: Path) -> dict:
    _, out = _genlfd(["validate", str(folder), str(model), "--json"], source, ok=(0, 1))  # 1: not found
    result = _last_json(out)
    row = result["rows"][0]
    return {"d_total": row["d_total"], "not_found": row.get("not_found")}


def run(args) -> dict:
    import genlfd
    from genlfd.report.table import format_table

    here = Path(genlfd.__file__).resolve().parents[1]
    root = Path(args.data)
    names = sorted(p.name for p in root.iterdir() if (p / "task.json").is_file()) if root.is_dir() else []
    if args.tasks:
        names = [n for n in names if n in args.tasks]
    repeats = max(1, int(args.repeats))
    base_source = Path(args.baseline_source).resolve() if args.baseline_source else here
    base_opts = FIXED if not args.baseline_source or getattr(args, "baseline_fixed", False) else []
    tasks = {}
    with tempfile.TemporaryDirectory(prefix="genlfd-bench-train-choices-") as tmp:
        for name in names:
            folder = root / name
            models = {w: Path(tmp) / f"{name}-{w}.model" for w in ("fixed", "auto")}
            times = {"fixed": [], "auto": []}
            summary = None
            for _ in range(repeats):
                t, _ = _genlfd(["train", str(folder), "-o", str(models["fixed"]), *base_opts], base_source)
                times["fixed"].append(t)
                t, out = _genlfd(["train", str(folder), "-o", str(models["auto"]), "--json"], here)
                times["auto"].append(t)
                summary = _last_json(out)
            entry = {w: float(np.median(v)) for w, v in times.items()}
            entry["ratio"] = entry["auto"] / entry["fixed"]
            entry["validate_fixed"] = _validate(folder, models["fixed"], base_source)
            entry["validate_auto"] = _validate(folder, models["auto"], here)
            entry["chosen"] = {k: c["value"] for k, c in summary.get("choices", {}).items()}
            entry["relevant"] = [r["frame"] for r in summary.get("relevant", [])]
            tasks[name] = entry

    def mm(v):
        return "not found" if v["d_total"] is None else f"{v['d_total'] * 1000:.1f}"

    baseline = (f"{base_source} " if args.baseline_source else "") + " ".join(["genlfd train", *base_opts])
    print(f"genlfd bench train-choices: median of {repeats} runs in alternation; fixed = {baseline}; "
          "auto = genlfd train (no options)")
    print(format_table(["task", "fixed s", "auto s", "auto / fixed", "chosen (group size, K, model)", "frames",
                        "demo 6 d_total mm fixed", "auto"],
                       [[n, e["fixed"], e["auto"], e["ratio"],
                         f"{e['chosen'].get('min_group_size', '-')}, {e['chosen'].get('n_components')}, "
                         f"{e['chosen'].get('model')}", ", ".join(e["relevant"]), mm(e["validate_fixed"]),
                         mm(e["validate_auto"])] for n, e in tasks.items()]))
    worst = max((e["ratio"] for e in tasks.values()), default=float("nan"))
    met = bool(tasks) and worst <= TARGET_RATIO
    print(f"largest ratio {worst:.2f} (target <= {TARGET_RATIO:g}): {'met' if met else 'NOT met'}")
    return {"tasks": tasks, "repeats": repeats, "baseline": baseline, "largest_ratio": worst,
            "target_ratio": TARGET_RATIO, "target_met": met}
