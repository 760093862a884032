"""RingTPGMM model files and hand-made ring models: round trip, validation, exact points."""

import json

import numpy as np
import pytest

import genlfd
from genlfd.datasets import make_two_frame_task
from genlfd.rings import RingModel


@pytest.fixture(scope="module")
def model():
    task = make_two_frame_task("OF-OLF", 5)
    return task, genlfd.RingTPGMM(3).fit(task.demonstrations, task.layout)


def test_round_trip_reproduces_identically(model, tmp_path):
    task, m = model
    path = tmp_path / "ring.json"
    m.save(path)
    back = genlfd.RingTPGMM.load(path)
    frames = task.sample_scene(np.random.default_rng(2))[0]
    np.testing.assert_array_equal(back.reproduce(frames)[0], m.reproduce(frames)[0])
    assert back.olf_flags_.tolist() == m.olf_flags_.tolist()
    assert back.olf_diagnostics_[1]["components"][0]["eigen_ratio"] == pytest.approx(
        m.olf_diagnostics_[1]["components"][0]["eigen_ratio"])
    assert back.get_params() == m.get_params()
    # The file is a core TP-GMM file with a versioned section: the plain model loads from it.
    plain = genlfd.TPGMM.load(path)
    np.testing.assert_allclose(plain.reproduce(frames)[0], m.reproduce(frames, rings=False)[0], atol=1e-12)
    assert json.loads(path.read_text())["rings"]["version"] == 4
    assert back.ring_rule == "directed" and set(back.direction_models_) == set(m.direction_models_)


def test_files_with_the_turns_gain_load_with_their_stored_flags(model, tmp_path):
    # Files written while the turns criterion confirmed the flags (95da21a to its revert) carry a
    # turns_gain per frame; it is ignored, and the stored flags (here: every frame's opposite of
    # the fitted verdict, which nothing refitted could give) are what the model reproduces with.
    task, m = model
    path = tmp_path / "ring.json"
    m.save(path)
    data = json.loads(path.read_text())
    data["rings"]["olf_flags"] = [not f for f in m.olf_flags_.tolist()]
    for d, g in zip(data["rings"]["diagnostics"], (2.1, -236.7)):
        d["turns_gain"] = g
    path.write_text(json.dumps(data))
    back = genlfd.RingTPGMM.load(path)
    assert back.olf_flags_.tolist() == [not f for f in m.olf_flags_.tolist()]
    assert all("turns_gain" not in d for d in back.olf_diagnostics_)


def test_version_1_files_reproduce_by_the_point_rule(model, tmp_path):
    # Files written before directed rings had neither ring_rule nor direction models.
    task, m = model

    def to_v1(r):
        r.update(version=1)
        r.pop("ring_rule")
        r.pop("direction_models")

    old = genlfd.RingTPGMM.load(_tampered(tmp_path, m, to_v1))
    assert old.ring_rule == "point" and old.direction_models_ == {}
    frames = task.sample_scene(np.random.default_rng(2))[0]
    m.set_params(ring_rule="point")
    try:
        np.testing.assert_array_equal(old.reproduce(frames)[0], m.reproduce(frames)[0])
    finally:
        m.set_params(ring_rule="directed")


def test_the_direction_estimate_and_the_demonstration_count_round_trip(model, tmp_path):
    task, m = model
    assert m.n_demonstrations_ == 5
    m.set_params(direction_estimate="chance-corrected")
    try:
        path = tmp_path / "ring.json"
        m.save(path)
        back = genlfd.RingTPGMM.load(path)
        assert back.direction_estimate == "chance-corrected" and back.n_demonstrations_ == 5
        frames = task.sample_scene(np.random.default_rng(4))[0]
        np.testing.assert_array_equal(back.reproduce(frames)[0], m.reproduce(frames)[0])
        corrected = m.reproduce(frames)[0]
    finally:
        m.set_params(direction_estimate="demonstrated")
    # The estimate changes the directed rings' path (this model has an OLF with direction models).
    assert np.max(np.abs(corrected - m.reproduce(frames)[0])) > 1e-4


def test_version_2_files_take_the_direction_as_demonstrated(model, tmp_path):
    # Files written before the chance correction record neither it nor how many demonstrations
    # they were fitted on; they reproduce as then, and cannot be switched to the correction.
    task, m = model

    def to_v2(r):
        r.update(version=2)
        r.pop("direction_estimate")
        r.pop("n_demonstrations")

    old = genlfd.RingTPGMM.load(_tampered(tmp_path, m, to_v2))
    assert old.direction_estimate == "demonstrated" and old.n_demonstrations_ == 0
    frames = task.sample_scene(np.random.default_rng(2))[0]
    np.testing.assert_array_equal(old.reproduce(frames)[0], m.reproduce(frames)[0])
    with pytest.raises(genlfd.InvalidInput, match="number of training demonstrations"):
        old.set_params(direction_estimate="chance-corrected")


def test_which_frames_get_rings_round_trips_and_version_3_files_chose_by_the_thesis_criteria(model, tmp_path):
    # The rule only chooses the flags at fit time; the file keeps it so a refit of a loaded
    # model's parameters chooses as the original did.
    task, m = model
    assert m.ring_frames == "thesis-or-turns"
    path = tmp_path / "ring.json"
    m.save(path)
    assert genlfd.RingTPGMM.load(path).ring_frames == "thesis-or-turns"
    thesis = genlfd.RingTPGMM(3, ring_frames="thesis").fit(task.demonstrations, task.layout)
    thesis.save(path)
    assert json.loads(path.read_text())["rings"]["ring_frames"] == "thesis"
    assert genlfd.RingTPGMM.load(path).get_params()["ring_frames"] == "thesis"

    def to_v3(r):
        r.update(version=3)
        r.pop("ring_frames")

    old = genlfd.RingTPGMM.load(_tampered(tmp_path, m, to_v3))
    assert old.ring_frames == "thesis" and old.olf_flags_.tolist() == m.olf_flags_.tolist()
    assert old.olf_turns_ == []  # evidence is not stored: the flags are
    frames = task.sample_scene(np.random.default_rng(2))[0]
    np.testing.assert_array_equal(old.reproduce(frames)[0], m.reproduce(frames)[0])


def test_files_without_of_point_reproduce_as_written_then(model, tmp_path):
    # Files written before of_point existed used the ring point nearest the OF's mean.
    # (of_point only matters to the point rule: the comparison is made with it.)
    task, m = model
    assert json.loads(m._core.to_json())["rings"]["of_point"] == "nearest-previous"
    old = genlfd.RingTPGMM.load(_tampered(tmp_path, m, lambda r: (r.pop("of_point"), r.update(ring_rule="point"))))
    assert old.of_point == "nearest-mean"
    frames = task.sample_scene(np.random.default_rng(2))[0]
    m.set_params(of_point="nearest-mean", ring_rule="point")
    try:
        np.testing.assert_array_equal(old.reproduce(frames)[0], m.reproduce(frames)[0])
    finally:
        m.set_params(of_point="nearest-previous")
    try:
        assert np.max(np.abs(old.reproduce(frames)[0] - m.reproduce(frames)[0])) > 1e-6
    finally:
        m.set_params(ring_rule="directed")


def _tampered(tmp_path, m, edit):
    doc = json.loads(m._core.to_json())
    edit(doc["rings"])
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda r: r.update(ring_models=[x for x in r["ring_models"] if x["frame"] != 1]), "no ring model"),
        (lambda r: r["ring_models"][1]["means"][0].__setitem__(1, -0.2), "negative or NaN"),
        (lambda r: r["ring_models"][1]["means"][0].__setitem__(1, None), "negative or NaN"),
        (lambda r: r.update(version=99), "newer"),
        (lambda r: r.update(olf_flags=[True]), "olf_flags"),
        (lambda r: r.update(side_rule="coin-flip"), "side_rule"),
        (lambda r: r.update(of_point="nearest-ghost"), "of_point"),
        (lambda r: r.update(of_point=3), "of_point"),
        (lambda r: r["ring_models"][0].update(frame=7), "frame"),
        (lambda r: r.update(ring_rule="arc"), "ring_rule"),
        (lambda r: r.pop("direction_models"), "direction_models"),
        (lambda r: r["direction_models"][0]["means"][0].__setitem__(1, -0.2), "negative or NaN"),
        (lambda r: r["direction_models"][0].update(reference=r["direction_models"][0]["frame"]), "differ"),
        (lambda r: r["direction_models"][0]["means"][0].pop(), "entries"),
        (lambda r: r.update(direction_estimate="guessed"), "direction_estimate"),
        (lambda r: r.pop("direction_estimate"), "direction_estimate"),
        (lambda r: r.update(n_demonstrations=-1), "n_demonstrations"),
        (lambda r: r.update(n_demonstrations=2.5), "n_demonstrations"),
        (lambda r: r.update(direction_estimate="chance-corrected", n_demonstrations=0), "number of training"),
        (lambda r: r.update(ring_frames="either"), "ring_frames"),
        (lambda r: r.update(ring_frames=True), "ring_frames"),
        (lambda r: r.pop("ring_frames"), "ring_frames"),
    ],
)
def test_invalid_files_are_model_format_errors(model, tmp_path, edit, match):
    _, m = model
    with pytest.raises(genlfd.ModelFormatError, match=match):
        genlfd.RingTPGMM.load(_tampered(tmp_path, m, edit))


def test_plain_file_and_truncated_file_are_rejected(model, tmp_path):
    _, m = model
    plain = tmp_path / "plain.json"
    m.tpgmm_.save(plain)
    with pytest.raises(genlfd.ModelFormatError, match="rings"):
        genlfd.RingTPGMM.load(plain)
    cut = tmp_path / "cut.json"
    cut.write_text(m._core.to_json()[:500])
    with pytest.raises(genlfd.ModelFormatError):
        genlfd.RingTPGMM.load(cut)
    with pytest.raises(genlfd.NotFittedError):
        genlfd.RingTPGMM().save(tmp_path / "x.json")


def _hand_made(var, local_means, flags, radius):
    P = len(local_means)
    means = np.array([[[1.0, x, y]] for x, y in local_means])
    covs = np.tile(np.eye(3), (P, 1, 1, 1))
    tp = genlfd.TPGMM.from_parameters([1.0], means, covs, genlfd.DataLayout(), time_grid=np.linspace(0.5, 2, 4),
                                      n_components=1)
    ring = RingModel(np.array([1.0]), np.array([[1.0, radius]]), np.array([[[1.0, 0.0], [0.0, var]]]))
    return genlfd.RingTPGMM.from_parts(tp, flags, {p: ring for p in range(P) if flags[p]})


def test_sigma_r_to_zero_pulls_the_path_onto_the_ring_point():
    # OF mean (0.5, 0) at the origin frame; OLF at (1, 0) radius 0.3: the point is (0.7, 0), and the
    # product with N(., I) leaves 0.2 * var / (1 + var) between them.
    frames = [genlfd.Frame.planar(0, 0), genlfd.Frame.planar(1, 0)]
    errors = []
    for var in (1e-2, 1e-4, 1e-8, 1e-12):
        m = _hand_made(var, [(0.5, 0), (0.3, 0)], [False, True], 0.3)
        path = m.reproduce(frames)[0]
        errors.append(np.abs(path[:, 0] - 0.7).max())
        assert errors[-1] == pytest.approx(0.2 * var / (1 + var), rel=1e-6)
    assert errors[-1] < 1e-12


def test_single_olf_gives_the_ring_point_nearest_its_own_estimate():
    m = _hand_made(1e-12, [(0.6, 0.8)], [True], 0.5)
    path = m.reproduce([genlfd.Frame.planar(2, 1)])[0]
    np.testing.assert_allclose(path[:, :2], np.tile([2.3, 1.4], (4, 1)), atol=1e-9)


def test_from_parts_needs_a_ring_for_every_olf():
    tp = _hand_made(1e-4, [(0.5, 0), (0.3, 0)], [False, False], 0.3).tpgmm_
    with pytest.raises(genlfd.InvalidInput, match="no ring model"):
        genlfd.RingTPGMM.from_parts(tp, [False, True], {})
    with pytest.raises(genlfd.InvalidInput, match="radi"):
        genlfd.RingTPGMM.from_parts(tp, [False, True], {1: RingModel(np.array([1.0]), np.array([[1.0, -0.3]]),
                                                                     np.array([[[1.0, 0], [0, 1e-4]]]))})
