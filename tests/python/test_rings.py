"""RingTPGMM against an independent numpy TP-GMR with rings written here (GENLFD.md section 7)."""

import numpy as np
import pytest

import genlfd
from genlfd import reference as ref
from genlfd.datasets import make_two_frame_task
from genlfd.rings import identify_olf

TINY = 1e-20


# ---- an independent numpy version: circles, ring centres and the product, step by step ----------
def np_point_on_ring(c, r, q, hint):
    v = q - c
    n = np.linalg.norm(v)
    if n < 1e-12:
        v, n = hint - c, np.linalg.norm(hint - c)
        return c + r * (v / n if n > 1e-12 else np.array([1.0, 0.0])), max(r, TINY)
    return c + r * v / n, max(abs(n - r), TINY)


def np_point_facing_circle(c, r, oc, orad, hint, fallback=None):
    d = oc - c
    f = np.linalg.norm(d)
    if f < 1e-12:
        p, _ = np_point_on_ring(c, r, c, hint)
        return p, max(abs(r - orad), TINY)
    u = d / f
    if f > r + orad:
        return c + r * u, f - r - orad
    if f < abs(r - orad):
        return (c + r * u, r - orad - f) if r >= orad else (c - r * u, orad - r - f)
    a = (f * f - orad * orad + r * r) / (2 * f)
    h = np.sqrt(max(r * r - a * a, 0.0))
    left = np.array([-u[1], u[0]])
    p1, p2 = c + a * u + h * left, c + a * u - h * left
    d1, d2 = np.linalg.norm(p1 - hint), np.linalg.norm(p2 - hint)
    if fallback is not None and abs(d1 - d2) <= 1e-9 * (d1 + d2):
        d1, d2 = np.linalg.norm(p1 - fallback), np.linalg.norm(p2 - fallback)
    return (p1 if d1 <= d2 else p2), TINY


def np_ring_tpgmr(model, frames, t, side_rule="nearest-plain", of_point="nearest-mean"):
    """side_rule "nearest-plain" or "nearest-previous"; of_point "nearest-mean" or "nearest-previous"."""
    tp = model.tpgmm_
    layout = tp.layout_
    D = layout.n_dims
    out = [i for i in range(D) if i != layout.time_index]
    ox, oy = [out.index(i) for i in layout.spatial_indices]
    P = tp.n_frames_
    mus, covs, origins, scales = [], [], [], []
    for p, f in enumerate(frames):
        A_full, b_full = ref.embed_frame(np.asarray(f.A), np.asarray(f.b), D, layout.spatial_indices)
        A_o, b_o = A_full[np.ix_(out, out)], b_full[out]
        mu, S = ref.gmr(tp.priors_, tp.means_[p], tp.covariances_[p], t, layout.time_index)
        mus.append(mu @ A_o.T + b_o)
        covs.append(A_o @ S @ A_o.T)
        origins.append(np.asarray(f.b)[:2])
        scales.append(np.sqrt(abs(np.linalg.det(np.asarray(f.A)))))
    mus, covs = np.stack(mus), np.stack(covs)
    plain, _ = ref.gaussian_product(mus, covs)
    radius = {}
    for p in range(P):
        if model.olf_flags_[p]:
            rm = model.ring_models_[p]
            m_r, v_r = ref.gmr(rm.priors, rm.means, rm.covariances, t, 0)
            radius[p] = (np.maximum(m_r[:, 0], 0) * scales[p], np.maximum(v_r[:, 0, 0], 0) * scales[p] ** 2)
    new_mu, new_cov = mus.copy(), covs.copy()
    path = plain.copy()
    for k in range(len(t)):
        previous = path[k - 1, [ox, oy]] if k > 0 else None
        hint = plain[k, [ox, oy]]
        side_hint = previous if side_rule == "nearest-previous" and k > 0 else hint
        for p in radius:
            pts, ws = [], []
            for q in range(P):
                if q == p:
                    continue
                if q in radius:
                    pt, d = np_point_facing_circle(origins[p], radius[p][0][k], origins[q], radius[q][0][k], side_hint,
                                                   hint if side_hint is not hint else None)
                else:
                    target = previous if of_point == "nearest-previous" and k > 0 else mus[q, k, [ox, oy]]
                    pt, d = np_point_on_ring(origins[p], radius[p][0][k], target, hint)
                pts.append(pt)
                ws.append(1.0 / max(d, TINY))
            if pts:
                centre = np.average(np.array(pts), axis=0, weights=np.array(ws))
            else:
                centre, _ = np_point_on_ring(origins[p], radius[p][0][k], hint, hint)
            new_mu[p, k, [ox, oy]] = centre
            for i in (ox, oy):
                new_cov[p, k, i, :] = 0
                new_cov[p, k, :, i] = 0
                new_cov[p, k, i, i] = radius[p][1][k]
        path[k] = ref.gaussian_product(new_mu[:, k : k + 1], new_cov[:, k : k + 1])[0][0]
    return ref.gaussian_product(new_mu, new_cov)


def np_directed_tpgmr(model, frames, t):
    """ring_rule "directed", written from docs/rings.md: per OLF p, with q its most concentrated
    reference, the moments of x - b_p = s r B e (B: towards q and its left normal; r, e regressed
    over t, r independent of e); the OLF's x-y Gaussian replaced by that, cross terms dropped."""
    tp = model.tpgmm_
    layout = tp.layout_
    D = layout.n_dims
    out = [i for i in range(D) if i != layout.time_index]
    ox, oy = [out.index(i) for i in layout.spatial_indices]
    mus, covs = [], []
    for p, f in enumerate(frames):
        A_full, b_full = ref.embed_frame(np.asarray(f.A), np.asarray(f.b), D, layout.spatial_indices)
        A_o, b_o = A_full[np.ix_(out, out)], b_full[out]
        mu, S = ref.gmr(tp.priors_, tp.means_[p], tp.covariances_[p], t, layout.time_index)
        mus.append(mu @ A_o.T + b_o)
        covs.append(A_o @ S @ A_o.T)
    mus, covs = np.stack(mus), np.stack(covs)
    for p in np.flatnonzero(model.olf_flags_):
        bp, s = np.asarray(frames[p].b)[:2], np.sqrt(abs(np.linalg.det(np.asarray(frames[p].A))))
        # the reference the direction is most concentrated about (mean |E[e]| over the training
        # grid, clipped at 1; ties to the lower index), skipping one that sits on the OLF's origin
        refs = []
        for (pp, q), dm in model.direction_models_.items():
            if pp == p:
                mg, _ = ref.gmr(dm.priors, dm.means, dm.covariances, model.time_grid_, 0)
                refs.append((-np.mean(np.minimum(np.linalg.norm(mg[:, 1:], axis=1), 1.0)), q))
        q = next(q for _, q in sorted(refs) if np.linalg.norm(np.asarray(frames[q].b)[:2] - bp) >= 1e-9)
        dm = model.direction_models_[(p, q)]
        w = np.asarray(frames[q].b)[:2] - bp
        u = w / np.linalg.norm(w)
        B = np.column_stack([u, [-u[1], u[0]]])
        m, C = ref.gmr(dm.priors, dm.means, dm.covariances, t, 0)
        r, vr = s * np.maximum(m[:, 0], 0), s * s * np.maximum(C[:, 0, 0], 0)
        e = m[:, 1:] / np.maximum(1.0, np.linalg.norm(m[:, 1:], axis=1))[:, None]
        mean = bp + r[:, None] * (e @ B.T)
        local = (vr + r * r)[:, None, None] * C[:, 1:, 1:] + vr[:, None, None] * np.einsum("ti,tj->tij", e, e)
        C = B @ local @ B.T + 1e-12 * np.eye(2)
        mus[p][:, [ox, oy]] = mean
        covs[p][:, [ox, oy], :] = 0
        covs[p][:, :, [ox, oy]] = 0
        covs[p][np.ix_(range(len(t)), [ox, oy], [ox, oy])] = C
    return ref.gaussian_product(mus, covs)


@pytest.fixture(scope="module")
def fitted():
    models = {}
    for variant, kw in [("OF-OLF", {}), ("OLF-OLF", {}), ("OLF-OLF", {"scale": (1.0, 1.5), "extra": ("z", "g")})]:
        task = make_two_frame_task(variant, 5, random_state=0, **kw)
        models[(variant, bool(kw))] = (task, genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout))
    return models


def test_canonical_flags():
    expected = {"OF-OF": [False, False], "OF-OLF": [False, True], "OLF-OLF": [True, True]}
    for variant, flags in expected.items():
        task = make_two_frame_task(variant, 5)  # the generator's defaults (seed 0)
        model = genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout)
        assert model.olf_flags_.tolist() == flags, (variant, model.olf_diagnostics_, model.olf_turns_)
        thesis = genlfd.RingTPGMM(4, ring_frames="thesis").fit(task.demonstrations, task.layout)
        assert thesis.olf_turns_ == []  # not run
        for f, d in zip(thesis.olf_flags_, thesis.olf_diagnostics_):
            assert d["olf"] == f
            # a frame is OF exactly when one component meets all three criteria
            assert (not f) == any(c["covers_all"] and c["narrow"] and c["aligned"] for c in d["components"])


def test_a_frame_gets_a_ring_where_either_test_finds_it_orientation_less():
    # OLF-OLF, training seed 26: frame 1 is orientation-less, but the five random turns of its
    # axes happen to line its first component up along the path, so the thesis criteria keep it
    # oriented (docs/rings.md "Which frames get rings"); the turns test has held-out evidence.
    task = make_two_frame_task("OLF-OLF", 5, random_state=26)
    thesis = genlfd.RingTPGMM(4, ring_frames="thesis").fit(task.demonstrations, task.layout)
    assert thesis.olf_flags_.tolist() == [True, False]
    either = genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout)
    assert either.ring_frames == "thesis-or-turns" and either.olf_flags_.tolist() == [True, True]
    turns = identify_olf(either.tpgmm_, task.demonstrations, criterion="turns")[1]
    assert [t["gain"] for t in either.olf_turns_] == pytest.approx([t["gain"] for t in turns])
    assert either.olf_turns_[1]["gain"] < 0
    # The flags are the two verdicts' union wherever the test ran, on every task.
    for variant in ("OF-OF", "OF-OLF", "OLF-OLF"):
        for seed in range(3):
            task = make_two_frame_task(variant, 5, random_state=seed)
            m = genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout)
            assert m.olf_flags_.tolist() == [d["olf"] or t["gain"] < 0
                                             for d, t in zip(m.olf_diagnostics_, m.olf_turns_)]
    # An override still wins over both.
    kept = genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout, olf_override={1: False})
    assert not kept.olf_flags_[1]


def _world_fixed_path(frame_angles, noise):
    """One frame per demonstration, turned by ``frame_angles``; the path keeps one world direction."""
    rng = np.random.default_rng(5)
    s = (np.arange(40) + 1.0) / 40
    local = np.stack([0.05 + 0.5 * s, 0.1 * s * s])
    R = np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
    demos = []
    for m, a in enumerate(frame_angles):
        b = np.array([0.1 * m, -0.05 * m])
        xy = (R @ local).T + b + rng.normal(0.0, noise, (40, 2))
        demos.append(genlfd.Demonstration(np.column_stack([2 * s, xy]), [genlfd.Frame.planar(b[0], b[1], a)]))
    return demos


def test_the_turns_test_without_held_out_evidence_leaves_the_thesis_verdict():
    # The frame turns a little (+-0.05 rad) and the path does not turn with it. The thesis
    # criteria see one narrow component along the path: oriented.
    angles = [-0.05, 0.0, 0.05]
    noisy = genlfd.RingTPGMM(2).fit(_world_fixed_path(angles, 0.003), genlfd.DataLayout())
    assert not noisy.olf_diagnostics_[0]["olf"]
    # With 3 mm of noise the others find steps where the frame's axes win by chance and the
    # held-out demonstration pays for them: evidence, so the frame gets a ring.
    assert noisy.olf_turns_[0]["gain"] < 0 and noisy.olf_flags_.tolist() == [True]
    # Noise-free, world axes beat the frame's at every step among the others: no held-out
    # demonstration is ever scored (G = 0), which is no evidence, so the thesis verdict stands.
    exact = genlfd.RingTPGMM(2).fit(_world_fixed_path(angles, 0.0), genlfd.DataLayout())
    assert not exact.olf_diagnostics_[0]["olf"]
    assert exact.olf_turns_[0]["gain"] == 0.0
    assert all(d["region"][0] == d["region"][1] for d in exact.olf_turns_[0]["demos"])
    assert exact.olf_flags_.tolist() == [False]
    # Two demonstrations are too few for the turns test: the thesis criteria decide alone.
    two = genlfd.RingTPGMM(2).fit(_world_fixed_path(angles[:2], 0.003), genlfd.DataLayout())
    assert two.olf_turns_ == [] and two.olf_flags_.tolist() == [two.olf_diagnostics_[0]["olf"]]
    with pytest.raises(genlfd.InvalidInput, match="ring_frames"):
        genlfd.RingTPGMM(2, ring_frames="either").fit(_world_fixed_path(angles, 0.003), genlfd.DataLayout())


@pytest.mark.parametrize("rules", [("nearest-previous", "nearest-previous"), ("nearest-plain", "nearest-mean"),
                                   ("nearest-plain", "nearest-previous"), ("nearest-previous", "nearest-mean")])
@pytest.mark.parametrize("key", [("OF-OLF", False), ("OLF-OLF", False), ("OLF-OLF", True)])
def test_ring_tpgmr_matches_numpy_in_new_scenes_and_on_demos(fitted, key, rules):
    task, model = fitted[key]
    assert model.olf_flags_[1]
    assert (model.side_rule, model.of_point) == ("nearest-previous", "nearest-previous")  # the defaults
    model.set_params(side_rule=rules[0], of_point=rules[1], ring_rule="point")
    rng = np.random.default_rng(3)
    scenes = [task.sample_scene(rng)[0] for _ in range(3)] + [d.frames for d in task.demonstrations[:2]]
    for frames in scenes:
        mean, cov = model.reproduce(frames)
        np_mean, np_cov = np_ring_tpgmr(model, frames, model.time_grid_, *rules)
        np.testing.assert_allclose(mean, np_mean, atol=1e-8, rtol=0)
        np.testing.assert_allclose(cov, np_cov, atol=1e-10, rtol=1e-6)
    model.set_params(side_rule="nearest-previous", of_point="nearest-previous", ring_rule="directed")


@pytest.mark.parametrize("key", [("OF-OLF", False), ("OLF-OLF", False), ("OLF-OLF", True)])
def test_directed_rings_match_numpy_in_new_scenes_on_and_off_the_grid(fitted, key):
    task, model = fitted[key]
    assert model.ring_rule == "directed"  # the default
    # one per frame flagged OLF towards every other frame
    flagged = np.flatnonzero(model.olf_flags_)
    assert set(model.direction_models_) == {(int(p), 1 - int(p)) for p in flagged}
    rng = np.random.default_rng(3)
    scenes = [task.sample_scene(rng)[0] for _ in range(3)] + [d.frames for d in task.demonstrations[:2]]
    off_grid = np.linspace(0.05, 1.95, 37)
    for frames in scenes:
        for t in (None, off_grid):
            mean, cov = model.reproduce(frames, t)
            tt = model.time_grid_ if t is None else t
            np_mean, np_cov = np_directed_tpgmr(model, frames, tt)
            np.testing.assert_allclose(mean, np_mean, atol=1e-8, rtol=0)
            np.testing.assert_allclose(cov, np_cov, atol=1e-10, rtol=1e-6)


def test_directed_rings_take_the_most_concentrated_reference_and_fall_back_on_the_point_rule():
    # A distractor frame gives each OLF a second reference: the numpy version picks the same one.
    # A scene in which the references sit on the OLF's origin leaves no direction: that OLF is
    # reproduced by the point rule.
    task = make_two_frame_task("OLF-OLF", 5, random_state=1, n_distractors=1)
    model = genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout, olf_override=[True, True, False])
    assert {(0, 1), (0, 2), (1, 0), (1, 2)} <= set(model.direction_models_)
    frames = task.sample_scene(np.random.default_rng(11))[0]
    mean, cov = model.reproduce(frames)
    np_mean, np_cov = np_directed_tpgmr(model, frames, model.time_grid_)
    np.testing.assert_allclose(mean, np_mean, atol=1e-8, rtol=0)
    np.testing.assert_allclose(cov, np_cov, atol=1e-10, rtol=1e-6)
    two = make_two_frame_task("OF-OLF", 5, random_state=1)
    m2 = genlfd.RingTPGMM(4).fit(two.demonstrations, two.layout, olf_override=[False, True])
    f = two.sample_scene(np.random.default_rng(2))[0]
    stacked = [f[0], genlfd.Frame(np.asarray(f[1].A), np.asarray(f[0].b))]  # the OLF on the OF's origin
    directed = m2.reproduce(stacked)[0]
    m2.set_params(ring_rule="point")
    np.testing.assert_array_equal(directed, m2.reproduce(stacked)[0])
    m2.set_params(ring_rule="directed")


def test_fitted_directed_ring_follows_a_demonstrated_arc_the_point_rule_does_not():
    # Every demonstration goes a quarter circle of radius 0.3 round OLF frame 1, starting on the
    # line to frame 0 and ending 90 degrees to its left, in scenes rotated at random (frame 1's axes
    # at random too: it carries no orientation). A ring knows the distance 0.3 only; the direction
    # model also knows the angle from the line to frame 0, which every demonstration repeats.
    rng = np.random.default_rng(7)
    T, R = 100, 0.3
    t = 2.0 * np.arange(1, T + 1) / T
    theta = 0.5 * np.pi * (t - t[0]) / (t[-1] - t[0])
    demos, arcs = [], []
    for _ in range(5):
        b1 = rng.uniform(-0.1, 0.1, 2)
        phi = rng.uniform(-np.pi, np.pi)
        u = np.array([np.cos(phi), np.sin(phi)])
        b0 = b1 + 0.8 * u
        arc = b1 + R * (np.cos(theta)[:, None] * u + np.sin(theta)[:, None] * np.array([-u[1], u[0]]))
        path = np.column_stack([t, arc + rng.normal(0, 0.002, arc.shape)])
        frames = [genlfd.Frame(np.eye(2), b0), genlfd.Frame(_rot(rng.uniform(-np.pi, np.pi)), b1)]
        demos.append(genlfd.Demonstration(path, frames))
    model = genlfd.RingTPGMM(4, random_state=0).fit(demos, olf_override={0: False, 1: True})
    # A new scene: frame 0 to the south-west of frame 1.
    b1, u = np.array([0.3, -0.2]), np.array([-np.sqrt(0.5), -np.sqrt(0.5)])
    scene = [genlfd.Frame(np.eye(2), b1 + 0.8 * u), genlfd.Frame(np.eye(2), b1)]
    truth = b1 + R * (np.cos(theta)[:, None] * u + np.sin(theta)[:, None] * np.array([-u[1], u[0]]))
    directed = model.reproduce(scene)[0][:, :2]
    model.set_params(ring_rule="point")
    point = model.reproduce(scene)[0][:, :2]
    model.set_params(ring_rule="directed")
    err_d = np.linalg.norm(directed - truth, axis=1)
    err_p = np.linalg.norm(point - truth, axis=1)
    # Tolerance: a 1 cm band round a 30 cm arc (demonstration noise 2 mm; GMR's piecewise-linear
    # regression of the direction cuts the arc's chords by at most R (1 - cos(pi / 16)) = 6 mm).
    assert np.max(err_d) < 0.01, np.max(err_d)
    assert np.linalg.norm(directed[-1] - truth[-1]) < 0.01
    # The point rule gets the radius but not the angle: it misses the arc's end by far more.
    assert np.linalg.norm(point[-1] - truth[-1]) > 0.1
    assert np.max(err_p) > 10 * np.max(err_d)


def _rot(a):
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def test_rings_off_is_the_plain_tpgmr(fitted):
    task, model = fitted[("OLF-OLF", False)]
    frames = task.sample_scene(np.random.default_rng(5))[0]
    plain, _ = model.tpgmm_.reproduce(frames)
    off, _ = model.reproduce(frames, rings=False)
    np.testing.assert_allclose(off, plain, atol=1e-12)


def test_rings_reach_the_olfs_where_plain_does_not():
    # Both ends of OLF-OLF: the plain product leans on each OLF's arbitrary orientation.
    task = make_two_frame_task("OLF-OLF", 5)
    model = genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout)
    rng = np.random.default_rng(1)
    ring_err, plain_err = [], []
    for _ in range(20):
        frames, clean = task.sample_scene(rng)
        ends = clean[[0, -1]][:, 1:3]
        ring_err.append(np.linalg.norm(model.reproduce(frames)[0][[0, -1], :2] - ends, axis=1))
        plain_err.append(np.linalg.norm(model.reproduce(frames, rings=False)[0][[0, -1], :2] - ends, axis=1))
    eps = 0.05 * task.distance
    assert np.max(ring_err) < eps < np.max(plain_err)


def test_override_flips_a_flag_and_bad_frame_is_an_error():
    task = make_two_frame_task("OF-OLF", 5)
    forced = genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout, olf_override={1: False, 0: True})
    assert forced.olf_flags_.tolist() == [True, False]
    assert forced.olf_diagnostics_[1]["olf"] is True  # the verdict stays visible
    same = genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout, olf_override=[True, None])
    assert same.olf_flags_.tolist() == [True, True]
    with pytest.raises(genlfd.InvalidInput, match="frame 2"):
        genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout, olf_override={2: True})


def test_ring_radius_and_density(fitted):
    task, model = fitted[("OF-OLF", False)]
    mu, var = model.ring_radius(1)
    # The path ends on frame 2 and starts about one frame distance away.
    assert mu[-1] < 0.05 and mu[0] == pytest.approx(1.0, abs=0.15)
    assert np.all(var >= 0) and np.all(mu >= 0)
    t = 1.0
    m, v = model.ring_radius(1, [t])
    h = 0.01
    g = np.arange(-2, 2, h) + h / 2
    X, Y = np.meshgrid(g, g)
    dens = model.ring_density(1, np.column_stack([X.ravel(), Y.ravel()]), t)
    assert dens.sum() * h * h == pytest.approx(1.0, abs=2e-3)
    on = model.ring_density(1, [[m[0], 0.0], [0.0, -m[0]]], t)
    assert on[0] == pytest.approx(on[1])


def test_side_rules_are_selectable(fitted):
    task, model = fitted[("OLF-OLF", False)]
    frames = task.sample_scene(np.random.default_rng(9))[0]
    model.set_params(ring_rule="point")  # the side rules choose the point rule's ring point
    base = model.reproduce(frames)[0]
    for rule in ("lower-index", "majority-vote"):
        model.set_params(side_rule=rule)
        assert np.all(np.isfinite(model.reproduce(frames)[0]))
    model.set_params(side_rule="nearest-previous")
    np.testing.assert_array_equal(model.reproduce(frames)[0], base)
    model.set_params(ring_rule="directed")
    assert np.max(np.abs(model.reproduce(frames)[0] - base)) > 1e-3
    with pytest.raises(genlfd.InvalidInput, match="ring_rule"):
        model.set_params(ring_rule="arc")
    assert model.ring_rule == "directed"
    with pytest.raises(genlfd.InvalidInput):
        genlfd.RingTPGMM(side_rule="coin-flip").fit(task.demonstrations, task.layout)
    with pytest.raises(genlfd.InvalidInput, match="of_point"):
        genlfd.RingTPGMM(of_point="nearest-ghost").fit(task.demonstrations, task.layout)
    with pytest.raises(genlfd.InvalidInput, match="of_point"):
        model.set_params(of_point="nearest-ghost")
    assert model.of_point == "nearest-previous"


def test_of_point_changes_the_ofolf_path_and_follows_the_previous_step(fitted):
    # nearest-previous projects the previous step radially onto the ring, so away from the
    # product's pull the path moves along the ray through the frame; nearest-mean does not.
    task, model = fitted[("OF-OLF", False)]
    frames = task.sample_scene(np.random.default_rng(4))[0]
    model.set_params(ring_rule="point")  # of_point chooses the point rule's ring point
    follow = model.reproduce(frames)[0]
    model.set_params(of_point="nearest-mean")
    mean = model.reproduce(frames)[0]
    model.set_params(of_point="nearest-previous", ring_rule="directed")
    assert np.max(np.linalg.norm(follow[:, :2] - mean[:, :2], axis=1)) > 1e-3
    np.testing.assert_array_equal(follow[0], mean[0])  # the first step has no previous step


def _scaled_bessel(n: int, x: np.ndarray) -> np.ndarray:
    """I_n(x) e^-x from its integral (1/pi) int_0^pi e^{x (cos th - 1)} cos(n th) d th."""
    th = np.linspace(0.0, np.pi, 2001)
    return np.trapezoid(np.exp(np.outer(x, np.cos(th) - 1.0)) * np.cos(n * th), th, axis=1) / np.pi


def _chance_corrected_length(R: float, M: int) -> float:
    """The posterior mean length of the population's mean direction, written from its definition:
    prior 1/2 at rho = 0, 1/2 uniform rho = A(kappa) on [0, 1]; M von Mises directions whose mean
    has length R."""
    kappa = np.concatenate([np.linspace(0.0, 10.0, 1001)[1:], np.geomspace(10.0, 3e4, 1500)[1:]])
    i0, i1 = _scaled_bessel(0, kappa), _scaled_bessel(1, kappa)
    i0r, i1r = _scaled_bessel(0, kappa * M * R), _scaled_bessel(1, kappa * M * R)
    rho = i1 / i0
    likelihood = np.exp(np.log(i0r) + kappa * M * R - M * (np.log(i0) + kappa))  # against rho = 0
    density = np.gradient(rho, kappa)  # uniform on rho
    evidence = np.trapezoid(likelihood * density, kappa)
    mean = np.trapezoid(likelihood * density * rho * i1r / i0r, kappa) / evidence
    return evidence / (1.0 + evidence) * mean


@pytest.mark.parametrize("M", [3, 5, 6])
def test_chance_corrected_length_matches_its_definition_in_numpy(M):
    lengths = [0.05, 0.2, 0.45, 0.7, 0.9, 0.97]
    got = [genlfd._genlfd.chance_corrected_length(r, M) for r in lengths]
    np.testing.assert_allclose(got, [_chance_corrected_length(r, M) for r in lengths], rtol=5e-3, atol=1e-4)


def test_chance_corrected_length_keeps_agreement_and_removes_chance():
    f = genlfd._genlfd.chance_corrected_length
    grid = np.linspace(0.0, 1.0, 201)
    g = np.array([f(r, 5) for r in grid])
    assert g[0] == 0.0 and g[-1] == 1.0
    assert np.all(np.diff(g) >= 0) and np.all(g <= grid + 1e-12)
    # Five directions leaving towards random sides average to about 1/sqrt(5) = 0.45 by chance:
    # most of that is removed; five that nearly agree keep most of their length; more
    # demonstrations are believed more.
    assert f(0.45, 5) < 0.1 and f(0.97, 5) > 0.8 and f(0.45, 20) > f(0.45, 5)
    for bad in ((-0.1, 5), (1.1, 5), (0.5, 1)):
        with pytest.raises(genlfd.InvalidInput):
            f(*bad)
