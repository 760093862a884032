"""12-megapixel photo tasks: the working-resolution rule, keypoints in full-resolution pixels, and a
4096 x 3072 task (a thesis task upscaled, z and gripper blanked) that trains and validates."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from genlfd import _genlfd
from genlfd.datasets.photos import PHONE_12MP, make_photo_task
from genlfd.errors import InvalidInput

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "thesis-tasks"
V = _genlfd.vision


@pytest.mark.parametrize("size, expected", [
    ((912, 1216), (912, 1216)),    # the thesis camera: used as it is
    ((1600, 1200), (1600, 1200)),  # the limit
    ((3072, 4096), (912, 1216)),   # 12 MP portrait: 4096 -> 1216, 3072 * 1216 / 4096 = 912
    ((4000, 3000), (1216, 912)),   # 3000 * 1216 / 4000 = 912
    ((2048, 1536), (1216, 912)),
])
def test_working_resolution_rule(size, expected):
    assert V.working_resolution(*size) == expected
    assert V.KeypointDetector("sift").working_resolution(*size) == expected
    assert V.KeypointDetector("sift", max_working_side=0).working_resolution(*size) == size


def test_upscaled_image_keypoints_are_the_small_images_in_full_resolution_pixels():
    rng = np.random.default_rng(0)
    small = np.full((300, 400), 128, np.uint8)
    for _ in range(150):  # discs of random grey: blobs SIFT finds at many scales
        cv2.circle(small, (int(rng.integers(0, 400)), int(rng.integers(0, 300))), int(rng.integers(3, 12)),
                   int(rng.integers(0, 256)), -1, cv2.LINE_AA)
    big = cv2.resize(small, (1600 * 2, 1200 * 2), interpolation=cv2.INTER_CUBIC)  # 8x, longer side > 1600
    a = V.KeypointDetector("sift", refine_positions=False).detect(small)
    det = V.KeypointDetector("sift", working_side=400, refine_positions=False)
    b = det.detect(big)
    assert (b.image_width, b.working_width) == (3200, 400)
    pa, pb = np.asarray(a.pixels), np.asarray(b.pixels)
    expect = (pa + 0.5) * 8 - 0.5  # pixel centres aligned
    d = np.linalg.norm(expect[:, None] - pb[None], axis=-1).min(axis=1)
    assert np.mean(d <= 2.0) > 0.8, np.percentile(d, [50, 80, 95])  # a quarter of a working pixel
    assert pb.max() > 400 and pb[:, 0].max() < 3200 and pb[:, 1].max() < 2400


def test_photo_fixture_refuses_a_wrong_aspect_ratio(tmp_path):
    if not (SHARED / "cubeinbox3").is_dir():
        pytest.skip("../shared/data not present")
    with pytest.raises(InvalidInput, match="aspect ratio"):
        make_photo_task(SHARED / "cubeinbox3", tmp_path / "x", (4096, 4096))


@pytest.fixture(scope="module")
def photo_tasks(tmp_path_factory):
    """cubeinbox3 demonstrations 1-4 at 3072 x 4096 (12 MP) and the same photos pre-scaled to 912 x 1216."""
    if not (SHARED / "cubeinbox3").is_dir():
        pytest.skip("../shared/data not present")
    root = tmp_path_factory.mktemp("photos")
    big = make_photo_task(SHARED / "cubeinbox3", root / "big", PHONE_12MP, demonstrations=[1, 2, 3, 4])
    small = make_photo_task(big, root / "small", (912, 1216), blank=(), interpolation=cv2.INTER_AREA)
    return big, small


def test_a_12_megapixel_photo_task_trains_and_validates_like_its_pre_scaled_copy(photo_tasks):
    from genlfd.demos import load_demonstrations
    from genlfd.pipeline import find_frames, train, validate

    big, small = photo_tasks
    ds = load_demonstrations(big)
    assert ds.images[0].shape == (4096, 3072, 3) and ds.metadata["planar_paths"] == ["z", "g"]
    results = {}
    for name, folder in (("big", big), ("small", small)):
        model, summary = train(folder, seed=0)
        report = validate(folder, model)
        assert report["not_found"] == 0
        found = find_frames(model, image=load_demonstrations(folder).validation_set().images[0])
        results[name] = (model, summary, report, found)
    (mb, sb, rb, fb), (ms, ss, rs, fs) = results["big"], results["small"]
    assert (mb.image.groups.frames.camera.width, mb.image.groups.frames.camera.height) == (3072, 4096)
    # Same scene, same metric camera: the working image of a 12 MP photo is the pre-scaled photo,
    # so the two models must agree to a few millimetres (the refinement moves keypoints by a
    # fraction of a working pixel, 0.36 mm).
    assert abs(rb["mean"]["d_total"] - rs["mean"]["d_total"]) < 0.003
    assert abs(sb["training_d_total"] - ss["training_d_total"]) < 0.003
    assert sb["groups"] == pytest.approx(ss["groups"], abs=1)
    if fb.names == fs.names:  # the same frames chosen: found at the same place in the new scene
        assert np.abs(fb.poses[:, :2] - fs.poses[:, :2]).max() < 0.003
    # The Python localiser refines the matched keypoints at full resolution as the core's locate
    # does, and leaves keypoints it is given as they were.
    image = load_demonstrations(big).validation_set().images[0]
    localiser = mb.localiser()
    kps = localiser.detect(image)
    before = np.array(kps.pixels)
    loc = localiser.localise(image, keypoints=kps)
    np.testing.assert_array_equal(np.array(kps.pixels), before)
    order = [list(loc.groups).index(f.group) for f in mb.frames if f.kind == "group"]
    np.testing.assert_allclose(loc.poses[order], fb.poses, atol=1e-9)
