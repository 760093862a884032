"""Reader of ``genlfd-thesis-task/1``: the original GenLfD data converted to an open format.

task.json (camera through its numeric fields, demonstrations, training/validation), demo_N.jpg
and demo_N.csv with columns ``t,x,y,z,rx,ry,rz,gripper``. In memory the gripper column is ``g``
and comes fifth: ``t, x, y, z, g, rx, ry, rz``.

Paths the original tool drew on photos are 2-D: their ``z`` and ``gripper`` cells are empty in
every row. Such a path lies on the camera's work plane with the gripper open: ``z`` is read as
the plane's height and ``g`` as 0, and the set's metadata says so (``planar_paths``: the
columns that were not demonstrated), so training and validation work and every report can say
that height and gripper were not taught. A column empty in some rows only is refused.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from genlfd.camera import Camera
from genlfd.demos import _files
from genlfd.demos.dataset import DemonstrationSet
from genlfd.errors import ModelFormatError

FORMAT = "genlfd-thesis-task"
VERSION = 1
CSV_COLUMNS = ("t", "x", "y", "z", "rx", "ry", "rz", "gripper")
# Euler angles may be written as empty cells when a recording lacks them (path_format); z and the
# gripper when the path was drawn on a photo (2-D).
OPTIONAL = ("rx", "ry", "rz")
PLANAR = ("z", "gripper")


def _indices(value: Any, field: str, where: Path) -> list[int]:
    if isinstance(value, int) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(i, int) and not isinstance(i, bool) for i in value):
        raise ModelFormatError(f"{where}: '{field}' must be demonstration numbers, got {value!r}")
    if len(set(value)) != len(value):
        raise ModelFormatError(f"{where}: '{field}' lists demonstration(s) "
                               f"{sorted({i for i in value if value.count(i) > 1})} more than once")
    return list(value)


def read_thesis_task(folder: Path, data: dict[str, Any]) -> DemonstrationSet:
    where = folder / _files.INDEX_FILE
    _files.check_format(data, where, {FORMAT: VERSION})
    camera = Camera.from_task_camera(data.get("camera"), f"{where}: camera")
    demos = data.get("demonstrations")
    if not isinstance(demos, list) or not demos:
        raise ModelFormatError(f"{where}: 'demonstrations' must be a non-empty list")
    indices, images, paths, image_files, path_files, columns = [], [], [], [], [], None
    planar = None  # the columns every path left empty (2-D paths drawn on photos)
    for k, d in enumerate(demos):
        if not isinstance(d, dict) or not isinstance(d.get("index"), int):
            raise ModelFormatError(f"{where}: demonstrations[{k}] must be an object with an integer 'index'")
        img_file, csv_file, img = _files.read_demo_image(folder, d, k, where, camera)
        raw, kept = _files.read_csv(csv_file, CSV_COLUMNS, OPTIONAL + PLANAR)
        empty = [c for c in PLANAR if c not in kept]
        if planar is None:
            planar = empty
        elif empty != planar:
            raise ModelFormatError(f"{csv_file}: columns {empty or 'none'} are empty here but {planar or 'none'} in "
                                   f"{path_files[0].name}; a task's paths are all 2-D (drawn on photos) or none")
        for c in empty:  # a 2-D path: on the work plane, the gripper open
            raw = np.column_stack([raw, np.full(len(raw), camera.plane_z if c == "z" else 0.0)])
            kept = [*kept, c]
        names = ["g" if c == "gripper" else c for c in kept]
        order = [names.index(c) for c in ("t", "x", "y", "z", "g")] + [i for i, c in enumerate(names) if c in OPTIONAL]
        path, names = raw[:, order], [names[i] for i in order]
        if columns is None:
            columns = names
        elif names != columns:
            raise ModelFormatError(f"{csv_file}: columns {names} differ from {path_files[0].name}'s {columns}")
        _files.check_path_values(path, names, csv_file)
        if d["index"] in indices:
            raise ModelFormatError(f"{where}: demonstration index {d['index']} appears twice")
        indices.append(d["index"])
        images.append(img)
        paths.append(path)
        image_files.append(img_file)
        path_files.append(csv_file)
    _files.check_same_shapes(images, paths, image_files, path_files)
    training = _indices(data.get("training_demonstrations", indices), "training_demonstrations", where)
    validation = _indices(data.get("validation_demonstration", []), "validation_demonstration", where)
    for i in training + validation:
        if i not in indices:
            raise ModelFormatError(f"{where}: training/validation demonstration {i} is not among {indices}")
    if set(training) & set(validation):
        raise ModelFormatError(f"{where}: demonstrations {sorted(set(training) & set(validation))} are both "
                               "training and validation")
    # known_issues stays out: the pipeline has to find such problems from images and paths.
    skip = {"format", "name", "camera", "demonstrations", "training_demonstrations", "validation_demonstration",
            "known_issues"}
    metadata = {k: v for k, v in data.items() if k not in skip}
    if planar:
        metadata["planar_paths"] = ["g" if c == "gripper" else c for c in planar]
    return DemonstrationSet(name=str(data.get("name", folder.name)), indices=indices, images=images,
                            paths=[np.ascontiguousarray(p) for p in paths], columns=list(columns or []),
                            camera=camera, training=training, validation=validation, source=folder,
                            format=f"{FORMAT}/{VERSION}", metadata=metadata)
