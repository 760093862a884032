"""``genlfd bench tpgmm``: TP-GMM EM and TP-GMR speed, genlfd beside the numpy reference.

Data: the fixed-seed synthetic two-frame task (``genlfd.datasets``), M = 5 demonstrations of
T = 200 points (N = 1000), K = 4 components, P in {2, 5, 25} frames (the extra frames are
distractors), D = 3 (t, x, y) or 5 (t, x, y, z, g); at P = 2 also D = 7 (+ gripper yaw, depth) and
D = 9 (+ roll, pitch), smooth noisy pass-through profiles appended to the D = 5 paths (the dataset
stops at g). EM runs exactly 20 iterations (tolerance and smoothing off) and is timed as a whole fit:
local data, time-bin initialisation and EM, for both implementations; ``em_iter_us`` is that whole
fit / 20 (conservative) and ``em_marginal_iter_us`` the cost of one more iteration without the
set-up. TP-GMR reproduces 200 steps for new frames and is timed through Python.
Every figure is the median of ``--repeats`` runs after one warm-up run; genlfd and numpy take turns
within each repeat.

Scaling in D (P = 2, N = 1000, K = 4): the genlfd fits at D = 5, 7, 9 take turns within each repeat
(20 iterations and 1 iteration each), so the ratios to D = 5 compare figures measured side by side.
The targets hold the marginal ratios (iterations only); the whole-fit ratios, diluted by the
set-up, come out a little lower.

One thread: BLAS and OpenMP pools read their size when the library loads, which is before this
module is imported (``genlfd`` imports numpy). So when ``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``
and ``MKL_NUM_THREADS`` are not all 1, the command re-executes itself once with them set to 1.
"""

from __future__ import annotations

import numpy as np

from genlfd.bench._timing import median_seconds, reexec_single_threaded, single_threaded

DESCRIPTION = "TP-GMM EM and TP-GMR timings (one thread), genlfd vs the numpy reference"

N_ITER = 20
N_COMPONENTS = 4
CASES = [(p, d) for p in (2, 5, 25) for d in (3, 5)] + [(2, 7), (2, 9)]
SCALING_DIMS = (5, 7, 9)
# Pass-through dims beyond the dataset's (t, x, y, z, g), two per step in D.
WIDE_DIMS = ("yaw", "depth", "roll", "pitch")
TARGETS = {"em_iter_us": ("<=", 60.0), "em_speedup_vs_numpy": (">=", 15.0), "em_p25_ms": ("<=", 80.0), "tpgmr_2frames_us": ("<=", 50.0),
           "em_marginal_iter_ratio_d7_vs_d5": ("<=", 2.0), "em_marginal_iter_ratio_d9_vs_d5": ("<=", 3.5)}


def add_arguments(parser) -> None:
    parser.add_argument("--repeats", type=int, default=9, help="timed runs per figure (median; at least 7)")


def _data(n_frames: int, n_dims: int):
    """``(task, paths, demos, layout)``: the synthetic task and its (M, T, D) paths at D = n_dims."""
    import genlfd
    from genlfd.datasets import make_demonstration, make_two_frame_task

    extra = ("z", "g") if n_dims >= 5 else ()
    task = make_two_frame_task("OF-OF", n_demos=5, n_steps=200, n_distractors=n_frames - 2, extra=extra, random_state=0)
    paths, names = task.paths, task.layout_names[3:] + WIDE_DIMS[:max(0, n_dims - 5)]
    if n_dims > 5:
        # Smooth profiles in u = t / t_max with the dataset's 1 cm noise: every wide dim varies
        # within a component, so no covariance is left to reg alone.
        u = task.t / task.t[-1]
        profiles = np.column_stack([0.3 * np.sin(2 * np.pi * u), 0.02 + 0.03 * u**2, 0.1 * np.cos(np.pi * u),
                                    0.2 * u * (1 - u)])[:, :n_dims - 5]
        noise = np.random.default_rng(7).normal(0.0, task.noise, size=(task.n_demos, task.t.size, n_dims - 5))
        paths = np.concatenate([paths, profiles[None] + noise], axis=2)
    demos = [make_demonstration(p, A, b) for p, A, b in zip(paths, task.frame_matrices, task.frame_origins)]
    return task, paths, demos, genlfd.DataLayout.planar(extra=names)


def _fitter(demos, layout, n_iter: int):
    import genlfd

    options = dict(reg=1e-8, tol=0.0, min_iter=n_iter, max_iter=n_iter, smoothing=False)
    return lambda: genlfd.TPGMM(N_COMPONENTS, init="time", **options).fit(demos, layout=layout)


def _case(n_frames: int, n_dims: int, repeats: int, marginal: bool = False) -> dict:
    from genlfd import reference as ref
    from genlfd.datasets import make_frames

    task, paths, demos, layout = _data(n_frames, n_dims)
    fit_genlfd = _fitter(demos, layout, N_ITER)

    def fit_numpy():
        return ref.fit_tpgmm(paths, task.frame_matrices, task.frame_origins, n_components=N_COMPONENTS,
                             reg=1e-8, n_iter=N_ITER)

    model = fit_genlfd()
    if model.n_iter_ != N_ITER:
        raise RuntimeError(f"genlfd ran {model.n_iter_} EM iterations, the benchmark needs exactly {N_ITER}")
    mixture = fit_numpy().mixture
    A, b, _ = task.scene_arrays(task.sample_poses(np.random.default_rng(1)))
    scene_frames, t = make_frames(A, b), task.t

    em_g, em_n = median_seconds([fit_genlfd, fit_numpy], repeats)
    gmr_g, gmr_n = median_seconds(
        [lambda: model.reproduce(scene_frames, t=t),
         lambda: ref.tp_gmr(mixture.priors, mixture.means, mixture.covariances, A, b, t, spatial=(1, 2))],
        repeats, inner=[200, 20],
    )
    row = {"P": n_frames, "D": n_dims, "em_ms": em_g * 1e3, "numpy_em_ms": em_n * 1e3, "em_ratio": em_n / em_g,
            "tpgmr_us": gmr_g * 1e6, "numpy_tpgmr_us": gmr_n * 1e6, "tpgmr_ratio": gmr_n / gmr_g}
    if marginal:
        # The cost of one more iteration, without the set-up (local data, initialisation) a whole
        # fit also pays: (20-iteration fit - 1-iteration fit) / 19.
        once_g, once_n = median_seconds(
            [_fitter(demos, layout, 1),
             lambda: ref.fit_tpgmm(paths, task.frame_matrices, task.frame_origins, n_components=N_COMPONENTS,
                                   reg=1e-8, n_iter=1)],
            repeats,
        )
        row["em_marginal_iter_us"] = (em_g - once_g) / (N_ITER - 1) * 1e6
        row["numpy_em_marginal_iter_us"] = (em_n - once_n) / (N_ITER - 1) * 1e6
    return row


def _dim_scaling(repeats: int) -> list[dict]:
    """genlfd EM cost per iteration at P = 2 for each of SCALING_DIMS, all fits taking turns."""
    fits = []
    for d in SCALING_DIMS:
        _, _, demos, layout = _data(2, d)
        fits += [_fitter(demos, layout, N_ITER), _fitter(demos, layout, 1)]
    times = median_seconds(fits, repeats)
    rows = []
    for i, d in enumerate(SCALING_DIMS):
        whole, once = times[2 * i], times[2 * i + 1]
        rows.append({"D": d, "iter_us": whole / N_ITER * 1e6, "marginal_iter_us": (whole - once) / (N_ITER - 1) * 1e6})
    base = rows[0]
    for r in rows:
        r["iter_ratio"] = r["iter_us"] / base["iter_us"]
        r["marginal_iter_ratio"] = r["marginal_iter_us"] / base["marginal_iter_us"]
    return rows


def run(args) -> dict:
    from genlfd.report.table import format_table

    reexec_single_threaded("tpgmm")
    repeats = max(7, int(getattr(args, "repeats", 9)))
    rows = [_case(p, d, repeats, marginal=(p, d) == (2, 3)) for p, d in CASES]
    scaling = _dim_scaling(repeats)
    by_dim = {r["D"]: r for r in scaling}
    print(f"TP-GMM EM ({N_ITER} iterations, whole fit) and TP-GMR (200 steps), K={N_COMPONENTS}, M=5, N=1000; "
          f"medians of {repeats} runs; one thread: {single_threaded()}")
    print(format_table(
        ["P", "D", "EM genlfd ms", "EM numpy ms", "EM ratio", "TP-GMR genlfd us", "TP-GMR numpy us", "TP-GMR ratio",
         "EM marginal iter / D=5"],
        [[r["P"], r["D"], r["em_ms"], r["numpy_em_ms"], r["em_ratio"], r["tpgmr_us"], r["numpy_tpgmr_us"], r["tpgmr_ratio"],
          by_dim[r["D"]]["marginal_iter_ratio"] if r["P"] == 2 and r["D"] in by_dim else ""]
         for r in rows],
    ))
    print()
    print(f"genlfd EM per iteration by D (P=2, N=1000, K={N_COMPONENTS}; the fits at D={SCALING_DIMS} take turns, "
          f"medians of {repeats} runs; 'vs D=5': ratio to the D=5 figure; marginal: one more iteration, no set-up)")
    print(format_table(
        ["D", "whole fit/20 us", "vs D=5", "marginal us", "vs D=5"],
        [[r["D"], r["iter_us"], r["iter_ratio"], r["marginal_iter_us"], r["marginal_iter_ratio"]] for r in scaling],
    ))
    by_case = {(r["P"], r["D"]): r for r in rows}
    small, large = by_case[(2, 3)], by_case[(25, 5)]
    result = {
        "em_iter_us": small["em_ms"] * 1e3 / N_ITER,
        "em_speedup_vs_numpy": small["em_ratio"],
        "em_p25_ms": large["em_ms"],
        "tpgmr_2frames_us": small["tpgmr_us"],
        "numpy_em_iter_us": small["numpy_em_ms"] * 1e3 / N_ITER,
        "numpy_em_p25_ms": large["numpy_em_ms"],
        "numpy_tpgmr_2frames_us": small["numpy_tpgmr_us"],
        "em_marginal_iter_us": small["em_marginal_iter_us"],
        "numpy_em_marginal_iter_us": small["numpy_em_marginal_iter_us"],
        "em_iter_ratio_d7_vs_d5": by_dim[7]["iter_ratio"],
        "em_iter_ratio_d9_vs_d5": by_dim[9]["iter_ratio"],
        "em_marginal_iter_ratio_d7_vs_d5": by_dim[7]["marginal_iter_ratio"],
        "em_marginal_iter_ratio_d9_vs_d5": by_dim[9]["marginal_iter_ratio"],
        "em_dim_scaling": scaling,
        "single_thread": single_threaded(),
        "repeats": repeats,
        "rows": rows,
    }
    print(f"P=2, D=3: one more EM iteration (marginal, no set-up) genlfd {result['em_marginal_iter_us']:.1f} us, "
          f"numpy {result['numpy_em_marginal_iter_us']:.1f} us")
    checks = {k: (result[k] <= v if op == "<=" else result[k] >= v) for k, (op, v) in TARGETS.items()}
    print()
    print(format_table(["figure", "value", "target", "met"],
                       [[k, result[k], f"{op} {v:g}", "yes" if checks[k] else "NO"] for k, (op, v) in TARGETS.items()]))
    result["targets_met"] = checks
    return result
