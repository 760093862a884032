"""``genlfd-demos/1``: genlfd's own demonstration folder (docs/demo-folder-format.md).

The writer adds one demonstration at a time; every file is written atomically and the index
(task.json) is rewritten atomically after each demonstration, so an interrupted recording
leaves a folder that loads with every demonstration finished before the interruption.
"""

from __future__ import annotations

import math
import os
import re
import shutil
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np

from genlfd.camera import Camera
from genlfd.demos import _files
from genlfd.demos.dataset import BASE_COLUMNS, DemonstrationSet
from genlfd.errors import InvalidInput, ModelFormatError

FORMAT = "genlfd-demos"
VERSION = 1
IMAGE_FORMATS = ("jpg", "png")
# The keys of task.json the format defines; any other key is the recorder's metadata.
_INDEX_KEYS = ("format", "name", "camera", "path_columns", "demonstrations", "training", "validation")
_COLUMN = re.compile(r"^[a-z_][a-z0-9_]*$")
FRAME_FIELDS = ("x", "y", "z", "angle")


def _check_columns(columns: Sequence[str], where: Any, error: type) -> list[str]:
    # Strings first: a task.json may hold anything there, and only strings can be compared and
    # counted (an object among them made set() raise TypeError; found by atheris).
    cols = list(columns) if isinstance(columns, (list, tuple)) else [columns]
    if not all(isinstance(c, str) and _COLUMN.match(c) for c in cols) or tuple(cols[:5]) != BASE_COLUMNS or len(
            set(cols)) != len(cols):
        raise error(f"{where}: path columns must start with {','.join(BASE_COLUMNS)} and continue with unique "
                    f"lower-case names, got {cols!r}")
    return cols


def _frames_from(value: Any, where: Any, error: type) -> dict[str, np.ndarray]:
    """Frames as ``{name: (x, y, z, angle)}`` from a list of dicts or a mapping."""
    items = value.items() if isinstance(value, Mapping) else None
    if items is None:
        if not isinstance(value, list):
            raise error(f"{where}: frames must be a list of {{name, x, y, z, angle}}, got {type(value).__name__}")
        items = []
        for f in value:
            if not isinstance(f, Mapping):
                raise error(f"{where}: each frame must be an object with name, x, y, z, angle")
            items.append((f.get("name"), [f.get(k) for k in FRAME_FIELDS]))
    out: dict[str, np.ndarray] = {}
    for name, pose in items:
        if not isinstance(name, str) or not name:
            raise error(f"{where}: frame name must be a non-empty string, got {name!r}")
        if name in out:
            raise error(f"{where}: frame {name!r} appears twice")
        if isinstance(pose, Mapping):
            pose = [pose.get(k) for k in FRAME_FIELDS]
        vals = list(pose) if isinstance(pose, (list, tuple, np.ndarray)) else []
        if len(vals) != 4 or not all(isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool)
                                     and math.isfinite(float(v)) for v in vals):
            raise error(f"{where}: frame {name!r} needs finite numbers x, y, z (metres) and angle (radians), "
                        f"got {pose!r}")
        out[name] = np.array([float(v) for v in vals])
    return out


def read_demo_folder(folder: Path, data: dict[str, Any]) -> DemonstrationSet:
    where = folder / _files.INDEX_FILE
    _files.check_format(data, where, {FORMAT: VERSION})
    camera = Camera.from_dict(data.get("camera"), f"{where}: camera")
    columns = _check_columns(data.get("path_columns", BASE_COLUMNS), where, ModelFormatError)
    demos = data.get("demonstrations")
    if not isinstance(demos, list) or not demos:
        raise ModelFormatError(f"{where}: 'demonstrations' must be a non-empty list")
    indices, images, paths, depth, frames = [], [], [], [], []
    image_files, path_files = [], []
    for k, d in enumerate(demos):
        if not isinstance(d, dict) or not isinstance(d.get("index"), int) or isinstance(d.get("index"), bool):
            raise ModelFormatError(f"{where}: demonstrations[{k}] must be an object with an integer 'index'")
        if d["index"] in indices:
            raise ModelFormatError(f"{where}: demonstration index {d['index']} appears twice")
        img_file, csv_file, img = _files.read_demo_image(folder, d, k, where, camera)
        path, _ = _files.read_csv(csv_file, columns)
        _files.check_path_values(path, columns, csv_file)
        dep = None
        if d.get("depth") is not None:
            dep = _files.read_depth(folder / _files.safe_name(d["depth"], f"demonstrations[{k}].depth", where),
                                    img.shape[:2])
        fr = None if d.get("frames") is None else _frames_from(d["frames"], f"{where}: demonstration {d['index']}",
                                                                ModelFormatError)
        indices.append(d["index"])
        images.append(img)
        paths.append(path)
        depth.append(dep)
        frames.append(fr)
        image_files.append(img_file)
        path_files.append(csv_file)
    _files.check_same_shapes(images, paths, image_files, path_files)
    known = None
    if any(f is not None for f in frames):
        names = next(f for f in frames if f is not None).keys()
        for i, f in zip(indices, frames):
            if f is None or set(f) != set(names):
                raise ModelFormatError(f"{where}: demonstration {i} has frames {sorted(f or [])} but others have "
                                       f"{sorted(names)}; give the same frames in every demonstration or none")
        known = {n: np.vstack([f[n] for f in frames]) for n in names}
    training = data.get("training", indices)
    validation = data.get("validation", [])
    for field, lst in (("training", training), ("validation", validation)):
        if not isinstance(lst, list) or not all(isinstance(i, int) and not isinstance(i, bool) and i in indices
                                                for i in lst):
            raise ModelFormatError(f"{where}: '{field}' must list demonstration numbers among {indices}, got {lst!r}")
        if len(set(lst)) != len(lst):
            twice = sorted({i for i in lst if lst.count(i) > 1})
            raise ModelFormatError(f"{where}: '{field}' lists demonstration(s) {twice} more than once")
    if set(training) & set(validation):
        raise ModelFormatError(f"{where}: demonstrations {sorted(set(training) & set(validation))} are both "
                               "training and validation")
    skip = set(_INDEX_KEYS)
    return DemonstrationSet(name=str(data.get("name", folder.name)), indices=indices, images=images, paths=paths,
                            columns=columns, camera=camera, training=list(training), validation=list(validation),
                            known_frames=known, depth=depth, source=folder, format=f"{FORMAT}/{VERSION}",
                            metadata={k: v for k, v in data.items() if k not in skip})



class DemoFolderWriter:
    """Write a ``genlfd-demos/1`` folder one demonstration at a time.

    Parameters
    ----------
    folder : path
        Created if missing. Refused if it already holds a task.json, unless ``append`` (continue
        numbering after its demonstrations) or ``overwrite`` (start afresh).
    name : str
        Task name.
    camera : Camera
        The camera the images come from; its image size is enforced.
    columns : sequence of str
        Path columns, starting ``t, x, y, z, g``; extras after them (e.g. ``"yaw"``).
    image_format : {"jpg", "png"}
        ``jpg`` (quality 95) as in the thesis data, or lossless ``png``.
    metadata : dict, optional
        Extra JSON-ready fields for task.json (e.g. the simulator's task definition and seed).

    Raises
    ------
    InvalidInput
        At once, naming the folder, if it cannot be created or written, or the disk lacks room
        for a demonstration.
    """

    def __init__(self, folder: Union[str, os.PathLike], name: str, camera: Camera,
                 columns: Sequence[str] = BASE_COLUMNS, image_format: str = "jpg", *, append: bool = False,
                 overwrite: bool = False, metadata: Optional[Mapping[str, Any]] = None):
        self.folder = Path(folder)
        if image_format not in IMAGE_FORMATS:
            raise InvalidInput(f"image_format must be one of {IMAGE_FORMATS}, got {image_format!r}")
        if not isinstance(camera, Camera):
            raise InvalidInput(f"camera must be a genlfd.Camera, got {type(camera).__name__}")
        self.name, self.camera, self.image_format = str(name), camera, image_format
        self.columns = _check_columns(columns, "columns", InvalidInput)
        self.metadata = dict(metadata or {})
        self._entries: list[dict[str, Any]] = []
        self._n_samples: Optional[int] = None
        self.training: Optional[list[int]] = None
        self.validation: list[int] = []
        self.previous_metadata: dict[str, Any] = {}
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise InvalidInput(f"cannot create demonstration folder {self.folder}: {e.strerror or e}") from None
        index = self.folder / _files.INDEX_FILE
        if index.exists() and not overwrite:
            if not append:
                raise InvalidInput(f"{self.folder} already holds a demonstration set ({index}); pass append=True "
                                   "to add to it or overwrite=True to replace it")
            self._resume()
        # Probe: a folder that is unwritable or full fails now, not after the first recording.
        need = 4 * camera.width * camera.height + (1 << 20)
        try:
            free = shutil.disk_usage(self.folder).free
        except OSError as e:
            raise InvalidInput(f"cannot use demonstration folder {self.folder}: {e.strerror or e}") from None
        if free < need:
            raise InvalidInput(f"demonstration folder {self.folder}: only {free} bytes free, a demonstration needs "
                               f"about {need}")
        _files.atomic_write(self.folder / ".genlfd-write-probe", b"probe")
        os.unlink(self.folder / ".genlfd-write-probe")
        self._write_index()

    def _resume(self) -> None:
        from genlfd.demos import load_demonstrations

        data = _files.read_index(self.folder)
        #: what the folder's task.json held besides the demonstrations (a recorder's source, seed, ...)
        self.previous_metadata = {k: v for k, v in data.items() if k not in _INDEX_KEYS}
        if data.get("demonstrations") == [] and data.get("format") == f"{FORMAT}/{VERSION}":
            return  # a recording stopped before its first demonstration: go on from nothing
        ds = load_demonstrations(self.folder)
        if ds.format != f"{FORMAT}/{VERSION}":
            raise InvalidInput(f"{self.folder} holds {ds.format}, not {FORMAT}/{VERSION}; cannot append to it")
        if ds.columns != self.columns or ds.camera.to_dict() != self.camera.to_dict():
            raise InvalidInput(f"{self.folder}: its camera or path columns differ from this writer's; cannot append")
        self._entries = list(data["demonstrations"])
        self._n_samples = ds.n_samples
        self.training = list(ds.training)
        self.validation = list(ds.validation)

    @property
    def indices(self) -> list[int]:
        return [e["index"] for e in self._entries]

    def add(self, image: np.ndarray, path: np.ndarray, depth: Optional[np.ndarray] = None,
            frames: Optional[Union[Mapping[str, Any], list]] = None) -> int:
        """Validate and write one demonstration; returns its number.

        Parameters
        ----------
        image : ndarray (H, W, 3) uint8 BGR
            The scene before the demonstration; H, W must match the camera.
        path : ndarray (T, D)
            Finite; D = len(columns); T the same for every demonstration; t increasing; g in [0, 1].
        depth : ndarray (H, W), optional
            Metres along the optical axis, > 0.
        frames : mapping name -> (x, y, z, angle) or list of {name, x, y, z, angle}, optional
            True frame poses (world metres, yaw radians), the same names in every demonstration.
        """
        img = np.asarray(image)
        if img.dtype != np.uint8 or img.shape != (self.camera.height, self.camera.width, 3):
            raise InvalidInput(f"image must be uint8 of shape ({self.camera.height}, {self.camera.width}, 3) "
                               f"(the camera's size, BGR), got {img.dtype} {img.shape}")
        p = np.asarray(path, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != len(self.columns) or p.shape[0] < 1:
            raise InvalidInput(f"path must have shape (T, {len(self.columns)}) for columns {self.columns}, "
                               f"got {np.shape(path)}")
        if not np.all(np.isfinite(p)):
            raise InvalidInput("path contains NaN or infinite values")
        if self._n_samples is not None and p.shape[0] != self._n_samples:
            raise InvalidInput(f"path has {p.shape[0]} samples but earlier demonstrations have {self._n_samples}")
        try:
            _files.check_path_values(p, self.columns, Path("path"))
        except ModelFormatError as e:
            raise InvalidInput(str(e)) from None
        dep = None
        if depth is not None:
            dep = np.asarray(depth, dtype=np.float32)
            if dep.shape != img.shape[:2] or not np.all(np.isfinite(dep)) or np.any(dep <= 0):
                raise InvalidInput(f"depth must be finite, > 0 and of shape {img.shape[:2]}, got {np.shape(depth)}")
        fr = None if frames is None else _frames_from(frames, "frames", InvalidInput)
        if self._entries and (fr is None) != (self._entries[0].get("frames") is None):
            raise InvalidInput("give frames for every demonstration or for none")
        if fr is not None and self._entries and set(fr) != {f["name"] for f in self._entries[0]["frames"]}:
            raise InvalidInput(f"frames {sorted(fr)} differ from the first demonstration's "
                               f"{sorted(f['name'] for f in self._entries[0]['frames'])}")
        index = max(self.indices, default=0) + 1
        entry: dict[str, Any] = {"index": index, "image": f"demo_{index}.{self.image_format}",
                                 "path": f"demo_{index}.csv"}
        _files.atomic_write(self.folder / entry["image"], _files.encode_image(img, self.image_format))
        _files.atomic_write(self.folder / entry["path"], _files.encode_csv(p, self.columns))
        if dep is not None:
            entry["depth"] = f"demo_{index}_depth.npy"
            _files.atomic_write(self.folder / entry["depth"], _files.encode_npy(dep))
        if fr is not None:
            entry["frames"] = [{"name": n, **dict(zip(FRAME_FIELDS, map(float, v)))} for n, v in fr.items()]
        self._entries.append(entry)
        self._n_samples = p.shape[0]
        try:
            self._write_index()
        except InvalidInput:
            self._entries.pop()
            raise
        return index

    def set_split(self, training: Sequence[int], validation: Sequence[int] = ()) -> None:
        """Choose the training and validation demonstrations (numbers); rewrites the index."""
        tr, va = [int(i) for i in training], [int(i) for i in validation]
        for i in tr + va:
            if i not in self.indices:
                raise InvalidInput(f"demonstration {i} has not been written; written: {self.indices}")
        if set(tr) & set(va):
            raise InvalidInput(f"demonstrations {sorted(set(tr) & set(va))} cannot be both training and validation")
        self.training, self.validation = tr, va
        self._write_index()

    def _write_index(self) -> None:
        data = {"format": f"{FORMAT}/{VERSION}", "name": self.name, "camera": self.camera.to_dict(),
                "path_columns": self.columns, "demonstrations": self._entries,
                "training": self.training if self.training is not None else
                [i for i in self.indices if i not in self.validation],
                "validation": self.validation, **self.metadata}
        _files.atomic_write(self.folder / _files.INDEX_FILE, _files.encode_json(data))

    def __enter__(self) -> "DemoFolderWriter":
        return self

    def __exit__(self, *exc: Any) -> None:
        return None


def save_demonstrations(ds: DemonstrationSet, folder: Union[str, os.PathLike], image_format: str = "png",
                        overwrite: bool = False) -> Path:
    """Write any DemonstrationSet (e.g. thesis data) as a ``genlfd-demos/1`` folder."""
    w = DemoFolderWriter(folder, ds.name, ds.camera, ds.columns, image_format, overwrite=overwrite)
    numbers = {}
    for k in range(len(ds)):
        d = ds[k]
        numbers[d.index] = w.add(d.image, d.path, d.depth, d.frames)
    w.set_split([numbers[i] for i in ds.training], [numbers[i] for i in ds.validation])
    return w.folder
