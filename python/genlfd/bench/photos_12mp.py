"""``genlfd bench photos-12mp``: a 12-megapixel photo task against the same photos pre-scaled.

Data, built in a temporary folder (:func:`genlfd.datasets.photos.make_photo_task`): a thesis task
(default ../shared/data/thesis-tasks/cubeinbox3, 912 x 1216) upscaled to 3072 x 4096 (12 MP,
bicubic, JPEG 95) with its ``z`` and ``gripper`` cells blank, as the original tool wrote photo
tasks; and those 12 MP photos scaled back to 912 x 1216 (INTER_AREA), "the same photos when first
scaled". Figures:

* train: ``genlfd.pipeline.train`` of each folder (loading the images included), each run in its
  own subprocess, the two alternating, ``--repeats`` times; median wall time, the ratio 12 MP /
  pre-scaled, and each run's max RSS (the child's own VmHWM at its end);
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
    """The work of one subprocess (its JSON result goes to stdout)."""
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
    out["max_rss_mb"] = _peak_rss_mb()
    return out


def _peak_rss_mb() -> float:
    """This process's peak resident memory, MB. VmHWM belongs to the process's own address space;
    getrusage's ru_maxrss is not reset by exec on Linux and can report the spawning parent's peak."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _frames_variant(folder: str, variant: str, out_npz: str) -> dict:
    """Training frames and groups of one detection variant, and each group localised in the
    validation image with that variant's keypoints (saved to ``out_npz`` for the parent)."""
    import numpy as np

    from genlfd import _genlfd
    from genlfd.demos import load_demonstrations
    from genlfd.errors import FrameNotFound
    from genlfd.frames_from_images import CandidateFrames, Localiser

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
    # Per group of two or more: its members' mean position in image 0 (world), its fitted lead
    # poses in every image, and its lead pose in the validation image (NaN: not found there),
    # localised as genlfd::TaskModel::locate does (strict ratio, then one looser retry).
    keep = [g for g in range(groups.n_groups) if groups.sizes[g] >= 2]
    centres = np.array([frames.positions[0][groups.members[g]].mean(axis=0) for g in keep]).reshape(-1, 2)
    leads = groups.lead_poses(keep).transpose(1, 0, 2) if keep else np.zeros((0, len(tr), 3))  # (G, M, 3)
    image = ds.validation_set().images[0]
    scene = det.detect(image)
    val = np.full((len(keep), 3), np.nan)
    for k, g in enumerate(keep):
        for ratio, inliers in ((0.6, 1), (0.75, 2)):
            loc = Localiser(groups, [g], ratio=ratio, min_inliers=inliers)
            try:
                found = loc.localise(image, keypoints=scene) if variant == "refined" else \
                    loc.estimate(loc.match(scene), loc._world(scene), scene)
            except FrameNotFound:
                continue
            val[k] = found.poses[0]
            break
    members = [frames.positions[0][groups.members[g]] for g in keep]
    np.savez(out_npz, centres=centres, leads=leads, val=val,
             member_xy=np.concatenate(members) if members else np.zeros((0, 2)),
             member_group=np.concatenate([np.full(len(m), k) for k, m in enumerate(members)]) if members else
             np.zeros(0, int))
    return {"variant": variant, "detect_s": detect_s, "refine_s": refine_s, "moved": int(moved),
            "candidate_frames": int(frames.n_frames), "groups": int(groups.n_groups),
            "keypoints_per_image": float(np.mean([len(k) for k in kps]))}


def _pair(arrays, members_xy, tolerance_m: float = 0.001) -> int:
    """The variant's group on the same object as a group whose members sit at ``members_xy``
    (image 0, world): the one holding most keypoints within ``tolerance_m`` of them; -1 if none."""
    import numpy as np

    if not len(arrays["member_xy"]):
        return -1
    d = np.linalg.norm(members_xy[:, None] - arrays["member_xy"][None], axis=-1)
    near = arrays["member_group"][d.argmin(axis=1)][d.min(axis=1) <= tolerance_m]
    return int(np.bincount(near).argmax()) if len(near) else -1


def _model_frames_via(model, arrays):
    """The 12 MP model's frame poses (P, 3) in the validation image as one variant's groups see
    them: for each model group, the variant's group on the same object carries the model's lead
    pose of training image 0 to the validation image. None if an object is missing."""
    import numpy as np

    from genlfd.pose import Pose2

    groups = model.image.groups
    poses = []
    for f in model.frames:
        if f.kind != "group":
            raise RuntimeError("the bench compares keypoint frames only; this model has a hand frame")
        j = _pair(arrays, groups.frames.positions[0][groups.members[f.group]])
        if j < 0 or not np.all(np.isfinite(arrays["val"][j])):
            return None
        lead0 = Pose2(*groups.lead_poses([f.group])[0, 0])
        moved = Pose2(*arrays["val"][j]) * (Pose2(*arrays["leads"][j][0]).inverse() * lead0)
        poses.append([moved.x, moved.y, moved.theta])
    return np.array(poses)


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
        raise InvalidInput(f"{args.data}: no thesis task there; give one with --data "
                           "(e.g. shared/data/thesis-tasks/cubeinbox3)")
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
        seconds = median_seconds([lambda: sift.detect(working),
                                  lambda: models["12mp"].core.reproduce_image(images["12mp"]),
                                  lambda: models["prescaled"].core.reproduce_image(images["prescaled"])],
                                 max(3, int(args.reproduce_repeats)))
        ms = {n: s * 1e3 for n, s in zip(names, seconds)}

        # Accuracy of the two models on the validation demonstration.
        report = {k: validate(arms[k], models[k]) for k in arms}
        paths = {k: reproduce(models[k], image=images[k])[0] for k in arms}
        between_mm = 1e3 * metrics.d_total(paths["12mp"][:, 1:3], paths["prescaled"][:, 1:3])

        # Working resolution (refined or not) against full-resolution detection, on the 12 MP images.
        variants = ["refined", "working"] + ([] if args.no_full else ["full"])
        frames = {v: _spawn("frames", big, v, tmp / f"{v}.npz") for v in variants}
        arrays = {v: dict(np.load(tmp / f"{v}.npz")) for v in variants}
    reference = "full" if "full" in variants else "refined"
    k = sets["12mp"].camera.metres_per_pixel
    truth = _xy(sets["12mp"])
    via = {v: _model_frames_via(models["12mp"], arrays[v]) for v in variants}
    for v in variants:
        frames[v]["motion_vs_reference_px"] = _motion_difference(arrays[v], arrays[reference], k)
        frames[v]["motion_vs_refined_px"] = _motion_difference(arrays[v], arrays["refined"], k)
        frames[v]["val_found"] = via[v] is not None  # every model object has a group of this variant there
        if via[v] is None:
            frames[v].update(val_d_total_mm=float("nan"), val_frames_vs_reference_px=float("nan"))
            continue
        path = regress(models["12mp"], via[v])
        frames[v]["val_d_total_mm"] = 1e3 * metrics.d_total(path[:, 1:3], truth)
        frames[v]["val_frames_vs_reference_px"] = float("nan") if via[reference] is None else \
            float(np.linalg.norm(via[v][:, :2] - via[reference][:, :2], axis=1).max() / k)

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
                        f"motion vs {reference} px (median / max)", "motion vs refined px",
                        f"val frames vs {reference} px (max)", "val d_total mm", "max RSS MB"],
                       [[v, f["detect_s"], f["refine_s"], f["moved"], f["candidate_frames"], f["groups"],
                         "%.2f / %.2f" % tuple(f["motion_vs_reference_px"]),
                         "%.2f / %.2f" % tuple(f["motion_vs_refined_px"]),
                         "objects not found" if not f["val_found"] else
                         "-" if f["val_frames_vs_reference_px"] != f["val_frames_vs_reference_px"] else
                         f["val_frames_vs_reference_px"],
                         f["val_d_total_mm"] if f["val_found"] else "-", f["max_rss_mb"]] for v, f in frames.items()]))
    print("motion: one point per object carried from training image 1 to the others by each variant's "
          "fitted group poses (objects paired by shared keypoints), full-resolution px; val frames: the "
          "12 MP model's frames in the validation image as each variant's groups place them")
    checks = {f"train 12 MP <= {TRAIN_RATIO} x pre-scaled": ratio <= TRAIN_RATIO,
              f"train max RSS < {MAX_RSS_MB:.0f} MB": rss["12mp"] < MAX_RSS_MB,
              f"reproduce <= {REPRODUCE_RATIO} x SIFT at the working resolution": rep_ratio <= REPRODUCE_RATIO}
    print(format_table(["target", "met"], [[k, "yes" if v else "NO"] for k, v in checks.items()]))
    return _json_safe({"image": f"{w}x{h}", "working_resolution": f"{ww}x{wh}", "repeats": repeats,
            "train_s": train_s, "train_ratio": ratio,
            "train_runs_s": {k: [r["seconds"] for r in v] for k, v in runs.items()},
            "max_rss_mb": rss, "reproduce_ms": ms, "reproduce_ratio": rep_ratio,
            "validation_d_total_m": d, "paths_between_mm": between_mm,
            "detection": frames,
            "reference": reference, "targets": checks, "targets_met": all(checks.values())})


def _json_safe(value):
    """NaN (a figure that does not exist, e.g. an object not found) as null, so the line is JSON."""
    if isinstance(value, float) and value != value:
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def _xy(ds):
    """The validation demonstration's x-y path (T, 2)."""
    import numpy as np

    return np.asarray(ds.validation_set().paths[0], float)[:, [list(ds.columns).index(c) for c in ("x", "y")]]


def _motion_difference(a, b, metres_per_pixel: float) -> tuple:
    """(median, max) over the groups both variants found and over the training images of how far
    apart (full-resolution px) one point lands when carried from image 0 by each variant's fitted
    lead poses. Groups pair up by shared keypoints (:func:`_pair`); the point is the members' mean
    position of ``a``'s group in image 0, so the choice of lead keypoint does not count."""
    import numpy as np

    from genlfd.pose import Pose2

    diffs = []
    for i, c in enumerate(a["centres"]):
        j = _pair(b, a["member_xy"][a["member_group"] == i])
        if j < 0:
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
