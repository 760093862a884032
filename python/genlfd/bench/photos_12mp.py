"""``genlfd bench photos-12mp``: a 12-megapixel photo task against the same photos pre-scaled.

Data, built in a temporary folder (:func:`genlfd.datasets.photos.make_photo_task`): a thesis task
(default ../shared/data/thesis-tasks/cubeinbox3, 912 x 1216) upscaled to 3072 x 4096 (12 MP,
bicubic, JPEG 95) with its ``z`` and ``gripper`` cells blank, as the original tool wrote photo
tasks; and those 12 MP photos scaled back to 912 x 1216 (INTER_AREA), "the same photos when first
scaled". Figures:

* train: ``genlfd.pipeline.train`` of each folder (loading the images included), each run in its
  own subprocess, the two alternating, ``--repeats`` times; median wall time, the ratio 12 MP /
  pre-scaled, and each run's max RSS (``getrusage(RUSAGE_SELF)`` in the child at its end);
* reproduce: ``genlfd::TaskModel::reproduce(image)`` of the 12 MP model on the decoded 12 MP
  validation image, against bare SIFT (the core's detector) on that image reduced to the working
  resolution, and the pre-scaled model on the pre-scaled image; medians in alternation, one thread;
* accuracy: validation d_total of both models and the distance between their two paths; then,
  on the 12 MP images, the working resolution with and without the full-resolution refinement
  against detection at full resolution (the 3 GB way, once, in its own subprocess): how far each
  object's motion from the first training image to every other image (and to the validation
  image, localised) differs, in full-resolution pixels, and the validation d_total of the 12 MP
  model with its frames localised from each variant's keypoints.

An upscaled photo holds no more detail than its source, so full-resolution detection cannot be
better here than the source's resolution allows: these figures bound the cost of the working
resolution on such images; a real phone photo's extra detail is not measured.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DESCRIPTION = "12 MP photo task: train/reproduce time, memory and accuracy against the same photos at 1216 x 912"
DATA = Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "thesis-tasks" / "cubeinbox3"
TRAIN_RATIO = 1.5      # 12 MP training <= 1.5 x the pre-scaled photos'
MAX_RSS_MB = 1024.0    # ... in under 1 GB
REPRODUCE_RATIO = 1.5  # reproduce <= 1.5 x bare SIFT at the working resolution


def add_arguments(parser) -> None:
    parser.add_argument("--repeats", type=int, default=3, help="training runs per folder (median; at least 1)")
    parser.add_argument("--reproduce-repeats", type=int, default=7, help="timed reproductions (median)")
    parser.add_argument("--data", type=Path, default=DATA, help="thesis task folder (default: cubeinbox3)")
    parser.add_argument("--no-full", action="store_true",
                        help="leave out full-resolution detection (about 3 GB and a minute)")


def _child_main(mode: str, *args: str) -> dict:
    """The work of one subprocess; prints its JSON result as the last line."""
    import resource

    from genlfd import _genlfd

    _genlfd.vision.set_num_threads(1)
    out: dict = {}
    if mode == "train":
        from genlfd.pipeline import train

        folder, model_path = args
        start = time.perf_counter()
        model, summary = train(folder, seed=0)
        model.save(model_path)
        out = {"seconds": time.perf_counter() - start, "groups": summary.get("groups"),
               "candidate_frames": summary.get("candidate_frames")}
    elif mode == "frames":
        out = _frames_variant(*args)
    out["max_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return out


def _frames_variant(folder: str, variant: str, model_path: str, out_npz: str) -> dict:
    """Training frames, groups and the validation localisation of one detection variant."""
    import numpy as np

    from genlfd import _genlfd
    from genlfd.demos import load_demonstrations
    from genlfd.frames_from_images import CandidateFrames
    from genlfd.pipeline import regress
    from genlfd.task_model import TaskModel
    from genlfd import metrics

    V = _genlfd.vision
    det = V.KeypointDetector("sift", max_working_side=0) if variant == "full" else V.KeypointDetector("sift")
    ds = load_demonstrations(folder)
    tr = ds.training_set()
    start = time.perf_counter()
    kps = [det.detect(a) for a in tr.images]
    detect_s = time.perf_counter() - start
    cpp = V.find_candidate_frames(kps)
    refine_s, moved = 0.0, 0
    if variant == "refined":
        start = time.perf_counter()
        cpp, moved = V.refine_candidate_frames(cpp, kps, list(tr.images), det)
        refine_s = time.perf_counter() - start
    frames = CandidateFrames(cpp, tr.camera, "sift", 0, None)
    groups = frames.group()
    # Per group of two or more: its members' mean position in image 0 (world) and its fitted lead
    # poses in every image; the parent carries one point with each variant's poses.
    keep = [g for g in range(groups.n_groups) if groups.sizes[g] >= 2]
    centres = np.array([frames.positions[0][groups.members[g]].mean(axis=0) for g in keep]).reshape(-1, 2)
    leads = groups.lead_poses(keep).transpose(1, 0, 2) if keep else np.zeros((0, len(tr), 3))  # (G, M, 3)
    # The validation image: the 12 MP model's relevant groups localised with this variant's keypoints.
    model = TaskModel.load(model_path)
    val = ds.validation_set()
    image = val.images[0]
    scene = det.detect(image)
    loc = model.localiser()
    if variant == "refined":
        loc_result = loc.localise(image, keypoints=scene)
    else:
        loc_result = loc.estimate(loc.match(scene), loc._world(scene), scene)
    cols = [list(val.columns).index(c) for c in ("t", "x", "y")]
    truth = np.asarray(val.paths[0], float)[:, cols]
    poses = _model_poses(model, loc_result)
    path = regress(model, poses)
    np.savez(out_npz, centres=centres, leads=leads, val_pixels=np.asarray(loc_result.pixels), path=path)
    return {"variant": variant, "detect_s": detect_s, "refine_s": refine_s, "moved": int(moved),
            "candidate_frames": int(frames.n_frames), "groups": int(groups.n_groups),
            "keypoints_per_image": float(np.mean([len(k) for k in kps])),
            "val_d_total": float(metrics.d_total(path[:, 1:3], truth[:, 1:3]))}


def _model_poses(model, loc):
    """The model's frame poses (P, 3) in model order from a localisation of its relevant groups."""
    import numpy as np

    order = {int(g): k for k, g in enumerate(loc.groups)}
    if any(f.kind != "group" for f in model.frames):
        raise RuntimeError("the bench compares keypoint frames only; this model has a hand frame")
    return np.array([loc.poses[order[int(f.group)]] for f in model.frames])


def _spawn(mode: str, *args) -> dict:
    code = "import sys, json; from genlfd.bench.photos_12mp import _child_main; " \
           "print(json.dumps(_child_main(*sys.argv[1:])))"
    run = subprocess.run([sys.executable, "-c", code, mode, *map(str, args)], capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError(f"bench child {mode} {args} failed:\n{run.stderr[-3000:]}")
    return json.loads(run.stdout.strip().splitlines()[-1])


def run(args) -> dict:
    import cv2
    import numpy as np

    from genlfd import _genlfd, metrics
    from genlfd.bench._timing import median_seconds
    from genlfd.datasets.photos import PHONE_12MP, make_photo_task
    from genlfd.demos import load_demonstrations
    from genlfd.errors import InvalidInput
    from genlfd.pipeline import regress, reproduce, validate
    from genlfd.report.table import format_table
    from genlfd.task_model import TaskModel

    V = _genlfd.vision
    if not (Path(args.data) / "task.json").is_file():
        raise InvalidInput(f"{args.data}: no thesis task there; give one with --data (e.g. shared/data/thesis-tasks/cubeinbox3)")
    repeats = max(1, int(args.repeats))
    with tempfile.TemporaryDirectory(prefix="genlfd-bench-photos-") as tmp:
        tmp = Path(tmp)
        big = make_photo_task(args.data, tmp / "12mp", PHONE_12MP)
        small = make_photo_task(big, tmp / "prescaled", (912, 1216), blank=(), interpolation=cv2.INTER_AREA)
        arms = {"12mp": big, "prescaled": small}
        runs: dict = {k: [] for k in arms}
        for _ in range(repeats):  # alternating, so a load change on the machine hits both alike
            for name, folder in arms.items():
                runs[name].append(_spawn("train", folder, tmp / f"{name}.model"))
        train_s = {k: float(np.median([r["seconds"] for r in v])) for k, v in runs.items()}
        rss = {k: float(max(r["max_rss_mb"] for r in v)) for k, v in runs.items()}

        # Reproduction from a decoded image, one thread.
        V.set_num_threads(1)
        models = {k: TaskModel.load(tmp / f"{k}.model") for k in arms}
        sets = {k: load_demonstrations(f) for k, f in arms.items()}
        images = {k: ds.validation_set().images[0] for k, ds in sets.items()}
        h, w = images["12mp"].shape[:2]
        ww, wh = V.working_resolution(w, h)
        working = cv2.resize(images["12mp"], (ww, wh), interpolation=cv2.INTER_AREA)
        sift = V.KeypointDetector("sift", 0)
        names = ["sift_working_ms", "reproduce_12mp_ms", "reproduce_prescaled_ms"]
        seconds = median_seconds([lambda: sift.detect(working), lambda: models["12mp"].core.reproduce_image(images["12mp"]),
                                  lambda: models["prescaled"].core.reproduce_image(images["prescaled"])],
                                 max(3, int(args.reproduce_repeats)))
        ms = {n: s * 1e3 for n, s in zip(names, seconds)}

        # Accuracy of the two models on the validation demonstration.
        report = {k: validate(arms[k], models[k]) for k in arms}
        paths = {k: reproduce(models[k], image=images[k])[0] for k in arms}
        between_mm = 1e3 * metrics.d_total(paths["12mp"][:, 1:3], paths["prescaled"][:, 1:3])

        # Working resolution (refined or not) against full-resolution detection, on the 12 MP images.
        variants = ["refined", "working"] + ([] if args.no_full else ["full"])
        frames = {v: _spawn("frames", big, v, tmp / "12mp.model", tmp / f"{v}.npz") for v in variants}
        arrays = {v: np.load(tmp / f"{v}.npz") for v in variants}
        reference = "full" if "full" in variants else "refined"
        motion_px, val_px = {}, {}
        for v in variants:
            motion_px[v] = _motion_difference(arrays[v], arrays[reference], sets["12mp"].camera.metres_per_pixel)
            val_px[v] = float(np.abs(arrays[v]["val_pixels"] - arrays[reference]["val_pixels"]).max()) \
                if arrays[v]["val_pixels"].shape == arrays[reference]["val_pixels"].shape else float("nan")
        path_vs_ref = {v: 1e3 * metrics.d_total(arrays[v]["path"][:, 1:3], arrays[reference]["path"][:, 1:3])
                       for v in variants}

    ratio = train_s["12mp"] / train_s["prescaled"]
    rep_ratio = ms["reproduce_12mp_ms"] / ms["sift_working_ms"]
    d = {k: report[k]["mean"]["d_total"] for k in arms}
    print(f"genlfd bench photos-12mp: {Path(args.data).name} upscaled to {w}x{h} (z, gripper blank) against the "
          f"same photos pre-scaled to 912x1216; working resolution {ww}x{wh}; train: median of {repeats} runs per "
          f"folder, each in its own process, alternating")
    print(format_table(["figure", "12 MP", "pre-scaled", "ratio"], [
        ["train s (median)", train_s["12mp"], train_s["prescaled"], ratio],
        ["train max RSS MB", rss["12mp"], rss["prescaled"], rss["12mp"] / rss["prescaled"]],
        ["reproduce ms (median, 1 thread)", ms["reproduce_12mp_ms"], ms["reproduce_prescaled_ms"],
         ms["reproduce_12mp_ms"] / ms["reproduce_prescaled_ms"]],
        ["validation d_total mm", 1e3 * d["12mp"], 1e3 * d["prescaled"], d["12mp"] / d["prescaled"]]]))
    print(f"bare SIFT at the working resolution {ms['sift_working_ms']:.0f} ms; 12 MP reproduce / SIFT = "
          f"{rep_ratio:.2f}; the two models' validation paths differ by {between_mm:.2f} mm (mean, x-y)")
    print(format_table(["12 MP detection", "detect s (5 img)", "refine s", "moved", "frames", "groups",
                        f"motion vs {reference} px (median / max)", f"val leads vs {reference} px",
                        f"val path vs {reference} mm", "val d_total mm", "max RSS MB"],
                       [[v, frames[v]["detect_s"], frames[v]["refine_s"], frames[v]["moved"],
                         frames[v]["candidate_frames"], frames[v]["groups"],
                         f"{motion_px[v][0]:.2f} / {motion_px[v][1]:.2f}", val_px[v], path_vs_ref[v],
                         1e3 * frames[v]["val_d_total"], frames[v]["max_rss_mb"]] for v in variants]))
    checks = {f"train 12 MP <= {TRAIN_RATIO} x pre-scaled": ratio <= TRAIN_RATIO,
              f"train max RSS < {MAX_RSS_MB:.0f} MB": rss["12mp"] < MAX_RSS_MB,
              f"reproduce <= {REPRODUCE_RATIO} x SIFT at the working resolution": rep_ratio <= REPRODUCE_RATIO}
    print(format_table(["target", "met"], [[k, "yes" if v else "NO"] for k, v in checks.items()]))
    return {"image": f"{w}x{h}", "working_resolution": f"{ww}x{wh}", "repeats": repeats,
            "train_s": train_s, "train_ratio": ratio, "train_runs_s": {k: [r["seconds"] for r in v] for k, v in runs.items()},
            "max_rss_mb": rss, "reproduce_ms": ms, "reproduce_ratio": rep_ratio,
            "validation_d_total_m": d, "paths_between_mm": between_mm,
            "detection": {v: dict(frames[v], motion_vs_reference_px=motion_px[v], val_leads_vs_reference_px=val_px[v],
                                  val_path_vs_reference_mm=path_vs_ref[v]) for v in variants},
            "reference": reference, "targets": checks, "targets_met": all(checks.values())}


def _motion_difference(a, b, metres_per_pixel: float) -> tuple:
    """(median, max) over the groups both variants found and over the training images of how far
    apart (full-resolution px) one point lands when carried from image 0 by each variant's fitted
    lead poses. Groups pair up by their members' mean position in image 0 (within 3 mm); the point
    is that mean position of ``a``'s group, so the choice of lead keypoint does not count."""
    import numpy as np

    from genlfd.pose import Pose2

    diffs = []
    for i, c in enumerate(a["centres"]):
        if not len(b["centres"]):
            break
        j = int(np.argmin(np.linalg.norm(b["centres"] - c, axis=1)))
        if np.linalg.norm(b["centres"][j] - c) > 0.003:
            continue
        carried = []
        for leads in (a["leads"][i], b["leads"][j]):
            local = Pose2(*leads[0]).inverse().transform(c.reshape(1, 2))
            carried.append(np.array([Pose2(*p).transform(local)[0] for p in leads]))
        diffs.append(np.linalg.norm(carried[0] - carried[1], axis=1)[1:] / metres_per_pixel)
    if not diffs:
        return (float("nan"), float("nan"))
    d = np.concatenate(diffs)
    return (float(np.median(d)), float(d.max()))
