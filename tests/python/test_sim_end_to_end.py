"""End to end in the simulator, through the camera: teach (with distractors), train on image
frames, test in new scenes beside the oracle and the baseline; the policy sees only observations."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import os

import numpy as np
import pytest

from genlfd.cli import main as cli_main
from genlfd.errors import FrameNotFound, InvalidInput
from genlfd.observation import Observation
from genlfd.sim import Scene, get_task
from genlfd.sim.evaluation import FAILURES, evaluate, evaluation_poses, run_trial
from genlfd.sim.executor import Executor
from genlfd.sim.policy import CameraPolicy
from genlfd.sim.run import run_demo, train_contenders
from genlfd.sim.teacher import record_demonstrations

TASK = get_task("pick-and-place")


@pytest.fixture(scope="module")
def scene():
    s = Scene()
    yield s
    s.close()


@pytest.fixture(scope="module")
def trained(scene, tmp_path_factory):
    folder = tmp_path_factory.mktemp("sim") / "demos"
    record_demonstrations(TASK, folder, 5, seed=1, scene=scene)
    return (folder, *train_contenders(folder, TASK, "image", seed=1))


def test_image_model_chooses_the_cube_and_box_not_a_distractor(trained):
    folder, task_model, summary, truth, _ = trained
    owners = truth.describe()
    # Ground truth (scoring only): every relevant frame sits on a task object, one on each.
    assert sorted(owners.values()) == ["box", "cube"], (owners, summary.get("frame_choice"))
    assert not truth.distractor_relevant
    # Both are orientation-less (square objects approached from above), anchored off their keypoint,
    # and the grasp yaw is learnt with the cube's four-fold symmetry.
    assert all(summary["orientation_less"].values())
    assert task_model.yaw_order == 4


def test_camera_policy_succeeds_in_new_scenes_like_the_oracle(scene, trained):
    _, task_model, _, truth, contenders = trained
    result = evaluate(TASK, contenders, trials=4, seed=3, scene=scene, truth=truth, task_model=task_model)
    model, oracle, fixed = result["model"], result["oracle"], result["fixed_path"]
    assert set(model["failures"]) == set(FAILURES)
    assert model["success_rate"] >= 3 / 4, [(o.failure, o.detail) for o in model["trials"] if not o.success]
    assert abs(model["success_rate"] - oracle["success_rate"]) <= 1 / 4
    assert fixed["success_rate"] <= 1 / 4
    loc = model["localisation"]
    assert loc["median_m"] < 0.003 and loc["yaw_median_deg"] < 2 and loc["grasp_yaw_median_deg"] < 3


def test_policy_plans_from_an_observation_only(scene, trained):
    _, task_model, _, _, _ = trained
    policy = CameraPolicy(task_model)
    with pytest.raises(InvalidInput, match="Observation"):
        policy.plan(scene)  # the simulator itself is not something a policy can look at
    with pytest.raises(InvalidInput, match="camera"):
        Observation(rgb=np.zeros((4, 4, 3), np.uint8), depth=None, camera=scene)
    scene.place(evaluation_poses(TASK, 0, 0))
    obs = scene.observe()
    assert not obs.rgb.flags.writeable
    plan = policy.plan(obs)
    assert plan.path.shape == (200, 6) and np.isfinite(plan.path).all()
    # The code path from observation to plan never imports the simulator.
    for module in ("observation.py", "pipeline.py", "task_model.py", "orientation.py", "fitting.py"):
        tree = ast.parse((Path(__import__("genlfd").__file__).parent / module).read_text())
        names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
        names += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
        assert not any(name.startswith("genlfd.sim") or name.startswith("pybullet") for name in names), module


def test_a_scene_without_the_cube_fails_naming_what_is_missing(scene, trained):
    _, task_model, _, truth, contenders = trained
    poses = evaluation_poses(TASK, 0, 1)
    poses["cube"] = type(poses["cube"])(2.0, 2.0, 0.0)  # off the table, out of view
    out = run_trial(scene, TASK, contenders["model"](scene), Executor(scene), poses, truth=truth)
    assert not out.success and out.failure == "object_not_found"
    cube_frame = next(n for n, o in truth.describe().items() if o == "cube")
    assert cube_frame in out.detail


def test_evaluate_command_prints_json_with_oracle_and_baseline(capsys):
    assert cli_main(["evaluate", "--task", "pick-and-place", "--trials", "2", "--seed", "2", "--json"]) == 0
    out = capsys.readouterr().out
    data = json.loads(out.strip().splitlines()[-1])
    assert data["frames"] == "image" and data["n_trials"] == 2 and set(data["failures"]) == set(FAILURES)
    for key in ("oracle_success_rate", "fixed_path_success_rate", "localisation"):
        assert key in data
    assert set(data["localisation"]) >= {"median_m", "p95_m", "yaw_median_deg", "grasp_yaw_median_deg"}
    assert "fixed-path baseline" in out and "oracle" in out


def test_unknown_task_on_the_command_line_lists_the_known_ones(capsys):
    assert cli_main(["evaluate", "--task", "juggle", "--trials", "1"]) == 2
    err = capsys.readouterr().err
    assert "juggle" in err and "pick-and-place" in err
    assert cli_main(["teach", "--task", "juggle", "-o", "/tmp/never-written"]) == 2


def test_demo_run_writes_the_report(tmp_path):
    summary = run_demo(tmp_path / "report", seed=1, n_scenes=2, show_progress=False)
    index = (tmp_path / "report" / "index.html").read_text()
    assert "demos/demo_5.png" in index and "tests/scene_1.png" in index
    umask = os.umask(0)
    os.umask(umask)
    for rel in ("demos/demo_1.png", "tests/scene_0.png", "summary.json", "index.html", "demonstrations/task.json",
                "task.model"):
        assert (tmp_path / "report" / rel).is_file(), rel
        # every file through one atomic writer, with the umask's ordinary permissions (not 0600)
        assert (tmp_path / "report" / rel).stat().st_mode & 0o777 == 0o666 & ~umask, rel
    assert summary["frames"] == "image" and "oracle_success_rate" in summary


def test_a_third_covered_object_is_still_located_through_its_group(scene, trained):
    """Thesis section 5.2: cover a third of each relevant object's top face from four sides; the
    found lead stays within 3 mm of its true pose (through the group where the lead is hidden).
    Measured over 48 covered scenes (6 scenes x 4 sides x 2 objects): 48 located."""
    _, task_model, _, truth, _ = trained
    policy = CameraPolicy(task_model)
    located, inferred = 0, 0
    for k, side in enumerate((0.0, np.pi / 2, np.pi, -np.pi / 2)):
        poses = evaluation_poses(TASK, 5, k)
        for obj in ("cube", "box"):
            scene.place(poses)
            scene.cover(obj, 1 / 3, side)
            try:
                plan = policy.plan(scene.observe())
            except FrameNotFound:
                continue
            rows = truth.localisation(plan.found.poses, scene)
            assert len(rows) == 2 and all(r["position_m"] < 0.003 for r in rows), (obj, side, rows)
            located += 1
            inferred += int((~plan.found.seen).sum())
    assert located == 8 and inferred >= 1  # some lead was hidden and found through its group


def test_known_frames_are_read_from_the_scene_being_planned(scene, trained, tmp_path):
    """--frames known: the model is handed each test scene's own true poses (not the last scene's)."""
    folder = trained[0]
    task_model, _, truth, contenders = train_contenders(folder, TASK, "known", seed=1)
    result = evaluate(TASK, contenders, trials=2, seed=3, scene=scene, truth=truth, task_model=task_model)
    loc = result["model"]["localisation"]
    assert loc["median_m"] < 1e-6 and result["model"]["success_rate"] == 1.0
