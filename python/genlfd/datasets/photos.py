"""Photo-task fixtures: a thesis task as a 12-megapixel phone and the original photo tool wrote it.

No 12-megapixel task exists in the shared data, so :func:`make_photo_task` makes one from a
``genlfd-thesis-task/1`` folder: every image resized (``cv2.resize``, bicubic) to a larger size,
the camera's pixel size in task.json changed to match, and, like the original tool's 2-D paths
drawn on photos, the ``z`` and ``gripper`` cells of every row left empty. The scene and the
metric camera are the same; only the pixel grid is finer.

An upscaled image holds no detail the small one lacked, so on such a fixture full-resolution
detection can only be as good as the original's resolution allows: it tests the mechanics
(coordinates, memory, time), not what a real 12 MP photo's extra detail is worth.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional, Sequence

import cv2
import numpy as np

from genlfd._atomic import atomic_write
from genlfd.errors import InvalidInput

PHONE_12MP = (3072, 4096)  # (width, height) of a 12-megapixel phone photo held like the thesis camera
BLANK_COLUMNS = ("z", "gripper")


def _encode(image: np.ndarray, suffix: str, quality: int) -> bytes:
    params = [cv2.IMWRITE_JPEG_QUALITY, int(quality)] if suffix.lower() in (".jpg", ".jpeg") else []
    ok, buf = cv2.imencode(suffix, image, params)
    if not ok:
        raise InvalidInput(f"could not encode an image as {suffix}")
    return buf.tobytes()


def make_photo_task(source, destination, size: tuple[int, int] = PHONE_12MP, *,
                    demonstrations: Optional[Sequence[int]] = None, blank: Sequence[str] = BLANK_COLUMNS,
                    quality: int = 95, interpolation: int = cv2.INTER_CUBIC) -> Path:
    """Write a copy of the thesis task ``source`` with images of ``size`` (width, height) pixels.

    Parameters
    ----------
    source : path
        A ``genlfd-thesis-task/1`` folder (e.g. ``shared/data/thesis-tasks/cubeinbox3``).
    destination : path
        Folder to create (must not exist or be empty).
    size : (int, int)
        Image width and height in pixels; the aspect ratio must be the source camera's (within 1 %).
    demonstrations : sequence of int, optional
        Keep only these demonstration numbers (the last kept one becomes the validation one,
        the others training); default all, with the source's training/validation split.
    blank : sequence of str
        CSV columns written as empty cells in every row (default ``z`` and ``gripper``: a path
        drawn on a photo). Empty: keep every column.
    quality : int
        JPEG quality of ``.jpg`` images.
    interpolation : int
        ``cv2.resize`` interpolation (cubic by default; INTER_AREA for shrinking).

    Returns
    -------
    Path of the new folder.

    Raises
    ------
    InvalidInput
        ``source`` is not a thesis task, the aspect ratio differs, ``destination`` is not empty,
        a demonstration number or column is unknown.
    """
    src, dst = Path(source), Path(destination)
    index = src / "task.json"
    if not index.is_file():
        raise InvalidInput(f"{src}: no task.json; give a genlfd-thesis-task/1 folder")
    data = json.loads(index.read_text(encoding="utf-8"))
    if not str(data.get("format", "")).startswith("genlfd-thesis-task/"):
        raise InvalidInput(f"{index}: format {data.get('format')!r} is not genlfd-thesis-task/1")
    cam = data["camera"]
    w0, h0 = int(cam["image_width_px"]), int(cam["image_height_px"])
    w, h = int(size[0]), int(size[1])
    if w < 16 or h < 16 or abs((w / h) / (w0 / h0) - 1) > 0.01:
        raise InvalidInput(f"size {w}x{h} must keep the source camera's aspect ratio ({w0}x{h0})")
    columns = data["path_format"]["columns"]
    unknown = [c for c in blank if c not in columns]
    if unknown:
        raise InvalidInput(f"cannot blank {unknown}: the task's columns are {columns}")
    demos = data["demonstrations"]
    if demonstrations is not None:
        keep = [int(i) for i in demonstrations]
        missing = sorted(set(keep) - {d["index"] for d in demos})
        if missing or len(keep) < 3:
            raise InvalidInput(f"demonstrations {keep}: need >= 3 of {[d['index'] for d in demos]} "
                               f"(unknown: {missing})")
        demos = [d for d in demos if d["index"] in keep]
        data["training_demonstrations"] = keep[:-1]
        data["validation_demonstration"] = keep[-1]
    dst.mkdir(parents=True, exist_ok=True)
    if any(dst.iterdir()):
        raise InvalidInput(f"{dst} is not empty; give a new folder")
    drop = [columns.index(c) for c in blank]
    for d in demos:
        image = cv2.imread(str(src / d["image"]), cv2.IMREAD_COLOR)
        if image is None:
            raise InvalidInput(f"{src / d['image']}: unreadable image")
        big = cv2.resize(image, (w, h), interpolation=interpolation)
        atomic_write(dst / d["image"], _encode(big, Path(d["image"]).suffix, quality))
        lines = (src / d["path"]).read_text(encoding="utf-8").splitlines()
        rows = [lines[0]] + [",".join("" if i in drop else c for i, c in enumerate(line.split(",")))
                             for line in lines[1:]]
        atomic_write(dst / d["path"], ("\n".join(rows) + "\n").encode())
        d.pop("image_sha256", None)  # the bytes are no longer the original's
    data["demonstrations"] = demos
    data["n_demonstrations"] = len(demos)
    cam["image_width_px"], cam["image_height_px"] = w, h
    cam["metres_per_pixel"] = float(cam["metres_per_pixel"]) * max(w0, h0) / max(w, h)
    data["name"] = f"{data.get('name', src.name)}-{w}x{h}"
    data["fixture"] = (f"made by genlfd.datasets.photos.make_photo_task from {src.name}: images resized "
                       f"{w0}x{h0} -> {w}x{h}, columns {list(blank)} blanked")
    data.pop("original_matlab_results", None)  # pixel figures of the original size
    atomic_write(dst / "task.json", json.dumps(data, indent=2).encode())
    return dst


__all__ = ["BLANK_COLUMNS", "PHONE_12MP", "make_photo_task"]
