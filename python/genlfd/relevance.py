"""Choosing the relevant frames among the lead frames of a fitted TP-GMM (GENLFD.md section 8).

The search runs in the C++ core; this module is its scikit-learn style face.

- :class:`RelevantFrameSearch`: the original's reinforcement-learning policy search (default),
  an exhaustive search over all subsets (the reference answer when they are few) or the
  importance score of Alizadeh et al. (a cheap baseline).
- :class:`SubsetReproducer`: reproductions of the training demonstrations with any subset of
  frames, and their cost (mean x-y distance, metres), the quantity every method optimises.
- :func:`reproduce_subset`: TP-GMR over a subset of frames for new poses of those frames only.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from genlfd import _genlfd
from genlfd._params import Params, as_float, as_int
from genlfd.errors import InvalidInput, NotFittedError

_R = _genlfd.RELEVANCE_DEFAULTS  # the core's RelevanceOptions defaults

__all__ = ["RelevantFrameSearch", "SubsetReproducer", "choose_n_relevant", "reproduce_subset"]

METHODS = ("rl", "exhaustive", "importance")
UPDATES = ("elimination", "original", "thesis")


def _core_of(model, what: str):
    """The C++ TPGMM behind a genlfd.TPGMM (or a core passed directly)."""
    if isinstance(model, _genlfd.TPGMMCore):
        core = model
    elif hasattr(model, "core_") and hasattr(model, "reproduce"):
        core = model.core_
        if core is None:
            raise NotFittedError(f"{what}: the TP-GMM is not fitted yet; call fit() or TPGMM.load() first")
    else:
        raise InvalidInput(f"{what}: model must be a genlfd.TPGMM, got {type(model).__name__}")
    return core


def _positive_or_default(value, name: str) -> int:
    """None -> 0 (the core's default), else a positive integer."""
    if value is None:
        return 0
    v = as_int(value, name)
    if v < 1:
        raise InvalidInput(f"{name}: expected a positive integer or None (the default), got {v}")
    return v


class SubsetReproducer:
    """Reproduce training demonstrations with any subset of a model's frames.

    GMR in one frame does not depend on which other frames take part, so each frame's world
    Gaussians in each demonstration are computed once here; a subset then costs one product of
    Gaussians per time step.

    Parameters
    ----------
    model : TPGMM
        Fitted, with P frames.
    demonstrations : sequence of Demonstration, length M >= 1
        Usually the training demonstrations; each has the model's P frames in training order and
        is reproduced at its own time values from its own frame poses.

    Attributes
    ----------
    n_frames : int
    n_demos : int
    n_outputs : int
        O = D - 1, the columns of :meth:`reproduce`.
    """

    def __init__(self, model, demonstrations):
        self._core = _genlfd.SubsetReproducer(_core_of(model, "SubsetReproducer"), list(demonstrations))

    @property
    def n_frames(self) -> int:
        return self._core.n_frames

    @property
    def n_demos(self) -> int:
        return self._core.n_demos

    @property
    def n_outputs(self) -> int:
        return self._core.n_outputs

    def reproduce(self, demo: int, subset: Sequence[int]) -> np.ndarray:
        """World means, shape (T, O), of demonstration ``demo`` reproduced with ``subset`` only."""
        return self._core.reproduce(as_int(demo, "demo"), list(subset))

    def cost(self, demo: int, subset: Sequence[int]) -> float:
        """Mean over t of the x-y distance between that reproduction and the demonstration, metres."""
        return self._core.cost(as_int(demo, "demo"), list(subset))

    def mean_cost(self, subset: Sequence[int]) -> float:
        """:meth:`cost` averaged over the demonstrations, metres."""
        return self._core.mean_cost(list(subset))

    def importance(self) -> np.ndarray:
        """Importance score of Alizadeh et al., shape (P,), sums to 1.

        ``F_{t,p} = |S_{p,t}^-1| / sum_i |S_{i,t}^-1|`` on the spatial block of each frame's world
        covariance, averaged over time steps and demonstrations.
        """
        return self._core.importance()


def reproduce_subset(model, subset: Sequence[int], frames, t=None):
    """TP-GMR (GMR per frame, then the product) over a subset of the model's frames.

    Parameters
    ----------
    model : TPGMM
        Fitted.
    subset : sequence of int
        Distinct frame indices of the model.
    frames : sequence of Frame
        One pose per subset entry, same order (the other frames need not be known).
    t : array_like, shape (T,), optional
        Query times, seconds; default the model's ``time_grid_``.

    Returns
    -------
    means : ndarray, shape (T, D - 1)
        World outputs in ``layout_.output_names`` order (metres for spatial dims).
    covariances : ndarray, shape (T, D - 1, D - 1)
    """
    return _genlfd.reproduce_subset(_core_of(model, "reproduce_subset"), list(subset), list(frames), t)


def choose_n_relevant(reproducer: SubsetReproducer, max_relevant: int = 4, *, tolerance: float = 0.3,
                      max_subsets: int = 5000, update: str = _R["update"], random_state: int = 0):
    """How many relevant frames the demonstrations need, and which.

    For k = 1 .. ``max_relevant`` (clipped to P), the best subset of size k: exhaustive when
    C(P, k) <= ``max_subsets``, else the RL search (``update``, ``random_state``). The answer is
    the smallest k whose mean training cost is within ``(1 + tolerance)`` of the best size's.

    Returns
    -------
    choice : NRelevantChoice
        ``n_relevant`` (int), ``relevant`` (its frames, ascending), ``costs`` (the best cost of
        each size, metres), ``subsets`` (the best subset of each size), ``exhaustive`` (whether
        each size was searched exhaustively).
    """
    if not isinstance(reproducer, SubsetReproducer):
        raise InvalidInput(f"reproducer: expected genlfd.SubsetReproducer, got {type(reproducer).__name__}")
    return _genlfd.choose_n_relevant(
        reproducer._core, max_relevant=min(as_int(max_relevant, "max_relevant"), reproducer.n_frames),
        tolerance=as_float(tolerance, "tolerance"), max_subsets=as_int(max_subsets, "max_subsets"),
        update=update, random_state=as_int(random_state, "random_state"))


class RelevantFrameSearch(Params):
    """Choose the ``n_relevant`` frames that best reproduce the demonstrations.

    Every method scores a subset of frames by the same cost: reproduce a training demonstration
    from its own frame poses with those frames only and take the mean x-y distance to the
    demonstrated path (metres).

    Parameters
    ----------
    n_relevant : int or "auto", default 2
        nbRelev, between 1 and the model's number of frames P. ``"auto"`` chooses it: for
        k = 1 .. ``max_relevant`` the best subset of size k (exhaustive when C(P, k) <=
        ``max_subsets``, else the RL search) and its mean training cost c_k; the smallest k with
        ``c_k <= (1 + tolerance) min_j c_j`` wins, then ``method`` runs with that k.
    method : {"rl", "exhaustive", "importance"}, default "rl"
        ``"rl"``: the original's policy search (GENLFD.md section 8): ``10 P n_relevant``
        iterations in periods of P, each trying the top ``n_relevant`` frames of a perturbed
        policy on a random training demonstration. ``"exhaustive"``: every subset, ranked by the
        cost averaged over all demonstrations (refused beyond ``max_subsets``).
        ``"importance"``: the frames of largest importance score (Alizadeh et al.).
    update : {"elimination", "original", "thesis"}, default "elimination"
        RL rule. ``"elimination"`` (successive elimination, a bandit rule; docs/relevance.md):
        rounds try every surviving frame once in random groups of ``n_relevant`` on one
        demonstration, a frame's score is the mean cost of its groups, the better half survives
        each stage, and the last few survivors are searched exactly; within the same budget of
        ``10 P n_relevant`` reproductions. ``"original"`` (the original code): each frame chosen
        in the period gains the mean of ``r * Delta`` over the iterations that chose it.
        ``"thesis"`` (the thesis text): every frame gains the sum of ``r * Delta`` over the period.
    exploration : float, default 0.05
        Perturbation scale, ``Delta = exploration * (rand - policy)``, in (0, 1).
    reward_slope : float, default 5.0
        Reward ``sigmoid(-reward_slope * cost_norm)`` of an iteration whose period-normalised
        cost is ``cost_norm`` in [0, 1].
    n_iter : int, optional
        RL budget in reproductions (one training demonstration reproduced with one subset);
        default ``10 P n_relevant``. For "original"/"thesis" one per iteration.
    period : int, optional
        RL iterations per policy update; default P.
    max_subsets : int, default 5000
        Largest C(P, n_relevant) the exhaustive search accepts.
    random_state : int, default 0
        Seeds the RL search (std::mt19937_64); the same seed gives the same result.
    max_relevant : int, default 4
        ``n_relevant="auto"`` only: the largest k tried (clipped to P).
    tolerance : float, default 0.3
        ``n_relevant="auto"`` only: a frame is worth adding if it cuts the cost by more than this
        fraction of the best cost. The training cost falls with every added frame, a random
        distractor included (by up to 20% measured on the synthetic tasks of ``genlfd
        experiment relevance``, against 3-5x for a frame the task needs), hence 0.3.

    Attributes
    ----------
    n_relevant_ : int
        The number of relevant frames used (``n_relevant``, or the automatic choice).
    n_relevant_costs_ : ndarray, shape (max_relevant,) or None
        ``n_relevant="auto"``: the best mean training cost of each size 1 .. max_relevant, metres.
    relevant_ : ndarray of int, shape (n_relevant,)
        The chosen frame indices, ascending.
    policy_ : ndarray, shape (P,)
        RL: the final probRelev (non-negative, sums to 1; elimination: ``1 / n_relevant`` on
        the answer). Importance: the scores (sum to 1).
        Exhaustive: for each frame, the lowest cost of a subset containing it (metres).
    cost_ : float
        Mean training cost of ``relevant_``, metres.
    n_reproductions_ : int
        Demonstrations the search reproduced (RL: its budget used; exhaustive: M C(P, k)).
    frame_scores_ : ndarray, shape (P,) or (0,)
        RL elimination: each frame's mean group cost when it was eliminated (or at the last
        stage), metres; NaN for frames never tried (when the exact stage covered all).
    cost_history_ : ndarray, shape (n_iter,)
        RL: the cost of each iteration's subset, metres (empty for the other methods).
    chosen_history_ : ndarray of int, shape (n_iter, n_relevant)
        RL: each iteration's subset.
    demo_history_ : ndarray of int, shape (n_iter,)
        RL: the demonstration each iteration reproduced.
    delta_history_ : ndarray, shape (n_iter, P)
        RL: each iteration's perturbation.
    policy_history_ : ndarray, shape (n_updates + 1, P)
        RL: the policy before the first update and after each one.
    subsets_ : ndarray of int, shape (C(P, n_relevant), n_relevant)
        Exhaustive: every subset, lexicographic order.
    subset_costs_ : ndarray, shape (C(P, n_relevant),)
        Exhaustive: their mean training costs, metres.
    n_frames_ : int
        P.
    """

    # RL defaults are the C++ RelevanceOptions' (genlfd/relevance.hpp), read from the core.
    def __init__(self, n_relevant: int = _R["n_relevant"], *, method: str = "rl", update: str = _R["update"],
                 exploration: float = _R["exploration"], reward_slope: float = _R["reward_slope"],
                 n_iter: Optional[int] = None, period: Optional[int] = None, max_subsets: int = 5000,
                 random_state: Optional[int] = _R["random_state"],
                 max_relevant: int = 4, tolerance: float = 0.3):
        self.n_relevant = n_relevant
        self.method = method
        self.update = update
        self.exploration = exploration
        self.reward_slope = reward_slope
        self.n_iter = n_iter
        self.period = period
        self.max_subsets = max_subsets
        self.random_state = random_state
        self.max_relevant = max_relevant
        self.tolerance = tolerance

    _PARAMS = ("n_relevant", "method", "update", "exploration", "reward_slope", "n_iter", "period",
               "max_subsets", "random_state", "max_relevant", "tolerance")

    def fit(self, model, demonstrations=None, *, reproducer: Optional[SubsetReproducer] = None) -> "RelevantFrameSearch":
        """Search the relevant frames of ``model``.

        Parameters
        ----------
        model : TPGMM
            Fitted, with P frames. Ignored when ``reproducer`` is given (pass None).
        demonstrations : sequence of Demonstration
            The training demonstrations (never the validation one), each with the model's P frames.
        reproducer : SubsetReproducer, optional
            A precomputed reproducer (saves the per-frame GMRs when several searches share one).

        Returns
        -------
        self
        """
        if self.method not in METHODS:
            raise InvalidInput(f"method: expected one of {METHODS}, got {self.method!r}")
        if self.update not in UPDATES:
            raise InvalidInput(f"update: expected one of {UPDATES}, got {self.update!r}")
        auto = isinstance(self.n_relevant, str)
        if auto and self.n_relevant != "auto":
            raise InvalidInput(f"n_relevant: expected an integer or 'auto', got {self.n_relevant!r}")
        k = None if auto else as_int(self.n_relevant, "n_relevant")
        if reproducer is None:
            if demonstrations is None:
                raise InvalidInput("fit: give the training demonstrations (or a SubsetReproducer)")
            reproducer = SubsetReproducer(model, demonstrations)
        elif not isinstance(reproducer, SubsetReproducer):
            raise InvalidInput(f"reproducer: expected genlfd.SubsetReproducer, got {type(reproducer).__name__}")
        rep = reproducer._core
        seed = 0 if self.random_state is None else as_int(self.random_state, "random_state")
        self.n_relevant_costs_ = None
        if auto:
            choice = choose_n_relevant(reproducer, self.max_relevant, tolerance=self.tolerance,
                                       max_subsets=self.max_subsets, update=self.update, random_state=seed)
            k = choice.n_relevant
            self.n_relevant_costs_ = np.asarray(choice.costs)
        self.n_relevant_ = k
        if self.method == "rl":
            result = _genlfd.search_relevant_rl(
                rep, n_relevant=k, exploration=as_float(self.exploration, "exploration"),
                reward_slope=as_float(self.reward_slope, "reward_slope"),
                n_iter=_positive_or_default(self.n_iter, "n_iter"),
                period=_positive_or_default(self.period, "period"),
                update=self.update, random_state=seed)
        elif self.method == "exhaustive":
            result = _genlfd.search_relevant_exhaustive(rep, n_relevant=k, max_subsets=as_int(self.max_subsets, "max_subsets"))
        else:
            result = _genlfd.search_relevant_importance(rep, n_relevant=k)
        self.n_frames_ = reproducer.n_frames
        self.relevant_ = np.asarray(result.relevant, dtype=np.int64)
        self.policy_ = result.policy
        self.cost_ = result.cost
        self.n_reproductions_ = int(result.n_reproductions)
        self.frame_scores_ = result.frame_scores
        self.cost_history_ = result.cost_history
        self.chosen_history_ = result.chosen_history
        self.demo_history_ = result.demo_history
        self.delta_history_ = result.delta_history
        self.policy_history_ = result.policy_history
        self.subsets_ = result.subsets
        self.subset_costs_ = result.subset_costs
        return self
