"""Relevant-frame searches (GENLFD.md section 8) against numpy computations written here."""

import numpy as np
import pytest
from conftest import demo_arrays

import genlfd
from genlfd import reference as ref
from genlfd.datasets import make_demonstration, make_two_frame_task
from genlfd.errors import InvalidInput, NotFittedError


def permuted_task(n_frames, order, seed, **kwargs):
    """A two-frame task with n_frames - 2 distractors, frames reordered by ``order`` so the true
    frames (generator frames 0 and 1) sit at ``order.index(0)`` and ``order.index(1)``."""
    task = make_two_frame_task("OF-OF", n_demos=5, n_distractors=n_frames - 2, random_state=seed, **kwargs)
    demos = [make_demonstration(p, A[order], b[order]) for p, A, b in zip(task.paths, task.frame_matrices, task.frame_origins)]
    truth = sorted([order.index(0), order.index(1)])
    return task, demos, truth


@pytest.fixture(scope="module")
def five_frames():
    task, demos, truth = permuted_task(5, [2, 4, 0, 3, 1], seed=3)
    model = genlfd.TPGMM(4).fit(demos, layout=task.layout)
    return model, demos, truth


@pytest.fixture(scope="module")
def extra_dims():
    """Scaled and reflected true frames plus z and g outputs (O = 4), one distractor."""
    task, demos, truth = permuted_task(3, [1, 2, 0], seed=8, scale=(0.5, 2.0), reflect=(False, True), extra=("z", "g"))
    model = genlfd.TPGMM(4).fit(demos, layout=task.layout)
    return model, demos, truth


def numpy_subset(model, demo, subset):
    """GMR per frame with genlfd.reference, mapped to the world, then the product over ``subset``."""
    priors, means, covs = (np.asarray(a) for a in (model.priors_, model.means_, model.covariances_))
    path = np.asarray(demo.path)
    D = path.shape[1]
    out = np.arange(1, D)
    lam = np.zeros((path.shape[0], D - 1, D - 1))
    eta = np.zeros((path.shape[0], D - 1))
    for p in subset:
        mu, sigma = ref.gmr(priors, means[p], covs[p], path[:, 0], 0)
        A_full, b_full = ref.embed_frame(np.asarray(demo.frames[p].A), np.asarray(demo.frames[p].b), D, (1, 2))
        A, b = A_full[np.ix_(out, out)], b_full[out]
        inv = np.linalg.inv(A @ sigma @ A.T)
        lam += inv
        eta += np.einsum("tij,tj->ti", inv, mu @ A.T + b)
    cov = np.linalg.inv(lam)
    return np.einsum("tij,tj->ti", cov, eta), cov


def test_rl_finds_the_true_frames_and_agrees_with_exhaustive(five_frames):
    model, demos, truth = five_frames
    rl = genlfd.RelevantFrameSearch(2, update="original", random_state=0).fit(model, demos)
    ex = genlfd.RelevantFrameSearch(2, method="exhaustive").fit(model, demos)
    assert rl.relevant_.tolist() == truth
    assert ex.relevant_.tolist() == truth
    assert rl.cost_ == pytest.approx(ex.cost_, rel=1e-12)
    assert rl.cost_history_.shape == (100,) and rl.chosen_history_.shape == (100, 2)
    # The true pair beats every other pair by a wide margin (the set-up really needs both frames).
    others = [c for s, c in zip(ex.subsets_.tolist(), ex.subset_costs_) if s != truth]
    assert len(others) == 9 and min(others) > 2 * ex.cost_


def test_subset_reproduction_equals_numpy(extra_dims):
    model, demos, _ = extra_dims
    rep = genlfd.SubsetReproducer(model, demos)
    for m, subset in [(0, [0]), (2, [2, 0]), (4, [0, 1, 2]), (3, [1, 2])]:
        mean, cov = numpy_subset(model, demos[m], subset)
        np.testing.assert_allclose(rep.reproduce(m, subset), mean, rtol=1e-9, atol=1e-12)
        # The same through the new-scene entry point, with only the subset's poses given.
        got_mean, got_cov = genlfd.reproduce_subset(model, subset, [demos[m].frames[p] for p in subset], demos[m].path[:, 0])
        np.testing.assert_allclose(got_mean, mean, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(got_cov, cov, rtol=1e-8, atol=1e-14)
        # Cost: mean x-y distance, metres.
        xy = np.asarray(demos[m].path)[:, 1:3]
        assert rep.cost(m, subset) == pytest.approx(np.linalg.norm(mean[:, :2] - xy, axis=1).mean(), rel=1e-10)


def test_all_frames_equal_full_reproduction(extra_dims):
    model, demos, _ = extra_dims
    full, _ = model.reproduce(demos[1].frames, demos[1].path[:, 0])
    np.testing.assert_allclose(genlfd.SubsetReproducer(model, demos).reproduce(1, [0, 1, 2]), full, rtol=1e-9, atol=1e-12)


def test_importance_equals_numpy(extra_dims):
    model, demos, _ = extra_dims
    priors, means, covs = (np.asarray(a) for a in (model.priors_, model.means_, model.covariances_))
    scores = []
    for d in demos:
        inv_det = []
        for p, f in enumerate(d.frames):
            _, sigma = ref.gmr(priors, means[p], covs[p], d.path[:, 0], 0)
            A = np.asarray(f.A)
            s_xy = A @ sigma[:, :2, :2] @ A.T  # spatial block of the world covariance
            inv_det.append(1.0 / np.linalg.det(s_xy))
        inv_det = np.array(inv_det)  # (P, T)
        scores.append((inv_det / inv_det.sum(axis=0)).mean(axis=1))
    expected = np.mean(scores, axis=0)
    imp = genlfd.RelevantFrameSearch(2, method="importance").fit(model, demos)
    np.testing.assert_allclose(imp.policy_, expected, rtol=1e-9)
    assert imp.relevant_.tolist() == sorted(np.argsort(-expected)[:2].tolist())


@pytest.mark.parametrize("update", ["original", "thesis"])
def test_every_update_follows_the_spec(five_frames, update):
    """Rebuild the whole policy trajectory from the recorded perturbations, subsets and costs."""
    model, demos, _ = five_frames
    s = genlfd.RelevantFrameSearch(2, update=update, random_state=5).fit(model, demos)
    P, period = 5, 5
    policy = np.full(P, 1.0 / P)
    rep = genlfd.SubsetReproducer(model, demos)
    for u in range(20):
        np.testing.assert_allclose(s.policy_history_[u], policy, rtol=0, atol=1e-14)
        js = range(u * period, (u + 1) * period)
        deltas = s.delta_history_[list(js)]
        rand = deltas / 0.05 + policy
        assert rand.min() >= -1e-12 and rand.max() < 1.0 + 1e-12
        costs = s.cost_history_[list(js)]
        for j, d in zip(js, deltas):
            lam = (policy + d) / (policy + d).sum()
            assert s.chosen_history_[j].tolist() == sorted(np.argsort(-lam, kind="stable")[:2].tolist())
            assert s.cost_history_[j] == pytest.approx(rep.cost(int(s.demo_history_[j]), s.chosen_history_[j].tolist()), rel=1e-12)
        reward = 1.0 / (1.0 + np.exp(5.0 * (costs - costs.min()) / (costs.max() - costs.min())))
        if update == "thesis":
            policy = policy + (reward[:, None] * deltas).sum(axis=0)
        else:
            step = np.zeros(P)
            for f in range(P):
                hit = [i for i, j in enumerate(js) if f in s.chosen_history_[j]]
                if hit:
                    step[f] = np.mean([reward[i] * deltas[i, f] for i in hit])
            policy = policy + step
        policy = np.clip(policy, 0.0, None)
        policy /= policy.sum()
    np.testing.assert_allclose(s.policy_, policy, rtol=0, atol=1e-13)
    assert s.relevant_.tolist() == sorted(np.argsort(-policy, kind="stable")[:2].tolist())


def test_policy_is_a_distribution_and_seeded(five_frames):
    model, demos, _ = five_frames
    rep = genlfd.SubsetReproducer(model, demos)
    for update in ("original", "thesis"):
        a = genlfd.RelevantFrameSearch(2, update=update, random_state=17).fit(None, reproducer=rep)
        b = genlfd.RelevantFrameSearch(2, update=update, random_state=17).fit(model, demos)
        c = genlfd.RelevantFrameSearch(2, update=update, random_state=18).fit(None, reproducer=rep)
        assert (a.policy_history_ >= 0).all()
        np.testing.assert_allclose(a.policy_history_.sum(axis=1), 1.0, atol=1e-12)
        np.testing.assert_array_equal(a.policy_, b.policy_)
        np.testing.assert_array_equal(a.cost_history_, b.cost_history_)
        np.testing.assert_array_equal(a.demo_history_, b.demo_history_)
        assert not np.array_equal(a.delta_history_, c.delta_history_)
        assert set(a.demo_history_.tolist()) <= set(range(5))


def test_elimination_is_the_default_and_repeats_exactly():
    # 24 frames: the budget 10 P 2 = 480 cannot afford the exact search (5 C(24, 2) = 1380).
    model, demos, truth = _distractor_task(24, seed=3)
    rep = genlfd.SubsetReproducer(model, demos)
    a = genlfd.RelevantFrameSearch(2, random_state=11).fit(None, reproducer=rep)
    b = genlfd.RelevantFrameSearch(2, update="elimination", random_state=11).fit(model, demos)
    c = genlfd.RelevantFrameSearch(2, random_state=12).fit(None, reproducer=rep)
    assert genlfd.RelevantFrameSearch().update == "elimination"
    assert a.relevant_.tolist() == truth and c.relevant_.tolist() == truth
    for name in ("chosen_history_", "demo_history_", "cost_history_", "subsets_", "subset_costs_", "policy_"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.chosen_history_, c.chosen_history_)
    assert a.n_reproductions_ <= 480
    assert a.n_reproductions_ == len(a.cost_history_) + 5 * len(a.subsets_)
    assert a.cost_ == pytest.approx(rep.mean_cost(truth), rel=1e-12)
    # Rebuild the first stage in numpy: every frame once per round, scores are mean group costs,
    # and the survivors are the frames of lowest score. Budget: the exact stage takes the largest n
    # with 5 C(n, 2) <= 480 / 2, n = 10 (225 reproductions); stages 24 -> 12 -> 10 share
    # (480 - 225) // 2 = 127, so stage one is 127 // 12 = 10 rounds of 12 groups.
    n = 10 * 12
    groups, costs = a.chosen_history_[:n], a.cost_history_[:n]
    np.testing.assert_array_equal(np.bincount(groups.ravel(), minlength=24), np.full(24, 10))
    for j in range(n):
        assert costs[j] == rep.cost(int(a.demo_history_[j]), groups[j].tolist())
    score = np.array([costs[(groups == f).any(axis=1)].mean() for f in range(24)])
    kept = np.flatnonzero(a.policy_history_[1] > 0)
    assert len(kept) == 12 and set(kept) == set(np.argsort(score, kind="stable")[:12])
    assert set(truth) <= set(kept)


def _distractor_task(n_frames, seed):
    task = make_two_frame_task("OF-OF", n_demos=5, n_distractors=n_frames - 2, random_state=seed)
    order = np.random.default_rng([seed, 1]).permutation(n_frames)
    demos = [make_demonstration(p, A[order], b[order])
             for p, A, b in zip(task.paths, task.frame_matrices, task.frame_origins)]
    truth = sorted(int(np.flatnonzero(order == f)[0]) for f in (0, 1))
    return genlfd.TPGMM(4).fit(demos, layout=task.layout), demos, truth


def test_errors(five_frames, extra_dims):
    model, demos, _ = five_frames
    S = genlfd.RelevantFrameSearch
    for k in (0, 6):
        with pytest.raises(InvalidInput, match="n_relevant"):
            S(k).fit(model, demos)
    with pytest.raises(InvalidInput, match="n_relevant"):
        S(6, method="exhaustive").fit(model, demos)
    with pytest.raises(NotFittedError):
        S(2).fit(genlfd.TPGMM(), demos)
    with pytest.raises(InvalidInput, match="5 dims per step"):
        S(2).fit(model, extra_dims[1])  # 5-D paths, the model is 3-D
    wrong_frames = [genlfd.Demonstration(d.path, d.frames[:4]) for d in demos]
    with pytest.raises(InvalidInput, match="4 frames but the model has 5"):
        S(2).fit(model, wrong_frames)
    with pytest.raises(InvalidInput, match="method"):
        S(2, method="greedy").fit(model, demos)
    with pytest.raises(InvalidInput, match="update"):
        S(2, update="sum").fit(model, demos)
    with pytest.raises(InvalidInput, match="exploration"):
        S(2, exploration=1.5).fit(model, demos)
    with pytest.raises(InvalidInput, match="n_iter"):
        S(2, n_iter=0).fit(model, demos)
    with pytest.raises(InvalidInput, match="max_subsets"):
        S(2, method="exhaustive", max_subsets=9).fit(model, demos)
    with pytest.raises(InvalidInput):
        S(2).fit(model, [])
    rep = genlfd.SubsetReproducer(model, demos)
    with pytest.raises(InvalidInput, match="twice"):
        rep.cost(0, [1, 1])
    with pytest.raises(InvalidInput, match="not a frame"):
        rep.cost(0, [5])
    with pytest.raises(InvalidInput, match="integer"):
        rep.cost(0, [0.5])
    with pytest.raises(InvalidInput, match="out of range"):
        rep.reproduce(5, [0])
    with pytest.raises(InvalidInput, match="one pose per subset entry"):
        genlfd.reproduce_subset(model, [0, 1], demos[0].frames[:1])
    with pytest.raises(NotFittedError):
        genlfd.reproduce_subset(genlfd.TPGMM(), [0], demos[0].frames[:1])


def test_experiment_command_prints_its_table_and_json():
    """`genlfd experiment relevance` end to end on a small run: the last line is its JSON object."""
    import json
    import os
    import subprocess
    import sys

    # The child must import the same genlfd as this process (installed package or dev tree).
    package_root = os.path.dirname(os.path.dirname(genlfd.__file__))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([package_root, os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-m", "genlfd", "experiment", "relevance", "--runs", "2", "--frames", "5", "8", "--json"],
                         capture_output=True, text=True, env=env, timeout=120, check=True).stdout
    lines = out.strip().splitlines()
    assert "thesis rule" in lines[1] and "published" in lines[1]
    result = json.loads(lines[-1])
    assert [r["P"] for r in result["rows"]] == [5, 8]
    for row in result["rows"]:
        assert row["runs"] == 2
        # The exhaustive search is the reference answer on this set-up; the chosen pair can never
        # cost less than the best pair.
        assert row["exhaustive_success"] == 1.0
        assert row["rl_cost_mm"] >= row["truth_cost_mm"] - 1e-9
        assert 0.0 <= row["rl_success"] <= 1.0 and 0.0 <= row["thesis_rule_success"] <= 1.0
        assert 0.0 <= row["auto_success"] <= 1.0 and 0.0 <= row["importance_success"] <= 1.0
    assert result["min_rl_success"] == min(r["rl_success"] for r in result["rows"])


def test_experiment_set_up_puts_the_true_frames_anywhere():
    from genlfd.experiments.relevance import make_run

    truths = {tuple(make_run(6, seed)[2]) for seed in range(8)}
    assert len(truths) > 2
    demos, _, truth = make_run(6, 3)
    assert len(demos) == 5 and all(d.n_frames == 6 for d in demos)
    # The true frames carry the path: in every demonstration each path end lies at a true origin
    # (up to the 1 cm noise).
    for d in demos:
        ends = np.asarray(d.path)[[0, -1], 1:3]
        origins = np.array([np.asarray(d.frames[p].b) for p in truth])
        dist = np.linalg.norm(ends[:, None, :] - origins[None, :, :], axis=2)
        assert dist.min(axis=1).max() < 0.05


def one_frame_demos(seed, n_frames=4, true_frame=2):
    """Paths that live in one frame only (a local curve), the other frames at random poses."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.01, 2.0, 200)
    local = np.column_stack([0.4 * t, 0.15 * np.sin(2.5 * t)])
    demos = []
    for _ in range(5):
        frames = [genlfd.Frame.planar(*rng.uniform(-1, 1, 2), rng.uniform(-np.pi, np.pi)) for _ in range(n_frames)]
        f = frames[true_frame]
        xy = local @ np.asarray(f.A).T + np.asarray(f.b) + rng.normal(0, 0.005, (200, 2))
        demos.append(genlfd.Demonstration(np.column_stack([t, xy]), frames))
    return demos


def test_auto_n_relevant_finds_how_many_frames_the_task_needs(five_frames):
    model, demos, truth = five_frames
    s = genlfd.RelevantFrameSearch("auto", method="exhaustive").fit(model, demos)
    assert s.n_relevant_ == 2 and s.relevant_.tolist() == truth
    c = s.n_relevant_costs_
    assert c.shape == (4,) and c[0] > 1.5 * c[1]  # one frame cannot carry a two-frame task
    rep = genlfd.SubsetReproducer(model, demos)
    assert c[1] == pytest.approx(rep.mean_cost(truth), rel=1e-12)
    rl = genlfd.RelevantFrameSearch("auto", random_state=0).fit(model, demos)
    assert rl.n_relevant_ == 2 and rl.relevant_.tolist() == truth

    demos1 = one_frame_demos(seed=4)
    model1 = genlfd.TPGMM(4).fit(demos1)
    s1 = genlfd.RelevantFrameSearch("auto", method="exhaustive", max_relevant=9).fit(model1, demos1)
    assert s1.n_relevant_ == 1 and s1.relevant_.tolist() == [2]
    assert s1.n_relevant_costs_.shape == (4,)  # clipped to P
    # A second frame cannot explain a path that lives in one frame.
    assert s1.n_relevant_costs_.min() > s1.n_relevant_costs_[0] / 1.05

    with pytest.raises(InvalidInput, match="n_relevant"):
        genlfd.RelevantFrameSearch("many").fit(model, demos)
    with pytest.raises(InvalidInput, match="tolerance"):
        genlfd.RelevantFrameSearch("auto", tolerance=-0.1).fit(model, demos)
    with pytest.raises(InvalidInput, match="max_relevant"):
        genlfd.RelevantFrameSearch("auto", max_relevant=0).fit(model, demos)
