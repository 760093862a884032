"""``genlfd bench rings``: TP-GMR with rings, beside plain TP-GMR, for 200 steps.

Data: the fixed-seed synthetic OLF-OLF task (``genlfd.datasets``), M = 5 demonstrations of
T = 200 points, K = 4, P in {2, 5, 25} frames (the extra frames are distractors), D = 3 (t, x, y)
and, for P = 2, D = 5 (t, x, y, z, g). Two flag sets: the identifier's own, and every frame an
OLF (the worst case: each ring looks at P - 1 others at every step). Each figure is the median of
``--repeats`` runs of 200 reproductions after a warm-up, timed through Python for new frames.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

DESCRIPTION = "TP-GMR with rings (200 steps) for P = 2, 5, 25, beside plain TP-GMR"

THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
TARGET_US = 100.0


def add_arguments(parser) -> None:
    parser.add_argument("--repeats", type=int, default=9, help="timed runs per figure (median; at least 7)")


def _single_threaded() -> bool:
    return all(os.environ.get(v) == "1" for v in THREAD_VARS)


def _reexec_single_threaded() -> None:
    if _single_threaded() or sys.argv[1:3] != ["bench", "rings"]:
        return
    for var in THREAD_VARS:
        os.environ[var] = "1"
    sys.stdout.flush()
    os.execv(sys.executable, [sys.executable, "-m", "genlfd", *sys.argv[1:]])


def median_us(fn, repeats: int, inner: int = 200) -> float:
    """Median wall time of one ``fn()`` in microseconds over ``repeats`` runs of ``inner`` calls."""
    for _ in range(10):
        fn()
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(inner):
            fn()
        runs.append((time.perf_counter() - start) / inner)
    return float(np.median(runs)) * 1e6


def _case(n_frames: int, n_dims: int, repeats: int) -> dict:
    import genlfd
    from genlfd.datasets import make_two_frame_task

    extra = ("z", "g") if n_dims == 5 else ()
    task = make_two_frame_task("OLF-OLF", 5, n_distractors=n_frames - 2, extra=extra, random_state=0)
    demos, layout = task.demonstrations, task.layout
    model = genlfd.RingTPGMM(4).fit(demos, layout)
    all_olf = genlfd.RingTPGMM.from_parts(model.tpgmm_, [True] * n_frames, model.ring_models_)
    frames, _ = task.sample_scene(np.random.default_rng(1))
    t = model.time_grid_
    inner = 200 if n_frames < 25 else 50
    return {
        "P": n_frames, "D": n_dims, "olf_frames": int(model.olf_flags_.sum()),
        "rings_us": median_us(lambda: model.reproduce(frames, t), repeats, inner),
        "rings_all_olf_us": median_us(lambda: all_olf.reproduce(frames, t), repeats, inner),
        "plain_us": median_us(lambda: model.reproduce(frames, t, rings=False), repeats, inner),
        "core_tpgmr_us": median_us(lambda: model.tpgmm_.reproduce(frames, t=t), repeats, inner),
    }


def run(args) -> dict:
    from genlfd.report.table import format_table

    _reexec_single_threaded()
    start = time.perf_counter()
    repeats = max(7, int(getattr(args, "repeats", 9)))
    rows = [_case(p, 3, repeats) for p in (2, 5, 25)] + [_case(2, 5, repeats)]
    print(f"TP-GMR with rings, 200 steps, K=4, medians of {repeats} runs after warm-up, through Python; "
          f"one thread: {_single_threaded()}")
    print(format_table(
        ["P", "D", "OLF frames", "rings us", "rings, all OLF us", "plain (rings off) us", "core TPGMM us"],
        [[r["P"], r["D"], f"{r['olf_frames']}/{r['P']}", r["rings_us"], r["rings_all_olf_us"], r["plain_us"],
          r["core_tpgmr_us"]] for r in rows]))
    two = rows[0]
    met = two["rings_us"] <= TARGET_US
    print(f"tpgmr_rings_2frames_us = {two['rings_us']:.1f} (target <= {TARGET_US:g}: {'met' if met else 'NOT met'})")
    print(f"time: {time.perf_counter() - start:.1f} s")
    by = {(r["P"], r["D"]): r for r in rows}
    return {
        "tpgmr_rings_2frames_us": two["rings_us"],
        "tpgmr_rings_5frames_us": by[(5, 3)]["rings_us"],
        "tpgmr_rings_25frames_us": by[(25, 3)]["rings_us"],
        "tpgmr_rings_25frames_all_olf_us": by[(25, 3)]["rings_all_olf_us"],
        "tpgmr_plain_2frames_us": two["plain_us"],
        "target_met": met,
        "single_thread": _single_threaded(),
        "repeats": repeats,
        "rows": rows,
    }
