"""GMR and TP-GMR in both orders (GENLFD.md section 4), written out plainly in numpy."""

from __future__ import annotations

import numpy as np

from genlfd.reference.gaussian import LOG_2PI, embed_frame, gaussian_product, logsumexp

ORDERS = ("gmr-then-product", "product-then-gmr")


def gmr(priors: np.ndarray, means: np.ndarray, covs: np.ndarray, t: np.ndarray, in_index: int = 0):
    """Condition a GMM on one input dimension, for every value of ``t``.

    ``h_k(t) ∝ pi_k N(t | mu^t_k, S^tt_k)``; per component the conditional Gaussian
    ``mu^o_k + S^ot_k (S^tt_k)^-1 (t - mu^t_k)``, ``S^oo_k - S^ot_k (S^tt_k)^-1 S^to_k``; then the
    moment-matched mixture ``mu = sum_k h_k mu_k``, ``Sigma = sum_k h_k (S_k + mu_k mu_k^T) - mu mu^T``.

    Parameters
    ----------
    priors : (K,) array
    means : (K, D) array
    covs : (K, D, D) array
    t : (T,) array of input values (seconds)
    in_index : index of the input dimension

    Returns
    -------
    mean : (T, D-1) array, output dims in their original order without ``in_index``
    cov : (T, D-1, D-1) array
    """
    t = np.asarray(t, dtype=float)
    n_dims = means.shape[1]
    out = np.array([d for d in range(n_dims) if d != in_index])
    mu_t = means[:, in_index]  # (K,)
    s_tt = covs[:, in_index, in_index]  # (K,)
    s_ot = covs[:, out, in_index]  # (K, O)
    s_oo = covs[:, out[:, None], out[None, :]]  # (K, O, O)

    log_h = np.log(priors)[:, None] - 0.5 * ((t[None, :] - mu_t[:, None]) ** 2 / s_tt[:, None] + np.log(s_tt)[:, None] + LOG_2PI)
    h = np.exp(log_h - logsumexp(log_h, axis=0))  # (K, T)

    gain = s_ot / s_tt[:, None]  # (K, O)
    cond_mean = means[:, None, out] + gain[:, None, :] * (t[None, :, None] - mu_t[:, None, None])  # (K, T, O)
    cond_cov = s_oo - gain[:, :, None] * s_ot[:, None, :]  # (K, O, O)

    mean = np.einsum("kt,kto->to", h, cond_mean)
    second = np.einsum("kt,kop->top", h, cond_cov) + np.einsum("kt,kto,ktp->top", h, cond_mean, cond_mean)
    cov = second - mean[:, :, None] * mean[:, None, :]
    return mean, 0.5 * (cov + np.swapaxes(cov, -1, -2))


def tp_gmr(
    priors: np.ndarray,
    means: np.ndarray,
    covs: np.ndarray,
    A: np.ndarray,
    b: np.ndarray,
    t: np.ndarray,
    *,
    spatial: tuple[int, ...],
    time_index: int = 0,
    order: str = "gmr-then-product",
    blocks=None,
):
    """Reproduce a path for new frames.

    ``"gmr-then-product"``: GMR in each frame, map each frame's Gaussians to the world
    (``A mu + b``, ``A S A^T``), fuse the frames by a product. ``"product-then-gmr"``: map every
    component of every frame to the world, fuse each component over the frames, then one GMR.

    Parameters
    ----------
    priors : (K,) array
    means : (P, K, D) array, local
    covs : (P, K, D, D) array, local
    A : (P, d, d) array, frame matrices (local -> world) on the spatial dims
    b : (P, d) array, frame origins (metres)
    t : (T,) array, time steps (seconds)
    spatial : indices of the d spatial dims in D
    time_index : index of t in D
    blocks : (D-1,) block number of every output, optional (gmr-then-product only): every frame's
        world covariance between outputs of different blocks is set to zero before the product
        (default one block)

    Returns
    -------
    mean : (T, D-1) array, world coordinates, all dims but time in order
    cov : (T, D-1, D-1) array
    """
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, got {order!r}")
    n_frames, _, n_dims = means.shape
    out = np.array([d for d in range(n_dims) if d != time_index])
    world_means, world_covs = [], []
    for p in range(n_frames):
        A_full, b_full = embed_frame(A[p], b[p], n_dims, spatial)
        if order == "gmr-then-product":
            mu, sigma = gmr(priors, means[p], covs[p], t, time_index)
            A_out, b_out = A_full[np.ix_(out, out)], b_full[out]
            world_means.append(mu @ A_out.T + b_out)
            world_covs.append(A_out @ sigma @ A_out.T)
        else:
            world_means.append(means[p] @ A_full.T + b_full)
            world_covs.append(A_full @ covs[p] @ A_full.T)
    world_covs = np.stack(world_covs)
    if blocks is not None:
        if order != "gmr-then-product":
            raise ValueError("outputs fused in blocks need the gmr-then-product order")
        blocks = np.asarray(blocks)
        world_covs[..., blocks[:, None] != blocks[None, :]] = 0.0
    mean, cov = gaussian_product(np.stack(world_means), world_covs)
    if order == "gmr-then-product":
        return mean, cov
    return gmr(priors, mean, cov, t, time_index)
