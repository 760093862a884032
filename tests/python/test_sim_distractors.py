"""Distractors and the occluding card: placement clear of the task, rendering, coverage, no contact."""

from __future__ import annotations

import math

import numpy as np
import pytest

from genlfd.errors import InvalidInput
from genlfd.sim import ObjectPose, Scene, get_task
from genlfd.sim.distractors import DISTRACTORS, card_geometry, sample_distractors
from genlfd.sim.scene import BOX_HEIGHT, BOX_INNER, BOX_WALL, CUBE_SIZE

TASK = get_task("pick-and-place")


@pytest.fixture(scope="module")
def scene():
    s = Scene()
    yield s
    s.close()


def _task_poses(rng):
    return {k: v for k, v in TASK.sample(rng).items() if k in ("cube", "box")}


def _rect(pose, hx, hy):
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return np.array([(pose.x + c * a - s * b, pose.y + s * a + c * b) for a, b in
                     ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))])


def _inside(points, corners):
    """Points strictly inside a convex polygon (either winding)."""
    signs = np.array([(b[0] - a[0]) * (points[:, 1] - a[1]) - (b[1] - a[1]) * (points[:, 0] - a[0])
                      for a, b in zip(corners, np.roll(corners, -1, axis=0))])
    return np.all(signs > 0, axis=0) | np.all(signs < 0, axis=0)


def _point_segment(p, a, b):
    t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return float(np.linalg.norm(a + t * (b - a) - p))


def _crosses(a, b, c, d):
    cross = lambda o, p, q: (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    return cross(a, b, c) * cross(a, b, d) < 0 and cross(c, d, a) * cross(c, d, b) < 0


def _gap(p, q):
    """Smallest distance between two convex polygons (0 when they overlap), metres: for disjoint
    ones it is reached at a vertex of one and an edge of the other."""
    edges = lambda r: list(zip(r, np.roll(r, -1, axis=0)))
    if _inside(p, q).any() or _inside(q, p).any() or any(_crosses(*e, *f) for e in edges(p) for f in edges(q)):
        return 0.0
    return min(_point_segment(v, *e) for r, other in ((p, q), (q, p)) for v in r for e in edges(other))


def test_distractors_keep_clear_of_the_task_objects_and_each_other_and_stay_in_view(scene):
    cam = scene.camera
    counts, near = [], 0
    for k in range(150):
        rng = np.random.default_rng([3, k])
        poses = _task_poses(rng)
        found = sample_distractors(rng, poses)
        counts.append(len(found))
        assert set(found) <= set(DISTRACTORS)
        cube, box = poses["cube"], poses["box"]
        rects = {n: _rect(p, DISTRACTORS[n][0] / 2, DISTRACTORS[n][1] / 2) for n, p in found.items()}
        box_rect = _rect(box, BOX_INNER / 2 + BOX_WALL, BOX_INNER / 2 + BOX_WALL)
        for name, r in rects.items():
            # The open fingers reach 57 mm from the cube's centre, and the lifted cube clears a 3 cm
            # distractor from 10 cm on: nothing may come closer.
            centre = np.array([cube.x, cube.y])
            assert not _inside(centre[None], r).any()
            assert min(_point_segment(centre, a, b) for a, b in zip(r, np.roll(r, -1, axis=0))) >= 0.10, (k, name)
            assert _gap(r, box_rect) >= 0.02, (k, name)
            # Every top corner inside the image, with a margin.
            top = np.column_stack([r, np.full(4, DISTRACTORS[name][2])])
            px = cam.world_to_pixel(top)
            assert px.min() >= 5 and px[:, 0].max() <= cam.width - 5 and px[:, 1].max() <= cam.height - 5
        names = sorted(rects)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                assert _gap(rects[a], rects[b]) >= 0.005, (k, a, b)
        seg_a, seg_b = np.array([cube.x, cube.y]), np.array([box.x, box.y])
        near += any(_point_segment(np.array([p.x, p.y]), seg_a, seg_b) < 0.035 for p in found.values())
    assert min(counts) == 2 and max(counts) == 4 and len(set(counts)) == 3
    # "At times near the path": neither never nor always.
    assert 0.2 < near / 150 < 0.8


def test_sampling_is_seeded_and_leaves_the_task_poses_alone():
    a = np.random.default_rng([1, 2])
    b = np.random.default_rng([1, 2])
    pa, pb = _task_poses(a), _task_poses(b)
    assert sample_distractors(a, pa) == sample_distractors(b, pb)
    assert pa == _task_poses(np.random.default_rng([1, 2]))


@pytest.mark.parametrize("kwargs, message", [
    (dict(n=(3, 2)), "n must be"), (dict(n=(1, 5)), "n must be"), (dict(near_path_probability=1.5), "near_path"),
])
def test_sample_distractors_rejects_bad_arguments(kwargs, message):
    with pytest.raises(InvalidInput, match=message):
        sample_distractors(np.random.default_rng(0), _task_poses(np.random.default_rng(0)), **kwargs)


def test_sample_distractors_rejects_an_unknown_occupant():
    with pytest.raises(InvalidInput, match="unknown object 'mug'"):
        sample_distractors(np.random.default_rng(0), {"mug": ObjectPose(0.4, 0.0, 0.0)})


def test_scene_renders_the_placed_distractors_and_parks_the_others(scene):
    rng = np.random.default_rng([5, 1])
    poses = _task_poses(rng)
    found = sample_distractors(rng, poses, n=(3, 3))
    scene.place({**poses, **found})
    obs, seg = scene.observe(segmentation=True)
    mm_per_px = 1.0 / scene.camera.fx  # metres per pixel at 1 m, the camera's height over the table
    for name, body in scene.distractors.items():
        pixels = int((seg == body).sum())
        if name in found:
            sx, sy, sz = DISTRACTORS[name]
            top = sx * sy / (mm_per_px * (1.0 - sz)) ** 2  # top face area in pixels at its height
            assert 0.8 * top < pixels < 1.6 * top, (name, pixels, top)  # plus a visible side face at most
            assert scene.object_top_height(name) == sz
            pos, yaw = scene.object_pose(name)
            assert np.allclose(pos, (found[name].x, found[name].y, 0.0)) and yaw == pytest.approx(found[name].yaw)
        else:
            assert pixels == 0
    # Back to a scene of cube and box only: every distractor leaves the view.
    scene.place(poses)
    _, seg = scene.observe(segmentation=True)
    assert not np.isin(seg, list(scene.distractors.values())).any()
    assert (seg == scene.objects["cube"]).sum() > 300 and (seg == scene.objects["box"]).sum() > 3000


def test_a_scripted_demonstration_beside_a_distractor_on_its_path_succeeds_without_touching_it(scene):
    from genlfd.sim import Executor, ScriptedTeacher

    tried = 0
    for k in range(40):
        rng = np.random.default_rng([9, k])
        poses = _task_poses(rng)
        found = sample_distractors(rng, poses, near_path_probability=1.0)
        first = sorted(found)[0]
        a, b = np.array([poses["cube"].x, poses["cube"].y]), np.array([poses["box"].x, poses["box"].y])
        p = np.array([found[first].x, found[first].y])
        if abs((b - a)[0] * (p - a)[1] - (b - a)[1] * (p - a)[0]) / np.linalg.norm(b - a) > 0.035:
            continue  # no room near this scene's path
        scene.place({**poses, **found})
        scene.step(5)
        path = ScriptedTeacher(TASK).path(poses)
        result = Executor(scene).execute(path[:, :5], yaw=path[:, 5])  # the teacher's path carries its yaw
        assert TASK.judge(scene, poses, result).success, (k, result.collisions)
        for name in found:
            assert not scene.client.getContactPoints(scene.robot, scene.distractors[name])
        tried += 1
        if tried == 2:
            break
    assert tried == 2


def _face_mask(cam, shape, centre, yaw, hx, hy, z):
    import cv2

    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(centre[0] + c * a - s * b, centre[1] + s * a + c * b, z) for a, b in
               ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]
    mask = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(mask, np.round(cam.world_to_pixel(corners)).astype(np.int32), 1)
    return mask.astype(bool)


@pytest.mark.parametrize("name, fraction, side", [
    ("cube", 1 / 3, 0.0), ("cube", 1 / 3, 2.3), ("box", 1 / 3, -0.8), ("box", 0.5, math.pi / 4),
])
def test_cover_hides_the_asked_share_of_the_top_face(scene, name, fraction, side):
    poses = {"cube": ObjectPose(0.46, -0.24, 0.4), "box": ObjectPose(0.44, 0.25, -0.3)}
    scene.place(poses)
    half, top = (CUBE_SIZE / 2, CUBE_SIZE) if name == "cube" else (BOX_INNER / 2 + BOX_WALL, BOX_HEIGHT)
    face = _face_mask(scene.camera, (scene.height, scene.width), (poses[name].x, poses[name].y), poses[name].yaw,
                      half, half, top)
    card = scene.cover(name, fraction, side)
    _, seg = scene.observe(segmentation=True)
    hidden = float((seg[face] == card).mean())
    assert hidden == pytest.approx(fraction, abs=0.04)
    # The covered side is the one ``side`` points to (object frame): the card's pixels lie there.
    v, u = np.nonzero((seg == card) & face)
    world = scene.camera.pixel_to_plane(np.column_stack([u, v]).astype(float), top)[:, :2].mean(axis=0)
    direction = world - (poses[name].x, poses[name].y)
    assert math.cos(math.atan2(direction[1], direction[0]) - (poses[name].yaw + side)) > 0.9
    # place() takes it away again.
    scene.place(poses)
    _, seg = scene.observe(segmentation=True)
    assert not (seg == card).any()


def test_the_card_is_visual_only_and_floats_just_above_the_face(scene):
    c = scene.client
    poses = {"cube": ObjectPose(0.45, -0.25, 0.0), "box": ObjectPose(0.45, 0.25, 0.0)}
    scene.place(poses)
    card = scene.cover("cube", 1 / 3, 0.0)
    assert c.getCollisionShapeData(card, -1) == ()  # nothing to collide with
    z = c.getBasePositionAndOrientation(card)[0][2]
    assert 0.002 <= z - CUBE_SIZE <= 0.003
    # Physics carries on as without it: the cube stays put, the card touches nothing.
    before, _ = scene.object_pose("cube")
    scene.step(120)
    after, _ = scene.object_pose("cube")
    assert np.linalg.norm(after - before) < 1e-4
    assert not c.getContactPoints(bodyA=card)
    with pytest.raises(InvalidInput, match="unknown object"):
        scene.cover("mug")
    with pytest.raises(InvalidInput, match="fraction"):
        scene.cover("cube", 0.0)


@pytest.mark.parametrize("fraction, side", [(1 / 3, 0.0), (1 / 3, 0.7), (0.5, -2.0), (0.9, math.pi / 4)])
def test_card_geometry_covers_the_fraction_of_the_face(fraction, side):
    hx, hy = 0.08, 0.05
    (cx, cy), (depth, width) = card_geometry(hx, hy, fraction, side, overhang=0.0)
    pts = np.random.default_rng(0).uniform((-hx, -hy), (hx, hy), (200_000, 2))
    d = np.array([math.cos(side), math.sin(side)])
    along = (pts - (cx, cy)) @ d
    across = (pts - (cx, cy)) @ np.array([-d[1], d[0]])
    covered = (np.abs(along) <= depth / 2) & (np.abs(across) <= width / 2)
    assert covered.mean() == pytest.approx(fraction, abs=0.005)
