"""``genlfd experiment ring-vs-plain``: plain against ring TP-GMM/R (thesis Table 4.3).

For each synthetic task (OF-OF, OF-OLF, OLF-OLF; generator defaults, M = 5, K = 4) and each
training seed, a RingTPGMM is fitted (frames classified with a smoothed fit, paths reproduced with
a converged unsmoothed one; its direction estimate chosen by held-out error, as ``genlfd train``
chooses it) and reproduced in new scenes drawn from the training distribution,
once with rings and once without (the plain product of the same TP-GMM); each path is the most
probable one under GMR's per-step Gaussians and the demonstrations' smoothness, as TaskModel
reproduces (rows "per-step means": GMR's means alone, as before it). Further rows measure
the alternatives: the ground-truth OLF flags (geometry without classification errors), each OLF
test's flags alone (the model rings a frame where either test calls it orientation-less), the point
rule (GENLFD.md 7: the ring point chosen against the other frames, the default before directed
rings) with its own choices (GENLFD.md 7 as written: side rule nearest-plain, OF point nearest the
OF's mean; each of its defaults reverted alone; the other side rules), K radius components and
reproducing with the smoothed fit.
"""

from __future__ import annotations

import time

import numpy as np

from genlfd.report.table import format_table

DESCRIPTION = "plain vs ring TP-GMM/R on the synthetic tasks: reachability, smoothness, efficiency (thesis Table 4.3)"

TRUTH = {"OF-OF": [False, False], "OF-OLF": [False, True], "OLF-OLF": [True, True]}
# Thesis Table 4.3 as summarised in GENLFD.md 11 (reachability %, smoothness count); efficiency
# there was printed as its inverse and is not quoted.
THESIS = {
    ("OF-OLF", "ring"): (100.0, 29.95), ("OF-OLF", "plain"): (62.5, 46.55),
    ("OLF-OLF", "ring"): (100.0, 29.78), ("OLF-OLF", "plain"): (62.5, 50.76),
}
TURN = 0.3  # rad: a turn sharper than this between consecutive steps counts in the rotation-invariant count
# A diagnostic beside it, not the goal's count: turns between segments of at least 2 mm (the
# ground truth's steps are 5.8-6.3 mm), which leaves out the millimetre wobble of a path that has
# slowed down at a frame (docs/rings.md, "Why the turns goal is missed").
SHORT_STEP = 0.002
ORACLE_DRAWS = 400  # approach directions per scene for --oracle


def add_arguments(parser) -> None:
    # 30, not 10: ring and plain differ in turns by less than the spread between training sets
    # (paired s.e. 0.25 turns a path at 30 sets), and an OLF kept oriented by chance, which costs
    # reachability, shows in a few sets of 30 (docs/rings.md, "Which frames get rings").
    parser.add_argument("--seeds", type=int, default=30, help="training sets per task (default 30)")
    parser.add_argument("--scenes", type=int, default=10, help="new scenes per training set (default 10)")
    parser.add_argument("--oracle", action="store_true",
                        help=f"also the generator's expected path and per-step geometric median over {ORACLE_DRAWS} "
                             "draws of the OLF approach directions in each scene (what no model can know; slow)")


def _metrics(paths, truths, eps):
    from genlfd import metrics

    xy = [p[:, :2] for p in paths]
    gt = [g[:, 1:3] for g in truths]
    return {
        "reachability_pct": metrics.reachability(xy, gt, eps),
        "smoothness": float(np.mean([metrics.smoothness(p) for p in xy])),
        "turns": float(np.mean([metrics.turning_count(p, max_turn=TURN) for p in xy])),
        "turns_2mm": float(np.mean([metrics.turning_count(p, max_turn=TURN, min_segment=SHORT_STEP) for p in xy])),
        "efficiency": float(np.mean([metrics.efficiency(p) for p in xy])),
        "d_total": float(np.mean([metrics.d_total(p, g) for p, g in zip(xy, gt)])),
        "d_start": float(np.mean([metrics.d_start(p, g) for p, g in zip(xy, gt)])),
        "d_end": float(np.mean([metrics.d_end(p, g) for p, g in zip(xy, gt)])),
    }


def _geometric_median(points: np.ndarray, iterations: int = 50) -> np.ndarray:
    """Weiszfeld's iteration for the point of least summed distance to ``points`` (n, 2)."""
    m = points.mean(axis=0)
    for _ in range(iterations):
        w = 1.0 / np.maximum(np.linalg.norm(points - m, axis=1), 1e-12)
        m = (w[:, None] * points).sum(axis=0) / w.sum()
    return m


def _oracle_paths(task, poses, rng) -> tuple:
    """The scene's expected path and per-step geometric median over redrawn OLF approaches."""
    import dataclasses

    draws = np.stack([task.scene_arrays(dataclasses.replace(poses, approach=rng.uniform(0.0, 2.0 * np.pi, 2)))[2][:, 1:3]
                      for _ in range(ORACLE_DRAWS)])
    return draws.mean(axis=0), np.stack([_geometric_median(draws[:, i]) for i in range(draws.shape[1])])


def _direction_estimate(demos, layout) -> tuple:
    """The direction estimate of a ring TP-GMM (K = 4) on ``demos`` as ``genlfd train`` chooses
    it (:func:`genlfd.model_choice.choose_model`): each demonstration left out in turn, reproduced
    from its own frames under each estimate, the least mean x-y error. Returns (estimate, errors
    in metres per estimate)."""
    import genlfd
    from genlfd.held_out import each_fold, least_error
    from genlfd.rings import DIRECTION_ESTIMATES

    def held_out(held):
        fitted = genlfd.RingTPGMM(4).fit([d for i, d in enumerate(demos) if i != held], layout)
        path = np.asarray(demos[held].path, float)
        errors = {}
        for estimate in DIRECTION_ESTIMATES:
            fitted.set_params(direction_estimate=estimate)
            xy = np.asarray(fitted.reproduce(demos[held].frames, t=path[:, 0])[0])[:, :2]
            errors[estimate] = float(np.linalg.norm(xy - path[:, 1:3], axis=1).mean())
        return errors

    folds = each_fold(held_out, len(demos))
    rows = [{"estimate": e, "loo_cost_m": float(np.mean([f[e] for f in folds]))} for e in DIRECTION_ESTIMATES]
    return least_error(rows)["estimate"], {r["estimate"]: r["loo_cost_m"] for r in rows}


def run(args) -> dict:
    import genlfd
    from genlfd.datasets import make_two_frame_task

    start = time.perf_counter()
    n_seeds, n_scenes = int(getattr(args, "seeds", 30)), int(getattr(args, "scenes", 10))
    from genlfd.rings import identify_olf
    from genlfd.smoothness import estimate_smoothness as smoothness_of, smooth_path

    oracle = bool(getattr(args, "oracle", False))
    methods = ("ring", "plain", "ring, demonstrated direction", "ring, chance-corrected direction", "ring, per-step means", "plain, per-step means", "ring, true flags", "ring, thesis-criteria flags", "ring, turns flags", "point rule", "point rule, true flags",
               "point rule, section 7 as written", "point rule, nearest-plain", "point rule, OF point nearest mean",
               "point rule, lower-index", "point rule, majority-vote", "ring, K radius comps", "ring, smoothed fit",
               "ground truth") + (("expected path (oracle)", "geometric median (oracle)") if oracle else ())
    results, flag_rate, thesis_rate, turns_rate, smoothnesses, corrected_rate = {}, {}, {}, {}, [], {}
    for variant, truth in TRUTH.items():
        paths = {m: [] for m in methods}
        truths, flagged, flagged_thesis, flagged_turns, eps, corrected = [], [], [], [], None, []
        for seed in range(n_seeds):
            task = make_two_frame_task(variant, 5, random_state=seed)
            eps = 0.05 * task.distance
            demos = task.demonstrations
            model = genlfd.RingTPGMM(4).fit(demos, task.layout)
            estimate = _direction_estimate(demos, task.layout)[0]
            corrected.append(estimate != "demonstrated")
            smoothed = genlfd.RingTPGMM(4, smoothing=True).fit(demos, task.layout)
            k_rings = genlfd.RingTPGMM(4, ring_components=4).fit(demos, task.layout)
            # Fitted with the flags given, so every OLF among them has its direction models.
            exact = genlfd.RingTPGMM(4).fit(demos, task.layout, olf_override=truth)
            # Each test's flags alone (the model's are where either calls the frame orientation-less;
            # docs/rings.md "Which frames get rings").
            thesis_flags = [d["olf"] for d in model.olf_diagnostics_]
            by_thesis = genlfd.RingTPGMM(4).fit(demos, task.layout, olf_override=thesis_flags)
            turns_flags = identify_olf(model.tpgmm_, demos, criterion="turns")[0].tolist()
            by_turns = genlfd.RingTPGMM(4).fit(demos, task.layout, olf_override=turns_flags)
            flagged_thesis.append(thesis_flags)
            flagged_turns.append(turns_flags)
            flagged.append(model.olf_flags_.tolist())
            # Every model's path is reproduced as TaskModel::reproduce does: the most probable path
            # under GMR's per-step Gaussians and the training demonstrations' smoothness.
            smoothness = smoothness_of(demos, task.layout)
            grid = np.asarray(demos[0].path, float)[:, 0]
            smoothnesses.append((smoothness.noise_sd, smoothness.acceleration_rate))

            def path(reproduction, grid=grid, smoothness=smoothness):
                return smooth_path(*reproduction, grid, smoothness)

            rng = np.random.default_rng(1000 + seed)
            oracle_rng = np.random.default_rng(2000 + seed)
            for _ in range(n_scenes):
                poses = task.sample_poses(rng)
                frames, clean = task.scene(poses)
                if oracle:
                    mean, median = _oracle_paths(task, poses, oracle_rng)
                    paths["expected path (oracle)"].append(mean)
                    paths["geometric median (oracle)"].append(median)
                truths.append(clean)
                for e in ("demonstrated", "chance-corrected"):
                    model.set_params(direction_estimate=e)
                    paths[f"ring, {e} direction"].append(path(model.reproduce(frames)))
                model.set_params(direction_estimate="demonstrated")  # the other rows' model
                paths["ring"].append(paths[f"ring, {estimate} direction"][-1])
                paths["plain"].append(path(model.reproduce(frames, rings=False)))
                paths["ring, per-step means"].append(model.reproduce(frames)[0])
                paths["plain, per-step means"].append(model.reproduce(frames, rings=False)[0])
                paths["ring, true flags"].append(path(exact.reproduce(frames)))
                paths["ring, thesis-criteria flags"].append(path(by_thesis.reproduce(frames)))
                paths["ring, turns flags"].append(path(by_turns.reproduce(frames)))
                paths["ground truth"].append(clean[:, 1:])
                paths["ring, K radius comps"].append(path(k_rings.reproduce(frames)))
                model.set_params(ring_rule="point")
                exact.set_params(ring_rule="point")
                paths["point rule"].append(path(model.reproduce(frames)))
                paths["point rule, true flags"].append(path(exact.reproduce(frames)))
                exact.set_params(ring_rule="directed")
                for rule in ("nearest-plain", "lower-index", "majority-vote"):
                    model.set_params(side_rule=rule)
                    paths[f"point rule, {rule}"].append(path(model.reproduce(frames)))
                model.set_params(side_rule="nearest-previous", of_point="nearest-mean")
                paths["point rule, OF point nearest mean"].append(path(model.reproduce(frames)))
                model.set_params(side_rule="nearest-plain")
                paths["point rule, section 7 as written"].append(path(model.reproduce(frames)))
                model.set_params(side_rule="nearest-previous", of_point="nearest-previous", ring_rule="directed")
                paths["ring, smoothed fit"].append(path(smoothed.reproduce(frames)))
        results[variant] = {m: _metrics(paths[m], truths, eps) for m in methods}
        results[variant]["identical"] = bool(all(np.array_equal(a, b) for a, b in zip(paths["ring"], paths["plain"])))
        flag_rate[variant] = np.mean(flagged, axis=0).tolist()
        thesis_rate[variant] = np.mean(flagged_thesis, axis=0).tolist()
        turns_rate[variant] = np.mean(flagged_turns, axis=0).tolist()
        corrected_rate[variant] = float(np.mean(corrected))
    elapsed = time.perf_counter() - start

    n = n_seeds * n_scenes
    print(f"Ring vs plain TP-GMM/R, {n} reproductions per task ({n_seeds} training sets x {n_scenes} new scenes), "
          f"eps = 5% of the frame distance; efficiency = straight/length (1 best; the thesis printed the inverse); "
          f"turns: steps turning more than {TURN} rad; row 'ring': the direction estimate chosen by held-out error "
          f"(genlfd train's choice), the other ring rows: demonstrated unless named")
    rows = []
    for variant in TRUTH:
        for m in methods:
            r = results[variant][m]
            th = THESIS.get((variant, m), (None, None))
            rows.append([variant, m, r["reachability_pct"], th[0] if th[0] is not None else "-", r["smoothness"],
                         th[1] if th[1] is not None else "-", r["turns"], r["turns_2mm"], r["efficiency"], 1.0 / r["efficiency"],
                         *(round(r[k] * 1000, 1) for k in ("d_total", "d_start", "d_end"))])  # metres -> mm
    sd, rate = np.median(np.array(smoothnesses), axis=0)
    print(f"Paths: the most probable under GMR's per-step Gaussians and the demonstrations' smoothness "
          f"(genlfd.estimate_smoothness; median over training sets: noise {sd * 100:.2f} cm, acceleration rate "
          f"{rate:.3g} m^2/s^3), as TaskModel reproduces; rows 'per-step means': GMR's means alone")
    print(format_table(["task", "method", "reach %", "thesis", "smooth", "thesis", "turns", "turns>=2mm", "effic.", "1/effic.",
                        "d_total mm", "d_start mm", "d_end mm"], rows))
    for variant in TRUTH:
        print(f"{variant}: fraction of training sets flagging each frame OLF: {flag_rate[variant]} "
              f"(truth {[float(x) for x in TRUTH[variant]]}; thesis criteria {thesis_rate[variant]}, turns criterion "
              f"{turns_rate[variant]}); "
              f"direction chance-corrected in {corrected_rate[variant]:.2f} of them")

    goals = []
    for variant in ("OF-OLF", "OLF-OLF"):
        reach = results[variant]["ring"]["reachability_pct"]
        goals.append((f"rings reach 100% on {variant}", reach == 100.0, f"{reach:.1f}%"))
    for variant in ("OF-OLF", "OLF-OLF"):  # issue 9 item 3
        r, p = results[variant]["ring"], results[variant]["plain"]
        ok = r["d_total"] <= p["d_total"] and r["turns"] <= p["turns"]
        goals.append((f"rings as close as plain with no more sharp turns on {variant}", ok,
                      f"d_total {r['d_total']:.4f} vs {p['d_total']:.4f} m, turns {r['turns']:.2f} vs {p['turns']:.2f}"))
    for variant in TRUTH:
        r, p = results[variant]["ring"], results[variant]["plain"]
        worse = [k for k, better in (("reachability_pct", r["reachability_pct"] >= p["reachability_pct"]),
                                     ("smoothness", r["smoothness"] <= p["smoothness"]),
                                     ("efficiency", r["efficiency"] >= p["efficiency"])) if not better]
        goals.append((f"rings at least as good as plain on {variant}", not worse, "worse on " + ", ".join(worse) if worse else "ok"))
    goals.append(("OF-OF identical for both", results["OF-OF"]["identical"],
                  "identical" if results["OF-OF"]["identical"] else "differs (an OF-OF frame was flagged OLF)"))
    for name, ok, detail in goals:
        print(f"goal: {name}: {'met' if ok else 'NOT met'} ({detail})")
    print(f"time: {elapsed:.1f} s")

    keep = ("reachability_pct", "smoothness", "efficiency", "turns", "turns_2mm", "d_total", "d_start", "d_end")
    out = {"tasks": {}}
    for variant in TRUTH:
        entry = {"ring": {k: results[variant]["ring"][k] for k in keep},
                 "plain": {k: results[variant]["plain"][k] for k in keep},
                 "alternatives": {m: {k: results[variant][m][k] for k in keep} for m in methods[2:]},
                 "identical": results[variant]["identical"], "olf_flag_rate": flag_rate[variant],
                 "olf_flag_rate_thesis": thesis_rate[variant], "olf_flag_rate_turns": turns_rate[variant],
                 "chance_corrected_rate": corrected_rate[variant]}
        out["tasks"][variant] = entry
    out["smoothness"] = {"noise_sd_m": float(sd), "acceleration_rate_m2_s3": float(rate)}
    out["goals"] = {name: ok for name, ok, _ in goals}
    out["seconds"] = round(elapsed, 2)
    return out
