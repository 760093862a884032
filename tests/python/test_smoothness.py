"""genlfd.smoothness against a numpy re-implementation written here (dense matrices, its own
likelihood search) and against the generator's known noise."""

import numpy as np
import pytest

import genlfd
from genlfd.datasets import make_two_frame_task


def _second_differences(t):
    """Dense (T-2, T) second divided differences and each row's mean step."""
    T = len(t)
    d = np.zeros((T - 2, T))
    hbar = np.zeros(T - 2)
    for i in range(1, T - 1):
        h0, h1 = t[i] - t[i - 1], t[i + 1] - t[i]
        d[i - 1, i - 1:i + 2] = np.array([1 / h0, -(1 / h0 + 1 / h1), 1 / h1]) * 2 / (h0 + h1)
        hbar[i - 1] = (h0 + h1) / 2
    return d, hbar


def _reml(paths):
    """(noise sd, acceleration rate) maximising the restricted likelihood: a log grid, then
    ternary search about its best point."""
    parts = []
    for p in paths:
        d, hbar = _second_differences(p[:, 0])
        parts.append((d @ d.T, np.diag(1 / hbar), d @ p[:, 1:], hbar.mean()))
    h = np.mean([x[3] for x in parts])
    n = sum(z.size for _, _, z, _ in parts)

    def cost(log_ratio):
        rho = 10.0 ** log_ratio / h ** 3
        logdet = quad = 0.0
        for ddt, lam, z, _ in parts:
            c = rho * lam + ddt
            logdet += z.shape[1] * np.linalg.slogdet(c)[1]
            quad += np.sum(z * np.linalg.solve(c, z))
        return logdet + n * np.log(quad / n), rho, quad / n

    u = min(np.arange(-8.0, 4.0, 0.1), key=lambda u: cost(u)[0])
    lo, hi = u - 0.1, u + 0.1
    for _ in range(40):
        a, b = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        lo, hi = (lo, b) if cost(a)[0] < cost(b)[0] else (a, hi)
    _, rho, noise2 = cost((lo + hi) / 2)
    return np.sqrt(noise2), rho * noise2


def _map_path(means, covariances, t, rate):
    """argmin sum (x - m)^T S^-1 (x - m) + sum hbar |a(x)|^2 / rate, by one dense solve."""
    T, D = means.shape
    d, hbar = _second_differences(t)
    prior = np.kron(d.T @ np.diag(hbar / rate) @ d, np.eye(D))
    precision = np.zeros((T * D, T * D))
    for i in range(T):
        precision[i * D:(i + 1) * D, i * D:(i + 1) * D] = np.linalg.inv(covariances[i])
    return np.linalg.solve(precision + prior, precision @ means.reshape(-1)).reshape(T, D)


def test_estimate_agrees_with_the_numpy_likelihood_and_finds_the_generator_noise():
    task = make_two_frame_task("OF-OLF", 5, random_state=4)
    paths = [np.asarray(d.path, float) for d in task.demonstrations]
    core = genlfd.estimate_smoothness(paths)
    noise, rate = _reml(paths)
    assert core.noise_sd == pytest.approx(noise, rel=2e-3)
    assert core.acceleration_rate == pytest.approx(rate, rel=1e-3)
    assert core.noise_sd == pytest.approx(task.noise, rel=0.05)
    # Demonstrations with their layout read the same columns.
    by_layout = genlfd.estimate_smoothness(task.demonstrations, task.layout)
    assert (by_layout.noise_sd, by_layout.acceleration_rate) == (core.noise_sd, core.acceleration_rate)


def test_smooth_path_is_the_dense_map_solution():
    rng = np.random.default_rng(5)
    T, D = 60, 3
    t = np.cumsum(rng.uniform(0.005, 0.015, T))
    means = np.cumsum(rng.normal(0, 0.01, (T, D)), axis=0)
    a = rng.normal(0, 0.02, (T, D, D))
    covariances = a @ a.transpose(0, 2, 1) + 1e-4 * np.eye(D)
    smoothness = genlfd.Smoothness(noise_sd=0.01, acceleration_rate=0.5)
    got = genlfd.smooth_path(means, covariances, t, smoothness)
    want = _map_path(means, covariances, t, 0.5)
    np.testing.assert_allclose(got, want, atol=1e-10)
    assert np.abs(got - means).max() > 1e-3  # it did smooth


def test_a_ring_path_loses_its_stalls_and_keeps_its_ends():
    """The directed ring's per-step means creep and turn at an orientation-less end (docs/rings.md);
    under the demonstrations' smoothness the same model turns sharply less often and is less
    rough, still reaching both ends."""
    from genlfd import metrics

    turns = {"means": 0, "smoothed": 0}
    rough = {"means": 0.0, "smoothed": 0.0}
    for seed in range(3):
        task = make_two_frame_task("OLF-OLF", 5, random_state=seed)
        model = genlfd.RingTPGMM(4).fit(task.demonstrations, task.layout)
        smoothness = genlfd.estimate_smoothness(task.demonstrations, task.layout)
        grid = np.asarray(task.demonstrations[0].path)[:, 0]
        rng = np.random.default_rng(seed)
        for _ in range(5):
            frames, clean = task.scene(task.sample_poses(rng))
            mean, cov = model.reproduce(frames)
            path = genlfd.smooth_path(mean, cov, grid, smoothness)
            turns["means"] += metrics.turning_count(mean, max_turn=0.3)
            turns["smoothed"] += metrics.turning_count(path, max_turn=0.3)
            rough["means"] += float(np.sum(np.diff(mean, 2, axis=0) ** 2))
            rough["smoothed"] += float(np.sum(np.diff(path, 2, axis=0) ** 2))
            eps = 0.05 * task.distance
            assert metrics.reach_score(path, clean[:, 1:3], eps) == 1.0
    assert turns["smoothed"] < turns["means"]
    assert rough["smoothed"] < 0.5 * rough["means"]


def test_bad_input_is_refused():
    with pytest.raises(genlfd.InvalidInput, match="ascend"):
        genlfd.estimate_smoothness([np.array([[0.0, 1.0], [1.0, 2.0], [0.5, 3.0]])])
    with pytest.raises(genlfd.InvalidInput, match="shape"):
        genlfd.estimate_smoothness([np.zeros(5)])
    assert genlfd.estimate_smoothness([np.column_stack([np.arange(5.0), 2 * np.arange(5.0)])]) is None
    with pytest.raises(genlfd.InvalidInput, match="covariances"):
        genlfd.smooth_path(np.zeros((4, 2)), np.zeros((4, 3, 3)), np.arange(4.0), genlfd.Smoothness(0.0, 1.0))
    with pytest.raises(genlfd.InvalidInput, match="rate"):
        genlfd.smooth_path(np.zeros((4, 2)), np.ones((4, 2, 2)), np.arange(4.0), genlfd.Smoothness(0.0, -1.0))
