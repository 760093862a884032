"""``genlfd bench vision``: image task parameters, train side and localisation.

Data: the five training images of ../shared/data/thesis-tasks/cubeinbox3 (912 x 1216) and its
sixth image as the new scene; without the shared data, generated scenes of the same size.
Rows: bare OpenCV SIFT detect + describe on the new image (``sift_ms``, the floor localisation
cannot beat; timed in alternation with the detector and the localisation so that load changes on
a shared machine hit them alike), genlfd's detector (1 px pre-blur, SIFT, angle refinement), matching the five images,
grouping by both rules, the whole train side (detect five images + match + world poses + group),
and localisation of every lead in the new image (detect + match to the stored descriptors +
rigid fits). The same for ORB and for SIFT on half-resolution images. Each figure is the median of
``--repeats`` runs after one warm-up run, all in this one process.

The simulated workcell at its default camera size: an image task model trained by the ordinary
pipeline (:func:`genlfd.pipeline.train`, ``frames="image"``) on five scripted demonstrations, and a
new scene's image. ``sim_sift_ms`` is bare SIFT on that image, ``sim_localise_ms`` the model's
whole localisation of its relevant groups there (``genlfd::TaskModel::locate``: detect, place
the keypoints at their depth, match, fit), timed in alternation.

Threads: OpenCV parallelises SIFT inside; ``--threads`` sets its pool (0 = OpenCV's default, all
cores). The bare SIFT floor is measured with the same setting.
"""

from __future__ import annotations

from pathlib import Path

from genlfd.bench._timing import interleaved_ms, median_ms

DESCRIPTION = "keypoints, matching, grouping and localisation timings (912 x 1216 images)"

TARGETS = {"train_side_ms": 1500.0, "localise_ms": 200.0, "localise_orb_ms": 60.0}
SIM_RATIO = 1.3  # sim_localise_ms <= 1.3 x sim_sift_ms
DATA = Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "thesis-tasks" / "cubeinbox3"


def add_arguments(parser) -> None:
    parser.add_argument("--repeats", type=int, default=7, help="timed runs per figure (median; at least 5)")
    parser.add_argument("--threads", type=int, default=0, help="OpenCV threads (0 = OpenCV's default)")
    parser.add_argument("--data", type=Path, default=DATA, help="thesis task folder (default: cubeinbox3)")
    parser.add_argument("--no-sim", action="store_true", help="leave out the simulated workcell's rows")


def _load(folder: Path):
    from genlfd.demos import load_demonstrations

    if (folder / "task.json").is_file():
        ds = load_demonstrations(folder)
        train = ds.training_set()
        return list(train.images), ds.images[ds.position_of(ds.validation[0])], ds.camera, f"thesis {ds.name}"
    from genlfd.datasets.scenes import make_scenes

    s = make_scenes(n_images=6, n_objects=3, width=912, height=1216, seed=0, object_size=(180, 300),
                    metres_per_pixel=0.00036)
    return s.images[:5], s.images[5], s.camera, "generated scenes"


def _half(images, new, camera):
    import cv2

    from genlfd.camera import Camera

    small = [cv2.resize(im, (im.shape[1] // 2, im.shape[0] // 2), interpolation=cv2.INTER_AREA) for im in images]
    new_small = cv2.resize(new, (new.shape[1] // 2, new.shape[0] // 2), interpolation=cv2.INTER_AREA)
    cam = Camera.from_intrinsics_pose(camera.fx / 2, camera.fy / 2, (camera.cx + 0.5) / 2 - 0.5,
                                      (camera.cy + 0.5) / 2 - 0.5, camera.width // 2, camera.height // 2,
                                      camera.rotation, camera.position, camera.plane_z)
    return small, new_small, cam


def _localiser_for_all_leads(groups, new):
    """A Localiser for every group found in ``new`` (a group hidden there is left out, reported)."""
    from genlfd.errors import FrameNotFound
    from genlfd.frames_from_images import Localiser

    keep = []
    probe = Localiser(groups)
    kps = probe.detect(new)
    for g in range(groups.n_groups):
        try:
            Localiser(groups, [g]).localise(new, keypoints=kps)
            keep.append(g)
        except FrameNotFound:
            pass
    return Localiser(groups, keep), groups.n_groups - len(keep)


def _pipeline(label, images, new, camera, detector, repeats, bare):
    from genlfd import _genlfd
    from genlfd.frames_from_images import CandidateFrames

    vision = _genlfd.vision
    det = vision.KeypointDetector(detector)
    kps = [det.detect(im) for im in images]
    frames = CandidateFrames.from_images(images, camera, detector, keypoints=kps)
    groups = frames.group()
    loc, hidden = _localiser_for_all_leads(groups, new)
    rows = interleaved_ms({"sift_ms": lambda: bare.detect(new), "detect_ms": lambda: det.detect(new),
                            "localise_ms": lambda: loc.localise(new)}, repeats)
    rows.update({
        "match_ms": median_ms(lambda: vision.find_candidate_frames(kps), repeats),
        "group_ms": median_ms(lambda: frames.group(), repeats),
        "group_thesis_ms": median_ms(lambda: frames.group("thesis"), repeats),
        "train_side_ms": median_ms(lambda: CandidateFrames.from_images(images, camera, detector).group(), repeats),
    })
    info = {"keypoints": len(kps[0]), "frames": frames.n_frames, "groups": groups.n_groups,
            "localised": len(loc.group_ids), "hidden": hidden}
    return label, rows, info


def _sim_model(seed: int = 0):
    """An image task model trained on five scripted demonstrations, and the first new scene whose
    image it localises: (task_model, bgr, depth, size)."""
    import tempfile

    import numpy as np

    from genlfd.errors import FrameNotFound
    from genlfd.pipeline import train
    from genlfd.sim.scene import Scene
    from genlfd.sim.tasks import get_task
    from genlfd.sim.teacher import record_demonstrations

    task = get_task("pick-and-place")
    with tempfile.TemporaryDirectory(prefix="genlfd-bench-sim-") as tmp, Scene() as scene:
        record_demonstrations(task, Path(tmp) / "demos", 5, seed, scene=scene)
        task_model, _ = train(Path(tmp) / "demos", seed=seed)  # what genlfd train would learn
        for j in range(10):  # scene j of the evaluation's draw (genlfd.sim.evaluation)
            scene.place(task.sample(np.random.default_rng([seed, 1_000_000 + j])))
            scene.step(5)
            obs = scene.observe()
            bgr = np.ascontiguousarray(obs.rgb[:, :, ::-1])
            try:
                task_model.core.locate(bgr, obs.depth)
            except FrameNotFound:
                continue
            return task_model, bgr, obs.depth, (scene.width, scene.height)
    raise FrameNotFound("bench vision: the simulated model found its objects in none of 10 new scenes")


def _sim_rows(repeats: int, bare) -> dict:
    task_model, bgr, depth, (w, h) = _sim_model()
    core = task_model.core
    rows = interleaved_ms({"sim_sift_ms": lambda: bare.detect(bgr),
                           "sim_localise_ms": lambda: core.locate(bgr, depth)}, repeats)
    rows["sim_size"] = f"{w}x{h}"
    rows["sim_groups"] = len(task_model.relevant_groups)
    return rows


def run(args) -> dict:
    from genlfd import _genlfd
    from genlfd.report.table import format_table

    repeats = max(5, int(args.repeats))
    _genlfd.vision.set_num_threads(int(args.threads))
    threads = _genlfd.vision.get_num_threads()
    images, new, camera, source = _load(Path(args.data))
    h, w = images[0].shape[:2]
    bare = _genlfd.vision.KeypointDetector("sift", 0, refine_angles=False, blur_sigma=0.0)
    half_images, half_new, half_cam = _half(images, new, camera)
    results = [_pipeline(f"sift {w}x{h}", images, new, camera, "sift", repeats, bare),
               _pipeline(f"orb {w}x{h}", images, new, camera, "orb", repeats, bare),
               _pipeline(f"sift {w // 2}x{h // 2}", half_images, half_new, half_cam, "sift", repeats, bare)]
    sift_ms, half_bare_ms = results[0][1]["sift_ms"], results[2][1]["sift_ms"]
    print(f"genlfd bench vision: {source}, 5 training images + 1 new scene of {w}x{h} px, "
          f"OpenCV threads {threads}, median of {repeats} runs after a warm-up")
    print("sift_ms: bare OpenCV SIFT detect+describe on that pipeline's new image (full or half size), timed "
          "in alternation with detect_ms and localise_ms")
    cols = ["pipeline", "sift_ms", "detect_ms", "match_ms", "group_ms", "group_thesis_ms", "train_side_ms",
            "localise_ms", "localise/sift", "keypoints", "frames", "groups", "localised"]
    table = []
    for label, r, info in results:
        table.append([label, r["sift_ms"], r["detect_ms"], r["match_ms"], r["group_ms"], r["group_thesis_ms"],
                      r["train_side_ms"], r["localise_ms"], r["localise_ms"] / r["sift_ms"], info["keypoints"],
                      info["frames"], info["groups"], info["localised"]])
    print(format_table(cols, table))
    full, orb, half = (r for _, r, _ in results)
    out = {
        "train_side_ms": full["train_side_ms"], "localise_ms": full["localise_ms"], "sift_ms": sift_ms,
        "localise_orb_ms": orb["localise_ms"], "train_side_orb_ms": orb["train_side_ms"],
        "train_side_half_ms": half["train_side_ms"], "localise_half_ms": half["localise_ms"],
        "sift_half_ms": half_bare_ms, "detect_ms": full["detect_ms"], "match_ms": full["match_ms"],
        "group_ms": full["group_ms"], "group_thesis_ms": full["group_thesis_ms"], "threads": threads,
        "repeats": repeats, "source": source,
    }
    checks = {
        "train_side_ms <= 1500": out["train_side_ms"] <= TARGETS["train_side_ms"],
        "localise_ms <= 1.3 x sift_ms": out["localise_ms"] <= 1.3 * sift_ms,
        "localise_ms <= 200": out["localise_ms"] <= TARGETS["localise_ms"],
        "localise_orb_ms <= 60": out["localise_orb_ms"] <= TARGETS["localise_orb_ms"],
    }
    if not getattr(args, "no_sim", False):
        sim = _sim_rows(repeats, bare)
        ratio = sim["sim_localise_ms"] / sim["sim_sift_ms"]
        print(f"simulated workcell, {sim['sim_size']} image, {sim['sim_groups']} relevant groups: "
              "bare SIFT and the trained image model's localisation (with depth), in alternation")
        print(format_table(["sim_sift_ms", "sim_localise_ms", "sim_localise/sift"],
                           [[sim["sim_sift_ms"], sim["sim_localise_ms"], ratio]]))
        out.update(sim_sift_ms=sim["sim_sift_ms"], sim_localise_ms=sim["sim_localise_ms"], sim_size=sim["sim_size"])
        checks[f"sim_localise_ms <= {SIM_RATIO} x sim_sift_ms"] = sim["sim_localise_ms"] <= SIM_RATIO * sim["sim_sift_ms"]
    print(format_table(["target", "met"], [[k, "yes" if v else "NO"] for k, v in checks.items()]))
    out["targets_met"] = all(checks.values())
    return out
