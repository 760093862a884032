"""``genlfd experiment sim-camera``: the workcell camera's resolution and textures, by measurement.

For each image size, texture variant and training seed: five training scenes of the pick-and-place
task (scene k from ``default_rng([seed, k])``, with its distractors) give candidate frames (SIFT keypoints
matched across the five images, at their depth) and their groups (tolerance rule), as the image
pipeline finds them. Every candidate frame is assigned to the object under it in all five
renders' segmentation (ground truth, used only to measure). In each test scene (scene j from
``default_rng([seed, 1_000_000 + j])``, as the evaluation draws them) the localiser matches every
group of the cube and the box (strict test-time ratio 0.6, keypoints at their depth); a frame
counts as *found* when it is an inlier of its group's fit and its scene keypoint lies on the same
object in the test render. The same scene is then rendered with a card over a third of each
object's top face (:meth:`Scene.cover`, from a random side) and counted again.

Goal: every object keeps at least 3 found frames in every test scene of every seed, at least 2
when covered; with margin: every one of those minima at least twice its goal. The cheapest
setting (fewest pixels) meeting the goal with margin is the Scene default.
"""

from __future__ import annotations

import math
import time

import numpy as np

DESCRIPTION = "camera resolution x texture variant: keypoint frames found per object, plain and a third covered"

GOAL = {"found": 3, "covered": 2}
MARGIN = 2.0  # "with margin": every minimum at least this many times its goal
TEXTURES = ("sparse", "dense", "blobs", "fine-blobs")
OBJECTS = ("cube", "box")
_TEST_OFFSET = 1_000_000  # test scene j is default_rng([seed, 1_000_000 + j]), as in genlfd.sim.evaluation
_SIDE_OFFSET = 2_000_000  # the covering card's side in test scene j


def add_arguments(parser) -> None:
    parser.add_argument("--seeds", default="0", help="training seeds, comma separated (default 0)")
    parser.add_argument("--train", type=int, default=5, help="training scenes (default 5)")
    parser.add_argument("--test", type=int, default=50, help="test scenes (default 50)")
    parser.add_argument("--sizes", default="640x480,800x600,960x720,1216x912", help="image sizes WxH, comma separated")
    parser.add_argument("--textures", default=",".join(TEXTURES), help="texture variants, comma separated")
    parser.add_argument("--no-distractors", action="store_true", help="scenes without distractors")


def _size(text: str) -> tuple[int, int]:
    from genlfd.errors import InvalidInput

    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise InvalidInput(f"image size must look like 640x480, got {text!r}") from None
    return w, h


def scene_poses(task, rng, distractors: bool) -> dict:
    """One scene's poses: the task's, plus distractors unless the task's sampler already drew them."""
    from genlfd.sim.distractors import DISTRACTORS, sample_distractors

    poses = task.sample(rng)
    if not distractors:
        return {k: v for k, v in poses.items() if k not in DISTRACTORS}
    if not any(k in DISTRACTORS for k in poses):
        poses.update(sample_distractors(rng, poses, pick=task.pick, place=task.place))
    return poses


def _look(scene):
    obs, seg = scene.observe(segmentation=True)
    return np.ascontiguousarray(obs.rgb[:, :, ::-1]), obs.depth, seg


def _under(seg: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """Segmentation id at each (column, row) pixel, nearest pixel."""
    px = np.rint(np.asarray(pixels, float).reshape(-1, 2)).astype(int)
    u = np.clip(px[:, 0], 0, seg.shape[1] - 1)
    v = np.clip(px[:, 1], 0, seg.shape[0] - 1)
    return seg[v, u]


def _train(scene, task, seed: int, n_train: int, distractors: bool):
    from genlfd.frames_from_images import CandidateFrames

    looks = []
    for k in range(n_train):
        scene.place(scene_poses(task, np.random.default_rng([seed, k]), distractors))
        scene.step(5)
        looks.append(_look(scene))
    cam = scene.camera
    frames = CandidateFrames.from_images([b for b, _, _ in looks], cam, "sift")
    for m, (_, depth, _) in enumerate(looks):  # as genlfd.frame_choice.image_candidates: keypoints at their depth
        kf = cam.keypoint_frames(frames.pixels[m], frames.keypoint_angles_deg[m], depth_image=depth)
        frames.positions[m], frames.angles[m] = kf[:, :2], kf[:, 3]
    groups = frames.group("tolerance")
    on = {name: np.all([_under(seg, frames.pixels[m]) == scene.objects[name] for m, (_, _, seg) in enumerate(looks)],
                       axis=0) for name in OBJECTS}
    return frames, groups, on


class _Counter:
    """Matches the scene once against every object group, then fits each group on its own (a group
    not found must not hide the others, as one Localiser over all of them would)."""

    def __init__(self, groups, object_groups: dict):
        from genlfd.frames_from_images import Localiser

        ids = sorted(g for gs in object_groups.values() for g in gs)
        self.all = Localiser(groups, ids)
        used = self.all.used_members
        self.single = {g: Localiser(groups, [g]) for g in ids}
        self.rows = {g: np.flatnonzero(used[:, 1] == g) for g in ids}
        self.object_groups = object_groups

    def count(self, scene, bgr, depth, seg) -> dict:
        from genlfd.errors import FrameNotFound

        kps = self.all.detect(bgr)
        if len(kps) == 0:
            return {name: (0, 0) for name in self.object_groups}
        kf = scene.camera.keypoint_frames(np.asarray(kps.pixels), np.asarray(kps.angles_deg), depth_image=depth)
        world = np.ascontiguousarray(kf[:, [0, 1, 3]])
        matches = self.all.match(kps)
        pixels = np.asarray(kps.pixels).reshape(-1, 2)
        out = {}
        for name, gs in self.object_groups.items():
            found = wrong = 0
            for g in gs:
                try:
                    res = self.single[g].estimate(matches[self.rows[g]], world)
                except FrameNotFound:
                    continue
                hit = _under(seg, pixels[np.asarray(res.scene_keypoints[0], int)]) == scene.objects[name]
                found += int(hit.sum())
                wrong += int((~hit).sum())
            out[name] = (found, wrong)
        return out


def measure(size, textures: str, seeds=(0,), n_train: int = 5, n_test: int = 50, distractors: bool = True,
            fraction: float = 1.0 / 3.0) -> dict:
    """Found frames per object for one camera setting over training seeds (see the module
    docstring); JSON-able dict."""
    from genlfd.sim.scene import Scene
    from genlfd.sim.tasks import get_task

    task = get_task("pick-and-place")
    found = {n: [] for n in OBJECTS}
    covered = {n: [] for n in OBJECTS}
    train = {n: [] for n in OBJECTS}
    n_groups = {n: [] for n in OBJECTS}
    wrong = render_s = detect_s = 0.0
    keypoints = []
    with Scene(image_size=size, textures=textures) as scene:
        for seed in seeds:
            frames, groups, on = _train(scene, task, seed, n_train, distractors)
            object_groups = {n: [g for g in range(groups.n_groups) if on[n][groups.leads[g]]] for n in OBJECTS}
            for n in OBJECTS:
                train[n].append(int(on[n].sum()))
                n_groups[n].append(len(object_groups[n]))
            keypoints.append(int(frames.keypoints_per_image[0]))
            counter = _Counter(groups, object_groups)
            r, d, w = _test(scene, task, counter, seed, n_test, distractors, fraction, found, covered)
            render_s, detect_s, wrong = render_s + r, detect_s + d, wrong + w
    n_runs = n_test * len(seeds)
    row = {"size": f"{size[0]}x{size[1]}", "textures": textures, "render_ms": 1e3 * render_s / n_runs,
           "count_ms": 1e3 * detect_s / n_runs, "keypoints_train": keypoints, "wrong_matches": int(wrong)}
    for n in OBJECTS:
        f, c = np.array(found[n]), np.array(covered[n])
        row[n] = {"train_frames": train[n], "groups": n_groups[n],
                  "found_min": int(f.min()), "found_p10": float(np.percentile(f, 10)), "found_median": float(np.median(f)),
                  "covered_min": int(c.min()), "covered_p10": float(np.percentile(c, 10)),
                  "covered_median": float(np.median(c)),
                  "scenes_below_goal": int(np.sum((f < GOAL["found"]) | (c < GOAL["covered"])))}
    row["goal_met"] = all(row[n]["scenes_below_goal"] == 0 for n in OBJECTS)
    row["margin_met"] = all(row[n]["found_min"] >= MARGIN * GOAL["found"] and
                            row[n]["covered_min"] >= MARGIN * GOAL["covered"] for n in OBJECTS)
    return row


def _test(scene, task, counter, seed, n_test, distractors, fraction, found, covered):
    """Count the found frames in ``n_test`` new scenes, plain and covered (appending to ``found`` and
    ``covered``); returns the render and counting seconds and the wrong matches."""
    wrong = render_s = detect_s = 0.0
    for j in range(n_test):
        scene.place(scene_poses(task, np.random.default_rng([seed, _TEST_OFFSET + j]), distractors))
        scene.step(5)
        start = time.perf_counter()
        scene.observe()
        render_s += time.perf_counter() - start
        look = _look(scene)
        start = time.perf_counter()
        counts = counter.count(scene, *look)
        detect_s += time.perf_counter() - start
        sides = np.random.default_rng([seed, _SIDE_OFFSET + j]).uniform(-math.pi, math.pi, len(OBJECTS))
        for name, side in zip(OBJECTS, sides):
            scene.cover(name, fraction, float(side))
        hidden = counter.count(scene, *_look(scene))
        for n in OBJECTS:
            found[n].append(counts[n][0])
            covered[n].append(hidden[n][0])
            wrong += counts[n][1] + hidden[n][1]
    return render_s, detect_s, wrong


def run(args) -> dict:
    from genlfd.report.table import format_table
    from genlfd.sim.scene import DEFAULT_IMAGE_SIZE, DEFAULT_TEXTURES

    sizes = [_size(s) for s in str(args.sizes).split(",") if s]
    variants = [t.strip() for t in str(args.textures).split(",") if t.strip()]
    seeds = [int(v) for v in str(args.seeds).split(",") if v.strip()]
    distractors = not getattr(args, "no_distractors", False)
    start = time.perf_counter()
    rows = []
    for size in sizes:
        for t in variants:
            rows.append(measure(size, t, seeds, int(args.train), int(args.test), distractors))
            print(f"  measured {rows[-1]['size']} {t}: {time.perf_counter() - start:.0f} s", flush=True)
    print(f"genlfd experiment sim-camera: pick-and-place, training seeds {seeds}, {args.train} training + {args.test} "
          f"test scenes each, {'with' if distractors else 'without'} distractors; frames found per object in a test "
          "scene (min / 10th percentile / median over all seeds' test scenes), plain and with a third of its top "
          "face covered; train: candidate frames on the object per seed")
    cols = ["size", "textures", "render_ms", "count_ms"]
    for n in OBJECTS:
        cols += [f"{n} train", f"{n} found", f"{n} covered"]
    cols += ["wrong", "goal met"]
    table = []
    for r in rows:
        line = [r["size"], r["textures"], r["render_ms"], r["count_ms"]]
        for n in OBJECTS:
            o = r[n]
            line += [",".join(str(v) for v in o["train_frames"]),
                     f"{o['found_min']} / {o['found_p10']:g} / {o['found_median']:g}",
                     f"{o['covered_min']} / {o['covered_p10']:g} / {o['covered_median']:g}"]
        line += [r["wrong_matches"], ("with margin" if r["margin_met"] else "yes") if r["goal_met"] else "NO"]
        table.append(line)
    print(format_table(cols, table))
    cheapest = _cheapest(rows, "goal_met")
    chosen = _cheapest(rows, "margin_met")
    default = f"{DEFAULT_IMAGE_SIZE[0]}x{DEFAULT_IMAGE_SIZE[1]} {DEFAULT_TEXTURES}"
    label = lambda r: f"{r['size']} {r['textures']}" if r else "none"
    print(f"goal: >= {GOAL['found']} frames found per object in every scene, >= {GOAL['covered']} a third covered "
          f"(with margin: minima >= {MARGIN:g} x goal); cheapest meeting it: {label(cheapest)}; with margin: "
          f"{label(chosen)}; Scene default: {default}; {time.perf_counter() - start:.0f} s")
    pick = lambda r: None if r is None else {"size": r["size"], "textures": r["textures"]}
    return {"goal": GOAL, "margin": MARGIN, "rows": rows, "cheapest": pick(cheapest), "chosen": pick(chosen),
            "scene_default": default,
            "seeds": seeds, "train": int(args.train), "test": int(args.test), "distractors": distractors}


def _cheapest(rows, key: str):
    """The row meeting ``key`` with the fewest pixels (cost grows with them: render and keypoints);
    measured times break ties."""
    met = [r for r in rows if r[key]]
    if not met:
        return None
    return min(met, key=lambda r: (int(np.prod(_size(r["size"]))), r["render_ms"] + r["count_ms"]))
