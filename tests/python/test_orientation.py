"""Orientation-less frames, anchors and the yaw order, against scenes built here by hand: an
object grasped at a point off its keypoint whatever its turn (orientation-less), one approached
along its own axis (oriented), and a yaw with a known symmetry."""

from __future__ import annotations

import numpy as np
import pytest

import genlfd
from genlfd.errors import InvalidInput
from genlfd.orientation import choose_frames, choose_orientations, yaw_order
from genlfd.task_model import FrameSpec

T = np.round(np.linspace(0.01, 2.0, 200), 10)


def _rot(a):
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def _scenes(n=6, seed=0, grasp_local=(0.02, -0.015), approach_oriented=False):
    """Frame 0: an object with a random turn whose keypoint lies off the grasp point. Frame 1: a
    container; the path goes from the grasp to the container's centre. With approach_oriented the
    path reaches the grasp along the object's own x axis (so its turn matters)."""
    rng = np.random.default_rng(seed)
    paths, poses = [], []
    for _ in range(n):
        obj = np.array([rng.uniform(0.3, 0.5), rng.uniform(-0.3, -0.1), rng.uniform(-np.pi, np.pi)])
        box = np.array([rng.uniform(0.3, 0.5), rng.uniform(0.1, 0.3), rng.uniform(-np.pi, np.pi)])
        grasp = obj[:2] + _rot(obj[2]) @ np.asarray(grasp_local)
        start = grasp + (_rot(obj[2]) @ np.array([0.12, 0.0]) if approach_oriented else np.array([-0.12, 0.0]))
        s = np.clip(T / 0.6, 0, 1)[:, None]
        u = np.clip((T - 1.0) / 0.8, 0, 1)[:, None]
        xy = (1 - s) * start + s * grasp
        xy = (1 - u) * xy + u * box[:2]
        z = 0.1 + 0.05 * np.sin(T)
        g = ((T > 0.6) & (T < 1.8)).astype(float)
        paths.append(np.column_stack([T, xy, z, g]))
        poses.append(np.stack([obj, box]))
    return np.stack(paths), np.stack(poses)


SPECS = [FrameSpec("object", "group", group=0), FrameSpec("box", "group", group=1)]


def _shrink(angles, turn=np.radians(5)):
    """The prior's factor h / (h + M turn^2), h = M (1 - |mean exp(i angle)|^2) (anchor.hpp)."""
    M = len(angles)
    h = M * (1 - abs(np.mean(np.exp(1j * np.asarray(angles)))) ** 2)
    return h / (h + M * turn ** 2)


def test_anchor_recovers_the_grasp_point_in_the_keypoint_frame():
    paths, poses = _scenes()
    exact = genlfd.orientation_free_anchor(paths[:, :, 1:3], poses[:, 0], turn=1e-9)
    np.testing.assert_allclose(exact, (0.02, -0.015), atol=1e-5)
    anchor = genlfd.orientation_free_anchor(paths[:, :, 1:3], poses[:, 0])
    np.testing.assert_allclose(anchor, np.asarray(exact) * _shrink(poses[:, 0, 2]), atol=1e-12)


def test_an_object_grasped_from_any_side_is_orientation_less_at_its_grasp_point():
    paths, poses = _scenes()
    specs, table = choose_orientations(paths, poses, SPECS, n_components=6, seed=0)
    assert not specs[0].oriented and not specs[1].oriented, table
    np.testing.assert_allclose(specs[0].anchor, np.array((0.02, -0.015)) * _shrink(poses[:, 0, 2]), atol=1e-5)
    assert len(table) == 4  # every combination was judged
    # The chosen combination is the lowest leave-one-out cost.
    assert min(r["loo_cost_m"] for r in table) == next(r["loo_cost_m"] for r in table
                                                        if sorted(r["orientation_less"]) == ["box", "object"])


def test_an_object_approached_along_its_own_axis_stays_oriented():
    paths, poses = _scenes(approach_oriented=True)
    specs, table = choose_orientations(paths, poses, SPECS, n_components=6, seed=0)
    assert specs[0].oriented, table
    assert specs[0].anchor == (0.0, 0.0)


def test_choose_frames_leaves_out_a_frame_the_path_ignores():
    paths, poses = _scenes()
    rng = np.random.default_rng(5)
    distractor = np.column_stack([rng.uniform(0.2, 0.6, len(poses)), rng.uniform(-0.3, 0.3, len(poses)),
                                  rng.uniform(-np.pi, np.pi, len(poses))])
    three = np.concatenate([poses[:, :1], distractor[:, None], poses[:, 1:]], axis=1)
    specs = [SPECS[0], FrameSpec("distractor", "group", group=2), SPECS[1]]
    chosen, picked, table = choose_frames(paths, three, specs, 2, n_components=6, seed=0)
    assert chosen == [0, 2] and [s.name for s in picked] == ["object", "box"], table
    with pytest.raises(InvalidInput, match="too many"):
        choose_frames(paths, np.repeat(three, 3, axis=1), specs * 3, 2, n_components=6)


def test_yaw_order_is_the_symmetry_the_demonstrations_show():
    rng = np.random.default_rng(1)
    angles = rng.uniform(-np.pi, np.pi, (6, 1))
    four_fold = angles + 0.3 + rng.integers(0, 4, (6, 1)) * np.pi / 2  # any of four sides
    assert yaw_order(np.repeat(four_fold, 50, axis=1), angles) == 4
    one_way = angles + 0.3 + np.radians(rng.normal(0, 2, (6, 1)))
    assert yaw_order(np.repeat(one_way, 50, axis=1), angles) == 1
    half_turn = angles + 0.3 + rng.integers(0, 2, (6, 1)) * np.pi
    assert yaw_order(np.repeat(half_turn, 50, axis=1), angles) == 2
    with pytest.raises(InvalidInput):
        yaw_order(np.zeros((3, 5)), np.zeros((4, 1)))


def test_at_most_two_frames_keeps_both_when_the_path_needs_both():
    """From the grasp to the container: neither frame alone explains the path, so the pair wins
    the one-standard-error rule, and the table holds every single frame and every pair."""
    paths, poses = _scenes()
    rng = np.random.default_rng(5)
    distractor = np.column_stack([rng.uniform(0.2, 0.6, len(poses)), rng.uniform(-0.3, 0.3, len(poses)),
                                  rng.uniform(-np.pi, np.pi, len(poses))])
    three = np.concatenate([poses[:, :1], distractor[:, None], poses[:, 1:]], axis=1)
    specs = [SPECS[0], FrameSpec("distractor", "group", group=2), SPECS[1]]
    chosen, _, table = choose_frames(paths, three, specs, ("at most", 2), n_components=6, seed=0)
    assert chosen == [0, 2], table
    assert sorted(len(r["frames"]) for r in table) == [1, 1, 1, 2, 2, 2]
    assert all(r["loo_se_m"] >= 0 for r in table)


def test_at_most_two_frames_takes_one_when_the_path_depends_on_one_object():
    """A path that stays on one object (traced along it, as a glue bead) with a random second frame
    beside it: the single object is within one standard error of any pair, so it alone is kept."""
    rng = np.random.default_rng(2)
    paths, poses = [], []
    for _ in range(6):
        book = np.array([rng.uniform(0.3, 0.5), rng.uniform(-0.2, 0.2), rng.uniform(-np.pi, np.pi)])
        other = np.array([rng.uniform(0.2, 0.6), rng.uniform(-0.3, 0.3), rng.uniform(-np.pi, np.pi)])
        local = np.column_stack([np.linspace(-0.1, 0.1, len(T)), np.full(len(T), -0.07)])
        xy = book[:2] + local @ _rot(book[2]).T + rng.normal(0, 0.001, (len(T), 2))
        paths.append(np.column_stack([T, xy, np.full(len(T), 0.045), np.ones(len(T))]))
        poses.append(np.stack([other, book]))
    specs = [FrameSpec("other", "group", group=0), FrameSpec("book", "group", group=1)]
    chosen, picked, table = choose_frames(np.stack(paths), np.stack(poses), specs, ("at most", 2), n_components=6,
                                          seed=0)
    assert chosen == [1] and picked[0].oriented, table  # the spine turns with the book
    with_pair = next(r for r in table if len(r["frames"]) == 2)
    alone = next(r for r in table if r["frames"] == ["book"])
    assert alone["loo_cost_m"] <= with_pair["loo_cost_m"] + alone["loo_se_m"]


def test_each_fold_runs_the_folds_at_once_in_fold_order():
    """Two folds that each wait for the other can only finish when they run at the same time."""
    import os
    import threading

    from genlfd.held_out import each_fold

    if (os.cpu_count() or 1) < 2:
        pytest.skip("one core: each_fold runs the folds one after another")
    barrier = threading.Barrier(2, timeout=30)

    def fold(m):
        barrier.wait()
        return 10 * m

    assert each_fold(fold, 2) == [0, 10]


def test_held_out_reproductions_in_threads_are_those_one_after_another(monkeypatch):
    """The folds fitted at once (plain and ring) give, bit for bit, the reproductions fitted in turn."""
    from genlfd import model_choice, orientation

    paths, poses = _scenes(5)
    at_once = (orientation.held_out_reproductions(paths, poses, SPECS, 4, seed=0),
               model_choice.ring_held_out_reproductions(paths, poses, SPECS, 4, seed=0))
    in_turn = lambda reproduce, n: [reproduce(m) for m in range(n)]  # noqa: E731
    monkeypatch.setattr(orientation, "each_fold", in_turn)
    monkeypatch.setattr(model_choice, "each_fold", in_turn)
    one_by_one = (orientation.held_out_reproductions(paths, poses, SPECS, 4, seed=0),
                  model_choice.ring_held_out_reproductions(paths, poses, SPECS, 4, seed=0))
    for threaded, serial in zip(at_once, one_by_one):
        assert len(threaded) == len(serial) == 5
        for a, b in zip(threaded, serial):
            np.testing.assert_array_equal(a, b)
