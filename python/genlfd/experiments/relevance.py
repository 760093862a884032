"""``genlfd experiment relevance``: finding the 2 true frames among P lead frames (thesis Table 3.2).

Set-up per run (seeded by ``--seed``, P and the run index): the synthetic OF-OF two-frame task of
:func:`genlfd.datasets.make_two_frame_task` (M = 5 demonstrations of T = 200 points, the path
leaves frame 1 along its x-axis and enters frame 2 along its x-axis, 1 cm noise) with P - 2
distractor frames placed at random in every demonstration, independent of the path. The frame
order is shuffled per run, so the true frames sit anywhere among the P (a search that favours low
indices gains nothing). One TP-GMM (K = 4, unsmoothed) is fitted on all P frames per run; one
:class:`genlfd.SubsetReproducer` then serves five searches on the same run:

- ``rl``: the RL search with its default rule (successive elimination, docs/relevance.md);
- ``original_rule``: the same search with the original code's update rule (the default before);
- ``thesis_rule``: the same search with the thesis text's update rule;
- ``exhaustive``: every pair, ranked by the mean training cost (the reference answer);
- ``importance``: the two largest importance scores of Alizadeh et al.;
- ``auto``: :func:`genlfd.choose_n_relevant` over k = 1..3 (exhaustive up to 1500 subsets, RL
  beyond), which must find both how many frames the task needs (2) and which.

A run succeeds when the chosen pair is exactly the true pair. Success rates are fractions (0-1).
The thesis reports 85-100% over P = 5..35 (20 runs each); the per-P figures are not in our spec, so
the range is printed beside every row.
"""

from __future__ import annotations

import time

import numpy as np

DESCRIPTION = "relevant-frame search: success at finding the 2 true frames among P (thesis Table 3.2)"

FRAME_COUNTS = (5, 10, 15, 20, 25, 30, 35, 50, 100)
PUBLISHED = "0.85-1.00"
AUTO_MAX_SUBSETS = 1500
METHODS = {
    "rl": dict(method="rl"),
    "original_rule": dict(method="rl", update="original"),
    "thesis_rule": dict(method="rl", update="thesis"),
    "exhaustive": dict(method="exhaustive"),
    "importance": dict(method="importance"),
}


def add_arguments(parser) -> None:
    from genlfd._arguments import seed

    parser.add_argument("--runs", type=int, default=20, help="runs per P (default 20, as the thesis)")
    parser.add_argument("--frames", type=int, nargs="+", default=list(FRAME_COUNTS), metavar="P",
                        help="lead-frame counts P (default 5 10 ... 35 50 100)")
    parser.add_argument("--seed", type=seed, default=0, help="base seed of the set-ups and searches")


def make_run(n_frames: int, seed: int):
    """One run's demonstrations, layout and true pair.

    Returns
    -------
    demos : list of Demonstration, M = 5, each with ``n_frames`` frames
    layout : DataLayout
    truth : list of 2 ints, ascending: the positions of the task's two frames
    """
    from genlfd.datasets import make_demonstration, make_two_frame_task

    if n_frames < 2:
        raise ValueError(f"need at least the 2 true frames, got P = {n_frames}")
    task = make_two_frame_task("OF-OF", n_demos=5, n_distractors=n_frames - 2, random_state=seed)
    order = np.random.default_rng([seed, 1]).permutation(n_frames)
    demos = [make_demonstration(p, A[order], b[order])
             for p, A, b in zip(task.paths, task.frame_matrices, task.frame_origins)]
    truth = sorted(int(np.flatnonzero(order == f)[0]) for f in (0, 1))
    return demos, task.layout, truth


def run_one(n_frames: int, seed: int) -> dict:
    """Fit once, search four ways; per method whether it found the true pair and its cost (m)."""
    import genlfd

    demos, layout, truth = make_run(n_frames, seed)
    start = time.perf_counter()
    model = genlfd.TPGMM(4).fit(demos, layout=layout)
    fitted = time.perf_counter()
    rep = genlfd.SubsetReproducer(model, demos)
    out = {"truth_cost": rep.mean_cost(truth)}
    for name, kwargs in METHODS.items():
        s = genlfd.RelevantFrameSearch(2, random_state=seed, **kwargs).fit(None, reproducer=rep)
        out[name] = s.relevant_.tolist() == truth
        out[name + "_cost"] = s.cost_
        out[name + "_reproductions"] = s.n_reproductions_
    choice = genlfd.choose_n_relevant(rep, 3, max_subsets=AUTO_MAX_SUBSETS, random_state=seed)
    out["auto"] = choice.n_relevant == 2 and list(choice.relevant) == truth
    out["auto_k"] = choice.n_relevant
    out["fit_s"] = fitted - start
    out["search_s"] = time.perf_counter() - fitted
    return out


def run(args) -> dict:
    from genlfd.report.table import format_table

    if args.runs < 1:
        raise SystemExit("--runs must be at least 1")
    if min(args.frames) < 2:
        raise SystemExit("--frames: every P must be at least 2")
    start = time.perf_counter()
    rows = []
    for P in args.frames:
        runs = [run_one(P, args.seed * 1_000_003 + 1000 * P + r) for r in range(args.runs)]
        row = {"P": P, "runs": args.runs}
        for name in [*METHODS, "auto"]:
            row[name + "_success"] = float(np.mean([r[name] for r in runs]))
        row["budget"] = 10 * P * 2  # today's RL budget, 10 P nbRelev reproductions
        for name in ("rl", "original_rule", "exhaustive"):
            row[name + "_reproductions"] = int(max(r[name + "_reproductions"] for r in runs))
        row["rl_cost_mm"] = 1e3 * float(np.median([r["rl_cost"] for r in runs]))
        row["truth_cost_mm"] = 1e3 * float(np.median([r["truth_cost"] for r in runs]))
        row["fit_s"] = float(np.median([r["fit_s"] for r in runs]))
        row["search_ms"] = 1e3 * float(np.median([r["search_s"] for r in runs]))
        rows.append(row)
    total = time.perf_counter() - start

    columns = ["P", "runs", "rl", "original rule", "thesis rule", "exhaustive", "importance", "auto k",
               "published", "rl repro", "10 P k", "exh. repro", "rl cost mm", "true-pair cost mm", "fit s",
               "searches ms"]
    print("Finding the 2 true frames among P lead frames (success rate, 0-1; thesis Table 3.2)")
    print(format_table(columns, [[r["P"], r["runs"], r["rl_success"], r["original_rule_success"],
                                  r["thesis_rule_success"], r["exhaustive_success"], r["importance_success"],
                                  r["auto_success"], PUBLISHED, r["rl_reproductions"], r["budget"],
                                  r["exhaustive_reproductions"], r["rl_cost_mm"], r["truth_cost_mm"], r["fit_s"],
                                  r["search_ms"]]
                                 for r in rows]))
    print("rl: the default rule (successive elimination); original / thesis rule: the policy updates of "
          "GENLFD.md section 8")
    print("rl repro / exh. repro: most demonstrations reproduced by one search over the runs; 10 P k: the "
          "original's budget")
    print("auto k: choose_n_relevant over k = 1..3 found k = 2 and the true pair")
    print("costs: median over runs of the mean training x-y error of the chosen pair / the true pair; "
          "fit s and search ms: medians per run")
    print(f"total run time {total:.1f} s")
    return {
        "rows": rows,
        "min_rl_success": min(r["rl_success"] for r in rows),
        "min_original_rule_success": min(r["original_rule_success"] for r in rows),
        "min_thesis_rule_success": min(r["thesis_rule_success"] for r in rows),
        "max_rl_budget_fraction": max(r["rl_reproductions"] / r["budget"] for r in rows),
        "min_exhaustive_success": min(r["exhaustive_success"] for r in rows),
        "min_auto_success": min(r["auto_success"] for r in rows),
        "published_success_range": [0.85, 1.0],
        "runs": args.runs,
        "seed": args.seed,
        "total_seconds": total,
    }
