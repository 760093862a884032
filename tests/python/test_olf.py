"""The OLF identifier through Python: diagnostics explain the verdict, thresholds and fits configurable."""

import math
from math import lgamma

import numpy as np
import pytest

import genlfd
from genlfd.datasets import make_two_frame_task
from genlfd.errors import InvalidInput
from genlfd.rings import identify_olf


@pytest.fixture(scope="module")
def of_olf():
    return make_two_frame_task("OF-OLF", 5)


def test_diagnostics_explain_the_flags(of_olf):
    m = genlfd.RingTPGMM(4).fit(of_olf.demonstrations, of_olf.layout)
    assert m.olf_flags_.tolist() == [False, True]
    d = m.olf_diagnostics_
    assert len(d) == 2 and all(len(f["components"]) == 4 for f in d)
    for frame in d:
        for c in frame["components"]:
            assert c["narrow"] == (c["eigen_ratio"] > 10)
            assert c["aligned"] == (not math.isnan(c["angle"]) and c["angle"] <= 0.1)
            assert 0 <= c["angle"] <= math.pi / 2 or math.isnan(c["angle"])
            assert c["oriented"] == (c["covers_all"] and c["narrow"] and c["aligned"])
    # The OF frame owes its verdict to a component on the slit: narrow and along the path.
    assert any(c["oriented"] for c in d[0]["components"])


def test_diagnostics_match_the_classifying_fit_computed_independently(of_olf):
    m = genlfd.RingTPGMM(4).fit(of_olf.demonstrations, of_olf.layout)
    cls = genlfd.TPGMM(4, smoothing=True).fit(of_olf.demonstrations, of_olf.layout)
    gamma = cls.responsibilities(of_olf.demonstrations)
    M, T = of_olf.paths.shape[:2]
    per_demo = gamma.reshape(M, T, -1).sum(axis=1)
    covers = (per_demo >= 0.5 * gamma.sum(axis=0) / M).all(axis=0)
    for p in range(2):
        for k in range(4):
            S = cls.covariances_[p, k]
            w, V = np.linalg.eigh(S[1:, 1:])
            ct = S[1:, 0]
            angle = math.acos(min(1.0, abs(V[:, 1] @ ct) / np.linalg.norm(ct)))
            c = m.olf_diagnostics_[p]["components"][k]
            assert c["eigen_ratio"] == pytest.approx(w[1] / w[0], rel=1e-9)
            assert c["angle"] == pytest.approx(angle, abs=1e-9)
            assert c["covers_all"] == bool(covers[k])


def test_thresholds_and_classifying_fit_are_configurable(of_olf):
    strict = genlfd.RingTPGMM(4, eigen_ratio=1e9).fit(of_olf.demonstrations, of_olf.layout)
    assert strict.olf_flags_.tolist() == [True, True]  # nothing is that narrow
    loose = dict(eigen_ratio=1.0, angle=math.pi / 2, coverage=0.0)
    thesis = genlfd.RingTPGMM(4, ring_frames="thesis", **loose).fit(of_olf.demonstrations, of_olf.layout)
    assert thesis.olf_flags_.tolist() == [False, False]  # every component passes
    # The thresholds are the thesis criteria's: the turns test, which has none, still rings the OLF.
    either = genlfd.RingTPGMM(4, **loose).fit(of_olf.demonstrations, of_olf.layout)
    assert [d["olf"] for d in either.olf_diagnostics_] == [False, False]
    assert either.olf_flags_.tolist() == [False, True]
    unsmoothed = genlfd.RingTPGMM(4, classify_smoothing=False).fit(of_olf.demonstrations, of_olf.layout)
    assert len(unsmoothed.olf_diagnostics_) == 2
    with pytest.raises(genlfd.InvalidInput):
        genlfd.RingTPGMM(4, angle=-1.0).fit(of_olf.demonstrations, of_olf.layout)


def test_three_d_frames_are_always_oriented():
    task = make_two_frame_task("OLF-OLF", 4, extra=("z",))
    demos = task.demonstrations
    layout = genlfd.DataLayout(("t", "x", "y", "z"), "t", ("x", "y", "z"))
    demos3 = [genlfd.Demonstration(d.path, [genlfd.Frame(np.eye(3), np.r_[np.asarray(f.b), 0.0]) for f in d.frames])
              for d in demos]
    m = genlfd.RingTPGMM(3).fit(demos3, layout)
    assert m.olf_flags_.tolist() == [False, False]
    assert m.ring_models_ == {}


# ---- the held-out likelihood criterion, recomputed in numpy ----


def _t2(e, scale, nu):
    q = np.einsum("ti,tij,tj->t", e, np.linalg.inv(scale), e)
    return (lgamma((nu + 2) / 2) - lgamma(nu / 2) - np.log(nu * np.pi) - 0.5 * np.log(np.linalg.det(scale))
            - (nu + 2) / 2 * np.log1p(q / nu))


def _loo_oriented(X, floor2):  # X (M, T, 2) -> (M, T)
    M = X.shape[0]
    n, nu = M - 1, M + 2
    out = np.empty(X.shape[:2])
    for m in range(M):
        o = np.delete(X, m, axis=0)
        mu = o.mean(0)
        S = np.einsum("mti,mtj->tij", o - mu, o - mu)
        out[m] = _t2(X[m] - mu, (floor2 * np.eye(2) + S) * (n + 1) / (n * nu), nu)
    return out


def _loo_ring(X, floor2):
    R = np.linalg.norm(X, axis=-1)
    M = R.shape[0]
    n, nu = M - 1, M + 1
    out = np.empty(R.shape)
    for m in range(M):
        o = np.delete(R, m, axis=0)
        mu = o.mean(0)
        s2 = (2 * floor2 + ((o - mu) ** 2).sum(0)) / nu * (1 + 1 / n)
        z = (R[m] - mu) ** 2 / s2
        out[m] = (lgamma((nu + 1) / 2) - lgamma(nu / 2) - 0.5 * np.log(nu * np.pi * s2) - (nu + 1) / 2 * np.log1p(z / nu)
                  - np.log(2 * np.pi * np.maximum(R[m], np.sqrt(floor2))))
    return out


def likelihood_criterion_numpy(paths, A, b, gamma):
    """paths (M, T, 2) world x-y, A (M, P, 2, 2), b (M, P, 2), gamma (M T, K): (flags, gains, shares)."""
    M, T, _ = paths.shape
    P = A.shape[1]
    L_or, L_free = np.empty((P, T)), np.empty((P, T))
    for p in range(P):
        d = paths - b[:, p][:, None, :]
        local = np.stack([np.linalg.solve(A[m, p], d[m].T).T for m in range(M)])
        world = d / np.sqrt(np.abs(np.linalg.det(A[:, p])))[:, None, None]
        e = local[:, 2:] - 2 * local[:, 1:-1] + local[:, :-2]
        noise = max(1.4826 * np.median(np.abs(e)) / np.sqrt(6), 1e-3 * np.sqrt((local ** 2).sum(-1).mean()))
        ang = np.arctan2(A[:, p, 1, 0], A[:, p, 0, 0])
        rel = np.remainder(ang - ang[0] + np.pi, 2 * np.pi) - np.pi
        L_or[p] = _loo_oriented(local, noise ** 2).sum(0)
        L_free[p] = _loo_ring(local, noise ** 2).sum(0)
        if np.ptp(rel) > 1e-9:
            L_free[p] = np.maximum(L_free[p], _loo_oriented(world, noise ** 2).sum(0))
    best = np.maximum(L_or, L_free)
    w = np.exp(best - best.max(0))
    w /= w.sum(0)
    gbar = gamma.reshape(M, T, -1).mean(0)
    gains = (gbar * (w * (L_or - L_free))[..., None]).sum(1)  # (P, K)
    shares = (gbar * w[..., None]).sum(1) / gbar.sum(0)
    flags = ~((shares >= 0.5) & (gains > np.log(gbar.shape[1]))).any(axis=1)
    return flags, gains, shares


@pytest.mark.parametrize("variant", ["OF-OF", "OF-OLF", "OLF-OLF"])
def test_likelihood_criterion_equals_numpy(variant):
    task = make_two_frame_task(variant, 4, slit_length=0.15, random_state=3, scale=(1.0, 1.3), reflect=(False, True))
    demos = task.demonstrations
    model = genlfd.TPGMM(3, smoothing=True).fit(demos, task.layout)
    flags, diag = identify_olf(model, demos, criterion="likelihood")
    gamma = np.asarray(model.core_.responsibilities(demos, None))
    want_flags, gains, shares = likelihood_criterion_numpy(task.paths[:, :, 1:3], task.frame_matrices,
                                                           task.frame_origins, gamma)
    np.testing.assert_array_equal(flags, want_flags)
    for p, d in enumerate(diag):
        np.testing.assert_allclose([c["gain"] for c in d["components"]], gains[p], rtol=1e-9, atol=1e-7)
        np.testing.assert_allclose([c["share"] for c in d["components"]], shares[p], rtol=1e-9, atol=1e-12)


def test_likelihood_criterion_rejects_a_bad_name():
    task = make_two_frame_task("OF-OF", 4, random_state=0)
    model = genlfd.TPGMM(3, smoothing=True).fit(task.demonstrations, task.layout)
    with pytest.raises(InvalidInput, match="criterion"):
        identify_olf(model, task.demonstrations, criterion="vote")
