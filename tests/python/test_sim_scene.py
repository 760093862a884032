"""The workcell: scene construction, tasks, camera calibration, IK and the executor's refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from genlfd.errors import InvalidInput
from genlfd.sim import Executor, ObjectPose, Scene, get_task
from genlfd.sim.assets import PART_LOOKS
from genlfd.sim.scene import CAMERA_FOV_DEG, CUBE_SIZE, DEFAULT_IMAGE_SIZE
from genlfd.sim.tasks import TASKS


@pytest.fixture(scope="module")
def scene():
    s = Scene()
    yield s
    s.close()


def test_scene_builds_with_arm_gripper_table_and_objects(scene):
    c = scene.client
    names = {c.getJointInfo(scene.robot, j)[12].decode() for j in range(c.getNumJoints(scene.robot))}
    assert {"shoulder_link", "wrist_3_link", "palm", "finger_left", "finger_right", "tcp"} <= names
    assert len(scene.arm_joints) == 6 and len(scene.movable_joints) == 8
    # Home: TCP at (0.30, 0, 0.40) pointing down.
    assert np.allclose(scene.tcp_position(), (0.30, 0.0, 0.40), atol=1e-3)
    # The cube rests on the table and the robot does not start inside anything.
    scene.place({"cube": ObjectPose(0.45, -0.25, 0.3), "box": ObjectPose(0.45, 0.25, -1.0)})
    scene.step(60)
    pos, yaw = scene.object_pose("cube")
    assert abs(pos[2] - CUBE_SIZE / 2) < 1e-3 and abs(yaw - 0.3) < 1e-3
    assert not c.getContactPoints(scene.robot, scene.table)
    obs = scene.observe()
    w, h = DEFAULT_IMAGE_SIZE
    assert obs.rgb.shape == (h, w, 3) and obs.rgb.dtype == np.uint8
    assert obs.depth.shape == (h, w)
    # Cube and box are textured: many distinct colours on their pixels, not a flat fill.
    assert len(np.unique(obs.rgb.reshape(-1, 3), axis=0)) > 500


def test_scene_builds_from_an_empty_asset_cache(tmp_path, monkeypatch):
    # A clean install: the combined URDF and the textures are generated, nothing is downloaded.
    monkeypatch.setenv("GENLFD_CACHE", str(tmp_path))
    with Scene() as fresh:
        assert np.allclose(fresh.tcp_position(), (0.30, 0.0, 0.40), atol=1e-3)
    made = sorted(p.suffix for p in (tmp_path / "sim").iterdir())
    assert made == [".png"] * len(PART_LOOKS) + [".urdf"]  # one texture per part: no two parts look alike
    urdf = next((tmp_path / "sim").glob("*.urdf")).read_text()
    assert "package://" not in urdf and 'name="finger_left_joint" type="prismatic"' in urdf


def test_camera_intrinsics_match_the_opengl_field_of_view(scene):
    cam = scene.camera
    w, h = DEFAULT_IMAGE_SIZE
    f = (h / 2) / math.tan(math.radians(CAMERA_FOV_DEG / 2))  # the vertical fov spans the image rows
    assert cam.fx == pytest.approx(f, rel=1e-6) and cam.fy == pytest.approx(f, rel=1e-6)
    # TinyRenderer puts row v at NDC y = 1 - 2 (v + 1) / H: cy is H/2 - 1, cx is W/2.
    assert cam.cx == pytest.approx(w / 2) and cam.cy == pytest.approx(h / 2 - 1)
    # Looking straight down from (0.45, 0, 1.0); image up is world +x, so camera y (down) is world -x.
    assert np.allclose(cam.position, (0.45, 0.0, 1.0), atol=1e-6)
    assert np.allclose(cam.rotation[:, 2], (0, 0, -1), atol=1e-6)
    assert np.allclose(cam.rotation[:, 1], (-1, 0, 0), atol=1e-6)


def _tile(scene, x, y, yaw, half=0.03):
    """A 1 mm thin tile on the table: its top face is (almost) the table plane."""
    c = scene.client
    vis = c.createVisualShape(c.GEOM_BOX, halfExtents=(half, half, 0.0005), rgbaColor=(0.9, 0.1, 0.1, 1))
    return c.createMultiBody(0, -1, vis, basePosition=(x, y, 0.0005), baseOrientation=c.getQuaternionFromEuler((0, 0, yaw)))


def test_pixel_sim_pixel_round_trip_on_table_and_cube_top(scene):
    rng = np.random.default_rng(3)
    cam = scene.camera
    for _ in range(4):
        cube = ObjectPose(rng.uniform(0.35, 0.55), rng.uniform(-0.35, -0.15), rng.uniform(-math.pi, math.pi))
        tile_xy = (rng.uniform(0.3, 0.6), rng.uniform(0.0, 0.1))
        scene.place({"cube": cube, "box": ObjectPose(0.45, 0.28, 0.0)})
        tile = _tile(scene, *tile_xy, rng.uniform(-1, 1))
        try:
            obs, seg = scene.observe(segmentation=True)
        finally:
            scene.client.removeBody(tile)
        # Renderer against model: projected true centres vs the centroids of the rendered faces.
        top = (seg == scene.objects["cube"]) & (np.abs(obs.depth - (cam.position[2] - CUBE_SIZE)) < 0.002)
        faces = ((top, (cube.x, cube.y, CUBE_SIZE), cube.yaw, CUBE_SIZE / 2), (seg == tile, (*tile_xy, 0.001), None, 0.03))
        for mask, centre, yaw, half in faces:
            v, u = np.nonzero(mask)
            assert len(u) > 300
            err = np.array([u.mean(), v.mean()]) - cam.world_to_pixel([centre])[0]
            assert np.abs(err).max() < 0.5, err
            # The face's interior pixels (the projected square shrunk by 2 px) with the rendered
            # depth: pixel + depth -> world lands on the face, and projects back to the same pixel.
            pix = _face_interior(cam, mask, centre, yaw, half)
            world = cam.pixel_to_world(pix, obs.depth[pix[:, 1].astype(int), pix[:, 0].astype(int)])
            assert np.abs(world[:, 2] - centre[2]).max() < 1e-3
            assert np.abs(cam.world_to_pixel(world) - pix).max() < 1.0
            # pixel -> plane at the face's height agrees with the depth route within 1 px (1.7 mm).
            assert np.abs(cam.pixel_to_plane(pix, centre[2])[:, :2] - world[:, :2]).max() < 1.7e-3


def _face_interior(cam, mask, centre, yaw, half):
    import cv2

    if yaw is None:  # the tile: its rendered mask is the face
        region = mask.astype(np.uint8)
    else:
        c, s = math.cos(yaw), math.sin(yaw)
        corners = [(centre[0] + c * a - s * b, centre[1] + s * a + c * b, centre[2]) for a, b in
                   ((half, half), (-half, half), (-half, -half), (half, -half))]
        region = np.zeros(mask.shape, np.uint8)
        cv2.fillConvexPoly(region, np.round(cam.world_to_pixel(corners)).astype(np.int32), 1)
    region = cv2.erode(region, np.ones((5, 5), np.uint8))
    v, u = np.nonzero(region)
    assert len(u) > 200
    return np.column_stack([u, v]).astype(float)


def test_camera_survives_task_json_round_trip(scene):
    import genlfd

    again = genlfd.Camera.from_dict(scene.camera.to_dict())
    pts = np.array([[0.4, -0.2, 0.0], [0.5, 0.3, 0.05], [0.35, 0.1, 0.07]])
    assert np.abs(again.world_to_pixel(pts) - scene.camera.world_to_pixel(pts)).max() < 1e-9


def test_unknown_task_lists_the_known_ones():
    with pytest.raises(InvalidInput) as info:
        get_task("stack-cubes")
    for name in TASKS:
        assert name in str(info.value)


def test_task_regions_are_large_disjoint_and_yaw_covers_the_circle():
    task = get_task("pick-and-place")
    cube, box = task.objects["cube"].region, task.objects["box"].region
    for r in (cube, box):
        assert r.x[1] - r.x[0] >= 0.2 - 1e-12 and r.y[1] - r.y[0] >= 0.2 - 1e-12
    assert not cube.overlaps(box)
    poses = task.scene_poses(seed=5, n=400)
    yaws = np.array([p["cube"].yaw for p in poses])
    assert yaws.min() >= -math.pi and yaws.max() < math.pi
    assert yaws.min() < -2.9 and yaws.max() > 2.9  # spread over the circle
    assert task.scene_poses(seed=5, n=3) == poses[:3]  # scene k does not depend on n
    assert poses[0] != get_task("pick-and-place").scene_poses(seed=6, n=1)[0]


def _straight(start, end, n=60, g=0.0):
    k = np.linspace(0, 1, n)[:, None]
    xyz = np.asarray(start) + (np.asarray(end) - np.asarray(start)) * k
    return np.column_stack([np.linspace(0.01, 0.01 * n, n), xyz, np.full(n, g)])


def test_ik_reaches_reachable_targets_within_2mm(scene):
    ex = Executor(scene)
    rng = np.random.default_rng(11)
    scene.place({"cube": ObjectPose(0.9, 0.9, 0.0), "box": ObjectPose(-0.9, 0.9, 0.0)})  # out of the way
    targets = np.column_stack([rng.uniform(0.3, 0.6, 8), rng.uniform(-0.4, 0.4, 8), rng.uniform(0.05, 0.4, 8)])
    for target in targets:
        scene.reset_robot()
        result = ex.execute(_straight(scene.tcp_position(), target), yaw=float(rng.uniform(-2.3, -0.8)))
        assert np.linalg.norm(scene.tcp_position() - target) < 2e-3
        assert result.tracking_error < 2e-3


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda p: p.__setitem__((50, 2), np.nan), "non-finite"),
        (lambda p: p.__setitem__((10, 4), 1.2), "gripper channel"),
        (lambda p: p.__setitem__((10, 4), -0.1), "gripper channel"),
        (lambda p: p.__setitem__((30, slice(1, 4)), (1.2, 0.0, 0.2)), "outside the arm's reach"),
        (lambda p: p.__setitem__((30, slice(1, 4)), (0.45, 0.0, -0.05)), "outside the arm's reach"),
    ],
)
def test_executor_refuses_bad_paths_before_moving(scene, edit, message):
    ex = Executor(scene)
    scene.reset_robot()
    path = _straight((0.3, 0.0, 0.4), (0.5, 0.1, 0.2))
    edit(path)
    before = scene.joint_positions()
    with pytest.raises(InvalidInput, match=message):
        ex.execute(path)
    assert np.allclose(scene.joint_positions(), before)


def test_executor_refuses_a_path_of_the_wrong_shape(scene):
    with pytest.raises(InvalidInput, match=r"shape \(T, 5\)"):
        Executor(scene).execute(np.zeros((10, 4)))


def test_an_object_looks_the_same_in_every_scene(scene):
    # Textures are fixed per workcell: the cube at one pose renders to the same pixels whatever
    # else is on the table (distractors included) and whatever came before.
    from genlfd.sim.distractors import sample_distractors

    cube = ObjectPose(0.47, -0.22, 0.6)
    views = []
    for k in range(2):
        rng = np.random.default_rng([4, k])
        poses = {"cube": cube, "box": ObjectPose(0.40 + 0.1 * k, 0.25, float(rng.uniform(-3, 3)))}
        scene.place({**poses, **sample_distractors(rng, poses)})
        obs, seg = scene.observe(segmentation=True)
        views.append((obs.rgb, seg == scene.objects["cube"]))
    (a, ma), (b, mb) = views
    assert ma.sum() > 300 and np.array_equal(ma, mb)
    assert np.array_equal(a[ma], b[mb])


def test_scene_names_unknown_objects():
    with Scene() as s:
        with pytest.raises(InvalidInput, match="unknown object"):
            s.place({"mug": ObjectPose(0.4, 0.0, 0.0)})
        with pytest.raises(InvalidInput, match="unknown object"):
            s.object_pose("mug")
        with pytest.raises(InvalidInput, match="texture variant"):
            Scene(textures="plaid")
