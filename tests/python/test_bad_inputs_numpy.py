"""Bad-input catalogue, family "numpy inputs" (N cases of ../shared/notes/bad-inputs-found.md): the
Python API given arrays and numbers of the wrong shape, kind or range. Each must raise a typed
genlfd error naming the argument; an input that is valid in another form (float32, strided,
Fortran order, lists, int64) must give the same result as the float64 array."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

pytest.importorskip("genlfd._genlfd")
import genlfd  # noqa: E402

from bad_inputs_helpers import case  # noqa: E402
from genlfd.datasets import make_two_frame_task  # noqa: E402
from genlfd.errors import InvalidInput, NotFittedError  # noqa: E402


@pytest.fixture(scope="module")
def task():
    return make_two_frame_task("OF-OF", n_demos=3, random_state=0)


@pytest.fixture(scope="module")
def fitted(task):
    return genlfd.TPGMM(n_components=4, random_state=0).fit(task.demonstrations)


def frames_of(task, m=0):
    return [genlfd.Frame(A, b) for A, b in zip(task.frame_matrices[m], task.frame_origins[m])]


def demos_with(task, path_of):
    return [genlfd.Demonstration(path_of(np.asarray(p)), frames_of(task, m)) for m, p in enumerate(task.paths)]


def fit(task, **kw):
    return lambda: genlfd.TPGMM(**kw).fit(task.demonstrations)


def spd_failing():
    return np.array([[[1.0, 0.0], [0.0, -1.0]]] * 2)


CASES = [
    case("N01", lambda t, m: fit(t, n_components=0)(), InvalidInput, "n_components must be >= 1, got 0"),
    case("N02", lambda t, m: fit(t, n_components=-2)(), InvalidInput, "n_components must be >= 1, got -2"),
    case("N03", lambda t, m: fit(t, n_components=1000)(), InvalidInput, "more than the data support"),
    case("N04", lambda t, m: fit(t, reg=-1)(), InvalidInput, "reg must be finite and >= 0"),
    case("N05", lambda t, m: fit(t, tol=-1)(), InvalidInput, "tol must be finite and >= 0"),
    case("N06", lambda t, m: fit(t, random_state=float("nan"))(), InvalidInput, "random_state: expected an integer"),
    case("N07", lambda t, m: fit(t, random_state=-1)(), InvalidInput, "random_state must be a non-negative integer"),
    case("N07b", lambda t, m: fit(t, random_state=2 ** 70)(), InvalidInput, "64-bit"),
    case("N08", lambda t, m: fit(t, max_iter=0)(), InvalidInput, r"max_iter must be >= min_iter \(5\), got 0"),
    case("N09", lambda t, m: fit(t, smoothing=True, smoothing_window=-1)(), InvalidInput, "smoothing_window must be >= 0"),
    case("N09b", lambda t, m: fit(t, smoothing_weight=float("nan"))(), InvalidInput, r"smoothing_weight must be in \[0, 1\]"),
    case("N09c", lambda t, m: fit(t, init="bogus")(), InvalidInput, "init must be 'time' or 'kmeans', got 'bogus'"),
    case("N09d", lambda t, m: fit(t, n_components=2.5)(), InvalidInput, "n_components: expected an integer, got 2.5"),
    case("N10", lambda t, m: genlfd.TPGMM(3).fit(t.demonstrations[:1]), InvalidInput, "need at least 2 demonstrations, got 1"),
    case("N11", lambda t, m: genlfd.TPGMM(3).fit([]), InvalidInput, "need at least 2 demonstrations, got 0"),
    case("N12", lambda t, m: genlfd.Demonstration(np.zeros(10), frames_of(t)), InvalidInput, r"got \(10,\)"),
    case("N16", lambda t, m: genlfd.Demonstration(np.zeros((0, 3)), frames_of(t)), InvalidInput, r"got \(0, 3\)"),
    case("N17", lambda t, m: genlfd.Demonstration(np.where(np.arange(30).reshape(10, 3) == 16, np.nan, 1.0), frames_of(t)),
         InvalidInput, r"contains NaN or inf \(at flat index 16\)"),
    case("N17c", lambda t, m: genlfd.Demonstration(np.array([["a", "b"], ["c", "d"]]), frames_of(t)), InvalidInput,
         "expected a float array"),
    case("N18", lambda t, m: genlfd.Frame(np.zeros((2, 2)), np.zeros(2)), InvalidInput, "A is singular or ill-conditioned"),
    case("N18b", lambda t, m: genlfd.TPGMM(3).fit([genlfd.Demonstration(np.asarray(p), [genlfd.Frame(np.zeros((2, 2)), np.zeros(2))] * 2)
                                                   for p in t.paths]), InvalidInput, "singular"),
    case("N19", lambda t, m: genlfd.Frame(np.zeros((3, 2)), np.zeros(3)), InvalidInput, r"A: expected shape \(s, s\), got \(3, 2\)"),
    case("N19b", lambda t, m: genlfd.Frame(np.eye(2), np.array([np.nan, 0.0])), InvalidInput, "b contains NaN or inf"),
    case("N20", lambda t, m: genlfd.Frame.planar(float("nan"), 0.0), InvalidInput, "must be finite"),
    case("N20b", lambda t, m: genlfd.Frame.planar(0.0, 0.0, angle=float("inf")), InvalidInput, "must be finite"),
    case("N21", lambda t, m: m.reproduce(frames_of(t)[:1]), InvalidInput, "got 1 frames but the model has 2"),
    case("N22", lambda t, m: m.reproduce(frames_of(t), t=[]), InvalidInput, "t: expected at least one time"),
    case("N23", lambda t, m: m.reproduce(frames_of(t), t=[0.1, np.nan]), InvalidInput, "t: contains NaN or inf"),
    case("N23b", lambda t, m: m.reproduce(frames_of(t), t=np.ones((3, 3))), InvalidInput, r"t: expected shape \(T,\), got \(3, 3\)"),
    case("N23d", lambda t, m: m.reproduce([0.1, 0.2]), InvalidInput, "frames\\[0\\]: expected genlfd.Frame, got float"),
    case("N23e", lambda t, m: m.reproduce([genlfd.Frame(np.eye(3), np.zeros(3))] * 2), InvalidInput, "frame is 3-D"),
    case("N24", lambda t, m: genlfd.TPGMM(3).reproduce(frames_of(t)), NotFittedError, "not fitted yet"),
    case("N25", lambda t, m: genlfd.TPGMM(3).fit([t.demonstrations[0], genlfd.Demonstration(np.asarray(t.paths[1]), frames_of(t)[:1])]),
         InvalidInput, "demonstrations\\[1\\] has 1 frames but demonstrations\\[0\\] has 2"),
    case("N26", lambda t, m: genlfd.TPGMM(3).fit(t.demonstrations, layout=genlfd.DataLayout(["t", "x", "y", "z", "g"], "t", ["x", "y"])),
         InvalidInput, "path has 3 dims per step but the layout"),
    case("N27", lambda t, m: genlfd.DataLayout(["t", "x", "x"], "t", ["x"]), InvalidInput, "name 'x' appears twice"),
    case("N27b", lambda t, m: genlfd.DataLayout(["t", "x", "y"], "s", ["x", "y"]), InvalidInput, "time 's' is not one of the names"),
    case("N28", lambda t, m: genlfd.gaussian_product(np.zeros((2, 3)), np.stack([np.eye(2)] * 2)), InvalidInput,
         r"covariances: expected shape \(2, 3, 3\), got \(2, 2, 2\)"),
    case("N28b", lambda t, m: genlfd.gaussian_product(np.zeros((2, 2)), spd_failing()), InvalidInput, "not positive definite"),
    case("N29", lambda t, m: genlfd.gmr([0.5, 0.5], np.zeros((2, 2)), spd_failing(), [0.1]), InvalidInput, "not positive definite"),
    case("N29b", lambda t, m: genlfd.gmr([2.5, 2.5], np.zeros((2, 2)), np.stack([np.eye(2)] * 2), [0.1]), InvalidInput,
         "priors sum to 5.000000, not 1"),
    case("N30", lambda t, m: genlfd.log_density([[np.nan, 0.0]], np.zeros(2), np.eye(2)), InvalidInput, "points: contains NaN"),
    case("N36", lambda t, m: genlfd.RelevantFrameSearch(5).fit(m, t.demonstrations), InvalidInput,
         "n_relevant must be between 1 and the number of frames \\(2\\), got 5"),
    case("N36b", lambda t, m: genlfd.RelevantFrameSearch(0).fit(m, t.demonstrations), InvalidInput, "n_relevant must be at least 1"),
    case("N36c", lambda t, m: genlfd.RelevantFrameSearch(-1, method="exhaustive").fit(m, t.demonstrations), InvalidInput,
         "n_relevant"),
    case("N36d", lambda t, m: genlfd.RelevantFrameSearch(2, exploration=-1).fit(m, t.demonstrations), InvalidInput,
         r"exploration must be in \(0, 1\)"),
    case("N36e", lambda t, m: genlfd.RelevantFrameSearch(2, random_state=float("nan")).fit(m, t.demonstrations), InvalidInput,
         "random_state: expected an integer"),
    case("N36f", lambda t, m: genlfd.reproduce_subset(m, [0, 7], frames_of(t)), InvalidInput, "subset\\[1\\] = 7 is not a frame"),
    case("N38", lambda t, m: make_two_frame_task("OF-OF", n_demos=0), InvalidInput, "n_demos"),
    case("N38b", lambda t, m: make_two_frame_task("bogus"), InvalidInput, "variant must be one of"),
    case("N40", lambda t, m: genlfd.TPGMM.from_parameters(m.priors_, m.means_, -m.covariances_, m.layout_), InvalidInput,
         "not positive definite"),
]


@pytest.mark.parametrize("call, error, fragment", CASES)
def test_a_bad_argument_raises_a_typed_error_naming_it(task, fitted, call, error, fragment):
    with pytest.raises(error, match=fragment):
        call(task, fitted)


def test_N33_a_path_that_is_not_a_path():
    with pytest.raises(InvalidInput, match="expected a file name"):
        genlfd.TPGMM.load(None)


def test_N34_N34b_saving_where_no_file_can_go(fitted, tmp_path):
    with pytest.raises(InvalidInput, match="does the directory exist"):
        fitted.save(tmp_path / "no" / "such" / "m.json")
    with pytest.raises(InvalidInput, match="Is a directory"):
        fitted.save(tmp_path)


def reference(task):
    return genlfd.TPGMM(n_components=4, random_state=0).fit(task.demonstrations).reproduce(frames_of(task))[0]


@pytest.mark.parametrize("convert, atol", [
    case("N13", lambda p: p.astype(np.float32), 1e-4),
    case("N14", lambda p: np.repeat(p, 2, axis=0)[::2], 0.0),
    case("N14b", np.asfortranarray, 0.0),
    case("N15", lambda p: p.tolist(), 0.0),
    case("N17b", lambda p: (p * 1e6).astype(np.int64), None),
])
def test_a_path_in_another_array_form_gives_the_same_model(task, convert, atol):
    """float32 rounds the data (a few 1e-8 m), the others give the float64 result exactly; int64
    is converted (the model of the integer path, compared with the model of that path as float)."""
    if atol is None:
        ints = [(np.asarray(p) * 1e6).astype(np.int64) for p in task.paths]
        a = genlfd.TPGMM(n_components=4, random_state=0).fit(
            [genlfd.Demonstration(p, frames_of(task, m)) for m, p in enumerate(ints)]).reproduce(frames_of(task))[0]
        b = genlfd.TPGMM(n_components=4, random_state=0).fit(
            [genlfd.Demonstration(p.astype(float), frames_of(task, m)) for m, p in enumerate(ints)]).reproduce(frames_of(task))[0]
        np.testing.assert_array_equal(a, b)
        return
    got = genlfd.TPGMM(n_components=4, random_state=0).fit(demos_with(task, convert)).reproduce(frames_of(task))[0]
    np.testing.assert_allclose(got, reference(task), atol=atol, rtol=0)


def test_N30b_log_density_takes_float32_and_lists():
    want = -np.log(2 * np.pi) * np.ones(2)  # 2-D standard normal at its mean
    got = genlfd.log_density(np.zeros((2, 2), np.float32), [0.0, 0.0], [[1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_N39_a_ring_model_of_one_frame(task):
    demos = [genlfd.Demonstration(np.asarray(p), frames_of(task, m)[:1]) for m, p in enumerate(task.paths)]
    m = genlfd.RingTPGMM(n_components=3, random_state=0).fit(demos)
    path = m.reproduce(frames_of(task)[:1])[0]
    assert path.shape == (np.asarray(task.paths[0]).shape[0], 2) and np.all(np.isfinite(path))


def test_N41_two_million_time_steps(fitted, task):
    t = np.linspace(0.01, 2.0, 2_000_000)
    path = fitted.reproduce(frames_of(task), t=t)[0]
    assert path.shape == (2_000_000, 2) and np.all(np.isfinite(path))
    np.testing.assert_allclose(path[::400_000], fitted.reproduce(frames_of(task), t=t[::400_000])[0], rtol=0, atol=1e-12)


def test_N03b_many_components_with_kmeans(task):
    m = genlfd.TPGMM(n_components=30, init="kmeans", random_state=0).fit(task.demonstrations)
    assert m.n_components == 30 and np.isclose(np.sum(m.priors_), 1.0)


def test_N31_N31b_N31c_camera_arguments():
    cam = genlfd.Camera.from_intrinsics_pose(500, 500, 319.5, 239.5, 640, 480, [[0, -1, 0], [-1, 0, 0], [0, 0, -1]],
                                             [0.45, 0.0, 1.0])
    with pytest.raises(InvalidInput, match=r"pixels must have shape \(n, 2\) or \(2,\), got \(4, 3\)"):
        cam.pixel_to_plane(np.zeros((4, 3)))
    with pytest.raises(InvalidInput, match="pixel must be finite"):
        cam.pixel_to_plane([np.nan, 1.0])
    with pytest.raises(InvalidInput, match="not in front of the camera"):
        cam.world_to_pixel([0.45, 0.0, 2.0])


def test_N32_load_demonstrations_of_a_file(tmp_path):
    (tmp_path / "model.json").write_text("{}")
    with pytest.raises(InvalidInput, match="is not a folder; give the folder that holds task.json"):
        genlfd.load_demonstrations(tmp_path / "model.json")


def test_N35_N35b_the_folder_writer_refuses_a_float_image_and_a_path_going_back(tmp_path):
    cam = genlfd.Camera.from_intrinsics_pose(500, 500, 31.5, 23.5, 64, 48, [[0, -1, 0], [-1, 0, 0], [0, 0, -1]],
                                             [0.45, 0.0, 1.0])
    w = genlfd.DemoFolderWriter(tmp_path / "d", "t", cam)
    path = np.column_stack([np.linspace(0, 1, 5), np.zeros((5, 4))])
    with pytest.raises(InvalidInput, match=r"image must be uint8 of shape \(48, 64, 3\)"):
        w.add(np.zeros((48, 64, 3)), path)
    path[2, 0] = path[1, 0]
    with pytest.raises(InvalidInput, match="t must increase"):
        w.add(np.zeros((48, 64, 3), np.uint8), path)


def test_N37_to_N37f_image_frames_api(tmp_path):
    from genlfd.datasets.scenes import make_scenes
    from genlfd.frames_from_images import CandidateFrames, Localiser

    s = make_scenes(n_images=3, n_objects=2, seed=3)
    with pytest.raises(InvalidInput, match="need at least 2 images.*got 1"):  # N37b (N37c: none, N37d: float)
        CandidateFrames.from_images(s.images[:1], s.camera)
    with pytest.raises(InvalidInput, match="need at least 2 images.*got 0"):
        CandidateFrames.from_images([], s.camera)
    with pytest.raises(InvalidInput, match="must be a uint8 image"):
        CandidateFrames.from_images([im.astype(float) for im in s.images], s.camera)
    cands = CandidateFrames.from_images(s.images[:2], s.camera)
    groups = cands.group()
    with pytest.raises(InvalidInput, match="group id 99 out of range"):
        Localiser(groups, [99])
    loc = Localiser(groups, range(groups.n_groups))
    colour = loc.localise(s.images[2]).poses
    grey = loc.localise(cv2.cvtColor(s.images[2], cv2.COLOR_BGR2GRAY)).poses  # N37e
    strided = loc.localise(np.repeat(s.images[2], 2, axis=1)[:, ::2]).poses  # N37f
    np.testing.assert_array_equal(strided, colour)
    np.testing.assert_allclose(grey, colour, atol=1e-9)
