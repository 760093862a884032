"""The scripted teacher: its paths, their success when executed, and the demonstration folder."""

from __future__ import annotations

import os

import numpy as np
import pytest

from genlfd.errors import InvalidInput
from genlfd.sim import Executor, Scene, ScriptedTeacher, get_task, gripper_yaw
from genlfd.demos import load_demonstrations as load_folder
from genlfd.sim.scene import BOX_HEIGHT, CUBE_SIZE
from genlfd.sim.tasks import GRASP_HEIGHT
from genlfd.sim.teacher import record_demonstrations
from genlfd.sim.waypoints import Waypoint, grasp_index, interpolate

TASK = get_task("pick-and-place")
# The 100-scene figure of the issue; GENLFD_SIM_TEACHER_SCENES lowers it where CI is slow.
N_REPLAY = int(os.environ.get("GENLFD_SIM_TEACHER_SCENES", "100"))


@pytest.fixture(scope="module")
def scene():
    s = Scene()
    yield s
    s.close()


def test_teacher_path_has_the_thesis_format_and_constant_speed():
    poses = TASK.sample(np.random.default_rng(1))
    teacher = ScriptedTeacher(TASK)
    path = teacher.path(poses)
    assert path.shape == (200, 6)
    # The yaw column: one yaw, square to the cube (modulo 90 degrees), within 45 degrees of home.
    assert np.all(path[:, 5] == teacher.yaw(poses)) and path[0, 5] == gripper_yaw(poses["cube"].yaw)
    assert path[0, 0] == pytest.approx(0.01) and path[-1, 0] == pytest.approx(2.00)
    assert np.allclose(np.diff(path[:, 0]), 0.01)
    cube, box = poses["cube"], poses["box"]
    # Starts above the cube (pre-grasp), ends above the box (drop), open at both ends.
    assert np.allclose(path[0, 1:4], (cube.x, cube.y, CUBE_SIZE + 0.10))
    assert np.allclose(path[-1, 1:4], (box.x, box.y, BOX_HEIGHT + 0.10))
    g = path[:, 4]
    assert set(np.unique(g)) == {0.0, 1.0}
    # One close, one open; the open state is held for at least the last 10 samples, standing still.
    changes = np.flatnonzero(np.diff(g))
    assert len(changes) == 2
    assert 200 - (changes[1] + 1) >= 10
    assert np.allclose(path[changes[1] + 1 :, 1:4], path[-1, 1:4])
    # The gripper closes at the grasp point, over the cube, fingertips below the cube's middle.
    k = grasp_index(path)
    assert np.allclose(path[k, 1:4], (cube.x, cube.y, GRASP_HEIGHT)) and 0.0 < GRASP_HEIGHT < CUBE_SIZE / 2
    # Constant speed while moving: all non-zero steps of equal length within rounding of the
    # per-segment sample counts (one sample in ~60 per segment).
    steps = np.linalg.norm(np.diff(path[:, 1:4], axis=0), axis=1)
    moving = steps[steps > 1e-9]
    assert moving.max() / moving.min() < 1.1


def test_interpolate_hits_every_waypoint_and_rejects_too_many_holds():
    w = [Waypoint((0.4, 0, 0.2), 0.0), Waypoint((0.4, 0, 0.0), 1.0, 3), Waypoint((0.5, 0.1, 0.2), 0.0, 4)]
    path = interpolate(w, n_samples=30)
    for wp in w:
        assert np.min(np.linalg.norm(path[:, 1:4] - wp.position, axis=1)) < 1e-12
    assert (path[-4:, 4] == 0).all() and path.shape == (30, 5)
    with pytest.raises(InvalidInput):
        interpolate([Waypoint((0, 0, 0), 0.0), Waypoint((1, 0, 0), 0.0, 50)], n_samples=20)


def test_gripper_yaw_stays_within_45_degrees_of_home_and_matches_the_cube_modulo_90():
    rng = np.random.default_rng(0)
    for angle in rng.uniform(-np.pi, np.pi, 200):
        yaw = gripper_yaw(angle)
        assert -3 * np.pi / 4 - 1e-12 <= yaw < -np.pi / 4
        k = (yaw - angle) / (np.pi / 2)
        assert abs(k - round(k)) < 1e-9


def test_scripted_demonstrations_succeed_when_replayed(scene):
    """The issue's figure: at least 99 of 100 seeded scenes (scaled if fewer are run)."""
    teacher, ex = ScriptedTeacher(TASK), Executor(scene)
    failures, worst = [], 0.0
    for k, poses in enumerate(TASK.scene_poses(seed=2024, n=N_REPLAY)):
        assert 2 <= sum(n.startswith("distractor") for n in poses) <= 4  # the scenes hold distractors
        scene.place(poses)
        scene.step(5)
        path = teacher.path(poses)
        result = ex.execute(path[:, :5], yaw=path[:, 5])
        worst = max(worst, result.tracking_error)
        verdict = TASK.judge(scene, poses, result)
        if not verdict.success:
            failures.append((k, verdict.failure, verdict.detail))
    assert len(failures) <= N_REPLAY // 100, failures
    assert worst < 2e-3


def test_teacher_folder_loads_with_the_reader_of_the_thesis_data(scene, tmp_path):
    from pathlib import Path

    from genlfd.demos import load_demonstrations

    out = tmp_path / "demos"
    demos = record_demonstrations(TASK, out, 3, seed=4, scene=scene)
    ds = load_demonstrations(out)  # the same function reads ../shared/data/thesis-tasks
    assert ds.format == "genlfd-demos/1" and len(ds.paths) == 3 and list(ds.columns) == ["t", "x", "y", "z", "g", "yaw"]
    assert ds.camera.to_dict() == scene.camera.to_dict()
    for m, d in enumerate(demos):
        assert np.array_equal(ds.paths[m], d["path"])  # repr() round-trips every double
        assert ds.known_frames["cube"][m][0] == pytest.approx(d["poses"]["cube"].x, abs=1e-4)
        assert ds.known_frames["box"][m][3] == pytest.approx(d["poses"]["box"].yaw, abs=1e-4)
        assert ds.known_frames["cube"][m][2] == pytest.approx(CUBE_SIZE)  # frames sit on the top face
        assert np.abs(ds.images[m][:, :, ::-1].astype(int) - d["image"]).mean() < 3  # JPEG quality 95, BGR
        assert ds.depth[m].shape == (scene.height, scene.width) and abs(float(np.median(ds.depth[m])) - 1.0) < 0.01
    assert sorted(ds.known_frames) == ["box", "cube"]  # truth of the task objects only, for scoring
    shared = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "thesis-tasks" / "cubeinbox3"
    if shared.is_dir():
        assert len(load_demonstrations(shared).paths) == 6


def test_interrupted_recording_keeps_finished_demonstrations(scene, tmp_path):
    out = tmp_path / "demos"

    def stop_after_two(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        record_demonstrations(TASK, out, 5, seed=4, scene=scene, progress=stop_after_two)
    assert len(load_folder(out).paths) == 2
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]


def test_unwritable_folder_fails_at_once_naming_it(scene, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(InvalidInput, match=str(blocker)):
        record_demonstrations(TASK, blocker / "demos", 1, scene=scene)
    if os.geteuid() != 0:  # root writes anywhere; the read-only case needs a normal user
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o500)
        with pytest.raises(InvalidInput, match=str(ro)):
            record_demonstrations(TASK, ro, 1, scene=scene)


def test_existing_folder_is_not_overwritten_silently(scene, tmp_path):
    record_demonstrations(TASK, tmp_path / "d", 1, seed=1, scene=scene)
    with pytest.raises(InvalidInput, match="already holds"):
        record_demonstrations(TASK, tmp_path / "d", 1, seed=1, scene=scene)


def test_a_stopped_recording_goes_on_where_it_stopped(scene, tmp_path):
    """Killed after two demonstrations (and, the worst case, before the first one), the same
    request goes on: the finished demonstrations are kept and the scenes continue, so the result
    equals an uninterrupted recording."""
    from genlfd.demos import load_demonstrations

    def stop_after(n):
        def progress(done, total):
            if done == n:
                raise KeyboardInterrupt
        return progress

    out = tmp_path / "resumed"
    with pytest.raises(KeyboardInterrupt):
        record_demonstrations(TASK, out, 2, seed=4, scene=scene, n_validation=1, progress=stop_after(2))
    record_demonstrations(TASK, out, 2, seed=4, scene=scene, n_validation=1, resume=True)
    straight = tmp_path / "straight"
    record_demonstrations(TASK, straight, 2, seed=4, scene=scene, n_validation=1)
    a, b = load_demonstrations(out), load_demonstrations(straight)
    assert a.training == [1, 2] and a.validation == [3] and b.training == [1, 2] and b.validation == [3]
    for p, q in zip(a.paths, b.paths):
        np.testing.assert_array_equal(p, q)
    empty = tmp_path / "empty"
    with pytest.raises(KeyboardInterrupt):
        _stop_before_first(empty, scene)
    record_demonstrations(TASK, empty, 1, seed=4, scene=scene, resume=True)
    assert len(load_demonstrations(empty).paths) == 1
    with pytest.raises(InvalidInput, match="--seed 4 to go on"):
        record_demonstrations(TASK, out, 2, seed=5, scene=scene, resume=True)


def _stop_before_first(folder, scene):
    """A recording killed after its folder was made, before any demonstration."""
    from genlfd.sim.recording import open_folder

    open_folder(folder, TASK, scene.camera, 4)
    raise KeyboardInterrupt


def test_overwrite_replaces_the_old_set_only_when_the_new_one_is_complete(scene, tmp_path):
    from genlfd.demos import load_demonstrations

    out = tmp_path / "d"
    record_demonstrations(TASK, out, 1, seed=1, scene=scene)
    before = load_demonstrations(out).paths[0]

    def stop(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        record_demonstrations(TASK, out, 2, seed=2, scene=scene, overwrite=True, progress=stop)
    np.testing.assert_array_equal(load_demonstrations(out).paths[0], before)  # the old set is intact
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]  # and the half-made one is gone
    record_demonstrations(TASK, out, 2, seed=2, scene=scene, overwrite=True)
    assert len(load_demonstrations(out).paths) == 2 and sorted(p.name for p in tmp_path.iterdir()) == ["d"]
