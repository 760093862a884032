"""How the pipeline fits a TP-GMM to demonstrations: one recipe for the final model, the
relevant-frame search and the leave-one-out choices, so they all judge the same model.

Two settings depart from the core's defaults, both measured on the simulated pick-and-place
(d_total / d_start / d_end over 20 new scenes, seed 0: 10.0 / 9.3 / 10.0 mm before, 6.5 / 0.3 /
0.3 mm after, with K = 10):

- **Ends held.** Each path is extended by :data:`END_HOLD` copies of its first and last sample,
  before and after its time range. GMR weighs components by a Gaussian in t; at the ends of the
  range a component centred elsewhere but wide in time keeps a few per cent of the weight, and
  its linear conditional mean, extrapolated there, lies far off the path (9 mm at the start,
  10 mm at the end, fixed in the object frame). The held samples give the end components the
  time span they need; the model still reproduces on the demonstrations' own time grid.
- **Regularisation** :data:`REG` (about 3 mm of standard deviation) instead of 1e-8: samples
  whose x-y is exactly constant (a grasp, a hold) otherwise form near-singular components that
  dominate the likelihood and pull wide components over the ends while EM converges.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from genlfd.task_model import model_frames, model_layout

END_HOLD = 10  # samples added before the first and after the last sample of each path
REG = 1e-5  # added to every covariance diagonal (m^2 on positions)


def held_at_ends(path: np.ndarray, n: int = END_HOLD) -> np.ndarray:
    """``path`` (T, D, time first) with ``n`` copies of its first and last rows at the same
    time step before and after it."""
    path = np.asarray(path, float)
    dt = float(path[1, 0] - path[0, 0]) if len(path) > 1 else 0.01
    before = np.repeat(path[:1], n, axis=0)
    before[:, 0] = path[0, 0] - dt * np.arange(n, 0, -1)
    after = np.repeat(path[-1:], n, axis=0)
    after[:, 0] = path[-1, 0] + dt * np.arange(1, n + 1)
    return np.vstack([before, path, after])


def fit_pipeline_tpgmm(paths: Sequence[np.ndarray], frames: Sequence[Sequence], layout, n_components: int,
                       seed: int = 0):
    """A TP-GMM on ``paths`` (each (T, D)) with their core ``frames``, by the recipe above; it
    reproduces on the first path's own time grid."""
    import genlfd

    demos = [genlfd.Demonstration(np.ascontiguousarray(held_at_ends(p)), list(f)) for p, f in zip(paths, frames)]
    fitted = genlfd.TPGMM(n_components=n_components, reg=REG, random_state=seed).fit(demos, layout)
    grid = np.asarray(paths[0], float)[:, 0]
    return genlfd.TPGMM.from_parameters(fitted.priors_, fitted.means_, fitted.covariances_, layout, time_grid=grid,
                                        n_components=n_components, reg=REG, random_state=seed)


def fit(kind: str, demos, n_components: int, seed: int, yaw_order: int = 0, direction_estimate: Optional[str] = None):
    """The model ``kind`` ("tpgmm": :func:`fit_pipeline_tpgmm`; "ring": a ring TP-GMM, with
    ``direction_estimate`` as :class:`genlfd.RingTPGMM`'s, None: its default) fitted on ``demos``
    with K ``n_components``; ``yaw_order`` as :func:`genlfd.task_model.model_layout`."""
    import genlfd

    if kind == "ring":
        options = {} if direction_estimate is None else {"direction_estimate": direction_estimate}
        return genlfd.RingTPGMM(n_components=n_components, random_state=seed, **options).fit(demos,
                                                                                             model_layout(yaw_order))
    return fit_pipeline_tpgmm([d.path for d in demos], [d.frames for d in demos], model_layout(yaw_order),
                              n_components, seed)


def demonstrations(paths, poses, specs, yaw_order: int = 0):
    """``genlfd.Demonstration`` per path (T, D), its frames built from ``specs`` (FrameSpec) at
    ``poses`` (P, 3: the leads' x, y metres and angle rad)."""
    import genlfd

    return [genlfd.Demonstration(np.ascontiguousarray(path), model_frames(specs, yaw_order, pose))
            for path, pose in zip(paths, poses)]


__all__ = ["END_HOLD", "REG", "demonstrations", "fit", "fit_pipeline_tpgmm", "held_at_ends"]
