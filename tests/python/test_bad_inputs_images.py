"""Bad-input catalogue, family "images and depth" (I cases of ../shared/notes/bad-inputs-found.md):
what `genlfd reproduce` does with the image (and depth image) of a new scene for an image model."""

from __future__ import annotations

import re

import cv2
import numpy as np
import pytest

pytest.importorskip("genlfd._genlfd")
import genlfd  # noqa: E402

if not hasattr(genlfd._genlfd, "vision"):
    pytest.skip("needs the vision build", allow_module_level=True)

from bad_inputs_helpers import case, cli_error, cli_ok, edited_folder, models, scenes  # noqa: E402,F401
from genlfd.cli import main  # noqa: E402
from genlfd.datasets.scenes import make_scenes  # noqa: E402


@pytest.fixture(scope="module")
def scene_5():
    """The validation scene of the `scenes` folder (same seed), with its objects' masks."""
    s = make_scenes(n_images=5, n_objects=2, seed=3)
    return s.images[4], s.masks[4]


def reproduce_csv(capsys, model, image_file, *extra):
    out = cli_ok(capsys, ["reproduce", model, "--image", image_file, "-o", "-", *extra])
    lines = out.strip().splitlines()
    assert lines[0] == "t,x,y,z,g"
    return np.array([[float(v) for v in line.split(",")] for line in lines[1:]])


def painted_out(img, masks, which):
    out = img.copy()
    background = np.median(img[~masks.any(axis=0)], axis=0)
    for k in which:
        out[masks[k]] = background
    return out


IMAGE_CASES = [
    case("I01", lambda img, m: b"", "InvalidInput", "is empty"),
    case("I02", lambda img, m: b"this is text, not a JPEG\n" * 10, "InvalidInput", "not an image file OpenCV can decode"),
    case("I03", lambda img, m: np.zeros_like(img), "FrameNotFound", "object not found"),
    case("I04", lambda img, m: np.full((8, 8, 3), 128, np.uint8), "InvalidInput", "image is 8x8 px but the camera is 640x480 px"),
    case("I05", lambda img, m: np.full_like(img, 140) + np.random.default_rng(0).integers(0, 8, img.shape, dtype=np.uint8),
         "FrameNotFound", "object not found"),
    case("I05b", lambda img, m: painted_out(img, m, (0, 1)), "FrameNotFound", "object not found"),
    case("I05c", lambda img, m: painted_out(img, m, (0,)), "FrameNotFound", "object not found"),
    case("I06", lambda img, m: cv2.resize(img, (1280, 960)), "InvalidInput", "image is 1280x960 px but the camera is 640x480 px"),
]


@pytest.mark.parametrize("make, error, fragment", IMAGE_CASES)
def test_reproduce_refuses_an_image_it_cannot_use(models, scene_5, tmp_path, capsys, make, error, fragment):
    data = make(*scene_5)
    f = tmp_path / "scene.png"
    if isinstance(data, bytes):
        f.write_bytes(data)
    else:
        assert cv2.imwrite(str(f), data)
    line = cli_error(capsys, ["reproduce", models / "image.model", "--image", f, "-o", tmp_path / "p.csv"])
    assert f"{error}:" in line and re.search(fragment, line), line
    assert not (tmp_path / "p.csv").exists()


def test_I10_I11_an_image_that_is_a_folder_or_missing(models, tmp_path, capsys):
    (tmp_path / "dir.png").mkdir()
    for f in (tmp_path / "dir.png", tmp_path / "nope.png"):
        line = cli_error(capsys, ["reproduce", models / "image.model", "--image", f])
        assert "InvalidInput" in line and str(f) in line


def test_I07_I08_grey_and_16_bit_images_give_the_same_path(models, scenes, tmp_path, capsys):
    colour = reproduce_csv(capsys, models / "image.model", scenes / "demo_5.png")
    img = cv2.imread(str(scenes / "demo_5.png"))
    cv2.imwrite(str(tmp_path / "grey.png"), cv2.cvtColor(img, cv2.COLOR_BGR2GRAY))
    cv2.imwrite(str(tmp_path / "deep.png"), img.astype(np.uint16) * 257)
    for f in ("grey.png", "deep.png"):
        np.testing.assert_allclose(reproduce_csv(capsys, models / "image.model", tmp_path / f), colour, atol=1e-9)


def test_I09_a_scene_turned_half_round_gives_the_path_turned_half_round(models, scenes, tmp_path, capsys):
    """The camera looks straight down at world (0, 0) from its principal point: turning the image
    by 180 degrees turns the scene about that point, so every frame and the path turn with it
    (TP-GMR is equivariant when all frames move by one rigid motion)."""
    colour = reproduce_csv(capsys, models / "image.model", scenes / "demo_5.png")
    cv2.imwrite(str(tmp_path / "turned.png"), cv2.rotate(cv2.imread(str(scenes / "demo_5.png")), cv2.ROTATE_180))
    turned = reproduce_csv(capsys, models / "image.model", tmp_path / "turned.png")
    np.testing.assert_allclose(turned[:, 1:3], -colour[:, 1:3], atol=0.005)  # metres; keypoints move sub-pixel
    np.testing.assert_allclose(turned[:, 3:], colour[:, 3:], atol=0.005)


@pytest.fixture(scope="module")
def depth_model(scenes, tmp_path_factory):
    """An image model trained with depth images: the camera looks straight down from 1 m at the
    table (z = 0), so the depth along its optical axis is 1 m at every pixel."""
    folder = edited_folder(scenes, tmp_path_factory.mktemp("depth") / "scenes", **with_depth())
    out = folder.parent / "depth.model"
    assert main(["train", str(folder), "-o", str(out), "--frames", "image"]) == 0
    return out


def with_depth():
    def files(folder):
        for i in range(1, 6):
            np.save(folder / f"demo_{i}_depth.npy", np.ones((480, 640), np.float32))

    def index(d):
        for e in d["demonstrations"]:
            e["depth"] = f"demo_{e['index']}_depth.npy"
    return dict(edit_files=files, edit_index=index)


DEPTH_CASES = [
    case("I12", lambda f: np.save(f, np.ones((10, 10))), "of the image.s size, 640x480 px; got 10x10 px"),
    case("I13", lambda f: np.save(f, np.full((480, 640), np.nan)), "must be finite and > 0 metres"),
    case("I14", lambda f: np.save(f, -np.ones((480, 640))), "must be finite and > 0 metres"),
    case("I15", lambda f: np.save(f, np.ones((480, 640), np.int32)), "dtype is <i4; expected a .npy float32/float64"),
    case("I16", lambda f: f.write_text("1 2 3\n"), "not a .npy file"),
    case("I17", lambda f: None, "depth.npy"),
]


@pytest.mark.parametrize("make, fragment", DEPTH_CASES)
def test_reproduce_refuses_a_depth_image_it_cannot_use(depth_model, scenes, tmp_path, capsys, make, fragment):
    f = tmp_path / "depth.npy"
    make(f)
    line = cli_error(capsys, ["reproduce", depth_model, "--image", scenes / "demo_5.png", "--depth", f])
    assert "InvalidInput:" in line and re.search(fragment, line), line


def test_a_depth_image_for_a_model_trained_without_depth_is_refused(models, scenes, tmp_path, capsys):
    np.save(tmp_path / "depth.npy", np.ones((480, 640)))
    line = cli_error(capsys, ["reproduce", models / "image.model", "--image", scenes / "demo_5.png", "--depth",
                              tmp_path / "depth.npy"])
    assert "trained without depth images" in line


def test_the_right_depth_gives_the_path_of_the_image_alone(depth_model, models, scenes, tmp_path, capsys):
    """Depth 1 m everywhere puts every keypoint on the table, where the model without depth puts
    them: the same scene gives (nearly) the same path either way."""
    np.save(tmp_path / "depth.npy", np.ones((480, 640)))
    with_d = reproduce_csv(capsys, depth_model, scenes / "demo_5.png", "--depth", tmp_path / "depth.npy")
    without = reproduce_csv(capsys, models / "image.model", scenes / "demo_5.png")
    np.testing.assert_allclose(with_d, without, atol=1e-3)
