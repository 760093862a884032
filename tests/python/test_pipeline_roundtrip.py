"""train -> save -> load -> reproduce on a generated folder, for both frame sources; occlusion and a
missing object. Expectations come from the generator's ground truth (true object poses)."""

import numpy as np
import pytest

pytest.importorskip("genlfd._genlfd")
import genlfd  # noqa: E402

if not hasattr(genlfd._genlfd, "vision"):
    pytest.skip("needs the vision build", allow_module_level=True)

from genlfd.datasets.scenes import TABLE_BGR, make_scenes, write_scene_demos  # noqa: E402
from genlfd.errors import FrameNotFound  # noqa: E402
from genlfd.pipeline import find_frames, regress, reproduce, train  # noqa: E402
from genlfd.task_model import TaskModel  # noqa: E402

VAL = 5  # 0-based position of the validation demonstration (the 6th)


@pytest.fixture(scope="module")
def scenes():
    return make_scenes(n_images=6, n_objects=3, seed=1)


@pytest.fixture(scope="module")
def folder(scenes, tmp_path_factory):
    return write_scene_demos(tmp_path_factory.mktemp("demos") / "scenes", scenes)


@pytest.fixture(scope="module")
def image_model(folder, tmp_path_factory):
    tm, summary = train(folder, frames="image", seed=0)
    path = tmp_path_factory.mktemp("model") / "image.json"
    tm.save(path)
    return tm, summary, path


@pytest.fixture(scope="module")
def known_model(folder, tmp_path_factory):
    tm, summary = train(folder, frames="known", seed=0)
    path = tmp_path_factory.mktemp("model") / "known.json"
    tm.save(path)
    return tm, summary, path


def _object_of(tm, scenes, p):
    """The generated object frame p's lead sits on: the one whose true pose keeps the lead at a
    fixed offset over the training images (ground truth of the generator, not of the model)."""
    lead = tm.image.groups.lead_poses([tm.frames[p].group])[:, 0]
    train = list(tm.info["training"])
    spreads = []
    for o in range(scenes.world_poses.shape[1]):
        obj = scenes.world_poses[[i - 1 for i in train], o]
        local = np.stack([_rot(a).T @ (l[:2] - b[:2]) for l, b, a in zip(lead, obj, obj[:, 2])])
        spreads.append(np.linalg.norm(local - local.mean(0), axis=1).max())
    return f"object{int(np.argmin(spreads))}", float(min(spreads))


def _rot(a):
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def test_image_model_finds_the_two_objects_the_path_uses(image_model, scenes):
    tm, summary, _ = image_model
    # The path goes from object0 to object1; object2 is a distractor.
    owners = [_object_of(tm, scenes, p) for p in range(len(tm.frames))]
    assert sorted(o for o, _ in owners) == ["object0", "object1"]
    assert all(spread < 0.002 for _, spread in owners)
    assert summary["candidate_frames"] > 20 and summary["groups"] >= 3


def test_image_round_trip_reproduces_the_same_path_and_starts_at_the_object(image_model, scenes):
    tm, _, path = image_model
    loaded = TaskModel.load(path)
    assert loaded.frame_names == tm.frame_names and loaded.source == "image"
    img = scenes.images[VAL]
    a, found_a = reproduce(tm, image=img)
    b, found_b = reproduce(loaded, image=img)
    np.testing.assert_array_equal(found_a.poses, found_b.poses)  # restored localiser: identical poses
    np.testing.assert_array_equal(a, b)  # the core's model JSON round-trips bit for bit
    assert b.shape == (200, 5) and np.all((b[:, 4] >= 0) & (b[:, 4] <= 1))
    start_true = scenes.world_poses[VAL, 0, :2]
    assert np.linalg.norm(b[0, 1:3] - start_true) < 0.005  # path starts above object0 (5 mm)


def test_known_round_trip_matches_the_in_memory_model(known_model, scenes):
    tm, _, path = known_model
    loaded = TaskModel.load(path)
    poses = {n: tuple(scenes.world_poses[VAL, int(n[-1])]) for n in loaded.frame_names}
    a, _ = reproduce(tm, known=poses)
    b, _ = reproduce(loaded, known=poses)
    np.testing.assert_array_equal(a, b)
    assert np.linalg.norm(b[0, 1:3] - scenes.world_poses[VAL, 0, :2]) < 0.005


def test_image_frames_agree_with_true_frames(image_model, scenes):
    """Both sources describe one scene: each relevant lead found in the validation image sits at
    the same place on its true object as in the training images (within 2 mm = 4 px at 0.5 mm/px)."""
    tm, _, _ = image_model
    found = find_frames(tm, image=scenes.images[VAL])
    train = [i - 1 for i in tm.info["training"]]
    for p, spec in enumerate(tm.frames):
        name, _ = _object_of(tm, scenes, p)
        o = int(name[-1])
        lead = tm.image.groups.lead_poses([spec.group])[:, 0]
        obj = scenes.world_poses[train, o]
        offset = np.mean([_rot(b[2]).T @ (l[:2] - b[:2]) for l, b in zip(lead, obj)], axis=0)
        truth = scenes.world_poses[VAL, o]
        expected = truth[:2] + _rot(truth[2]) @ offset
        assert np.linalg.norm(found.poses[p, :2] - expected) < 0.002


def _lead_pixel(tm, image, frame):
    loc = tm.localiser().localise(image)
    k = list(loc.groups).index(tm.frames[frame].group)
    return loc.pixels[k]


def test_hidden_lead_is_inferred_from_its_group(image_model, scenes):
    tm, _, _ = image_model
    img = scenes.images[VAL].copy()
    p = next(i for i in range(len(tm.frames)) if _object_of(tm, scenes, i)[0] == "object0")
    u, v = np.rint(_lead_pixel(tm, img, p)).astype(int)
    import cv2

    cv2.circle(img, (int(u), int(v)), 10, TABLE_BGR, -1)  # cover the lead keypoint only
    path, found = reproduce(tm, image=img)
    assert found.inferred[p]
    assert np.linalg.norm(path[0, 1:3] - scenes.world_poses[VAL, 0, :2]) < 0.005


def test_missing_object_raises_frame_not_found_naming_it(image_model, scenes):
    tm, _, _ = image_model
    img = scenes.images[VAL].copy()
    img[scenes.masks[VAL, 1]] = TABLE_BGR  # object1 removed from the scene
    p = next(i for i in range(len(tm.frames)) if _object_of(tm, scenes, i)[0] == "object1")
    with pytest.raises(FrameNotFound) as info:
        reproduce(tm, image=img)
    msg = str(info.value)
    assert f"group {tm.frames[p].group}" in msg and tm.frames[p].name in msg


def test_regress_is_tp_gmr_of_the_core(known_model, scenes):
    """The pipeline's path is the core's TP-GMR for the model frames of those lead poses (each at
    its anchor in the lead's frame, with the lead's angle or none: orientation-less), under the
    smoothness train learnt; the gripper as regressed; time column = the model grid."""
    tm, _, _ = known_model
    poses = [scenes.world_poses[VAL, int(n[-1])] for n in tm.frame_names]
    frames = []
    for spec, (x, y, a) in zip(tm.frames, poses):
        ox, oy = np.array([x, y]) + _rot(a) @ np.asarray(spec.anchor)
        frames.append(genlfd.Frame.planar(ox, oy, a if spec.oriented else 0.0))
    means, covariances = (np.asarray(a) for a in tm.model.reproduce(frames))
    want = means[:, :3]
    if tm.smoothness is not None:  # x-y-z made the most probable under the demonstrations' smoothness
        want = genlfd.smooth_path(want, covariances[:, :3, :3], tm.model.time_grid_, tm.smoothness)
    path = regress(tm, poses)
    np.testing.assert_allclose(path[:, 1:4], want)
    np.testing.assert_allclose(path[:, 4], np.clip(means[:, 3], 0, 1))
    np.testing.assert_allclose(path[:, 0], tm.model.time_grid_)


def test_train_detects_each_image_once(folder, image_model, monkeypatch, tmp_path):
    """The consistency check over all six images and the candidate frames of the five training
    ones share one keypoint detection per image (detecting the training images twice cost 1.3 s of
    10 on thesis handover), and the model is the one trained before."""
    from genlfd.frames_from_images import candidates

    detected = []
    real = candidates._vision.KeypointDetector

    class Counting:
        def __init__(self, *args):
            self._detector = real(*args)

        def detect(self, image):
            detected.append(image.shape)
            return self._detector.detect(image)

        def __getattr__(self, name):
            return getattr(self._detector, name)

    monkeypatch.setattr(candidates._vision, "KeypointDetector", Counting)
    tm, summary = train(folder, frames="image", seed=0)
    assert len(detected) == 6
    assert summary["training"] == [1, 2, 3, 4, 5]
    tm.save(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_bytes() == image_model[2].read_bytes()


def test_many_leads_are_shortlisted_then_judged_held_out(tmp_path):
    """With more leads than pairs one can judge leave-one-out (C(P, 2) > 15), the in-sample search
    shortlists, the held-out judgement decides among the shortlist, and the path's objects win."""
    many = make_scenes(n_images=6, n_objects=7, seed=3, object_size=(70, 100))
    tm, summary = train(write_scene_demos(tmp_path / "many", many), frames="image", seed=0)
    assert len(summary["leads"]) >= 7 and summary["relevance_method"] in ("exhaustive", "rl")
    assert len(summary["frame_choice"]) == 4 + 6  # C(4, 1) + C(4, 2) subsets of the shortlist
    assert sorted(_object_of(tm, many, p)[0] for p in range(len(tm.frames))) == ["object0", "object1"]
