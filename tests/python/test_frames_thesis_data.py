"""Frames, groups and the consistency check on the thesis's own images (../shared/data)."""

from pathlib import Path

import numpy as np
import pytest

from genlfd import _genlfd
from genlfd.demos import load_demonstrations
from genlfd.frames_from_images import CandidateFrames, check_consistency

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "thesis-tasks"
TASKS = ("cubeinbox3", "cubeinbox3OFOF", "handover", "handoverOFOF")
# The placing tasks end over the box, which has keypoints; the handover tasks end at a hand, which
# the keypoint groups do not follow (the hand detector does).
END_ON_KEYPOINT_OBJECT = {"cubeinbox3": True, "cubeinbox3OFOF": True, "handover": False, "handoverOFOF": False}

pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason=f"thesis data not found at {DATA}")


class Task:
    """One task's demonstrations, keypoints detected once and reused by every test."""

    def __init__(self, name):
        self.name = name
        self.all = load_demonstrations(DATA / name)
        det = _genlfd.vision.KeypointDetector("sift")
        self.keypoints = [det.detect(im) for im in self.all.images]
        pos = [self.all.position_of(i) for i in self.all.training]
        self.training = self.all.training_set()
        self.frames = CandidateFrames.from_images(self.training.images, self.training.camera,
                                                  keypoints=[self.keypoints[p] for p in pos])
        self.groups = self.frames.group()
        everything = CandidateFrames.from_images(self.all.images, self.all.camera, keypoints=self.keypoints)
        self.report = check_consistency(self.all, everything.group())


@pytest.fixture(scope="session")
def tasks():
    return {name: Task(name) for name in TASKS}


def _spread(local):
    """RMS distance (metres) of points (M, 2) from their mean: the 2-D standard deviation."""
    return float(np.sqrt(np.mean(np.sum((local - local.mean(axis=0)) ** 2, axis=1))))


def _best_group(task, row, keep):
    tr = task.training
    pts = np.array([p[row, [tr.column("x"), tr.column("y")]] for p in tr.paths])
    spreads = [_spread(task.groups.express(pts, g)[keep]) for g in range(task.groups.n_groups)]
    g = int(np.argmin(spreads))
    return g, spreads[g]


@pytest.mark.parametrize("name", TASKS)
def test_a_group_holds_the_path_start_and_end(tasks, name):
    task = tasks[name]
    # Demonstrations whose image shows another scene cannot hold anything; the consistency check
    # finds them from images and paths (test below), not from task.json.
    keep = [m for m, i in enumerate(task.training.indices) if i not in task.report.flagged]
    assert len(keep) >= 4
    g, spread = _best_group(task, 0, keep)
    assert spread <= 0.010, f"{name}: start spread {spread * 1000:.1f} mm in group {g}"
    assert g != int(np.argmax(task.groups.sizes)), "the start must be held by an object, not by the table"
    if END_ON_KEYPOINT_OBJECT[name]:
        g_end, spread_end = _best_group(task, -1, keep)
        assert spread_end <= 0.010, f"{name}: end spread {spread_end * 1000:.1f} mm in group {g_end}"
        assert g_end != g, "the cube and the box are different objects"


def test_consistency_check_flags_only_the_overwritten_image(tasks):
    flagged = {name: tasks[name].report.flagged for name in TASKS}
    assert flagged == {"cubeinbox3": [], "cubeinbox3OFOF": [2], "handover": [], "handoverOFOF": []}
    assert "mm" in tasks["cubeinbox3OFOF"].report.reasons[2]


def test_consistency_check_uses_images_and_paths_only(tasks):
    import copy

    ds = copy.copy(tasks["cubeinbox3OFOF"].all)
    ds.metadata = {"known_issues": ["demonstration 4's image does not match its path"]}
    everything = CandidateFrames.from_images(ds.images, ds.camera, keypoints=tasks["cubeinbox3OFOF"].keypoints)
    assert check_consistency(ds, everything.group()).flagged == [2]
    # swapping two paths of a sound task makes both demonstrations disagree with their images
    task = tasks["cubeinbox3"]
    ds = copy.copy(task.all)
    everything = CandidateFrames.from_images(ds.images, ds.camera, keypoints=task.keypoints)
    ds.paths = list(ds.paths)
    ds.paths[0], ds.paths[3] = ds.paths[3], ds.paths[0]
    assert set(check_consistency(ds, everything.group()).flagged) >= {1, 4}


@pytest.mark.parametrize("name", TASKS)
def test_frames_and_groups_are_sane(tasks, name):
    task = tasks[name]
    f, g = task.frames, task.groups
    assert f.n_frames >= 100 and f.n_images == 5
    assert f.positions.shape == (5, f.n_frames, 2) and np.all(np.isfinite(f.positions))
    # the table does not move: its group is the largest and its frames keep their world position
    table = int(np.argmax(g.sizes))
    mem = g.members[table]
    assert np.median(np.ptp(f.positions[:, mem], axis=0)) < 0.001
    assert g.sizes.sum() == f.n_frames
    thesis = f.group("thesis")
    assert thesis.n_groups <= 25


def test_a_trays_rim_and_floor_are_one_object_once_their_parallax_is_fitted(tasks):
    """cubeinbox3OFOF's tray has keypoints on its rim and on its floor, 2-3 cm lower. Mapped onto
    one plane they drift apart by parallax as the tray moves, so without a height they are two
    groups; with it, one group whose members sit at two heights and keep their offsets rigidly."""
    task = tasks["cubeinbox3OFOF"]
    tr = task.training.select([i for i in task.training.indices if i not in task.report.flagged])
    frames = CandidateFrames.from_images(tr.images, tr.camera)
    flat, groups = frames.group(parallax=False), frames.group()
    # the tray: the group holding every path's end (as _best_group, on these four demonstrations)
    ends = np.array([p[-1, [tr.column("x"), tr.column("y")]] for p in tr.paths])
    spreads = [_spread(groups.express(ends, g)) for g in range(groups.n_groups)]
    tray = int(np.argmin(spreads))
    assert spreads[tray] <= 0.010
    members = groups.members[tray]
    heights = groups.heights_m[members]
    assert np.ptp(heights) >= 0.015, "rim and floor are centimetres apart"
    assert groups.offset_spread_m[tray].max() < 0.002  # the tolerance the group stands for
    assert len({int(flat.group_of[f]) for f in members}) >= 2, "on the plane alone the tray splits"
    assert groups.n_groups < flat.n_groups
    # every other task's groups are those of the plane: no pair needed a height there
    for name in ("cubeinbox3", "handover", "handoverOFOF"):
        t = tasks[name]
        plain = t.frames.group(parallax=False)
        assert [list(m) for m in t.groups.members] == [list(m) for m in plain.members], name
