"""The in-memory demonstration set that every demonstration-folder format loads into."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Optional, Sequence

import numpy as np

from genlfd.camera import Camera
from genlfd.errors import InvalidInput

#: The leading columns of every path in memory, whatever the file format called them.
BASE_COLUMNS = ("t", "x", "y", "z", "g")


@dataclass
class DemoRecord:
    """One recorded demonstration: the image of the scene before it and the path the robot took.

    (Not :class:`genlfd.Demonstration`, which is a path with its frames for TP-GMM; see
    :meth:`DemonstrationSet.to_demonstrations`.)
    """

    index: int
    image: np.ndarray
    path: np.ndarray
    depth: Optional[np.ndarray] = None
    frames: Optional[dict[str, np.ndarray]] = None


@dataclass
class DemonstrationSet:
    """Demonstrations of one task, read from a folder (see docs/demo-folder-format.md).

    Attributes
    ----------
    name : str
        Task name.
    indices : list of int
        Demonstration numbers as in the files (1-based, ``demo_<index>``), in file order.
    images : list of ndarray, each (H, W, 3) uint8 BGR
        One image per demonstration, all the same size.
    paths : list of ndarray, each (T, D) float64
        One path per demonstration, all the same length; columns named by :attr:`columns`.
    columns : list of str
        ``["t", "x", "y", "z", "g", ...extras]``: time (s), end-effector position (world metres),
        gripper (0 open, 1 closed), then extra columns (thesis data: ``rx, ry, rz``).
    camera : Camera
        The camera the images were taken with.
    training, validation : list of int
        Demonstration numbers (members of :attr:`indices`) to train on and to keep back.
    known_frames : dict of str to ndarray (n_demonstrations, 4), or None
        Frame poses recorded by a simulator: ``x, y, z`` (world metres) and ``angle`` (world
        yaw, radians, counter-clockwise about +z), per demonstration in :attr:`indices` order.
    depth : list of (ndarray (H, W) float32 or None)
        Depth images (metres along the optical axis) where recorded.
    source : Path
        The folder it was read from.
    format : str
        ``"genlfd-thesis-task/1"`` or ``"genlfd-demos/1"``.
    metadata : dict
        Other fields of the index file (thesis data: ``original_matlab_results``,
        ``verification`` ...; never ``known_issues``, which the pipeline must not use).
    """

    name: str
    indices: list[int]
    images: list[np.ndarray]
    paths: list[np.ndarray]
    columns: list[str]
    camera: Camera
    training: list[int]
    validation: list[int]
    known_frames: Optional[dict[str, np.ndarray]] = None
    depth: list[Optional[np.ndarray]] = field(default_factory=list)
    source: Optional[Path] = None
    format: str = ""
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.depth:
            self.depth = [None] * len(self.indices)

    def __len__(self) -> int:
        return len(self.indices)

    def __getitem__(self, position: int) -> DemoRecord:
        frames = None
        if self.known_frames is not None:
            frames = {k: v[position] for k, v in self.known_frames.items()}
        return DemoRecord(self.indices[position], self.images[position], self.paths[position],
                             self.depth[position], frames)

    @property
    def image_size(self) -> tuple[int, int]:
        """``(width, height)`` in pixels."""
        h, w = self.images[0].shape[:2]
        return w, h

    @property
    def n_samples(self) -> int:
        return int(self.paths[0].shape[0])

    def position_of(self, index: int) -> int:
        """Position in the lists of demonstration number ``index``."""
        try:
            return self.indices.index(int(index))
        except ValueError:
            raise InvalidInput(f"no demonstration {index} in {self.name!r}; it has {self.indices}") from None

    def column(self, name: str) -> int:
        """Position of column ``name`` in the paths."""
        try:
            return self.columns.index(name)
        except ValueError:
            raise InvalidInput(f"no path column {name!r}; the columns are {self.columns}") from None

    def select(self, indices: Iterable[int]) -> "DemonstrationSet":
        """A set of the demonstrations numbered ``indices`` (in that order)."""
        pos = [self.position_of(i) for i in indices]
        chosen = [self.indices[p] for p in pos]
        return DemonstrationSet(
            name=self.name, indices=chosen, images=[self.images[p] for p in pos],
            paths=[self.paths[p] for p in pos], columns=list(self.columns), camera=self.camera,
            training=[i for i in self.training if i in chosen], validation=[i for i in self.validation if i in chosen],
            known_frames=None if self.known_frames is None else {k: v[pos] for k, v in self.known_frames.items()},
            depth=[self.depth[p] for p in pos], source=self.source, format=self.format, metadata=dict(self.metadata))

    def to_demonstrations(self, frame_names: Optional[Sequence[str]] = None,
                          columns: Sequence[str] = BASE_COLUMNS) -> list:
        """TP-GMM demonstrations (:class:`genlfd.Demonstration`) on the known frames.

        Parameters
        ----------
        frame_names : sequence of str, optional
            Which of :attr:`known_frames`, in this order (default: all, in file order). Each
            becomes ``Frame.planar(x, y, angle)``.
        columns : sequence of str, default ``("t", "x", "y", "z", "g")``
            Path columns to keep, in this order (match the model's DataLayout).
        """
        from genlfd.demonstration import Demonstration
        from genlfd.frame import Frame

        if self.known_frames is None:
            raise InvalidInput(f"{self.name!r} has no known frames (a simulator records them); find frames in the "
                               "images instead")
        names = list(self.known_frames if frame_names is None else frame_names)
        missing = [n for n in names if n not in self.known_frames]
        if missing or not names:
            raise InvalidInput(f"no known frames named {missing or names}; there are {list(self.known_frames)}")
        cols = [self.column(c) for c in columns]
        return [Demonstration(np.ascontiguousarray(self.paths[m][:, cols]),
                              [Frame.planar(float(self.known_frames[n][m, 0]), float(self.known_frames[n][m, 1]),
                                            angle=float(self.known_frames[n][m, 3])) for n in names])
                for m in range(len(self))]

    def training_set(self) -> "DemonstrationSet":
        return self.select(self.training)

    def validation_set(self) -> "DemonstrationSet":
        return self.select(self.validation)


__all__ = ["BASE_COLUMNS", "DemoRecord", "DemonstrationSet"]
