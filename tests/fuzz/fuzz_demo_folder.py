"""atheris harnesses for the demonstration-folder reader (genlfd.demos.load_demonstrations).

    python tests/fuzz/fuzz_demo_folder.py task_json   [libFuzzer flags] CORPUS...
    python tests/fuzz/fuzz_demo_folder.py demo_folder [libFuzzer flags] CORPUS...
    python tests/fuzz/fuzz_demo_folder.py --write-seeds   (rewrites tests/fuzz/corpus/atheris_*)

``task_json``: the input is task.json of a small valid folder (two demonstrations, a depth image).
``demo_folder``: the first byte picks one file of that folder (task.json, a path CSV, an image, a
depth .npy) and the rest replaces it. Any input must load or raise a genlfd error
(GenlfdError); anything else (TypeError, RecursionError, a hang, ...) is a bug. atheris instruments
genlfd (the Python the reader runs) for coverage; the C++ it calls is not
instrumented (the libFuzzer harnesses cover the C++ loaders).
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
import tempfile
from pathlib import Path

try:
    import atheris
except ImportError:  # tests/python replays the reproducers through load() without atheris
    atheris = None

with atheris.instrument_imports(include=["genlfd"]) if atheris else contextlib.nullcontext():
    import numpy as np

    from genlfd.camera import Camera
    from genlfd.demos import _files, load_demonstrations
    from genlfd.errors import GenlfdError

SEEDS = Path(__file__).resolve().parent / "corpus"
# The files demo_folder can replace, by the input's first byte (modulo their number).
FILES = ("task.json", "demo_1.csv", "demo_2.csv", "demo_1.png", "demo_2_depth.npy")


def template() -> dict[str, bytes]:
    """A valid genlfd-demos/1 folder, small (32 x 24 px) so one load takes a fraction of a millisecond."""
    cam = Camera.from_intrinsics_pose(30.0, 30.0, 15.5, 11.5, 32, 24, [[0, -1, 0], [-1, 0, 0], [0, 0, -1]],
                                      [0.4, 0.0, 1.0])
    rng = np.random.default_rng(0)  # seeded: the seeds are committed and must not change by themselves
    t = np.linspace(0.0, 1.0, 6)
    files: dict[str, bytes] = {}
    demos = []
    for i in (1, 2):
        img = rng.integers(0, 256, (24, 32, 3), dtype=np.uint8)
        path = np.column_stack([t, 0.3 + 0.1 * t * i, 0.05 * t, 0.1 + 0 * t, (t > 0.5).astype(float)])
        files[f"demo_{i}.png"] = _files.encode_image(img, "png")
        files[f"demo_{i}.csv"] = _files.encode_csv(path, ("t", "x", "y", "z", "g"))
        entry = {"index": i, "image": f"demo_{i}.png", "path": f"demo_{i}.csv",
                 "frames": [{"name": "cube", "x": 0.4, "y": 0.01 * i, "z": 0.0, "angle": 0.1 * i}]}
        if i == 2:
            files["demo_2_depth.npy"] = _files.encode_npy(np.full((24, 32), 0.9, np.float32))
            entry["depth"] = "demo_2_depth.npy"
        demos.append(entry)
    files["task.json"] = _files.encode_json({"format": "genlfd-demos/1", "name": "fuzz", "camera": cam.to_dict(),
                                             "path_columns": ["t", "x", "y", "z", "g"], "demonstrations": demos,
                                             "training": [1], "validation": [2]})
    return files


def write_seeds() -> None:
    files = template()
    for name in ("atheris_task_json", "atheris_demo_folder"):
        (SEEDS / name).mkdir(parents=True, exist_ok=True)
    (SEEDS / "atheris_task_json" / "valid.json").write_bytes(files["task.json"])
    thesis = {"format": "genlfd-thesis-task/1", "camera": {"position_world_m": [0.4, 0, 1], "distance_to_work_plane_m": 1,
              "perspective_angle_rad": 1.0, "image_width_px": 32, "image_height_px": 24},
              "demonstrations": [{"index": 1, "image": "demo_1.png", "path": "demo_1.csv"}], "training": 1}
    (SEEDS / "atheris_task_json" / "thesis.json").write_bytes(json.dumps(thesis).encode())
    for k, name in enumerate(FILES):
        (SEEDS / "atheris_demo_folder" / f"{k}-{name}").write_bytes(bytes([k]) + files[name])


def load(folder: Path, files: dict[str, bytes], target: str, data: bytes) -> None:
    """One input: ``folder`` holds ``files``; replace the file the input names, load, put it back."""
    if target == "task_json":
        name, content = "task.json", data
    elif data:
        name, content = FILES[data[0] % len(FILES)], data[1:]
    else:
        name, content = "task.json", files["task.json"]
    (folder / name).write_bytes(content)
    try:
        load_demonstrations(folder)
    finally:
        (folder / name).write_bytes(files[name])


def main() -> None:
    if sys.argv[1:2] == ["--write-seeds"]:
        write_seeds()
        return
    target = sys.argv.pop(1)
    if target not in ("task_json", "demo_folder"):
        sys.exit(f"usage: {sys.argv[0]} task_json|demo_folder [libFuzzer flags] CORPUS...")
    files = template()
    # In memory where there is a tmpfs: every input writes one of the folder's files and puts it
    # back, and on a busy disk small writes cost more than the load itself. One folder per target
    # and user, reused by the next run: libFuzzer ends the process with exit(), past any clean-up.
    shm = Path("/dev/shm") if Path("/dev/shm").is_dir() else Path(tempfile.gettempdir())
    folder = shm / f"genlfd-fuzz-{target}-{os.getuid()}"
    folder.mkdir(exist_ok=True)

    for name, content in files.items():
        (folder / name).write_bytes(content)

    def one(data: bytes) -> None:
        try:
            load(folder, files, target, data)
        except GenlfdError:
            pass

    atheris.Setup(sys.argv, one)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
