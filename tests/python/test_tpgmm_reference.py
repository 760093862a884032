"""The C++ core agrees with the separately written numpy reference (genlfd.reference).

The numpy side is handed the C++ initial parameters and runs the same number of EM iterations, so
the comparison is of one algorithm, not of two initialisations. Tolerance: 1e-8 relative and
1e-12 times the data scale (squared for covariances) absolute.
"""

import numpy as np
import pytest
from conftest import demo_arrays, frame_arrays

import genlfd
from genlfd import reference as ref

RTOL = 1e-8


def assert_close(actual, expected, scale):
    np.testing.assert_allclose(np.asarray(actual), np.asarray(expected), rtol=RTOL, atol=1e-12 * scale)


def fit_pair(task, n_iter, **options):
    """Fit genlfd for exactly ``n_iter`` iterations and the reference from genlfd's initial parameters."""
    model = genlfd.TPGMM(4, tol=0.0, min_iter=n_iter, max_iter=n_iter, **options)
    model.fit(task.demonstrations, layout=task.layout)
    assert model.n_iter_ == n_iter
    paths, A, b = demo_arrays(task.demonstrations)
    X = ref.to_local(paths, A, b, task.spatial_indices)
    init = ref.Mixture(np.asarray(model.initial_priors_), np.asarray(model.initial_means_), np.asarray(model.initial_covariances_))
    result = ref.fit_em(
        X,
        init,
        n_demos=task.n_demos,
        reg=options.get("reg", 1e-8),
        smoothing=options.get("smoothing", False),
        smoothing_window=options.get("smoothing_window", 3),
        smoothing_weight=options.get("smoothing_weight", 0.5),
        n_iter=n_iter,
    )
    return model, result, X


@pytest.mark.parametrize("which", ["rotated_task", "scaled_reflected_task"])
def test_time_bin_initialisation_matches(which, request):
    task = request.getfixturevalue(which)
    model = genlfd.TPGMM(4, init="time", min_iter=1, max_iter=1).fit(task.demonstrations, layout=task.layout)
    paths, A, b = demo_arrays(task.demonstrations)
    X = ref.to_local(paths, A, b, task.spatial_indices)
    expected = ref.time_bin_init(X, 4)
    scale = np.abs(X).max()
    assert_close(model.initial_priors_, expected.priors, 1.0)
    assert_close(model.initial_means_, expected.means, scale)
    assert_close(model.initial_covariances_, expected.covariances, scale**2)


@pytest.mark.parametrize("which", ["rotated_task", "scaled_reflected_task"])
@pytest.mark.parametrize("smoothing", [False, True])
def test_em_matches_the_reference(which, smoothing, request):
    task = request.getfixturevalue(which)
    model, result, X = fit_pair(task, 12, smoothing=smoothing)
    scale = np.abs(X).max()
    assert_close(model.priors_, result.mixture.priors, 1.0)
    assert_close(model.means_, result.mixture.means, scale)
    assert_close(model.covariances_, result.mixture.covariances, scale**2)
    assert_close(model.log_likelihood_history_, result.log_likelihood_history, 1.0)
    assert np.sum(model.priors_) == pytest.approx(1.0, abs=1e-12)


def test_em_matches_with_kmeans_start_and_strong_regularisation(rotated_task):
    model, result, X = fit_pair(rotated_task, 8, init="kmeans", reg=1e-4, random_state=3)
    scale = np.abs(X).max()
    assert_close(model.means_, result.mixture.means, scale)
    assert_close(model.covariances_, result.mixture.covariances, scale**2)


@pytest.mark.parametrize("which", ["rotated_task", "scaled_reflected_task"])
@pytest.mark.parametrize("order", ["gmr-then-product", "product-then-gmr"])
def test_tp_gmr_matches_the_reference_in_both_orders(which, order, request):
    task = request.getfixturevalue(which)
    model = genlfd.TPGMM(4).fit(task.demonstrations, layout=task.layout)
    frames, _ = task.sample_scene(np.random.default_rng(5))
    A, b = frame_arrays(frames)
    mean, cov = model.reproduce(frames, t=task.t, order=order)
    expected_mean, expected_cov = ref.tp_gmr(
        np.asarray(model.priors_), np.asarray(model.means_), np.asarray(model.covariances_), A, b, task.t,
        spatial=task.spatial_indices, order=order,
    )
    assert mean.shape == (task.t.size, task.paths.shape[2] - 1)
    assert_close(mean, expected_mean, 1.0)
    assert_close(cov, expected_cov, 1.0)


def test_tp_gmr_in_blocks_matches_the_reference_and_differs_from_one_block(rotated_task):
    task, order = rotated_task, "gmr-then-product"
    model = genlfd.TPGMM(4).fit(task.demonstrations, layout=task.layout)
    frames, _ = task.sample_scene(np.random.default_rng(7))
    A, b = frame_arrays(frames)
    n_out = task.paths.shape[2] - 1
    blocks = [0] + [1] * (n_out - 1)  # x apart from y (and the rest)
    mean, cov = model.reproduce(frames, t=task.t, order=order, blocks=blocks)
    expected_mean, expected_cov = ref.tp_gmr(
        np.asarray(model.priors_), np.asarray(model.means_), np.asarray(model.covariances_), A, b, task.t,
        spatial=task.spatial_indices, order=order, blocks=blocks,
    )
    assert_close(mean, expected_mean, 1.0)
    assert_close(cov, expected_cov, 1.0)
    whole, _ = model.reproduce(frames, t=task.t, order=order)
    assert np.abs(whole - mean).max() > 1e-6
    same, _ = model.reproduce(frames, t=task.t, order=order, blocks=[3] * n_out)  # one block, any number
    np.testing.assert_array_equal(same, whole)
    with pytest.raises(genlfd.InvalidInput, match="one block per output"):
        model.reproduce(frames, t=task.t, blocks=[0] * (n_out + 1))
    with pytest.raises(genlfd.InvalidInput, match="blocks"):
        model.reproduce(frames, t=task.t, blocks="xy")
    with pytest.raises(genlfd.InvalidInput, match="gmr-then-product"):  # a split component need not be SPD
        model.reproduce(frames, t=task.t, order="product-then-gmr", blocks=blocks)


def test_the_two_orders_differ_and_the_default_is_gmr_then_product(rotated_task):
    model = genlfd.TPGMM(4).fit(rotated_task.demonstrations, layout=rotated_task.layout)
    frames, _ = rotated_task.sample_scene(np.random.default_rng(6))
    default, _ = model.reproduce(frames)
    first, _ = model.reproduce(frames, order="gmr-then-product")
    second, _ = model.reproduce(frames, order="product-then-gmr")
    np.testing.assert_array_equal(default, first)
    assert np.abs(first - second).max() > 1e-6
    other = genlfd.TPGMM(4, order="product-then-gmr").fit(rotated_task.demonstrations, layout=rotated_task.layout)
    np.testing.assert_allclose(other.reproduce(frames)[0], second, rtol=1e-12, atol=1e-14)


def test_gmr_and_gaussian_product_match_the_reference():
    rng = np.random.default_rng(8)
    priors = np.array([0.25, 0.45, 0.3])
    means = np.column_stack([[0.3, 1.0, 1.6], rng.normal(size=(3, 3))])
    covs = np.stack([(lambda M: M @ M.T + 0.1 * np.eye(4))(rng.normal(size=(4, 4)) * 0.3) for _ in range(3)])
    t = np.linspace(0.01, 2.0, 50)
    for in_index in (0, 2):
        mu, sigma = genlfd.gmr(priors, means, covs, t, in_index=in_index)
        mu_ref, sigma_ref = ref.gmr(priors, means, covs, t, in_index)
        assert_close(mu, mu_ref, 1.0)
        assert_close(sigma, sigma_ref, 1.0)
    pm = rng.normal(size=(4, 2))
    pc = np.stack([(lambda M: M @ M.T + 0.05 * np.eye(2))(rng.normal(size=(2, 2))) for _ in range(4)])
    mu, sigma = genlfd.gaussian_product(pm, pc)
    mu_ref, sigma_ref = ref.gaussian_product(pm, pc)
    assert_close(mu, mu_ref, 1.0)
    assert_close(sigma, sigma_ref, 1.0)


@pytest.mark.parametrize("which", ["rotated_task", "scaled_reflected_task"])
def test_score_and_responsibilities_match_the_reference(which, request):
    task = request.getfixturevalue(which)
    model = genlfd.TPGMM(4).fit(task.demonstrations, layout=task.layout)
    paths, A, b = demo_arrays(task.demonstrations)
    X = ref.to_local(paths, A, b, task.spatial_indices)
    mixture = ref.Mixture(np.asarray(model.priors_), np.asarray(model.means_), np.asarray(model.covariances_))
    log_dens = ref.component_log_densities(X, mixture)
    assert model.score(task.demonstrations) == pytest.approx(ref.mean_log_likelihood(log_dens, mixture.priors), rel=RTOL)
    gamma = model.responsibilities(task.demonstrations)
    assert gamma.shape == (X.shape[1], 4)
    assert_close(gamma, ref.responsibilities(log_dens, mixture.priors), 1.0)


def test_local_data_invert_scaled_and_reflected_frames(scaled_reflected_task):
    task = scaled_reflected_task
    model = genlfd.TPGMM(4, min_iter=1, max_iter=1).fit(task.demonstrations, layout=task.layout)
    local = model.local_data(task.demonstrations)
    paths, A, b = demo_arrays(task.demonstrations)
    assert np.linalg.det(A[0, 1]) < 0 and np.allclose(np.linalg.norm(A[0, 0][:, 0]), 0.5)
    assert_close(local, ref.to_local(paths, A, b, task.spatial_indices), 4.0)
    # Mapping back with xi = A X + b gives the world path; t, z and g pass through untouched.
    X = np.asarray(local).reshape(task.n_frames, task.n_demos, -1, paths.shape[2])
    for p in range(task.n_frames):
        for m in range(task.n_demos):
            np.testing.assert_allclose(X[p, m][:, 1:3] @ A[m, p].T + b[m, p], paths[m][:, 1:3], rtol=1e-12, atol=1e-12)
            np.testing.assert_array_equal(X[p, m][:, [0, 3, 4]], paths[m][:, [0, 3, 4]])
