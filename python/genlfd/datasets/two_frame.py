"""Calinon-style synthetic two-frame tasks: leave frame 1 through a slit, enter frame 2 through one.

Geometry (world x-y, metres). Each end p of the path has a *slit*: the straight segment from the
frame's origin ``b_p`` to ``b_p + L d_p``, with ``L = slit_length * distance``. The path runs

    b_1  --straight-->  b_1 + L d_1  --cubic Hermite curve-->  b_2 + L d_2  --straight-->  b_2

with the curve leaving along ``d_1`` and arriving along ``-d_2``; it is resampled at constant
speed to ``n_steps`` points, ``t = 2 * (1..T) / T`` seconds (0.01 .. 2.00 for T = 200).

- An **OF** end's slit lies on the frame's positive x-axis: ``d_p = R(angle_p) e_x`` (scale and a
  reflection of the y-axis leave that direction alone). Seen from the frame, the slit is always the
  same local segment, so the frame's orientation carries the path.
- An **OLF** end's slit points in a direction ``psi_p`` drawn uniformly from [0, 2 pi) for every
  demonstration, independently of the frame's rotation. Seen from the frame, the path arrives from
  any side; only its distance to the origin over time is repeatable. That is what makes the end
  orientation-less: no rotation of the frame explains the local data better than another.

Frame 2 sits at ``distance`` from frame 1 in the direction ``direction``. Frame 1's x-axis is at
``direction + delta_1`` and frame 2's at ``direction + pi + delta_2`` (so an OF slit on frame 2
faces frame 1 when ``delta_2 = 0``); ``delta_p`` is drawn from ``angle_range``. Frames may be
scaled (``A = s R``) and reflected (``A = s R diag(1, -1)``). Optional distractor frames sit at
random poses and have nothing to do with the path.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from genlfd.errors import InvalidInput

VARIANTS = ("OF-OF", "OF-OLF", "OLF-OLF")
EXTRA_DIMS = ("z", "g")
_DENSE = 4000  # samples of the curve before resampling at constant speed


def frame_matrix(angle: float, scale: float = 1.0, reflect: bool = False) -> np.ndarray:
    """``s R(angle)``, times ``diag(1, -1)`` when reflected (local -> world, 2 x 2)."""
    c, s = np.cos(angle), np.sin(angle)
    A = scale * np.array([[c, -s], [s, c]])
    return A @ np.diag([1.0, -1.0]) if reflect else A


@dataclass(frozen=True)
class ScenePoses:
    """The generative parameters of one scene (radians and metres).

    Attributes
    ----------
    origin : (2,) frame 1's origin
    direction : angle of the line from frame 1 to frame 2
    delta : (2,) each frame's x-axis offset (frame 1: ``direction + delta[0]``, frame 2:
        ``direction + pi + delta[1]``)
    approach : (2,) slit direction of each end when it is an OLF (unused for an OF end)
    distractors : (n, 3) rows ``(x, y, angle)`` of the distractor frames
    """

    origin: np.ndarray
    direction: float
    delta: np.ndarray
    approach: np.ndarray
    distractors: np.ndarray

    def vector(self) -> np.ndarray:
        """The pose parameters that held-out scenes keep inside the training range."""
        return np.concatenate([self.origin, [self.direction], self.delta, self.distractors.ravel()])


@dataclass
class SyntheticTask:
    """Demonstrations of one synthetic task plus everything needed to judge a reproduction.

    Attributes
    ----------
    variant : "OF-OF", "OF-OLF" or "OLF-OLF"
    t : (T,) time steps in seconds
    paths : (M, T, D) noisy demonstrated paths, columns ``layout_names``
    clean_paths : (M, T, D) the same paths without noise (ground truth)
    frame_matrices : (M, P, 2, 2) each demonstration's frames, local -> world
    frame_origins : (M, P, 2) metres
    poses : the M scenes' generative parameters
    layout_names : ("t", "x", "y") or with "z", "g"
    """

    variant: str
    t: np.ndarray
    paths: np.ndarray
    clean_paths: np.ndarray
    frame_matrices: np.ndarray
    frame_origins: np.ndarray
    poses: list[ScenePoses]
    layout_names: tuple[str, ...]
    distance: float
    slit_length: float
    noise: float
    scales: tuple[float, float]
    reflects: tuple[bool, bool]
    _pose_low: np.ndarray = field(repr=False, default=None)
    _pose_high: np.ndarray = field(repr=False, default=None)

    @property
    def n_demos(self) -> int:
        return self.paths.shape[0]

    @property
    def n_frames(self) -> int:
        return self.frame_matrices.shape[1]

    @property
    def spatial_indices(self) -> tuple[int, int]:
        return (1, 2)

    @property
    def layout(self):
        """The :class:`genlfd.DataLayout` of the paths (x, y spatial; t, z, g pass through)."""
        from genlfd.layout import DataLayout

        return DataLayout.planar(extra=self.layout_names[3:])

    @property
    def demonstrations(self) -> list:
        """The noisy paths with their frames as :class:`genlfd.Demonstration` objects."""
        return [make_demonstration(p, A, b) for p, A, b in zip(self.paths, self.frame_matrices, self.frame_origins)]

    def sample_poses(self, rng: np.random.Generator) -> ScenePoses:
        """Draw a held-out scene whose every pose parameter lies inside the training range.

        Each parameter (frame 1's origin, the direction to frame 2, both angle offsets, the
        distractors' poses) is drawn uniformly between its minimum and maximum over the M
        training demonstrations; OLF approach directions are drawn from [0, 2 pi) as in training.
        """
        v = rng.uniform(self._pose_low, self._pose_high)
        n_dis = self.n_frames - 2
        return ScenePoses(v[0:2], float(v[2]), v[3:5], rng.uniform(0.0, 2.0 * np.pi, 2), v[5:].reshape(n_dis, 3))

    def scene_arrays(self, poses: ScenePoses) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Frames and noise-free path of a scene: ``A`` (P, 2, 2), ``b`` (P, 2), path (T, D)."""
        A, b = _frames(poses, self.distance, self.scales, self.reflects)
        path = _path(poses, A, b, self.t, self.variant, self.distance * self.slit_length, self.layout_names)
        return A, b, path

    def scene(self, poses: ScenePoses) -> tuple[list, np.ndarray]:
        """``(frames, clean_path)``: :class:`genlfd.Frame` objects and the noise-free (T, D) path."""
        A, b, path = self.scene_arrays(poses)
        return make_frames(A, b), path

    def sample_scene(self, rng: np.random.Generator) -> tuple[list, np.ndarray]:
        """A held-out scene inside the training range: ``(frames, clean_path)``."""
        return self.scene(self.sample_poses(rng))


def make_two_frame_task(
    variant: str = "OF-OF",
    n_demos: int = 5,
    *,
    n_steps: int = 200,
    slit_length: float = 0.2,
    noise: float = 0.01,
    distance: float = 1.0,
    scale: float | tuple[float, float] = 1.0,
    reflect: bool | tuple[bool, bool] = False,
    origin_range: tuple[float, float] = (-0.1, 0.1),
    direction_range: tuple[float, float] = (-np.pi / 4, np.pi / 4),
    angle_range: tuple[float, float] = (-np.pi / 4, np.pi / 4),
    n_distractors: int = 0,
    extra: tuple[str, ...] = (),
    random_state: int | np.random.Generator | None = 0,
) -> SyntheticTask:
    """Generate M demonstrations of a two-frame slit task (see the module docstring).

    Parameters
    ----------
    variant : "OF-OF", "OF-OLF" or "OLF-OLF" (frame 1 end, frame 2 end)
    n_demos : M
    n_steps : T points per path, t from 2/T to 2 s
    slit_length : straight slit length as a fraction of ``distance``
    noise : standard deviation (metres) of the i.i.d. Gaussian noise on x, y (and z)
    distance : frame 1 to frame 2 distance in metres
    scale : ``s`` in ``A = s R``, one for both frames or one per frame
    reflect : reflect the frame's y-axis, one for both frames or one per frame
    origin_range : range (metres) of frame 1's x and y
    direction_range : range (radians) of the direction from frame 1 to frame 2
    angle_range : range (radians) of each frame's x-axis offset ``delta``
    n_distractors : extra frames at random poses, irrelevant to the path
    extra : pass-through dims to add after x, y: any of ("z", "g") in that order
    random_state : seed or Generator; the same seed gives the same task

    Returns
    -------
    SyntheticTask
    """
    if variant not in VARIANTS:
        raise InvalidInput(f"variant must be one of {VARIANTS}, got {variant!r}")
    if n_demos < 1 or n_steps < 2:
        raise InvalidInput(f"need n_demos >= 1 and n_steps >= 2, got {n_demos} and {n_steps}")
    if not 0.0 < slit_length < 0.5:
        raise InvalidInput(f"slit_length is a fraction of the frame distance in (0, 0.5), got {slit_length}")
    extra = tuple(extra)
    if extra not in [(), ("z",), ("g",), ("z", "g")]:
        raise InvalidInput(f"extra must list 'z' and/or 'g' in that order, got {extra}")
    rng = np.random.default_rng(random_state)
    scales = _pair(scale, float)
    reflects = _pair(reflect, bool)
    names = ("t", "x", "y") + extra
    t = 2.0 * np.arange(1, n_steps + 1) / n_steps

    poses = []
    for _ in range(n_demos):
        poses.append(
            ScenePoses(
                origin=rng.uniform(*origin_range, size=2),
                direction=float(rng.uniform(*direction_range)),
                delta=rng.uniform(*angle_range, size=2),
                approach=rng.uniform(0.0, 2.0 * np.pi, size=2),
                distractors=np.column_stack(
                    [
                        rng.uniform(-0.5 * distance, 1.5 * distance, n_distractors),
                        rng.uniform(-distance, distance, n_distractors),
                        rng.uniform(-np.pi, np.pi, n_distractors),
                    ]
                ),
            )
        )
    frames = [_frames(p, distance, scales, reflects) for p in poses]
    A = np.stack([f[0] for f in frames])
    b = np.stack([f[1] for f in frames])
    clean = np.stack([_path(p, A[m], b[m], t, variant, distance * slit_length, names) for m, p in enumerate(poses)])
    noisy = clean.copy()
    noisy_dims = [1, 2] + ([3] if "z" in extra else [])
    noisy[:, :, noisy_dims] += rng.normal(0.0, noise, size=(n_demos, n_steps, len(noisy_dims)))
    vectors = np.stack([p.vector() for p in poses])
    return SyntheticTask(
        variant=variant,
        t=t,
        paths=noisy,
        clean_paths=clean,
        frame_matrices=A,
        frame_origins=b,
        poses=poses,
        layout_names=names,
        distance=distance,
        slit_length=slit_length,
        noise=noise,
        scales=scales,
        reflects=reflects,
        _pose_low=vectors.min(axis=0),
        _pose_high=vectors.max(axis=0),
    )


def make_frames(A: np.ndarray, b: np.ndarray) -> list:
    """:class:`genlfd.Frame` objects from ``A`` (P, 2, 2) and ``b`` (P, 2)."""
    from genlfd.frame import Frame

    return [Frame(A_p, b_p) for A_p, b_p in zip(A, b)]


def make_demonstration(path: np.ndarray, A: np.ndarray, b: np.ndarray):
    """A :class:`genlfd.Demonstration` from a (T, D) path and its frames ``A`` (P, 2, 2), ``b`` (P, 2)."""
    from genlfd.demonstration import Demonstration

    return Demonstration(path, make_frames(A, b))


def _pair(value, kind):
    if isinstance(value, (tuple, list, np.ndarray)):
        if len(value) != 2:
            raise InvalidInput(f"expected one value or one per frame (2), got {value!r}")
        return (kind(value[0]), kind(value[1]))
    return (kind(value), kind(value))


def _frames(poses: ScenePoses, distance: float, scales, reflects) -> tuple[np.ndarray, np.ndarray]:
    heading = np.array([np.cos(poses.direction), np.sin(poses.direction)])
    b = [poses.origin, poses.origin + distance * heading]
    angles = [poses.direction + poses.delta[0], poses.direction + np.pi + poses.delta[1]]
    A = [frame_matrix(angles[p], scales[p], reflects[p]) for p in range(2)]
    for x, y, angle in poses.distractors:
        A.append(frame_matrix(angle))
        b.append(np.array([x, y]))
    return np.stack(A), np.stack(b)


def _slit_direction(end: str, A: np.ndarray, approach: float) -> np.ndarray:
    if end == "OF":
        x_axis = A[:, 0]
        return x_axis / np.linalg.norm(x_axis)
    return np.array([np.cos(approach), np.sin(approach)])


def _path(poses: ScenePoses, A: np.ndarray, b: np.ndarray, t: np.ndarray, variant: str, slit: float, names) -> np.ndarray:
    ends = variant.split("-")
    d1 = _slit_direction(ends[0], A[0], poses.approach[0])
    d2 = _slit_direction(ends[1], A[1], poses.approach[1])
    p0, p1 = b[0] + slit * d1, b[1] + slit * d2
    chord = np.linalg.norm(p1 - p0)
    # Cubic Hermite from p0 (leaving along d1) to p1 (arriving along -d2), tangents of chord length.
    s = np.linspace(0.0, 1.0, _DENSE)[:, None]
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    curve = h00 * p0 + h10 * chord * d1 + h01 * p1 - h11 * chord * d2
    dense = np.vstack([b[0], curve, b[1]])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    # Constant speed: the T points are equally spaced in arc length, first at b_1, last at b_2.
    target = np.linspace(0.0, arc[-1], t.size)
    xy = np.column_stack([np.interp(target, arc, dense[:, i]) for i in range(2)])

    u = (t - t[0]) / (t[-1] - t[0])
    columns = [t, xy[:, 0], xy[:, 1]]
    if "z" in names:
        columns.append(0.05 + 0.1 * np.sin(np.pi * u))  # lift over the middle, metres
    if "g" in names:
        columns.append(((u > 0.1) & (u < 0.9)).astype(float))  # closed while carrying
    return np.column_stack(columns)
