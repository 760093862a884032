"""``genlfd experiment olf-identifier``: F1 of the OLF identifier (thesis Tables 4.1 and 4.2).

Every frame of OF-OF, OF-OLF and OLF-OLF synthetic runs is classified (OLF is the positive class)
for every cell of K x M x L, with the classifying TP-GMM fitted with and without the
demonstration-aware smoothing, on the same demonstrations (seeds 0..n-1, the generator's
defaults otherwise), by three criteria: the held-out test of whether the local positions turn with
the frame (``criterion="turns"``, docs/rings.md; it uses no fit, so its verdicts are the same with
and without smoothing, and it is the criterion the goal is judged on), the held-out likelihood test
(``criterion="likelihood"``; its component windows come from the classifying fit) and the thesis's
three component criteria (GENLFD.md section 5).
"""

from __future__ import annotations

import time

from genlfd.report.table import format_table

DESCRIPTION = "F1 of the OLF identifier over K x M x L, with and without smoothing (thesis Tables 4.1/4.2)"

KS = (3, 4)
MS = (4, 5, 6)
LS = (0.10, 0.15, 0.20, 0.25)
TRUTH = {"OF-OF": (False, False), "OF-OLF": (False, True), "OLF-OLF": (True, True)}
CRITERIA = ("turns", "likelihood", "thesis")
GOAL = 0.98


def add_arguments(parser) -> None:
    parser.add_argument("--seeds", type=int, default=10, help="synthetic runs per variant and cell (default 10)")
    parser.add_argument("--thesis-data", default=None, metavar="DIR",
                        help="also classify the original's lead frames of the thesis tasks in DIR "
                             "(e.g. ../shared/data/thesis-tasks) and compare with the original's flags")
    parser.add_argument("--windows", type=int, default=0, metavar="N",
                        help="likelihood criterion's windows: 0 (default) the classifying fit's components; "
                             "a power of 2, N, dyadic time windows down to N parts")
    parser.add_argument("--angle-range", type=float, default=None, metavar="RAD",
                        help="half-width of the frames' angle offsets in the generator (default: its own, pi/4)")


def f1_score(tp: int, fp: int, fn: int) -> float:
    """F1 with OLF positive; 1.0 when there is nothing to find and nothing was found."""
    return 1.0 if tp + fp + fn == 0 else 2.0 * tp / (2.0 * tp + fp + fn)


def _tally_nearest_miss(diag: dict, counts: dict) -> None:
    """Count which criteria the most nearly oriented component of a misclassified OF failed."""
    names = ("covers_all", "narrow", "aligned")
    best = min(diag["components"], key=lambda c: sum(not c[n] for n in names))
    key = "+".join(n for n in names if not best[n]) or "none"
    counts[key] = counts.get(key, 0) + 1


def _thesis_tasks(root: str, windows: int = 0) -> dict:
    """Flags of the original's own lead frames (task.json) with and without smoothing."""
    import json
    from pathlib import Path

    import numpy as np

    import genlfd
    from genlfd.rings import identify_olf

    rows, out = [], {}
    crit = {"smoothed": (True, "thesis"), "unsmoothed": (False, "thesis"), "likelihood": (True, "likelihood"),
            "turns": (True, "turns")}
    for task_json in sorted(Path(root).glob("*/task.json")):
        meta = json.loads(task_json.read_text())
        res = meta.get("original_matlab_results", {})
        if "lead_frame_poses_per_demo" not in res:
            continue
        demos = []
        for i in meta["training_demonstrations"]:
            data = np.loadtxt(task_json.parent / f"demo_{i}.csv", delimiter=",", skiprows=1)
            frames = []
            for pose in res["lead_frame_poses_per_demo"][i - 1]:
                a = pose["keypoint_angle_rad"] + np.pi / 2  # the original's world rotation Rot(a + 90 deg)
                frames.append(genlfd.Frame(np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]),
                                           np.array([pose["x_m"], pose["y_m"]])))
            demos.append(genlfd.Demonstration(data[:, [0, 1, 2, 3, 7]], frames))  # t, x, y, z, gripper
        layout = genlfd.DataLayout.planar(extra=("z", "g"))
        models = {sm: genlfd.TPGMM(int(res.get("n_states", 4)), smoothing=sm).fit(demos, layout) for sm in (True, False)}
        flags = {name: [int(f) for f in identify_olf(models[sm], demos, criterion=c, windows=windows)[0]]
                 for name, (sm, c) in crit.items()}
        original = [int(f) for f in res["orientation_less_flags"]]
        agree = lambda f: sum(a == b for a, b in zip(f, original))
        row = [meta["name"], "".join(map(str, original))]
        for name in crit:
            row += ["".join(map(str, flags[name])), agree(flags[name])]
        rows.append(row + [len(original)])
        out[meta["name"]] = {"original": original, "smoothing": flags["smoothed"], "no_smoothing": flags["unsmoothed"],
                             "likelihood": flags["likelihood"], "turns": flags["turns"]}
    print("\nThesis tasks, the original's lead frames (1 = OLF): the thesis criteria with and without smoothing, "
          "the likelihood criterion (smoothed fit's windows) and the turns criterion, vs the original's flags")
    print(format_table(["task", "original", "thesis smoothed", "agree", "thesis unsmoothed", "agree",
                        "likelihood", "agree", "turns", "agree", "frames"], rows))
    return out


def run(args) -> dict:
    import genlfd
    from genlfd.datasets import make_two_frame_task
    from genlfd.rings import identify_olf

    start = time.perf_counter()
    seeds = range(int(getattr(args, "seeds", 10)))
    extra = {}
    if getattr(args, "angle_range", None) is not None:
        extra["angle_range"] = (-args.angle_range, args.angle_range)
    tasks = {}
    for M in MS:
        for L in LS:
            for seed in seeds:
                for variant in TRUTH:
                    task = make_two_frame_task(variant, M, slit_length=L, random_state=seed, **extra)
                    tasks[(M, L, seed, variant)] = (task.demonstrations, task.layout)
    windows = int(getattr(args, "windows", 0) or 0)
    cells, rows = [], {}
    failed = {True: {}, False: {}}  # smoothing -> criterion -> count, over OF frames called OLF
    turns = {}  # the turns criterion uses no fit: one verdict per task, whatever K and smoothing
    for smoothing in (True, False):
        for K in KS:
            for M in MS:
                for L in LS:
                    counts = {c: [0, 0, 0] for c in CRITERIA}  # tp, fp, fn
                    for seed in seeds:
                        for variant, truth in TRUTH.items():
                            demos, layout = tasks[(M, L, seed, variant)]
                            model = genlfd.TPGMM(K, smoothing=smoothing).fit(demos, layout)
                            for c in CRITERIA:
                                if c == "turns":
                                    key = (M, L, seed, variant)
                                    if key not in turns:
                                        turns[key] = identify_olf(model, demos, criterion=c)
                                    flags, diag = turns[key]
                                else:
                                    flags, diag = identify_olf(model, demos, criterion=c, windows=windows)
                                for got, want, d in zip(flags, truth, diag):
                                    if c == "thesis" and got and not want:
                                        _tally_nearest_miss(d, failed[smoothing])
                                    counts[c][0] += bool(got and want)
                                    counts[c][1] += bool(got and not want)
                                    counts[c][2] += bool(want and not got)
                    for c in CRITERIA:
                        tp, fp, fn = counts[c]
                        f1 = f1_score(tp, fp, fn)
                        cells.append({"K": K, "M": M, "L": L, "smoothing": smoothing, "criterion": c, "f1": f1,
                                      "fp": fp, "fn": fn})
                        rows.setdefault((K, M, L), {})[(smoothing, c)] = (f1, fp, fn)
    elapsed = time.perf_counter() - start

    table = []
    for (K, M, L), r in rows.items():
        line = [K, M, f"{round(100 * L)}%"]
        for key in ((True, "turns"), (True, "likelihood"), (True, "thesis")):
            line += list(r[key])
        line.append("1.0")
        for key in ((False, "likelihood"), (False, "thesis")):
            line += list(r[key])
        table.append(line)
    print(f"OLF identifier, F1 with OLF positive over {3 * 2 * len(seeds)} frames per cell "
          f"({len(seeds)} runs each of OF-OF, OF-OLF, OLF-OLF); fp = OF called OLF, fn = OLF called OF")
    print("turns: the held-out test of whether the local positions turn with the frame (docs/rings.md; no fit, "
          "so the same without smoothing); likelihood: the held-out likelihood criterion, windows: "
          f"{'the classifying fit' + chr(39) + 's components' if not windows else f'dyadic, down to {windows} parts'}; "
          "thesis: the three criteria of GENLFD.md 5")
    print(format_table(["K", "M", "L", "F1 turns", "fp", "fn", "F1 likelihood", "fp", "fn", "F1 thesis", "fp", "fn",
                        "thesis 4.1",
                        "no-smooth: likelihood", "fp", "fn", "thesis", "fp", "fn"], table))

    def f1s(smoothing, c):
        return [x["f1"] for x in cells if x["smoothing"] == smoothing and x["criterion"] == c]

    with_s, like_s, thesis_s = f1s(True, "turns"), f1s(True, "likelihood"), f1s(True, "thesis")
    without, like_u = f1s(False, "thesis"), f1s(False, "likelihood")
    mean = lambda v: sum(v) / len(v)
    missed = [f"K={c['K']} M={c['M']} L={round(100 * c['L'])}%" for c in cells
              if c["smoothing"] and c["criterion"] == "turns" and c["f1"] < GOAL]
    print(f"mean / min F1 with smoothing: turns {mean(with_s):.3f} / {min(with_s):.3f}, likelihood "
          f"{mean(like_s):.3f} / {min(like_s):.3f}, thesis criteria "
          f"{mean(thesis_s):.3f} / {min(thesis_s):.3f}; without smoothing: likelihood {mean(like_u):.3f} / "
          f"{min(like_u):.3f}, thesis criteria {mean(without):.3f} / {min(without):.3f} "
          "(thesis: 1.0 in every cell with smoothing (Table 4.1); Table 4.2, without, fails)")
    print(f"goal (turns criterion, F1 >= {GOAL} in every cell with smoothing): "
          f"{'met' if not missed else 'NOT met in ' + str(len(missed)) + ' of ' + str(len(with_s)) + ' cells: ' + ', '.join(missed)}")
    if missed:
        print("why: docs/rings.md")
    for sm in (True, False):
        total = sum(failed[sm].values())
        if total:
            parts = ", ".join(f"{k} {v}" for k, v in sorted(failed[sm].items(), key=lambda kv: -kv[1]))
            print(f"thesis criteria, OF frames called OLF ({'with' if sm else 'without'} smoothing): the component nearest to "
                  f"passing failed: {parts}")
    thesis = _thesis_tasks(args.thesis_data, windows) if getattr(args, "thesis_data", None) else None
    print(f"time: {time.perf_counter() - start:.1f} s")
    return {"thesis_tasks": thesis, "cells": cells, "min_f1_with_smoothing": min(with_s),
            "min_f1_thesis_criteria": min(thesis_s), "min_f1_likelihood_with_smoothing": min(like_s),
            "mean_f1_with_smoothing": mean(with_s), "min_f1_without_smoothing": min(without),
            "min_f1_likelihood_without_smoothing": min(like_u), "likelihood_windows": windows,
            "seconds": round(elapsed, 2)}
