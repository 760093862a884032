"""``genlfd bench pipeline``: from a camera image to a path, in the C++ core and through Python.

Data: a task model trained as ``genlfd train`` trains it on ../shared/data/thesis-tasks/cubeinbox3
(912 x 1216), and that task's validation image as the new scene; without the shared data, a
generated scene set of the same size. Rows, timed in alternation so a load change hits them alike:

* ``sift_ms``: the core's own SIFT detect + describe on the decoded image (the floor);
* ``cpp_reproduce_from_image_ms``: ``genlfd::TaskModel::reproduce(image)`` (locate: detect,
  match, fit; then TP-GMR), one call into the core with the GIL released;
* ``python_reproduce_from_image_ms``: ``genlfd.pipeline.reproduce(model, image=...)``, the Python
  shell over the same call (argument checks, result conversion);
* ``task_model_load_ms``: ``genlfd::TaskModel::load`` of the model file (parse, checksum, rebuild
  the localisers).

Targets: C++ <= 1.2 x sift_ms, Python <= 1.05 x C++, load <= 0.1 x sift_ms.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

DESCRIPTION = "image -> path: C++ core against the Python shell and bare SIFT (912 x 1216)"
DATA = Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "thesis-tasks" / "cubeinbox3"


def add_arguments(parser) -> None:
    parser.add_argument("--repeats", type=int, default=9, help="timed runs per figure (median; at least 5)")
    parser.add_argument("--threads", type=int, default=1, help="OpenCV threads (default 1: the floor and the "
                                                                "pipeline on one core alike)")
    parser.add_argument("--data", type=Path, default=DATA, help="thesis task folder (default: cubeinbox3)")


def _model_and_image(folder: Path, tmp: Path):
    from genlfd import _genlfd
    from genlfd.pipeline import train

    if (folder / "task.json").is_file():
        from genlfd.demos import load_demonstrations

        ds = load_demonstrations(folder)
        index = ds.validation_set().indices[0]
        image = _genlfd.vision.read_image(str(folder / f"demo_{index}.jpg"))
        source = str(folder)
    else:
        from genlfd.datasets.scenes import make_scenes, write_scene_demos

        scenes = make_scenes(n_images=6, n_objects=3, width=912, height=1216, seed=0)
        folder = write_scene_demos(tmp / "scenes", scenes)
        image = scenes.images[-1]
        source = "generated scenes (no ../shared/data)"
    task_model, _ = train(folder, seed=0)
    task_model.save(tmp / "task.model")
    return task_model, image, tmp / "task.model", source


def run(args) -> dict:
    from genlfd import _genlfd
    from genlfd.bench._timing import median_seconds
    from genlfd.pipeline import reproduce
    from genlfd.report.table import format_table

    repeats = max(5, int(args.repeats))
    _genlfd.vision.set_num_threads(int(args.threads))
    with tempfile.TemporaryDirectory(prefix="genlfd-bench-pipeline-") as tmp:
        task_model, image, path, source = _model_and_image(Path(args.data), Path(tmp))
        core = task_model.core
        sift = _genlfd.vision.KeypointDetector("sift", 0)
        names = ["sift_ms", "cpp_reproduce_from_image_ms", "python_reproduce_from_image_ms", "task_model_load_ms"]
        seconds = median_seconds([lambda: sift.detect(image), lambda: core.reproduce_image(image),
                                  lambda: reproduce(task_model, image=image),
                                  lambda: _genlfd.vision.TaskModel.load(str(path))], repeats)
        size = path.stat().st_size
    ms = {n: s * 1e3 for n, s in zip(names, seconds)}
    h, w = image.shape[:2]
    print(f"genlfd bench pipeline: {source}, new scene {w}x{h} px, model {size / 1e6:.2f} MB, "
          f"OpenCV threads {_genlfd.vision.get_num_threads()}, median of {repeats} runs in alternation")
    print(format_table(["figure", "ms", "ratio"], [
        ["sift_ms (floor: the core's SIFT detect + describe)", ms["sift_ms"], 1.0],
        ["cpp_reproduce_from_image_ms / sift_ms", ms["cpp_reproduce_from_image_ms"],
         ms["cpp_reproduce_from_image_ms"] / ms["sift_ms"]],
        ["python_reproduce_from_image_ms / cpp", ms["python_reproduce_from_image_ms"],
         ms["python_reproduce_from_image_ms"] / ms["cpp_reproduce_from_image_ms"]],
        ["task_model_load_ms / sift_ms", ms["task_model_load_ms"], ms["task_model_load_ms"] / ms["sift_ms"]]]))
    checks = {
        "cpp <= 1.2 x sift_ms": ms["cpp_reproduce_from_image_ms"] <= 1.2 * ms["sift_ms"],
        "python <= 1.05 x cpp": ms["python_reproduce_from_image_ms"] <= 1.05 * ms["cpp_reproduce_from_image_ms"],
        "load <= 0.1 x sift_ms": ms["task_model_load_ms"] <= 0.1 * ms["sift_ms"],
    }
    print(format_table(["target", "met"], [[k, "yes" if v else "NO"] for k, v in checks.items()]))
    return dict(ms, model_bytes=size, repeats=repeats, source=source, image=f"{w}x{h}",
                threads=int(_genlfd.vision.get_num_threads()), targets_met=all(checks.values()))
