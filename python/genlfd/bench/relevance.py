"""``genlfd bench relevance``: relevant-frame search times, and what caching the per-frame GMRs buys.

Data: the set-up of ``genlfd experiment relevance`` (synthetic OF-OF task, M = 5, T = 200, P - 2
random distractors), one fit per P. Timed, each the median of ``--repeats`` runs after a warm-up:

- ``reproducer_ms``: building the :class:`genlfd.SubsetReproducer` (GMR of every frame in every
  demonstration, world precisions);
- ``rl_ms``: the RL search (10 P nbRelev iterations) on that reproducer;
- ``rl_uncached_ms``: the same iterations (same subsets and demonstrations) when each one
  reproduces from scratch with :func:`genlfd.reproduce_subset` (GMR of the chosen frames, then the
  product) and computes the cost in numpy: the search without the cache, through Python;
- ``exhaustive_ms`` (all C(P, 2) pairs on all demonstrations) and ``importance_ms``.
"""

from __future__ import annotations

import numpy as np

from genlfd.bench._timing import median_ms

DESCRIPTION = "relevant-frame searches: RL with and without the per-frame GMR cache, exhaustive, importance"

FRAME_COUNTS = (5, 15, 25, 35)


def add_arguments(parser) -> None:
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per figure (median)")


def _case(P: int, repeats: int) -> dict:
    import genlfd
    from genlfd.experiments.relevance import make_run

    demos, layout, _ = make_run(P, 1000 * P)
    model = genlfd.TPGMM(4).fit(demos, layout=layout)
    rep = genlfd.SubsetReproducer(model, demos)
    # The cache is measured on the original rule's iterations (one reproduction each); the default
    # rule (elimination) is timed beside it.
    search = genlfd.RelevantFrameSearch(2, update="original", random_state=0)
    found = search.fit(None, reproducer=rep)
    chosen, which = found.chosen_history_.tolist(), found.demo_history_.tolist()
    paths = [np.asarray(d.path) for d in demos]

    def uncached():
        total = 0.0
        for subset, m in zip(chosen, which):
            mean, _ = genlfd.reproduce_subset(model, subset, [demos[m].frames[p] for p in subset], paths[m][:, 0])
            total += np.linalg.norm(mean[:, :2] - paths[m][:, 1:3], axis=1).mean()
        return total

    # Same subsets, same costs: the uncached loop is the same search, only slower.
    assert abs(uncached() - float(np.sum(found.cost_history_))) < 1e-9 * len(chosen)
    return {
        "P": P,
        "iterations": len(chosen),
        "reproducer_ms": median_ms(lambda: genlfd.SubsetReproducer(model, demos), repeats),
        "rl_ms": median_ms(lambda: search.fit(None, reproducer=rep), repeats),
        "rl_uncached_ms": median_ms(uncached, repeats),
        "elimination_ms": median_ms(lambda: genlfd.RelevantFrameSearch(2, random_state=0).fit(None, reproducer=rep), repeats),
        "exhaustive_ms": median_ms(lambda: genlfd.RelevantFrameSearch(2, method="exhaustive").fit(None, reproducer=rep), repeats),
        "importance_ms": median_ms(lambda: genlfd.RelevantFrameSearch(2, method="importance").fit(None, reproducer=rep), repeats),
    }


def run(args) -> dict:
    from genlfd.report.table import format_table

    if args.repeats < 1:
        raise SystemExit("--repeats must be at least 1")
    rows = [_case(P, args.repeats) for P in FRAME_COUNTS]
    for r in rows:
        r["rl_cache_speedup"] = r["rl_uncached_ms"] / (r["rl_ms"] + r["reproducer_ms"])
    print(f"Relevant-frame searches, nbRelev = 2, M = 5, T = 200 (medians of {args.repeats} runs, ms)")
    print(format_table(
        ["P", "iterations", "reproducer", "rl (original rule)", "rl uncached", "speed-up (incl. reproducer)",
         "rl (elimination)", "exhaustive", "importance"],
        [[r["P"], r["iterations"], r["reproducer_ms"], r["rl_ms"], r["rl_uncached_ms"], r["rl_cache_speedup"],
          r["elimination_ms"], r["exhaustive_ms"], r["importance_ms"]] for r in rows]))
    return {"rows": rows, "rl_p35_ms": rows[-1]["rl_ms"] + rows[-1]["reproducer_ms"],
            "rl_cache_speedup_p35": rows[-1]["rl_cache_speedup"], "repeats": args.repeats}
