"""The turns OLF criterion through Python, recomputed in numpy from its definition (docs/rings.md)."""

import numpy as np
import pytest

import genlfd
from genlfd.datasets import make_two_frame_task
from genlfd.errors import InvalidInput
from genlfd.rings import identify_olf
from test_olf import _loo_oriented, _loo_ring  # the numpy predictives, written from their formulas


def _turns(a, reference):
    rel = np.remainder(a - reference - (a[0] - reference[0]) + np.pi, 2 * np.pi) - np.pi
    return np.ptp(rel) > 1e-9


def _best_run(g):
    """[start, end) of the positive run of g with the largest sum ((0, 0) if none)."""
    best, span, run, start = 0.0, (0, 0), 0.0, 0
    for t, x in enumerate(g):
        if x > 0:
            start = t if run == 0 else start
            run += x
            if run > best:
                best, span = run, (start, t + 1)
        else:
            run = 0.0
    return span


def turns_numpy(paths, A, b):
    """paths (M, T, 2) world x-y, A (M, P, 2, 2), b (M, P, 2): per frame (olf, alternatives, gains, regions)."""
    M, T, _ = paths.shape
    out = []
    for p in range(A.shape[1]):
        d = paths - b[:, p][:, None, :]
        local = np.stack([np.linalg.solve(A[m, p], d[m].T).T for m in range(M)])
        s = np.sqrt(np.abs(np.linalg.det(A[:, p])))[:, None, None]
        theta = np.arctan2(A[:, p, 1, 0], A[:, p, 0, 0])
        models = {"ring": local}
        if _turns(theta, np.zeros(M)):
            models["world"] = d / s
        for q in range(A.shape[1]):
            v = b[:, q] - b[:, p]
            phi = np.arctan2(v[:, 1], v[:, 0])
            if q != p and _turns(theta, phi):
                c, n = np.cos(phi)[:, None], np.sin(phi)[:, None]
                models[f"toward {q}"] = np.stack([c * d[..., 0] + n * d[..., 1], -n * d[..., 0] + c * d[..., 1]], -1) / s
        e = local[:, 2:] - 2 * local[:, 1:-1] + local[:, :-2]
        f2 = max(1.4826 * np.median(np.abs(e)) / np.sqrt(6), 1e-3 * np.sqrt((local ** 2).sum(-1).mean())) ** 2

        def score(name, X):
            return _loo_ring(X, f2) if name == "ring" else _loo_oriented(X, f2)

        outer_own = _loo_oriented(local, f2)
        outer = np.stack([score(k, X) for k, X in models.items()])  # (F, M, T)
        gains, regions = [], []
        for m in range(M):
            keep = [j for j in range(M) if j != m]
            inner_own = _loo_oriented(local[keep], f2).sum(0)
            inner = np.stack([score(k, X[keep]).sum(0) for k, X in models.items()])
            k = inner.argmax(0)  # the others' best orientation-free model at each step
            a, z = _best_run(inner_own - inner[k, np.arange(T)])
            gains.append((outer_own[m] - outer[k, m, np.arange(T)])[a:z].sum())
            regions.append((a, z))
        out.append((not sum(gains) > 0, list(models), np.array(gains), regions))
    return out


@pytest.mark.parametrize("variant", ["OF-OF", "OF-OLF", "OLF-OLF"])
def test_turns_criterion_equals_numpy(variant):
    # Scaled and reflected frames: the local positions are A^-1 (x - b), world axes (x - b) / s.
    task = make_two_frame_task(variant, 4, slit_length=0.15, random_state=3, scale=(1.0, 1.3), reflect=(False, True))
    model = genlfd.TPGMM(3, smoothing=True).fit(task.demonstrations, task.layout)
    flags, diag = identify_olf(model, task.demonstrations, criterion="turns")
    want = turns_numpy(task.paths[:, :, 1:3], task.frame_matrices, task.frame_origins)
    for p, (olf, alternatives, gains, regions) in enumerate(want):
        assert flags[p] == olf == diag[p]["olf"]
        assert diag[p]["alternatives"] == alternatives
        assert [tuple(d["region"]) for d in diag[p]["demos"]] == regions
        np.testing.assert_allclose([d["gain"] for d in diag[p]["demos"]], gains, rtol=1e-9, atol=1e-7)
        assert diag[p]["gain"] == pytest.approx(gains.sum(), rel=1e-9, abs=1e-7)


def test_turns_criterion_ignores_the_fit():
    # No fit enters the verdict: different K and smoothing give the same evidence.
    task = make_two_frame_task("OF-OLF", 5, random_state=1)
    runs = [identify_olf(genlfd.TPGMM(K, smoothing=sm).fit(task.demonstrations, task.layout), task.demonstrations,
                         criterion="turns")[1] for K, sm in ((3, True), (4, False))]
    assert [d["gain"] for d in runs[0]] == [d["gain"] for d in runs[1]]


def test_turns_criterion_needs_three_demonstrations():
    task = make_two_frame_task("OF-OF", 2, random_state=0)
    model = genlfd.TPGMM(2, smoothing=True).fit(task.demonstrations, task.layout)
    with pytest.raises(InvalidInput, match="at least 3 demonstrations"):
        identify_olf(model, task.demonstrations, criterion="turns")
