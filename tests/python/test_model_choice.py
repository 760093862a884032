"""genlfd train chooses plain or ring model and K leave-one-out (genlfd.model_choice), obeys an
explicit option, and says what it chose and why.

Two hand-built known-frame tasks, geometry written here:

- **stand-off** (rings win): the path runs straight from a start frame towards a target and stops
  0.1 m short of it; the direction from start to target is drawn from the whole circle and both
  frames' angles are random, so no frame's rotation says where the path goes, only the distance
  to the target does. A ring around the target knows that distance; a plain model cannot know the
  side, so its held-out error is of the order of the stand-off.
- **slide**: from a fixed home the path reaches a point 0.1 m from the target along the target's
  x-axis, then slides a quarter circle at that radius. Which way it slides is the target's
  rotation; a ring that keeps the radius only (the point rule) knows nothing of the direction and
  loses to plain. The ring model of the directed rings (the default) keeps the target oriented
  (it is not flagged orientation-less) and adds, around home, the direction of the path relative
  to the line towards the target, which repeats across demonstrations: it beats plain.
"""

from __future__ import annotations

import numpy as np
import pytest

from genlfd.errors import InvalidInput
from genlfd.frame_spec import FrameSpec
from genlfd.held_out import Scoring, one_standard_error
from genlfd.model_choice import COMPONENT_GRID, choose_timing, ring_leave_one_out_costs, ring_specs
from genlfd.pipeline import train

T = 100
M = 6  # 5 training, 1 validation


def standoff(seed: int):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.02, 2.0, T)
    paths, frames = [], []
    for _ in range(M):
        start = rng.uniform(-0.2, 0.2, 2)
        phi = rng.uniform(0, 2 * np.pi)
        u = np.array([np.cos(phi), np.sin(phi)])
        target = start + 0.4 * u
        xy = start + np.outer(t / t[-1] * 0.3, u) + rng.normal(0, 0.002, (T, 2))
        paths.append(np.column_stack([t, xy, np.full(T, 0.1), np.zeros(T)]))
        frames.append({"start": (*start, 0.0, rng.uniform(-np.pi, np.pi)),
                       "target": (*target, 0.0, rng.uniform(-np.pi, np.pi))})
    return paths, frames


def slide(seed: int):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.02, 2.0, T)
    s = t / t[-1]
    paths, frames = [], []
    for _ in range(M):
        phi, th = rng.uniform(-0.5, 0.5), rng.uniform(-1.5, 1.5)
        target = 0.35 * np.array([np.cos(phi), np.sin(phi)])
        reach = target + 0.1 * np.array([np.cos(th), np.sin(th)])
        a = th + np.clip((s - 0.6) / 0.4, 0, 1) * np.pi / 2
        xy = np.where((s < 0.6)[:, None], (s / 0.6)[:, None] * reach,
                      target + 0.1 * np.column_stack([np.cos(a), np.sin(a)]))
        paths.append(np.column_stack([t, xy + rng.normal(0, 0.002, (T, 2)), np.full(T, 0.1), np.zeros(T)]))
        frames.append({"home": (0.0, 0.0, 0.0, 0.0), "target": (*target, 0.0, th)})
    return paths, frames


def offset_grasp(seed: int):
    """The object is seen through a keypoint 4 cm from the point the path starts at (its grasp
    point), and turns at random; the path leaves the grasp point 0.25 m towards the target, which
    lies in any direction and turns at random too. Only distances are repeatable: from the grasp
    point (not from the keypoint) and from the target."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.02, 2.0, T)
    paths, frames = [], []
    for _ in range(M):
        key, th = rng.uniform(-0.2, 0.2, 2), rng.uniform(-np.pi, np.pi)
        grasp = key + 0.04 * np.array([np.cos(th), np.sin(th)])
        phi = rng.uniform(0, 2 * np.pi)
        u = np.array([np.cos(phi), np.sin(phi)])
        xy = grasp + np.outer(t / t[-1] * 0.25, u) + rng.normal(0, 0.001, (T, 2))
        paths.append(np.column_stack([t, xy, np.full(T, 0.1), np.zeros(T)]))
        frames.append({"object": (*key, 0.0, th), "target": (*(grasp + 0.35 * u), 0.0, rng.uniform(-np.pi, np.pi))})
    return paths, frames


def write_folder(folder, name, task):
    from genlfd.camera import Camera
    from genlfd.demos import DemoFolderWriter

    cam = Camera.from_intrinsics_pose(100.0, 100.0, 31.5, 23.5, 64, 48, [[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0],
                                      [0.0, 0.0, -1.0]], [0.0, 0.0, 1.0], plane_z=0.0)
    w = DemoFolderWriter(folder, name, cam, image_format="png")
    rng = np.random.default_rng(0)
    for path, frames in zip(*task):
        w.add(rng.integers(0, 255, (48, 64, 3), dtype=np.uint8), path, frames=frames)
    w.set_split(list(range(1, M)), [M])
    return w.folder


@pytest.fixture(scope="module")
def standoff_folder(tmp_path_factory):
    return write_folder(tmp_path_factory.mktemp("standoff") / "demos", "standoff", standoff(0))


@pytest.fixture(scope="module")
def ring_task(standoff_folder):
    return train(standoff_folder, frames="known")


@pytest.fixture(scope="module")
def slide_task(tmp_path_factory):
    folder = write_folder(tmp_path_factory.mktemp("slide") / "demos", "slide", slide(2))
    return train(folder, frames="known")


def _row(choice, model, k):
    return next(r for r in choice["table"] if r["model"] == model and r["n_components"] == k)


def test_rings_are_chosen_where_only_the_distance_to_the_target_is_repeatable(ring_task):
    task_model, summary = ring_task
    assert summary["model"] == "ring" and task_model.kind == "ring"
    choice = summary["choices"]["model"]
    assert choice["by"] == "leave-one-out" and choice["value"] == "ring"
    k = summary["n_components"]
    ring, plain = _row(choice, "ring", k), _row(choice, "tpgmm", k)
    # A plain model does not know the side the target lies on: its held-out error is a sizeable
    # part of the 0.1-0.4 m the path spans; a ring knows the distance, and the noise is 2 mm.
    assert ring["loo_cost_m"] < 0.01 < 0.02 < plain["loo_cost_m"]
    assert ring["loo_cost_m"] < plain["loo_cost_m"] - ring["loo_se_m"]


def test_where_the_targets_rotation_carries_the_path_the_ring_model_keeps_it(slide_task):
    task_model, summary = slide_task
    choice = summary["choices"]["model"]
    k = summary["n_components"]
    ring, plain = _row(choice, "ring", k), _row(choice, "tpgmm", k)
    # A ring that knows only the radius loses here, not merely ties: the slide's direction is lost
    # with the rotation. Judged on the same training demonstrations (the folder's first M - 1).
    paths, frames = slide(2)
    poses = np.array([[[f[n][0], f[n][1], f[n][3]] for n in ("home", "target")] for f in frames])
    specs = ring_specs([FrameSpec("home", "known"), FrameSpec("target", "known")])
    scoring = Scoring(summary["choices"]["timing"]["judged"])  # as the table was judged
    point = ring_leave_one_out_costs(np.stack(paths[:M - 1]), poses[:M - 1], specs, k, 0, ring_rule="point",
                                     scoring=scoring)
    assert point.mean() > plain["loo_cost_m"]
    # The directed rings' model keeps the target oriented and wins by more than a standard error.
    assert summary["olf_flags"]["target"] is False
    # Neither test calls it orientation-less: the turns test's held-out gain of its axes is positive.
    tests = summary["olf_tests"]["target"]
    assert tests["thesis_criteria"] is False and tests["turns_gain_nats"] > 0
    assert ring["loo_cost_m"] < plain["loo_cost_m"] - ring["loo_se_m"]
    assert summary["model"] == "ring" and task_model.kind == "ring"


def test_a_ring_sits_at_its_frames_anchor_where_the_path_keeps_its_distance_from_that(tmp_path, ring_task):
    folder = write_folder(tmp_path / "demos", "offset-grasp", offset_grasp(1))
    task_model, summary = train(folder, frames="known")
    choice = summary["choices"]["model"]
    rows = {tuple(r["anchored"]): r for r in choice["table"] if r["model"] == "ring"}
    assert summary["model"] == "ring" and () in rows and ("object",) in rows
    # Round the keypoint the start is 4 cm off, on a side only the target's direction can tell;
    # round the grasp point (the object's anchor, 4 cm along the keypoint's axis) it is at radius 0.
    frames = {s.name: s for s in task_model.frames}
    assert abs(np.hypot(*frames["object"].anchor) - 0.04) < 0.005
    assert rows[("object",)]["loo_cost_m"] < rows[()]["loo_cost_m"] - rows[("object",)]["loo_se_m"]
    # The target's anchor is found from noise (the path never touches it): its ring stays at the lead.
    assert frames["target"].anchor == (0.0, 0.0)
    assert "rings round the anchor of object" in choice["why"]
    # The standoff's anchors are noise too (its frames turn at random, the path holds neither).
    standoff = ring_task[1]["choices"]["model"]
    assert all(s.anchor == (0.0, 0.0) for s in ring_task[0].frames) and "rings round the leads" in standoff["why"]


@pytest.mark.parametrize("fixture", ["ring_task", "slide_task"])
def test_components_are_those_of_least_held_out_error(fixture, request):
    _, summary = request.getfixturevalue(fixture)
    choice = summary["choices"]["n_components"]
    rows = choice["table"]
    assert [r["n_components"] for r in rows] == list(COMPONENT_GRID) and all(r["model"] == "tpgmm" for r in rows)
    # recomputed from the folds: the K whose mean held-out error is least
    expected = min(rows, key=lambda r: np.mean(r["folds_m"]))["n_components"]
    assert choice["value"] == summary["n_components"] == expected and choice["by"] == "leave-one-out"


def test_an_explicit_option_is_obeyed_and_said(standoff_folder):
    task_model, summary = train(standoff_folder, frames="known", model="tpgmm", n_components=5)
    assert summary["model"] == "tpgmm" and summary["n_components"] == 5
    assert task_model.model.n_components == 5
    assert summary["choices"]["model"] == {"value": "tpgmm", "by": "option", "why": "--model tpgmm"}
    assert summary["choices"]["n_components"]["by"] == "option"


def test_the_summary_and_the_printout_say_what_and_why(ring_task, capsys):
    from genlfd.cli.train import print_choices

    _, summary = ring_task
    print_choices(summary["choices"])
    out = capsys.readouterr().out
    k = summary["n_components"]
    assert f"components K: {k} (leave-one-out" in out and "model: ring (leave-one-out" in out
    ring = _row(summary["choices"]["model"], "ring", k)
    assert f"ring, {k}" in out and f"{ring['loo_cost_m'] * 1000:.1f}" in out
    # The stand-off path moves at constant speed and never holds: both timings judged, each said.
    timing = summary["choices"]["timing"]
    assert timing["by"] == "leave-one-out" and f"timing: {timing['value']} (leave-one-out" in out
    assert {(r["judged"], r["timing"]) for r in timing["table"]} == {
        ("as-regressed", "as-regressed"), ("as-regressed", "constant-speed"), ("constant-speed", "constant-speed")}
    assert "constant-speed (choices judged constant-speed)" in out
    assert ring_task[0].info["choices"] == summary["choices"]  # kept in the model file's metadata


def test_the_ring_models_direction_estimate_is_the_one_of_least_held_out_error(ring_task, capsys):
    from genlfd.cli.train import print_choices

    task_model, summary = ring_task
    choice = summary["choices"]["direction_estimate"]
    rows = {r["direction_estimate"]: r["loo_cost_m"] for r in choice["table"]}
    assert set(rows) == {"demonstrated", "chance-corrected"} and choice["by"] == "leave-one-out"
    assert choice["value"] == min(rows, key=rows.get)
    assert task_model.model.direction_estimate == choice["value"]  # what the file reproduces with
    print_choices(summary["choices"])
    assert f"ring direction: {choice['value']} (leave-one-out" in capsys.readouterr().out


def test_one_standard_error_rule():
    rows = [{"k": 4, "loo_cost_m": 0.030, "loo_se_m": 0.004}, {"k": 6, "loo_cost_m": 0.027, "loo_se_m": 0.002},
            {"k": 8, "loo_cost_m": 0.020, "loo_se_m": 0.005}, {"k": 10, "loo_cost_m": None, "loo_se_m": None}]
    # best 0.020 + 0.005 = 0.025: only K=8 is within; among the first two, 0.027 + 0.002 leaves K=4 out
    assert one_standard_error(rows, lambda r: (r["k"],))["k"] == 8
    assert one_standard_error(rows[:2], lambda r: (r["k"],))["k"] == 6
    assert one_standard_error(rows[:2] + [{"k": 2, "loo_cost_m": 0.028, "loo_se_m": 0.01}], lambda r: (r["k"],))["k"] == 2
    with pytest.raises(InvalidInput, match="no candidate"):
        one_standard_error(rows[3:], lambda r: (r["k"],))
    # Paired: K=4 loses to K=8 on every fold by 2-4 mm, though the folds spread far more than that.
    paired = [{"k": 4, "loo_cost_m": 0.043, "loo_se_m": 0.016, "folds_m": [0.012, 0.033, 0.084, 0.022, 0.064]},
              {"k": 8, "loo_cost_m": 0.040, "loo_se_m": 0.016, "folds_m": [0.010, 0.030, 0.080, 0.019, 0.061]}]
    assert one_standard_error(paired, lambda r: (r["k"],))["k"] == 8
    # ... and where it wins on some folds and loses on others, the simpler one is kept.
    mixed = [dict(paired[0], loo_cost_m=0.0404, folds_m=[0.006, 0.033, 0.078, 0.023, 0.062]), paired[1]]
    assert one_standard_error(mixed, lambda r: (r["k"],))["k"] == 4


class _Groups:
    """Just what the group-size choice reads of genlfd.frames_from_images.FrameGroups."""

    def __init__(self, sizes):
        self.sizes = np.array(sizes)
        self.n_groups = len(sizes)
        self.leads = np.arange(len(sizes))
        self.complete = np.ones(len(sizes), bool)  # every group seen in every image

    def lead_poses(self, keep):
        return np.zeros((5, len(keep), 3))


class _Candidates:
    def __init__(self, n):
        self.mean_responses = np.linspace(1.0, 0.5, n)  # group 0 strongest
        self.n_frames = n


def _group_choice(sizes, costs, requested=None):
    """The choice for groups of ``sizes`` when the relevant frames judged among a lead set score
    ``costs[names of the leads]`` = (held-out error, standard error)."""
    from genlfd.frame_choice import FrameChoice, choose_leads

    def judge(specs, poses):
        return FrameChoice(specs, poses, True, {}, costs.get(tuple(s.name for s in specs)))

    _, leads, choice = choose_leads(_Candidates(len(sizes)), _Groups(sizes), None, requested, judge, "f")
    return [s.name for s in leads], choice


def test_singletons_are_kept_only_when_they_beat_groups_by_more_than_one_standard_error():
    leads, choice = _group_choice([3, 1], {("g0",): (0.030, 0.002), ("g0", "g1"): (0.010, 0.001)})
    assert (leads, choice["value"], choice["by"]) == (["g0", "g1"], 1, "leave-one-out")
    leads, choice = _group_choice([3, 1], {("g0",): (0.030, 0.002), ("g0", "g1"): (0.029, 0.003)})
    assert (leads, choice["value"], choice["by"]) == (["g0"], 2, "leave-one-out")
    assert [r["min_group_size"] for r in choice["table"]] == [2, 1]


def test_group_size_without_a_choice_to_make_says_why():
    leads, choice = _group_choice([1, 1], {})
    assert (leads, choice["value"], choice["by"]) == (["g0", "g1"], 1, "default")
    assert "no group has 2 or more members" in choice["why"]
    leads, choice = _group_choice([3, 2], {})
    assert (choice["value"], choice["by"]) == (2, "default") and "same either way" in choice["why"]
    leads, choice = _group_choice([3, 1], {("g0",): (0.030, 0.002), ("g0", "g1"): (0.010, 0.001)}, requested=2)
    assert (leads, choice["value"], choice["by"]) == (["g0"], 2, "option")


def test_an_unjudged_lead_set_ends_the_group_size_choice():
    """Without a held-out judgement of groups of >= 2 (``--n-relevant auto``, all leads asked for)
    there is nothing to compare singletons with: they are not judged at all."""
    judged = []
    from genlfd.frame_choice import FrameChoice, choose_leads

    def judge(specs, poses):
        judged.append(len(specs))
        return FrameChoice(specs, poses, False, {}, None)

    _, leads, choice = choose_leads(_Candidates(2), _Groups([3, 1]), None, None, judge, "f")
    assert judged == [1] and [s.name for s in leads] == ["g0"]
    assert (choice["value"], choice["by"]) == (2, "default") and "not judged" in choice["why"]


def _carry(rng, profile: str, n: int = 100):
    """A pick (down 0.1 m and up again where the path starts), then a carry of random length
    (0.05-0.5 m) in x-y; sampled at ``n`` times with the teacher's speed profile: "constant" (every
    step as long), "ease" (slow at both ends, the same profile in every demonstration)."""
    start, length = rng.uniform(-0.1, 0.1, 2), rng.uniform(0.05, 0.5)
    way = np.array([[*start, 0.2], [*start, 0.1], [*start, 0.2], [start[0] + length, start[1], 0.2]])
    s = np.r_[0, np.cumsum(np.linalg.norm(np.diff(way, axis=0), axis=1))]
    f = np.linspace(0, 1, n)
    u = s[-1] * (f if profile == "constant" else 0.5 - 0.5 * np.cos(np.pi * f))
    xyz = np.column_stack([np.interp(u, s, way[:, j]) for j in range(3)])
    return np.column_stack([np.linspace(0.02, 2.0, n), xyz, (u >= s[1]).astype(float)]), way, s


def test_timing_is_constant_speed_where_the_teacher_moved_so_and_as_regressed_where_not():
    """Held-out reproductions with each demonstration's own shape, timed as TP-GMR at equal t
    would time it (every sample at the mean share of time the demonstrations gave the pick, 0.4,
    instead of its own): re-timed at constant speed they are the demonstrations again, by
    construction, so constant speed wins. Where the teacher eased in and out, the held-out paths
    are the demonstrations themselves plus noise, and constant speed would only move them off."""
    rng = np.random.default_rng(3)
    paths, held = [], []
    for _ in range(6):
        path, way, s = _carry(rng, "constant")
        paths.append(path)
        # the same shape, the pick given 0.4 of the time: piecewise-linear in time at the corners
        f = np.linspace(0, 1, len(path))
        u = np.where(f < 0.4, f / 0.4 * s[2], s[2] + (f - 0.4) / 0.6 * (s[-1] - s[2]))
        held.append(np.column_stack([path[:, 0], *[np.interp(u, s, way[:, j]) for j in range(3)], path[:, 4]]))
    c = choose_timing(np.stack(paths), {"as-regressed": held})
    assert c["value"] == "constant-speed" and c["judged"] == "as-regressed" and c["by"] == "leave-one-out"
    regressed, constant = (next(r for r in c["table"] if r["timing"] == t) for t in ("as-regressed", "constant-speed"))
    assert constant["loo_cost_m"] < 1e-3 < regressed["loo_cost_m"]
    paths = [_carry(rng, "ease")[0] for _ in range(6)]
    held = [p + np.column_stack([np.zeros(len(p)), rng.normal(0, 0.001, (len(p), 3)), np.zeros(len(p))]) for p in paths]
    c = choose_timing(np.stack(paths), {"as-regressed": held})
    assert c["value"] == "as-regressed" and c["by"] == "leave-one-out"
    regressed, constant = (next(r for r in c["table"] if r["timing"] == t) for t in ("as-regressed", "constant-speed"))
    assert regressed["loo_cost_m"] < 2e-3 < constant["loo_cost_m"]


def test_choices_judged_at_constant_speed_are_kept_only_reproduced_so():
    """The frames, K and model judged at constant speed compete as a whole, reproduced at constant
    speed. Their held-out paths here are the demonstrations' shapes mistimed as in the test above
    (so at constant speed they are the demonstrations), those judged as regressed are 5 mm off
    sideways: the constant-speed choices win. Not reproduced as regressed: held-out paths that
    are the demonstrations as regressed but lose at constant speed are not taken from a pass
    judged at constant speed."""
    rng = np.random.default_rng(5)
    paths, mistimed = [], []
    for _ in range(6):
        path, way, s = _carry(rng, "constant")
        paths.append(path)
        f = np.linspace(0, 1, len(path))
        u = np.where(f < 0.4, f / 0.4 * s[2], s[2] + (f - 0.4) / 0.6 * (s[-1] - s[2]))
        mistimed.append(np.column_stack([path[:, 0], *[np.interp(u, s, way[:, j]) for j in range(3)], path[:, 4]]))
    off = [p + np.array([0, 0, 0.005, 0, 0]) for p in paths]
    c = choose_timing(np.stack(paths), {"as-regressed": off, "constant-speed": mistimed})
    assert (c["value"], c["judged"]) == ("constant-speed", "constant-speed")
    assert sorted((r["judged"], r["timing"]) for r in c["table"]) == [
        ("as-regressed", "as-regressed"), ("as-regressed", "constant-speed"), ("constant-speed", "constant-speed")]
    # Within 0.6 mm as regressed, but a 3 mm zigzag over the first 30 samples adds 18 cm of way
    # there, which constant speed spends time on: far off.
    zigzag = [p.copy() for p in paths]
    for z in zigzag:
        z[:30, 2] += 0.003 * (-1.0) ** np.arange(30)
    c = choose_timing(np.stack(paths), {"as-regressed": off, "constant-speed": zigzag})
    assert (c["value"], c["judged"]) == ("as-regressed", "as-regressed")
    assert min(r["loo_cost_m"] for r in c["table"]) > 0.004


def test_demonstrations_that_hold_still_keep_the_regressions_timing_and_say_why():
    rng = np.random.default_rng(4)
    paths = [_carry(rng, "constant")[0] for _ in range(4)]
    paths[2][40:44, 1:4] = paths[2][40, 1:4]  # the teacher held still for three steps
    c = choose_timing(np.stack(paths), {"as-regressed": paths, "constant-speed": paths})
    assert c == {"value": "as-regressed", "judged": "as-regressed", "by": "default", "why": c["why"]}
    assert "hold still (3 steps)" in c["why"]
    with pytest.raises(InvalidInput, match="one held-out reproduction per demonstration"):
        choose_timing(np.stack(paths), {"as-regressed": paths[:3]})
    with pytest.raises(InvalidInput, match="'as-regressed' included"):
        choose_timing(np.stack(paths), {"constant-speed": paths})
