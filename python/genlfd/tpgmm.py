"""Task-parametrised Gaussian mixture models (TP-GMM) and TP-GMR reproduction.

The maths runs in the C++ core (``genlfd._genlfd.TPGMMCore``); this class is its scikit-learn
style face: hyper-parameters are keyword arguments, ``fit`` returns ``self``, learnt state lives
in trailing-underscore attributes (read-only copies of the core's state).
"""

from __future__ import annotations

import os
from typing import Optional, Sequence, Tuple

import numpy as np

from genlfd import _genlfd
from genlfd._genlfd import DataLayout, Demonstration, Frame

_D = _genlfd.TPGMM_DEFAULTS
from genlfd._params import Params, as_float, as_int, as_path
from genlfd.errors import InvalidInput, NotFittedError

__all__ = ["TPGMM"]

_PARAMS = (
    "n_components", "reg", "tol", "min_iter", "max_iter", "init", "smoothing",
    "smoothing_window", "smoothing_weight", "order", "random_state",
)


def _as_demonstrations(demonstrations, name="demonstrations"):
    if isinstance(demonstrations, (Demonstration, str, bytes)) or not hasattr(demonstrations, "__len__"):
        raise InvalidInput(f"{name}: expected a sequence of genlfd.Demonstration, got "
                           f"{type(demonstrations).__name__}")
    out = []
    for i, d in enumerate(demonstrations):
        if isinstance(d, Demonstration):
            out.append(d)
        elif isinstance(d, tuple) and len(d) == 2:
            out.append(Demonstration(*d))
        else:
            raise InvalidInput(f"{name}[{i}]: expected genlfd.Demonstration or a (path, frames) "
                               f"tuple, got {type(d).__name__}")
    return out


class TPGMM(Params):
    """Task-parametrised GMM with shared responsibilities across frames (GENLFD.md section 3).

    Parameters
    ----------
    n_components : int, default 4
        Number of Gaussian components K.
    reg : float, default 1e-8
        lambda added to every covariance diagonal after each M-step.
    tol : float, default 1e-5
        EM stops once the change of the mean per-point log-likelihood (unsmoothed) is below tol
        (after at least ``min_iter`` iterations). ``tol=0`` with ``min_iter == max_iter`` runs a
        fixed number of iterations.
    min_iter, max_iter : int, default 5 and 100
    init : {"time", "kmeans"}, default "time"
        Time-bin initialisation (K equal bins of t) or seeded k-means++ on the local data.
    smoothing : bool, default False
        Demonstration-aware smoothing of the E-step likelihoods (S = ``smoothing_window``,
        omega = ``smoothing_weight``). Smoothed fits classify frames; unsmoothed fits reproduce.
    smoothing_window : int, default 3
    smoothing_weight : float, default 0.5
    order : {"gmr-then-product", "product-then-gmr"}, default "gmr-then-product"
        Default TP-GMR order of :meth:`reproduce`.
    random_state : int, default 0
        Seeds the k-means initialisation (``None`` means 0).

    Attributes
    ----------
    layout_ : DataLayout
    n_frames_ : int
        P.
    priors_ : ndarray, shape (K,)
    means_ : ndarray, shape (P, K, D)
        Local (per-frame) component means.
    covariances_ : ndarray, shape (P, K, D, D)
    n_iter_ : int
        EM iterations (M-steps) run.
    converged_ : bool
    log_likelihood_history_ : ndarray, shape (n_iter_,)
        Mean per-point log-likelihood (unsmoothed) seen by each E-step; entry i is the model
        before M-step i + 1, entry 0 the initial parameters.
    initial_priors_, initial_means_, initial_covariances_ : ndarray
        The parameters EM started from (same shapes as the fitted ones).
    time_grid_ : ndarray, shape (T,)
        Time values of the first training demonstration, seconds: the default query grid.
    """

    _PARAMS = _PARAMS

    # Defaults are the C++ TPGMMOptions' (genlfd/tpgmm.hpp), read from the core: written once.
    def __init__(self, n_components: int = _D["n_components"], *, reg: float = _D["reg"], tol: float = _D["tol"],
                 min_iter: int = _D["min_iter"], max_iter: int = _D["max_iter"], init: str = _D["init"],
                 smoothing: bool = _D["smoothing"], smoothing_window: int = _D["smoothing_window"],
                 smoothing_weight: float = _D["smoothing_weight"], order: str = _D["order"],
                 random_state: Optional[int] = _D["random_state"]):
        self.n_components = n_components
        self.reg = reg
        self.tol = tol
        self.min_iter = min_iter
        self.max_iter = max_iter
        self.init = init
        self.smoothing = smoothing
        self.smoothing_window = smoothing_window
        self.smoothing_weight = smoothing_weight
        self.order = order
        self.random_state = random_state
        self._core = None

    def _new_core(self):
        p = self.get_params()
        if p["random_state"] is None:
            p["random_state"] = 0
        for k in ("n_components", "min_iter", "max_iter", "smoothing_window", "random_state"):
            p[k] = as_int(p[k], k)
        for k in ("reg", "tol", "smoothing_weight"):
            p[k] = as_float(p[k], k)
        for k in ("init", "order"):
            if not isinstance(p[k], str):
                raise InvalidInput(f"{k}: expected a string, got {p[k]!r}")
        p["smoothing"] = bool(p["smoothing"])
        return _genlfd.TPGMMCore(**p)

    # --- fitting ---------------------------------------------------------------------------
    def fit(self, demonstrations: Sequence[Demonstration], layout: Optional[DataLayout] = None,
            *, init_params: Optional[Tuple[np.ndarray, np.ndarray, np.ndarray]] = None) -> "TPGMM":
        """Fit by EM.

        Parameters
        ----------
        demonstrations : sequence of Demonstration, length M >= 2
            Paths of shape (T_m, D) (equal T needed with smoothing) with P frames each.
        layout : DataLayout, optional
            Required unless D == 3, where ``DataLayout()`` (t, x, y) is assumed.
        init_params : (priors (K,), means (P, K, D), covariances (P, K, D, D)), optional
            Start EM from these instead of ``init``.

        Returns
        -------
        self
        """
        demos = _as_demonstrations(demonstrations)
        if len(demos) < 2:
            raise InvalidInput(f"demonstrations: need at least 2 demonstrations, got {len(demos)}")
        if layout is None:
            d = demos[0].n_dims
            if d != 3:
                raise InvalidInput(
                    f"layout: required for {d}-D paths (only D = 3 implies (t, x, y)); pass e.g. "
                    f"layout=genlfd.DataLayout.planar(extra=('z', 'g')) for (t, x, y, z, g)")
            layout = DataLayout()
        elif not isinstance(layout, DataLayout):
            raise InvalidInput(f"layout: expected genlfd.DataLayout, got {type(layout).__name__}")
        core = self._new_core()
        if init_params is None:
            core.fit(demos, layout)
        else:
            if len(init_params) != 3:
                raise InvalidInput("init_params: expected (priors, means, covariances)")
            core.fit_from(demos, layout, *init_params)
        self._set_core(core)
        return self

    def _set_core(self, core) -> None:
        self._core = core
        self.layout_ = core.layout
        self.n_frames_ = core.n_frames
        self.priors_ = core.priors
        self.means_ = core.means
        self.covariances_ = core.covariances
        self.time_grid_ = core.time_grid
        self.n_iter_ = core.n_iter
        self.converged_ = core.converged
        self.log_likelihood_history_ = core.log_likelihood_history
        self.initial_priors_ = core.initial_priors
        self.initial_means_ = core.initial_means
        self.initial_covariances_ = core.initial_covariances

    def _fitted(self, what: str):
        if self._core is None:
            raise NotFittedError(f"TPGMM.{what}: this model is not fitted yet; call fit() or "
                                 f"TPGMM.load() first")
        return self._core

    @property
    def core_(self):
        """The fitted C++ model (``genlfd._genlfd.TPGMMCore``) for the bindings that take one
        (:class:`genlfd.SubsetReproducer`); None before ``fit``."""
        return self._core

    # --- using the model -------------------------------------------------------------------
    def reproduce(self, frames: Sequence[Frame], t=None, order: Optional[str] = None, blocks=None):
        """TP-GMR for new frame poses.

        Parameters
        ----------
        frames : sequence of Frame, length P
            One per training frame, same order.
        t : array_like, shape (T,), optional
            Query times, seconds; default the training time grid ``time_grid_``.
        order : {"gmr-then-product", "product-then-gmr"}, optional
            Default: the ``order`` hyper-parameter.
        blocks : sequence of int, length D - 1, optional
            Fuse the outputs over the frames in blocks: every frame's world covariance between
            outputs of different blocks is dropped before the product (``genlfd::TPGMM::reproduce``;
            a task model's yaw is fused apart from its position), in the gmr-then-product order
            only. Default: one block.

        Returns
        -------
        means : ndarray, shape (T, D - 1)
            World outputs in ``layout_.output_names`` order (metres for spatial dims).
        covariances : ndarray, shape (T, D - 1, D - 1)
        """
        return self._fitted("reproduce").reproduce(frames, t, order, blocks)

    def responsibilities(self, demonstrations, smoothing: Optional[bool] = None) -> np.ndarray:
        """Per-point responsibilities, shape (N, K), N = sum of T_m in demonstration order.

        ``smoothing`` None uses the ``smoothing`` hyper-parameter.
        """
        core = self._fitted("responsibilities")
        return core.responsibilities(_as_demonstrations(demonstrations), smoothing)

    def score(self, demonstrations) -> float:
        """Mean per-point log-likelihood (unsmoothed) of the demonstrations."""
        return self._fitted("score").score(_as_demonstrations(demonstrations))

    def local_data(self, demonstrations) -> np.ndarray:
        """Per-frame local data ``A^-1 (xi - b)``, shape (P, N, D), points in demonstration order."""
        return self._fitted("local_data").local_data(_as_demonstrations(demonstrations))

    # --- files -------------------------------------------------------------------------------
    def save(self, path) -> None:
        """Write the model as versioned JSON (docs/model-format.md), atomically."""
        self._fitted("save").save(os.fspath(path))

    @classmethod
    def load(cls, path) -> "TPGMM":
        """Read a model file written by :meth:`save` (C++ or Python); validated on load.

        Raises
        ------
        genlfd.errors.ModelFormatError
            Missing/truncated/edited file or a newer format version.
        """
        return cls.from_core(_genlfd.TPGMMCore.load(as_path(path)))

    @classmethod
    def from_parameters(cls, priors, means, covariances, layout: DataLayout, *, time_grid=None,
                        **params) -> "TPGMM":
        """A fitted model from given parameters.

        Parameters
        ----------
        priors : array_like, shape (K,)
        means : array_like, shape (P, K, D)
        covariances : array_like, shape (P, K, D, D)
        layout : DataLayout
        time_grid : array_like, shape (T,), optional
            Default query grid, seconds; default 200 steps from 0.01 to 2.00.
        **params
            Hyper-parameters (``n_components`` is taken from ``priors``).
        """
        model = cls(**params)
        model.n_components = int(np.shape(priors)[0]) if np.ndim(priors) == 1 else model.n_components
        if time_grid is None:
            time_grid = np.linspace(0.01, 2.0, 200)
        core = model._new_core().with_parameters(layout, priors, means, covariances, time_grid)
        model._set_core(core)
        return model

    @classmethod
    def from_core(cls, core) -> "TPGMM":
        """A TPGMM over a fitted C++ model (``genlfd._genlfd.TPGMMCore``)."""
        model = cls(**core.options)
        model._set_core(core)
        return model
