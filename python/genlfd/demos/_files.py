"""File-level reading and atomic writing shared by the demonstration-folder formats.

Every reader error is a ModelFormatError that names the file and what is wrong with it.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any, Sequence

import cv2
import numpy as np

from genlfd._atomic import atomic_write  # noqa: F401  (the writer calls it through this module)
from genlfd.errors import InvalidInput, ModelFormatError

INDEX_FILE = "task.json"


def read_index(folder: Path) -> dict[str, Any]:
    if not folder.exists():
        raise InvalidInput(f"demonstration folder {folder} does not exist")
    if not folder.is_dir():
        raise InvalidInput(f"{folder} is not a folder; give the folder that holds {INDEX_FILE}")
    p = folder / INDEX_FILE
    if not p.is_file():
        raise ModelFormatError(f"{p}: missing; a demonstration folder needs {INDEX_FILE}")
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise ModelFormatError(f"{p}: cannot be read ({e})") from None
    except json.JSONDecodeError as e:
        raise ModelFormatError(f"{p}: not valid JSON (line {e.lineno}, column {e.colno}: {e.msg})") from None
    except RecursionError:  # Python's decoder recurses once per nesting level
        raise ModelFormatError(f"{p}: nested too deeply to be a task index (arrays or objects inside each other "
                               "thousands of levels deep)") from None
    if not isinstance(data, dict):
        raise ModelFormatError(f"{p}: must hold a JSON object, got {type(data).__name__}")
    return data


def check_format(data: dict[str, Any], where: Path, known: dict[str, int]) -> tuple[str, int]:
    """Split ``format`` into family and version; refuse unknown families and newer versions."""
    fmt = data.get("format")
    if not isinstance(fmt, str) or "/" not in fmt:
        raise ModelFormatError(f"{where}: 'format' must be one of {sorted(f'{k}/{v}' for k, v in known.items())}, "
                               f"got {fmt!r}")
    family, _, ver = fmt.rpartition("/")
    if family not in known:
        raise ModelFormatError(f"{where}: unknown format {fmt!r}; this genlfd reads "
                               f"{sorted(f'{k}/{v}' for k, v in known.items())}")
    if not ver.isdigit():
        raise ModelFormatError(f"{where}: format version must be a number, got {fmt!r}")
    if int(ver) > known[family]:
        raise ModelFormatError(f"{where}: format {fmt!r} is newer than this genlfd reads ({family}/{known[family]}); "
                               "upgrade genlfd")
    return family, int(ver)


def safe_name(name: Any, field: str, where: Path) -> str:
    """A plain file name inside the folder (no directories, no '..')."""
    if not isinstance(name, str) or not name or Path(name).name != name or name in (".", ".."):
        raise ModelFormatError(f"{where}: {field} must be a file name inside the folder, got {name!r}")
    return name


def read_image(path: Path) -> np.ndarray:
    if not path.is_file():
        raise ModelFormatError(f"{path}: image file missing")
    data = np.fromfile(str(path), dtype=np.uint8)
    img = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if img is None:
        raise ModelFormatError(f"{path}: unreadable image (empty, truncated or not an image file)")
    return img


def read_demo_image(folder: Path, entry: dict[str, Any], k: int, where: Path,
                    camera: Any) -> tuple[Path, Path, np.ndarray]:
    """The image and path file names of ``demonstrations[k]`` and its image, checked against the
    camera's size (a resized image would put every frame in the wrong place)."""
    img_file = folder / safe_name(entry.get("image"), f"demonstrations[{k}].image", where)
    csv_file = folder / safe_name(entry.get("path"), f"demonstrations[{k}].path", where)
    img = read_image(img_file)
    if (img.shape[1], img.shape[0]) != (camera.width, camera.height):
        raise ModelFormatError(f"{img_file}: image is {img.shape[1]}x{img.shape[0]} but the camera in {where} "
                               f"is {camera.width}x{camera.height}")
    return img_file, csv_file, img


def read_depth(path: Path, shape: tuple[int, int]) -> np.ndarray:
    if not path.is_file():
        raise ModelFormatError(f"{path}: depth file missing")
    try:
        d = np.load(str(path), allow_pickle=False)
    except (OSError, ValueError, EOFError) as e:  # EOFError: an empty file (numpy's own message)
        raise ModelFormatError(f"{path}: unreadable depth file ({e}); expected a .npy array") from None
    if d.shape != shape or d.dtype.kind != "f":
        raise ModelFormatError(f"{path}: depth must be a float array of shape {shape} (the image's rows, columns), "
                               f"got {d.dtype} {d.shape}")
    if not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise ModelFormatError(f"{path}: depth must be finite and > 0 metres everywhere")
    return d.astype(np.float32, copy=False)


def read_csv(path: Path, header: Sequence[str], optional: Sequence[str] = ()) -> tuple[np.ndarray, list[str]]:
    """Read a numeric CSV whose header is ``header`` (exact order).

    Columns in ``optional`` may be entirely empty cells; they are then dropped. Returns the
    array and the names of the columns kept.
    """
    if not path.is_file():
        raise ModelFormatError(f"{path}: path file missing")
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError) as e:
        raise ModelFormatError(f"{path}: cannot be read ({e})") from None
    if not rows:
        raise ModelFormatError(f"{path}: empty file; expected a header {','.join(header)} and rows")
    got = [c.strip() for c in rows[0]]
    if got != list(header):
        raise ModelFormatError(f"{path}: wrong columns {','.join(got)}; expected {','.join(header)}")
    body = [r for r in rows[1:] if any(c.strip() for c in r)]
    if not body:
        raise ModelFormatError(f"{path}: no data rows")
    out = np.empty((len(body), len(header)))
    for i, r in enumerate(body):
        if len(r) != len(header):
            raise ModelFormatError(f"{path}: line {i + 2} has {len(r)} cells, expected {len(header)}")
        for j, c in enumerate(r):
            c = c.strip()
            if c == "":
                out[i, j] = math.nan
                continue
            try:
                out[i, j] = float(c)
            except ValueError:
                raise ModelFormatError(f"{path}: line {i + 2}, column '{header[j]}': not a number {c!r}") from None
    keep = [j for j, name in enumerate(header) if not (name in optional and np.all(np.isnan(out[:, j])))]
    out = out[:, keep]
    bad = np.argwhere(~np.isfinite(out))
    if bad.size:
        i, j = bad[0]
        raise ModelFormatError(f"{path}: line {i + 2}, column '{header[keep[j]]}' is not finite "
                               f"({'empty' if math.isnan(out[i, j]) else out[i, j]}); "
                               f"{len(bad)} bad cell(s) in all")
    return out, [header[j] for j in keep]


def check_path_values(path: np.ndarray, columns: Sequence[str], where: Path) -> None:
    t = path[:, columns.index("t")]
    if path.shape[0] > 1 and not np.all(np.diff(t) > 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ModelFormatError(f"{where}: t must increase, but line {i + 3} has t = {t[i + 1]} after {t[i]}")
    g = path[:, columns.index("g")]
    if np.any((g < 0) | (g > 1)):
        i = int(np.flatnonzero((g < 0) | (g > 1))[0])
        raise ModelFormatError(f"{where}: line {i + 2}: gripper {g[i]} outside [0, 1] (0 open, 1 closed)")


def check_same_shapes(images: list[np.ndarray], paths: list[np.ndarray], image_files: list[Path],
                      path_files: list[Path]) -> None:
    for img, p in zip(images[1:], image_files[1:]):
        if img.shape != images[0].shape:
            raise ModelFormatError(f"{p}: image is {img.shape[1]}x{img.shape[0]} but {image_files[0].name} is "
                                   f"{images[0].shape[1]}x{images[0].shape[0]}; all images must have one size")
    for path, p in zip(paths[1:], path_files[1:]):
        if path.shape[0] != paths[0].shape[0]:
            raise ModelFormatError(f"{p}: {path.shape[0]} samples but {path_files[0].name} has {paths[0].shape[0]}; "
                                   "all paths must have the same length (resample them)")


def encode_image(img: np.ndarray, ext: str) -> bytes:
    params = [cv2.IMWRITE_JPEG_QUALITY, 95] if ext == "jpg" else []
    ok, buf = cv2.imencode("." + ext, img, params)
    if not ok:
        raise InvalidInput(f"cannot encode the image as {ext}")
    return buf.tobytes()


def encode_npy(a: np.ndarray) -> bytes:
    b = io.BytesIO()
    np.save(b, a, allow_pickle=False)
    return b.getvalue()


def encode_csv(path: np.ndarray, columns: Sequence[str]) -> bytes:
    lines = [",".join(columns)]
    lines += [",".join(repr(float(v)) for v in row) for row in path]  # repr round-trips a double
    return ("\n".join(lines) + "\n").encode("utf-8")


def encode_json(data: Any) -> bytes:
    return (json.dumps(data, indent=1, allow_nan=False) + "\n").encode("utf-8")
