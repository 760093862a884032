"""The thesis's tasks in the workcell: each task's teacher succeeds when replayed, its success
check says no to what fails, the hand is found by the hand detector, the occluder really hides
the lead keypoint, and a parallel evaluation equals the serial one."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

from genlfd.cli import main as cli_main
from genlfd.errors import InvalidInput
from genlfd.hands import SkinHandDetector, hand_frame
from genlfd.sim import Executor, Scene, ScriptedTeacher, get_task
from genlfd.sim.evaluation import evaluation_poses, occluder
from genlfd.sim.tasks import FAILURES
from genlfd.sim.tasks.glue_spine import SPINE_TOLERANCE, spine, spine_coverage
from genlfd.sim.workcell import BOOK, CUBE_SIZE, ObjectPose

# Replayed scenes per task (the figure is 100; CI replays 20).
N_REPLAY = int(os.environ.get("GENLFD_SIM_TASK_SCENES", "20"))
# Teacher replays that must succeed, as a share: the 99 of 100.
REPLAY_SHARE = {"sorting": 0.99, "handover": 0.99, "glue-spine": 0.99, "obstacle": 0.99, "two-obstacles": 0.99}


@pytest.mark.parametrize("name", sorted(REPLAY_SHARE))
def test_each_tasks_teacher_succeeds_when_replayed(name):
    task = get_task(name)
    teacher = ScriptedTeacher(task)
    failures = []
    with Scene(objects=task.bodies) as scene:
        executor = Executor(scene)
        for k, poses in enumerate(task.scene_poses(seed=2024, n=N_REPLAY)):
            scene.place(poses)
            scene.step(5)
            path = teacher.path(poses)
            try:
                verdict = task.judge(scene, poses, executor.execute(path[:, :5], yaw=path[:, 5]))
            except InvalidInput as refused:  # the executor's reach check
                failures.append((k, "refused", str(refused)))
                continue
            if not verdict.success:
                failures.append((k, verdict.failure, verdict.detail))
    assert len(failures) <= math.floor(N_REPLAY * (1 - REPLAY_SHARE[name])), failures


def test_a_fixed_path_fails_where_the_objects_moved():
    """The success checks say no: the first scene's demonstration replayed in another scene."""
    for name in ("sorting", "handover", "glue-spine"):
        task = get_task(name)
        first, other = task.scene_poses(seed=3, n=2)
        path = ScriptedTeacher(task).path(first)
        with Scene(objects=task.bodies) as scene:
            scene.place(other)
            scene.step(5)
            verdict = task.judge(scene, other, Executor(scene).execute(path[:, :5], yaw=path[:, 5]))
        assert not verdict.success and verdict.failure in FAILURES, (name, verdict)


def test_spine_coverage_counts_the_traced_length_within_the_tolerance():
    """Hand-built tip traces against a book at a known pose."""
    pose = ObjectPose(0.5, 0.0, math.pi / 2)  # the spine then runs along world y at x = 0.5 + width/2
    a, b = spine(pose)
    assert np.allclose(a, (0.5 + BOOK[1] / 2, -BOOK[0] / 2)) and np.allclose(b, (0.5 + BOOK[1] / 2, BOOK[0] / 2))
    z = BOOK[2] + 0.01
    along = np.linspace(0, 1, 50)[:, None]
    half = a + (b - a) * along * 0.5  # the first half of the spine, on the line
    assert spine_coverage(np.column_stack([half, np.full(50, z)]), pose) == pytest.approx(0.5, abs=0.01)
    off = np.column_stack([a + (b - a) * along + (2 * SPINE_TOLERANCE, 0), np.full(50, z)])
    assert spine_coverage(off, pose) == 0.0  # parallel, 10 mm off
    high = np.column_stack([a + (b - a) * along, np.full(50, z + 0.05)])
    assert spine_coverage(high, pose) == 0.0  # on the line, but 5 cm over the bead height


def test_the_simulated_hand_is_found_and_nothing_else_is_taken_for_one():
    task = get_task("handover")
    n = int(os.environ.get("GENLFD_SIM_HAND_SCENES", "30"))
    with Scene(objects=task.bodies) as scene:
        detector = SkinHandDetector.for_camera(scene.camera)
        found = []
        for poses in task.scene_poses(seed=11, n=n):
            scene.place(poses)
            frame = hand_frame(scene.observe().bgr, scene.camera, detector)
            if frame is not None:
                found.append(np.hypot(frame[0] - poses["hand"].x, frame[1] - poses["hand"].y))
        # the hand's box centre lies between the palm's centre and the finger tips: within 6 cm
        assert len(found) >= math.ceil(0.99 * n) and max(found) < 0.06
        for poses in get_task("pick-and-place").scene_poses(seed=11, n=5):  # the same cell, no hand
            scene.place({k: v for k, v in poses.items() if k in scene.objects})
            assert hand_frame(scene.observe().bgr, scene.camera, detector) is None


def test_the_occluders_card_hides_the_lead_keypoint_in_the_render():
    """The card of an occlusion scene covers at least a third of the cube and lies over the model
    frame's lead keypoint: the segmentation shows the card, not the cube, at that pixel."""
    from types import SimpleNamespace

    task = get_task("occlusion")
    lead = (0.012, -0.008, 0.3)  # a lead keypoint on the cube's top face, 14 mm off its centre
    truth = SimpleNamespace(owners=[SimpleNamespace(object="cube", offset=lead)])
    with Scene(objects=task.bodies) as scene:
        for k in range(4):
            poses = evaluation_poses(task, 0, k)
            name, fraction, side = occluder(task, truth, poses, 0, k)
            assert name == "cube" and fraction >= 1 / 3
            scene.place(poses)
            card = scene.cover(name, fraction, side)
            obs, seg = scene.observe(segmentation=True)
            cube = poses["cube"]
            c, s = math.cos(cube.yaw), math.sin(cube.yaw)
            world = (cube.x + c * lead[0] - s * lead[1], cube.y + s * lead[0] + c * lead[1], 0.05)
            u, v = obs.camera.world_to_pixel(np.array([world]))[0]
            assert seg[int(round(v)), int(round(u))] == card
            scene.place(poses)
            bare_obs, bare = scene.observe(segmentation=True)
            top = (bare == scene.objects["cube"]) & (np.abs(bare_obs.depth - (obs.camera.position[2] - CUBE_SIZE)) < 0.002)
            assert ((seg == card) & top).sum() >= (1 / 3 - 0.03) * top.sum()  # a third of the top face hidden


def test_parallel_evaluation_equals_the_serial_one(tmp_path):
    """Two processes and one give the same outcomes, scene by scene."""
    from genlfd.sim.run import contenders, evaluate_parallel
    from genlfd.sim.teacher import record_demonstrations
    from genlfd.pipeline import train

    task = get_task("sorting")
    folder = tmp_path / "demos"
    record_demonstrations(task, folder, 5, seed=4)
    task_model, _ = train(folder, seed=4)
    truth, planners = contenders(task, task_model, folder)
    serial = evaluate_parallel(task, task_model, folder, planners, truth, 4, 9, jobs=1)
    parallel = evaluate_parallel(task, task_model, folder, planners, truth, 4, 9, jobs=2)
    for name in planners:
        a, b = serial[name]["trials"], parallel[name]["trials"]
        assert [o.scene_index for o in b] == [0, 1, 2, 3]
        assert [(o.success, o.failure) for o in a] == [(o.success, o.failure) for o in b]
        for x, y in zip(a, b):
            assert (x.path is None) == (y.path is None)
            if x.path is not None:
                assert np.array_equal(x.path, y.path)
            if x.execution is not None:
                assert np.array_equal(x.execution.tcp, y.execution.tcp)


def test_every_task_evaluates_end_to_end_with_one_table(capsys):
    assert cli_main(["evaluate", "--task", "all", "--trials", "1", "--seed", "1", "--jobs", "2", "--json"]) == 0
    out = capsys.readouterr().out
    data = json.loads(out.strip().splitlines()[-1])
    # JSON objects carry no order (emit_json sorts keys); the table keeps the order
    assert sorted(data["tasks"]) == sorted(["pick-and-place", "sorting", "handover", "glue-spine", "obstacle",
                                            "occlusion"])
    table = out[out.index("thesis (Table 3.4)"):]
    assert [table.index(n + " ") for n in ("pick-and-place", "sorting", "handover", "glue-spine")] == sorted(
        table.index(n + " ") for n in ("pick-and-place", "sorting", "handover", "glue-spine"))
    for name, result in data["tasks"].items():
        assert result["task"] == name and result["n_trials"] == 1 and set(result["failures"]) == set(FAILURES)
        assert {"success_rate", "fixed_path_success_rate", "oracle_success_rate", "learnt"} <= set(result)
    assert "thesis (Table 3.4)" in out
    # the hand is found by the hand detector, not by keypoints on its outline (its fingers move)
    assert "hand" in data["tasks"]["handover"]["learnt"]["frames"]
    # nobody declared the obstacle: training found it from the demonstrations' detours, and kept
    # out of nothing in the tasks that have none (their distractors never made a path go round)
    kept_out = data["tasks"]["obstacle"]["learnt"]["obstacles"]
    assert [o["on"] for o in kept_out.values()] == ["obstacle"]
    assert 0.10 < next(iter(kept_out.values()))["clearance_m"] < 0.16  # the teacher's 0.13 m, seen from its keypoints
    for name in ("pick-and-place", "sorting", "handover", "glue-spine", "occlusion"):
        assert data["tasks"][name]["learnt"]["obstacles"] == {}, name


def test_every_scene_of_the_obstacle_tasks_can_be_drawn():
    """A draw that leaves no room between the objects is drawn again (it stopped an evaluation of
    two-obstacles at one of seed 1's scenes); the obstacles then stand clear of both ends."""
    from genlfd.sim.tasks.obstacle import CLEAR_OF_ENDS

    task = get_task("two-obstacles")
    for k in range(300):
        poses = evaluation_poses(task, 1, k)
        for name in ("obstacle", "obstacle2"):
            for end in ("cube", "box"):
                assert math.hypot(poses[name].x - poses[end].x, poses[name].y - poses[end].y) >= CLEAR_OF_ENDS - 1e-9


def test_training_finds_the_obstacle_and_the_teachers_clearance_from_known_frames(tmp_path):
    """Nothing names the obstacle: from the objects' true poses, training keeps out of the one the
    teacher went round, at the teacher's distance (SAFE_DISTANCE from its centre), on the teacher's
    side (towards the robot's base at the world origin), and of nothing else."""
    from genlfd.pipeline import regress, train
    from genlfd.sim.tasks.obstacle import SAFE_DISTANCE
    from genlfd.sim.teacher import record_demonstrations

    task = get_task("obstacle")
    folder = tmp_path / "demos"
    record_demonstrations(task, folder, 5, seed=1)
    task_model, summary = train(folder, frames="known")
    assert [o.frame.name for o in task_model.obstacles] == ["obstacle"]
    (obstacle,) = task_model.obstacles
    assert abs(obstacle.radius - SAFE_DISTANCE) < 0.005
    assert obstacle.side[0] < -0.9  # the base lies at -x of every obstacle the task places
    # The model learnt the paths without the detours: exactly the demonstrations whose scene had
    # the obstacle in the way were straightened.
    from genlfd.demos import load_demonstrations
    from genlfd.sim.workcell import ObjectPose

    known = load_demonstrations(folder).training_set().known_frames
    scenes = [{n: ObjectPose(known[n][m][0], known[n][m][1], known[n][m][3]) for n in known} for m in range(5)]
    assert summary["straightened"] == [m for m, p in enumerate(scenes) if task.in_the_way(p)]
    assert summary["straightened"]  # seed 1 has some: the check above is not empty
    # In a scene with the obstacle on the straight line, the path keeps the distance.
    poses = next(p for p in task.scene_poses(seed=5, n=20) if task.in_the_way(p))
    leads = [(poses[n].x, poses[n].y, poses[n].yaw) for n in task_model.frame_names]
    o = poses["obstacle"]
    path = regress(task_model, leads, obstacles=[(o.x, o.y, o.yaw)])
    assert np.hypot(path[:, 1] - o.x, path[:, 2] - o.y).min() >= obstacle.radius - 1e-9
    free = regress(task_model, leads)  # not told of the obstacle: the model's own path
    assert np.hypot(free[:, 1] - o.x, free[:, 2] - o.y).min() < obstacle.radius


def test_an_obstacle_missing_from_a_training_image_is_still_found_from_the_camera(tmp_path):
    """Seed 1's ten two-obstacles demonstrations: obstacle2 runs off the first image (its top face
    rows -25 to 142), so no keypoint on it is seen in every image, and it stands in the way of two
    demonstrations. Its partly seen frames (genlfd/matching.hpp) make a group, and training keeps
    out of it, beside the other obstacle, while the relevant frames stay on the cube and the box."""
    from genlfd.demos import load_demonstrations
    from genlfd.frame_choice import image_candidates
    from genlfd.pipeline import train
    from genlfd.sim.teacher import record_demonstrations

    folder = tmp_path / "demos"
    record_demonstrations(get_task("two-obstacles"), folder, 10, seed=1)
    tr = load_demonstrations(folder).training_set()
    frames, groups, _, _ = image_candidates(tr)
    assert frames.complete[:int(frames.complete.sum())].all()  # the complete frames come first
    assert not frames.complete.all()

    def on(group, name):  # the group's lead within 6 cm of the object's centre wherever it is seen
        lead = groups.lead_poses([group])[:, 0]
        true = np.array([tr.known_frames[name][m][:2] for m in range(len(tr))])
        seen = np.isfinite(lead[:, 0])
        return seen.sum() >= len(tr) - 2 and np.hypot(*(lead[seen, :2] - true[seen]).T).max() < 0.06

    complete_on_obstacle2 = [g for g in range(groups.n_groups) if groups.complete[g] and on(g, "obstacle2")]
    assert complete_on_obstacle2 == []  # the reason it was never found before
    task_model, summary = train(folder, seed=1)
    assert summary["dropped_inconsistent"] == {}  # so its groups are the ones above
    kept = {o.frame.group: o for o in task_model.obstacles}
    assert any(on(g, "obstacle2") and not groups.complete[g] for g in kept), summary["obstacle_choice"]
    assert any(on(g, "obstacle") for g in kept)
    relevant = [s.group for s in task_model.frames if s.kind == "group"]
    assert all(groups.complete[g] for g in relevant)
    assert sorted(n for g in relevant for n in ("cube", "box") if on(g, n)) == ["box", "cube"]
    # The model file keeps the partly seen frames (keypoint index -1, NaN where not seen), and the
    # loaded model finds the obstacles in an image as the trained one does.
    from genlfd import TaskModel
    from genlfd.pipeline import reproduce

    task_model.save(tmp_path / "two.model")
    loaded = TaskModel.load(tmp_path / "two.model")
    ds = load_demonstrations(folder)
    image, depth = ds.images[-1], ds.depth[-1]
    a, found_a = reproduce(task_model, image=image, depth=depth)
    b, found_b = reproduce(loaded, image=image, depth=depth)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(found_a.obstacles, found_b.obstacles)
    assert np.isfinite(found_a.obstacles).all()  # both obstacles are in the validation scene


def test_an_obstacle_beside_every_demonstration_is_kept_out_like_the_one_they_went_round(tmp_path):
    """Seed 1's five two-obstacles demonstrations: obstacle2 stands beside all five, so no held-out
    path meets it and its own judgement has no evidence. It is kept out like the obstacle the
    teacher went round (genlfd::clearance_like): at the teacher's clearance, on the teacher's side;
    in a new scene with obstacle2 in the way, the path keeps that distance from it, where the
    model without that keep-out runs through it."""
    from genlfd.demos import load_demonstrations
    from genlfd.pipeline import regress, train
    from genlfd.sim.tasks.obstacle import SAFE_DISTANCE
    from genlfd.sim.teacher import record_demonstrations
    from genlfd.sim.workcell import ObjectPose

    task = get_task("two-obstacles")
    folder = tmp_path / "demos"
    record_demonstrations(task, folder, 5, seed=1)
    known = load_demonstrations(folder).training_set().known_frames
    scenes = [{n: ObjectPose(known[n][m][0], known[n][m][1], known[n][m][3]) for n in known} for m in range(5)]
    assert not any("obstacle2" in task.in_the_way(p) for p in scenes)  # the case this test is about
    task_model, summary = train(folder, frames="known")
    kept = {o.frame.name: o for o in task_model.obstacles}
    assert sorted(kept) == ["obstacle", "obstacle2"]
    rows = {r["frame"]: r for r in summary["obstacle_choice"]}
    assert rows["obstacle"]["like"] is None and rows["obstacle2"]["like"] == "obstacle"
    assert abs(kept["obstacle2"].radius - SAFE_DISTANCE) < 0.005  # known frames: no keypoints' reach
    assert kept["obstacle2"].side == kept["obstacle"].side
    poses = next(p for p in task.scene_poses(seed=5, n=50) if task.in_the_way(p) == ["obstacle2"])
    leads = [(poses[n].x, poses[n].y, poses[n].yaw) for n in task_model.frame_names]
    o, o2 = poses["obstacle"], poses["obstacle2"]
    path = regress(task_model, leads, obstacles=[(o.x, o.y, o.yaw), (o2.x, o2.y, o2.yaw)])
    low = path[:, 3] < 0.3  # below the block's top (0.28 m) and then some: where it could be hit
    assert np.hypot(path[low, 1] - o2.x, path[low, 2] - o2.y).min() >= kept["obstacle2"].radius - 1e-9
    unseen = regress(task_model, leads, obstacles=[(o.x, o.y, o.yaw), (np.nan, np.nan, np.nan)])
    assert np.hypot(unseen[low, 1] - o2.x, unseen[low, 2] - o2.y).min() < kept["obstacle2"].radius


def test_a_straightened_detour_is_timed_as_the_teacher_times_the_straight_path():
    """The teacher draws at constant speed, so in a scene with the obstacle in the way it reaches
    the grasp 2-6 samples earlier than in the same scene without it. Straightened
    (genlfd::straighten_detour) the demonstration keeps that timing; re-timed
    (genlfd::retime_reshaped) it grasps within one sample of the obstacle-free teacher."""
    from genlfd import _genlfd
    from genlfd.sim.tasks.obstacle import SAFE_DISTANCE
    from genlfd.sim.waypoints import grasp_index
    from genlfd.sim.workcell import OBSTACLE

    task = get_task("obstacle")
    scenes = [p for p in task.scene_poses(seed=1, n=30) if task.in_the_way(p)][:10]
    assert len(scenes) == 10
    for poses in scenes:
        detour = ScriptedTeacher(task).path(poses)
        free = grasp_index(ScriptedTeacher(task.without_obstacles()).path(poses))
        o = poses["obstacle"]
        xyz = np.ascontiguousarray(detour[:, 1:4])
        straight, moved = _genlfd.keep_out.straighten_detour(xyz, (o.x, o.y), SAFE_DISTANCE, OBSTACLE[2])
        assert moved > 0
        assert grasp_index(detour) <= free - 2
        retimed = _genlfd.timing.retime_reshaped(xyz, np.column_stack([straight, detour[:, 4]]))
        assert abs(grasp_index(np.column_stack([detour[:, 0], retimed])) - free) <= 1
