"""``genlfd experiment thesis-tasks``: the real tasks of the thesis, trained with default settings
(thesis Tables 3.3 and 4.4).

For every task under ../shared/data/thesis-tasks: ``genlfd train`` as a user runs it (nothing
but the folder), validated on demonstration 6 (the folder's validation split), and leave-one-out
over all six demonstrations (train on five, reproduce the sixth from its image). d_total,
d_start and d_end (x-y, metres) with the relevant frames ``train`` chose, and for demonstration
6 also with all lead frames (``--n-relevant`` = every lead), beside the thesis's figure.

A fold whose held-out demonstration a task's ``known_issues`` name as broken is left out, and
the table says so: cubeinbox3OFOF's demo_2.jpg shows another scene than its path.
"""

from __future__ import annotations

import json
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

DESCRIPTION = "the thesis's real tasks with default settings: demo 6 and leave-one-out (thesis Tables 3.3, 4.4)"

def _default_data() -> Path:
    """../shared/data/thesis-tasks beside the source tree, else beside the working directory (an
    installed package lives elsewhere)."""
    for base in (Path(__file__).resolve().parents[3], Path.cwd()):
        candidate = base / ".." / "shared" / "data" / "thesis-tasks"
        if candidate.is_dir():
            return candidate
    return Path.cwd() / ".." / "shared" / "data" / "thesis-tasks"


DATA = _default_data()
# d_total (m) of the thesis: Table 3.3 with relevant frames (OF-OF tasks), Table 4.4 with OLF rings.
THESIS_D_TOTAL = {"cubeinbox3OFOF": 0.0124, "handoverOFOF": 0.0236, "cubeinbox3": 0.0248, "handover": 0.0097}
# The obstacle's outline in each image of a task, marked once (pixels of the full image).
OUTLINES = {"obstacleavoid": Path(__file__).with_name("obstacleavoid-outlines.json")}
# Held-out demonstrations a task's known_issues describe as broken (the image is of another scene).
BROKEN = {"cubeinbox3OFOF": {2: "demo_2.jpg shows another scene than demo_2.csv (known_issues)"}}


def add_arguments(parser) -> None:
    parser.add_argument("--data", type=Path, default=DATA, help="folder of thesis tasks (default: ../shared/data/thesis-tasks)")
    parser.add_argument("--tasks", nargs="+", default=None, metavar="TASK", help="only these tasks")
    parser.add_argument("--no-loo", action="store_true", help="demonstration 6 only (no leave-one-out folds)")


def _fold(src: Path, dst: Path, training: list, validation: int) -> Path:
    """A copy of a task folder whose task.json trains on ``training`` and validates on ``validation``."""
    if not dst.exists():
        shutil.copytree(src, dst)
    data = json.loads((src / "task.json").read_text())
    data["training_demonstrations"], data["validation_demonstration"] = list(training), int(validation)
    (dst / "task.json").write_text(json.dumps(data))
    return dst


def _outlines(name: str) -> dict:
    """{image file name: outline polygon (n, 2) pixels} of a task's obstacle, or {}."""
    if name not in OUTLINES:
        return {}
    data = json.loads(OUTLINES[name].read_text())
    return {k: np.asarray(v, np.float32) for k, v in data["outlines"].items()}


def _clearance(path_xy: np.ndarray, camera, outline: np.ndarray) -> float:
    """How far (metres, on the work plane) a path (T, 2 world x-y) stays outside an outline drawn
    on the image; negative by how deep it enters. The outline is taken to the plane through the
    task's camera, so the margin reads in the units of the paths."""
    import cv2

    polygon = (camera.pixel_to_plane(outline)[:, :2] * 1000.0).astype(np.float32)  # mm: cv2 wants float32
    inside = max(cv2.pointPolygonTest(polygon, (float(x), float(y)), True) for x, y in np.asarray(path_xy) * 1000.0)
    return -inside / 1000.0


def _scores(folder: Path, outlines: dict | None = None, **options) -> dict:
    """Train with ``options`` (defaults otherwise), validate; distances or why there are none.
    With ``outlines``, also whether the reproduced path (and the demonstration) crosses the
    obstacle's outline in the validation image."""
    from genlfd.demos import load_demonstrations
    from genlfd.errors import GenlfdError
    from genlfd.pipeline import reproduce, train, validate

    try:
        task_model, summary = train(folder, **options)
        result = validate(folder, task_model)
    except GenlfdError as error:
        return {"d_total": None, "error": f"{type(error).__name__}: {error}"}
    if outlines:
        val = load_demonstrations(folder).validation_set()
        outline = outlines.get(f"demo_{val.indices[0]}.jpg")  # the thesis folders' image names
        if outline is not None:
            try:
                path, _ = reproduce(task_model, image=val.images[0])
                clearance = _clearance(path[:, 1:3], val.camera, outline)
            except GenlfdError:
                clearance = None
            truth = np.asarray(val.paths[0], float)[:, [list(val.columns).index(c) for c in ("x", "y")]]
            own = _clearance(truth, val.camera, outline)
            summary["_crossing"] = {"crosses_obstacle": None if clearance is None else clearance <= 0.0,
                                    "obstacle_clearance": clearance, "demonstration_crosses": own <= 0.0,
                                    "demonstration_clearance": own}
    row = result["rows"][0]
    out = {k: row[k] for k in ("d_total", "d_start", "d_end")}
    out.update(frames=list(task_model.frame_names), leads=len(summary.get("leads", [])), timing=task_model.timing,
               orientation_less=[k for k, v in summary.get("orientation_less", {}).items() if v],
               obstacles=[o["frame"] for o in summary.get("obstacles", [])], **summary.get("_crossing", {}))
    if row.get("not_found"):
        out["error"] = f"FrameNotFound: {row['not_found']}"
    return out


def _mm_pair(fold: dict) -> str:
    def mm(v):
        return "-" if v is None else f"{v * 1000:.1f}"

    return f"{mm(fold.get('obstacle_clearance'))} / {mm(fold.get('demonstration_clearance'))}"


def _mean(folds: list) -> dict:
    done = [f for f in folds if f.get("d_total") is not None]
    out = {k: float(np.mean([f[k] for f in done])) if done else None for k in ("d_total", "d_start", "d_end")}
    out.update(folds=len(folds), failed=len(folds) - len(done))
    return out


def run(args) -> dict:
    from genlfd.demos import load_demonstrations
    from genlfd.report.table import format_table

    start = time.perf_counter()
    root = Path(getattr(args, "data", DATA))
    names = sorted(p.name for p in root.iterdir() if (p / "task.json").is_file()) if root.is_dir() else []
    if getattr(args, "tasks", None):
        names = [n for n in names if n in args.tasks]
    tasks = {}
    with tempfile.TemporaryDirectory(prefix="genlfd-thesis-tasks-") as tmp:
        for name in names:
            folder = root / name
            ds = load_demonstrations(folder)
            outlines = _outlines(name)
            demo6 = _scores(folder, outlines)
            every = demo6.get("leads") or 0
            all_frames = _scores(folder, n_relevant=every) if every > 0 else {"d_total": None}
            entry = {"demo6": demo6, "demo6_all_leads": all_frames, "thesis_d_total": THESIS_D_TOTAL.get(name),
                     "skipped_folds": {str(k): v for k, v in BROKEN.get(name, {}).items()}}
            if not getattr(args, "no_loo", False):
                folds = []
                for held in ds.indices:
                    if held in BROKEN.get(name, {}):
                        continue
                    rest = [i for i in ds.indices if i != held]
                    folds.append(_scores(_fold(folder, Path(tmp) / f"{name}-{held}", rest, held), outlines))
                entry["loo"] = folds
                entry["loo_mean"] = _mean(folds)
                if outlines:
                    entry["obstacle_crossings"] = sum(1 for f in folds if f.get("crosses_obstacle"))
            tasks[name] = entry

    def mm(v):  # metres (the results and the thesis's figures) shown in millimetres, as every table
        return "-" if v is None else f"{v * 1000:.1f}"

    rows = []
    for name, e in tasks.items():
        d6, al, loo = e["demo6"], e["demo6_all_leads"], e.get("loo_mean", {})
        rows.append([name, mm(d6.get("d_total")), mm(d6.get("d_start")), mm(d6.get("d_end")), mm(al.get("d_total")),
                     mm(loo.get("d_total")), f"{loo.get('failed', 0)}/{loo.get('folds', 0)}" if loo else "-",
                     mm(e["thesis_d_total"]), ", ".join(d6.get("frames", [])) or d6.get("error", "")[:60]])
    print("d_total, d_start, d_end in millimetres (x-y); 'all leads' trains with every lead frame; "
          "LOO: leave-one-out over the six demonstrations")
    print(format_table(["task", "demo 6 d_total", "d_start", "d_end", "demo 6 all leads", "LOO mean d_total",
                        "LOO failed", "thesis d_total", "relevant frames (demo 6 model)"], rows))
    for name, e in tasks.items():
        for k, why in e["skipped_folds"].items():
            print(f"{name}: fold {k} left out: {why}")
        for f in [e["demo6"], *e.get("loo", [])]:
            if f.get("error"):
                print(f"{name}: {f['error'][:160]}")
    for name, e in tasks.items():
        if "obstacle_crossings" in e:
            folds = e["loo"]
            print(f"{name}: {e['obstacle_crossings']} of {len(folds)} leave-one-out paths cross the obstacle's outline "
                  f"(folds crossing: {[k + 1 for k, f in enumerate(folds) if f.get('crosses_obstacle')]}; "
                  f"demonstrations crossing it themselves: "
                  f"{[k + 1 for k, f in enumerate(folds) if f.get('demonstration_crosses')]}; "
                  f"obstacles kept out of per fold: {[f.get('obstacles', []) for f in folds]}; clearance of the "
                  f"outline per fold, path / demonstration, mm: {[_mm_pair(f) for f in folds]})")
    return {"tasks": tasks, "wall_time_s": time.perf_counter() - start}
