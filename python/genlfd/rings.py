"""TP-GMM/TP-GMR with ring Gaussians for orientation-less frames (GENLFD.md sections 5-7).

:class:`RingTPGMM` composes :class:`genlfd.TPGMM`: it fits a converged, unsmoothed TP-GMM to
reproduce, a smoothed one to classify frames as oriented (OF) or orientation-less (OLF), and a
radius model per frame; :meth:`RingTPGMM.reproduce` runs TP-GMR in which every OLF's ring becomes
one Gaussian at every time step. All of it runs in the C++ core (``genlfd._genlfd.RingTPGMMCore``).
"""

from __future__ import annotations

import os
from typing import Dict, Mapping, NamedTuple, Optional, Sequence, Union

import numpy as np

from genlfd import _genlfd
from genlfd._genlfd import DataLayout, Frame
from genlfd._params import Params, as_path
from genlfd.errors import InvalidInput, NotFittedError
from genlfd.tpgmm import TPGMM, _as_demonstrations

__all__ = ["RingTPGMM", "RingModel", "DirectionModel", "SIDE_RULES", "OF_POINTS", "RING_RULES", "DIRECTION_ESTIMATES",
           "RING_FRAMES", "identify_olf"]

SIDE_RULES = _genlfd.SIDE_RULES  # the core's choices (ring_tpgmm.hpp)
OF_POINTS = _genlfd.OF_POINTS
RING_RULES = _genlfd.RING_RULES
DIRECTION_ESTIMATES = _genlfd.DIRECTION_ESTIMATES
RING_FRAMES = _genlfd.RING_FRAMES
_D, _R = _genlfd.TPGMM_DEFAULTS, _genlfd.RING_DEFAULTS  # the core's option defaults
_LIVE = ("side_rule", "of_point", "ring_rule", "direction_estimate")  # reproduction-time choices: applied to a fitted model at once

_TPGMM_PARAMS = ("n_components", "reg", "tol", "min_iter", "max_iter", "init", "smoothing",
                 "smoothing_window", "smoothing_weight", "random_state")
_RING_PARAMS = ("classify_smoothing", "eigen_ratio", "angle", "coverage", "ring_frames", "side_rule", "ring_components",
                "of_point", "ring_rule", "direction_estimate")


class RingModel(NamedTuple):
    """One frame's radius GMM on (t, r): r is the distance to the frame origin in local units.

    Attributes
    ----------
    priors : ndarray, shape (K,)
    means : ndarray, shape (K, 2)
        Rows (t seconds, r).
    covariances : ndarray, shape (K, 2, 2)
    """

    priors: np.ndarray
    means: np.ndarray
    covariances: np.ndarray


class DirectionModel(NamedTuple):
    """An OLF's GMM on (t, r, c, s) relative to a reference frame (ring_direction.hpp).

    ``r`` is the local radius as in :class:`RingModel`; ``(c, s)`` the unit direction of the path
    point seen from the OLF, in the world basis (towards the reference frame, its left normal).

    Attributes
    ----------
    priors : ndarray, shape (K,)
    means : ndarray, shape (K, 4)
        Rows (t seconds, r, c, s).
    covariances : ndarray, shape (K, 4, 4)
    """

    priors: np.ndarray
    means: np.ndarray
    covariances: np.ndarray


class RingTPGMM(Params):
    """TP-GMM whose orientation-less frames are reproduced as rings.

    Parameters
    ----------
    n_components, reg, tol, min_iter, max_iter, init, smoothing, smoothing_window, smoothing_weight, random_state
        As :class:`genlfd.TPGMM`; they configure the reproduction fit (``smoothing`` False by
        default: the smoothed fit reproduces badly) and the per-frame radius GMMs.
    classify_smoothing : bool, default True
        Fit the classifying TP-GMM with the demonstration-aware smoothing (same other options).
    eigen_ratio : float, default 10
        OLF criterion 2: a component is narrow if ``e_1 / e_2 > eigen_ratio`` on its x-y block.
    angle : float, default 0.1
        OLF criterion 3: its long axis is within ``angle`` radians of the time-position covariance
        direction ``C_t`` (or of its opposite).
    coverage : float, default 0.5
        OLF criterion 1: every demonstration holds at least ``coverage`` times its fair share
        (total responsibility / M) of the component.
    ring_frames : {"thesis-or-turns", "thesis"}, default "thesis-or-turns"
        Which frames get rings: where the thesis criteria call the frame an OLF, or also where
        the turns test (``identify_olf(..., criterion="turns")``) has held-out evidence against its
        axes (gain < 0). The two tests miss different OLFs, and an OLF kept oriented can end off
        its frame where a ring on an OF still arrives (docs/rings.md "Which frames get rings").
        The turns test needs 3 demonstrations of equal length; with fewer, the thesis criteria
        decide alone.
    side_rule : {"nearest-plain", "nearest-previous", "lower-index", "majority-vote"}, default "nearest-previous"
        Which of two ring-ring intersections to take: the one nearer the plain TP-GMR estimate at
        that t (GENLFD.md 7); the one nearer the path's previous step (plain estimate at the first
        step and when the previous step cannot tell them apart; needs ascending ``t``); the
        original's frame-order rule; the side most demonstrations passed. "nearest-previous" is
        the default because it measured better on every metric of ``genlfd experiment
        ring-vs-plain`` (docs/rings.md).
    ring_components : int, optional
        Components of each radius GMM; default ``2 * n_components`` (measured: with K the radius
        regression sometimes misses 0 at the frame).
    of_point : {"nearest-previous", "nearest-mean"}, default "nearest-previous"
        Which point of an OLF's ring stands for an OF neighbour: the one nearest the path's
        previous step (the OF's mean at the first step; needs ascending ``t``), or the one nearest
        the OF's regressed mean (GENLFD.md 7.1 as written). Either way the OF's own Gaussian
        enters the product; the first measured better on every metric (docs/rings.md).
        Used by ``ring_rule="point"`` (and by an OLF with no usable direction model).
    ring_rule : {"directed", "point"}, default "directed"
        How an OLF's ring becomes one Gaussian per step: from its direction models (radius and
        direction relative to each other frame, regressed together: a full position per step),
        or GENLFD.md 7's point on the ring chosen against the other frames (``side_rule``,
        ``of_point``). "directed" is the default: measured closer to the ground truth than both
        "point" and the plain product (docs/rings.md).
    direction_estimate : {"demonstrated", "chance-corrected"}, default "demonstrated"
        How ``ring_rule="directed"`` takes the direction a new path leaves an OLF in: the training
        demonstrations' regressed mean, or its posterior mean allowing that the teachers have no
        preferred side (:func:`genlfd._genlfd.chance_corrected_length`), which stops a path from
        following the chance agreement of a few demonstrations out and back (docs/rings.md
        "Chance agreement"). ``genlfd train`` chooses it by held-out error.

    Attributes
    ----------
    tpgmm_ : TPGMM
        The reproduction TP-GMM.
    n_frames_ : int
    layout_ : DataLayout
    time_grid_ : ndarray, shape (T,)
    olf_flags_ : ndarray of bool, shape (P,)
        True for an orientation-less frame (after any override).
    olf_diagnostics_ : list of dict, length P
        ``{"olf": verdict before overrides, "components": [{"eigen_ratio", "angle" (rad, NaN for a
        zero C_t), "covers_all", "narrow", "aligned", "oriented"}, ...]}`` per frame: the thesis
        criteria's.
    olf_turns_ : list of dict
        The turns test's evidence per frame, as :func:`identify_olf` with ``criterion="turns"``
        returns it; empty when it was not run (``ring_frames="thesis"``, too few or unequal
        demonstrations, a loaded or hand-made model).
    ring_models_ : dict of int -> RingModel
        Radius model of every planar frame (OLF or not, so flags can be overridden).
    n_demonstrations_ : int
        How many demonstrations the model was fitted on (0 for a file that does not record it).
    direction_models_ : dict of (int, int) -> DirectionModel
        Direction model (frame, reference) of every frame flagged OLF towards every other planar
        frame whose origin never coincides with it in training (a flag turned on later without
        refitting reproduces by the point rule).
    """

    _PARAMS = _TPGMM_PARAMS + _RING_PARAMS

    # Defaults are the C++ option structs' (tpgmm.hpp, ring_tpgmm.hpp), read from the core.
    def __init__(self, n_components: int = _D["n_components"], *, reg: float = _D["reg"], tol: float = _D["tol"],
                 min_iter: int = _D["min_iter"], max_iter: int = _D["max_iter"], init: str = _D["init"],
                 smoothing: bool = _D["smoothing"], smoothing_window: int = _D["smoothing_window"],
                 smoothing_weight: float = _D["smoothing_weight"], random_state: Optional[int] = _D["random_state"],
                 classify_smoothing: bool = _R["classify_smoothing"], eigen_ratio: float = _R["eigen_ratio"],
                 angle: float = _R["angle"], coverage: float = _R["coverage"], ring_frames: str = _R["ring_frames"],
                 side_rule: str = _R["side_rule"],
                 ring_components: Optional[int] = None, of_point: str = _R["of_point"],
                 ring_rule: str = _R["ring_rule"], direction_estimate: str = _R["direction_estimate"]):
        self.n_components = n_components
        self.reg = reg
        self.tol = tol
        self.min_iter = min_iter
        self.max_iter = max_iter
        self.init = init
        self.smoothing = smoothing
        self.smoothing_window = smoothing_window
        self.smoothing_weight = smoothing_weight
        self.random_state = random_state
        self.classify_smoothing = classify_smoothing
        self.eigen_ratio = eigen_ratio
        self.angle = angle
        self.coverage = coverage
        self.ring_frames = ring_frames
        self.side_rule = side_rule
        self.ring_components = ring_components
        self.of_point = of_point
        self.ring_rule = ring_rule
        self.direction_estimate = direction_estimate
        self._core = None

    def set_params(self, **params) -> "RingTPGMM":
        """Set hyper-parameters; ``side_rule``, ``of_point``, ``ring_rule`` and ``direction_estimate`` also apply
        to a fitted model at once."""
        for k, v in params.items():
            if k in _LIVE and self._core is not None:
                self._check_choice(k, v)
                setattr(self._core, k, v)
        return super().set_params(**params)

    def _new_core(self):
        template = TPGMM(**{k: getattr(self, k) for k in _TPGMM_PARAMS})._new_core()
        opts = self._ring_options()
        return _genlfd.RingTPGMMCore(template, **opts)

    @staticmethod
    def _check_choice(name: str, value) -> None:
        allowed = {"side_rule": SIDE_RULES, "of_point": OF_POINTS, "ring_rule": RING_RULES,
                   "direction_estimate": DIRECTION_ESTIMATES, "ring_frames": RING_FRAMES}[name]
        if value not in allowed:
            raise InvalidInput(f"{name}: expected one of {allowed}, got {value!r}")

    def _ring_options(self) -> dict:
        for name in _LIVE + ("ring_frames",):
            self._check_choice(name, getattr(self, name))
        opts = {}
        for k in ("eigen_ratio", "angle", "coverage"):
            try:
                opts[k] = float(getattr(self, k))
            except (TypeError, ValueError):
                raise InvalidInput(f"{k}: expected a number, got {getattr(self, k)!r}") from None
        opts["classify_smoothing"] = bool(self.classify_smoothing)
        opts["side_rule"] = self.side_rule
        opts["of_point"] = self.of_point
        opts["ring_rule"] = self.ring_rule
        opts["direction_estimate"] = self.direction_estimate
        opts["ring_frames"] = self.ring_frames
        rc = self.ring_components
        if rc is not None and (isinstance(rc, bool) or not isinstance(rc, (int, np.integer)) or rc < 1):
            raise InvalidInput(f"ring_components: expected None or an integer >= 1, got {rc!r}")
        opts["ring_components"] = 0 if rc is None else int(rc)
        return opts

    # --- fitting -----------------------------------------------------------------------------
    def fit(self, demonstrations, layout: Optional[DataLayout] = None, *,
            olf_override: Union[None, Mapping[int, bool], Sequence[Optional[bool]]] = None) -> "RingTPGMM":
        """Fit the reproduction TP-GMM, classify the frames, fit the radius models.

        Parameters
        ----------
        demonstrations : sequence of Demonstration, length M >= 2
            Equal lengths T when any fit is smoothed.
        layout : DataLayout, optional
            Required unless D == 3 ((t, x, y) is assumed).
        olf_override : dict {frame index: bool} or sequence of bool/None (None: no override)
            Replaces the identifier's verdict for those frames. A frame index that does not exist
            raises :class:`~genlfd.errors.InvalidInput`.

        Returns
        -------
        self
        """
        demos = _as_demonstrations(demonstrations)
        if len(demos) < 2:
            raise InvalidInput(f"demonstrations: need at least 2 demonstrations, got {len(demos)}")
        if layout is None:
            if demos[0].n_dims != 3:
                raise InvalidInput(f"layout: required for {demos[0].n_dims}-D paths; pass a genlfd.DataLayout")
            layout = DataLayout()
        core = self._new_core()
        core.fit(demos, layout, _overrides(olf_override))
        self._set_core(core)
        return self

    def _set_core(self, core) -> None:
        self._core = core
        self.tpgmm_ = TPGMM(**{k: getattr(self, k) for k in _TPGMM_PARAMS})
        self.tpgmm_._set_core(core.model)
        self.n_frames_ = self.tpgmm_.n_frames_
        self.layout_ = self.tpgmm_.layout_
        self.time_grid_ = self.tpgmm_.time_grid_
        self.olf_flags_ = np.array(core.olf_flags, dtype=bool)
        self.n_demonstrations_ = int(core.n_demonstrations)
        self.olf_diagnostics_ = core.diagnostics
        self.olf_turns_ = core.turns_evidence
        self.ring_models_ = {int(p): RingModel(*arrs) for p, arrs in core.ring_models.items()}
        self.direction_models_ = {(int(p), int(q)): DirectionModel(*arrs)
                                  for (p, q), arrs in core.direction_models.items()}

    def _fitted(self, what: str):
        if self._core is None:
            raise NotFittedError(f"RingTPGMM.{what}: this model is not fitted yet; call fit() or load() first")
        return self._core

    @property
    def core_(self):
        """The fitted C++ model (``genlfd._genlfd.RingTPGMMCore``) for the bindings that take one;
        None before ``fit``."""
        return self._core

    # --- using the model ---------------------------------------------------------------------
    def reproduce(self, frames: Sequence[Frame], t=None, *, rings: bool = True):
        """TP-GMR with rings for new frame poses (or a demonstration's own frames).

        Parameters
        ----------
        frames : sequence of Frame, length P, in training order
        t : array_like, shape (T,), optional
            Query times, seconds; default ``time_grid_``.
        rings : bool, default True
            False gives the plain TP-GMR product (identical to ``tpgmm_.reproduce``).

        Returns
        -------
        means : ndarray, shape (T, D - 1)
            World outputs in ``layout_.output_names`` order (metres for x, y).
        covariances : ndarray, shape (T, D - 1, D - 1)
        """
        return self._fitted("reproduce").reproduce(list(frames), t, bool(rings))

    def ring_radius(self, frame: int, t=None):
        """``(mu_r, sigma_r**2)`` of a frame's radius model at times ``t``, each shape (T,), local units."""
        return self._fitted("ring_radius").ring_predict(int(frame), t)

    def ring_density(self, frame: int, points, t: float) -> np.ndarray:
        """Normalised ring density of a frame at local points of shape (n, 2), time ``t`` s; shape (n,)."""
        return self._fitted("ring_density").ring_density(int(frame), points, float(t))

    # --- assembling and files ----------------------------------------------------------------
    @classmethod
    def from_parts(cls, tpgmm: TPGMM, olf_flags: Sequence[bool], ring_models: Mapping[int, RingModel],
                   direction_models: Optional[Mapping[tuple, DirectionModel]] = None, n_demonstrations: int = 0,
                   **params) -> "RingTPGMM":
        """A model from a fitted TPGMM, per-frame flags, radius and direction models (tests, hand-made models).

        Every frame flagged OLF needs a ring model; ``direction_models`` maps (frame, reference)
        to a :class:`DirectionModel` (an OLF without any reproduces by the point rule);
        ``n_demonstrations`` is how many the parts were fitted on (0: unknown, which
        ``direction_estimate="chance-corrected"`` cannot use); ``params`` are the hyper-parameters.
        """
        self = cls(**{k: v for k, v in tpgmm.get_params().items() if k in _TPGMM_PARAMS}, **params)
        model = tpgmm._fitted("RingTPGMM.from_parts")
        rings = {int(p): tuple(np.asarray(a, dtype=float) for a in rm) for p, rm in ring_models.items()}
        dirs = {}
        for key, dm in (direction_models or {}).items():
            if not (isinstance(key, tuple) and len(key) == 2):
                raise InvalidInput(f"direction_models: keys must be (frame, reference) pairs, got {key!r}")
            dirs[(int(key[0]), int(key[1]))] = tuple(np.asarray(a, dtype=float) for a in dm)
        core = _genlfd.RingTPGMMCore.from_parts(model, olf_flags=[bool(f) for f in olf_flags], ring_models=rings,
                                                direction_models=dirs, n_demonstrations=int(n_demonstrations),
                                                **self._ring_options())
        self._set_core(core)
        return self

    def save(self, path) -> None:
        """Write the core TP-GMM JSON with its versioned "rings" section, atomically."""
        self._fitted("save").save(os.fspath(path))

    @classmethod
    def load(cls, path) -> "RingTPGMM":
        """Read a file written by :meth:`save`; validated (raises ModelFormatError)."""
        return cls.from_core(_genlfd.RingTPGMMCore.load(as_path(path)))

    @classmethod
    def from_core(cls, core) -> "RingTPGMM":
        """A RingTPGMM over a C++ ring model (its hyper-parameters read back from the core)."""
        import json

        opts = core.model.options
        self = cls(**{k: opts[k] for k in _TPGMM_PARAMS})

        section = json.loads(core.to_json())["rings"]
        self.classify_smoothing = section["classify_smoothing"]
        self.eigen_ratio = section["olf_options"]["eigen_ratio"]
        self.angle = section["olf_options"]["angle"]
        self.coverage = section["olf_options"]["coverage"]
        self.side_rule = section["side_rule"]
        self.of_point = section.get("of_point", "nearest-mean")
        self.ring_rule = section.get("ring_rule", "point")  # version 1 files predate directed rings
        self.direction_estimate = section.get("direction_estimate", "demonstrated")  # version 3 added it
        self.ring_frames = section.get("ring_frames", "thesis")  # version 4 added it
        self.ring_components = section["ring_components"] or None
        self._set_core(core)
        return self


OLF_CRITERIA = ("thesis", "likelihood", "turns")


def identify_olf(tpgmm: TPGMM, demonstrations, *, eigen_ratio: float = _R["eigen_ratio"],
                 angle: float = _R["angle"], coverage: float = _R["coverage"], criterion: str = "thesis",
                 windows: int = 0):
    """Classify the frames of an already fitted TP-GMM as oriented or orientation-less.

    ``criterion="thesis"``: the three component criteria of GENLFD.md section 5.
    ``criterion="likelihood"``: the held-out likelihood test of docs/rings.md (issue 9): a frame is
    oriented when, on a component window it is mostly in charge of, its own axes predict each
    held-out demonstration's local positions better than both world axes (orientation removed)
    and a ring (radius only); the thresholds below are not used.
    ``criterion="turns"``: the held-out test of whether the local positions turn with the frame
    (docs/rings.md): where the other demonstrations say the frame's own axes explain the path better
    than every model that knows its position but not its rotation (a ring, world axes, axes towards
    each other frame), do they predict the held-out demonstration better? The fit and the
    thresholds are not used (only its layout), so smoothing does not change the verdict.

    Parameters
    ----------
    tpgmm : TPGMM
        The classifying fit (normally ``smoothing=True``); its responsibilities on
        ``demonstrations`` (with its own smoothing setting) feed criterion 1.
    demonstrations : sequence of Demonstration
        The training demonstrations.
    eigen_ratio, angle, coverage : float
        Thresholds of the thesis criteria, as in :class:`RingTPGMM`.
    criterion : {"thesis", "likelihood", "turns"}, default "thesis"
    windows : int, default 0
        Likelihood criterion only: 0 judges each component window of ``tpgmm``; a power of 2, n,
        judges dyadic time windows (the whole path, halves, ..., n parts) instead.

    Returns
    -------
    flags : ndarray of bool, shape (P,)
        True for an orientation-less frame.
    diagnostics : list of dict
        Thesis: as :attr:`RingTPGMM.olf_diagnostics_`. Likelihood: per frame ``olf``,
        ``rotates``, ``noise`` (metres), ``threshold`` (log of the number of windows, nats) and
        ``components``, one dict per window with ``gain`` (nats), ``share`` (0-1) and ``oriented``.
        Turns: per frame ``olf``, ``gain`` (the summed held-out gain, nats; OF iff > 0), ``noise``
        (metres), ``alternatives`` (the orientation-free models compared) and ``demos``, one dict
        per held-out demonstration with ``region`` (start, end steps) and ``gain`` (nats).
    """
    if criterion not in OLF_CRITERIA:
        raise InvalidInput(f"criterion: expected one of {OLF_CRITERIA}, got {criterion!r}")
    demos = _as_demonstrations(demonstrations)
    core = tpgmm._fitted("identify_olf")
    if criterion == "turns":
        diag = _genlfd.identify_olf_turns(core.layout, demos)
        return np.array([d["olf"] for d in diag], dtype=bool), diag
    gamma = core.responsibilities(demos, None)
    if criterion == "likelihood":
        diag = _genlfd.identify_olf_likelihood(core, demos, gamma, int(windows))
        return np.array([d["olf"] for d in diag], dtype=bool), diag
    diag = _genlfd.identify_olf(core, gamma, [d.n_steps for d in demos], float(eigen_ratio), float(angle),
                                float(coverage))
    return np.array([d["olf"] for d in diag], dtype=bool), diag


def _overrides(olf_override) -> Dict[int, bool]:
    if olf_override is None:
        return {}
    if isinstance(olf_override, Mapping):
        out = {}
        for k, v in olf_override.items():
            if isinstance(k, bool) or not isinstance(k, (int, np.integer)):
                raise InvalidInput(f"olf_override: keys must be frame indices (int), got {k!r}")
            out[int(k)] = bool(v)
        return out
    return {i: bool(v) for i, v in enumerate(olf_override) if v is not None}
