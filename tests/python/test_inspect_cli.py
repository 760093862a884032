"""``genlfd inspect`` and the consistency check on a generated demonstration folder."""

import cv2
import numpy as np
import pytest

from genlfd.cli import main
from genlfd.datasets.scenes import make_scenes
from genlfd.demos import DemoFolderWriter, load_demonstrations
from genlfd.frames_from_images import check_consistency


def _write_folder(folder, swap=None):
    """Pick-and-place paths from object 0 to object 1 of generated scenes (paths ``swap``ped)."""
    s = make_scenes(n_images=5, n_objects=2, seed=21)
    paths = []
    for m in range(5):
        start, end = s.world_poses[m, 0, :2], s.world_poses[m, 1, :2]
        t = np.linspace(0.01, 2.0, 50)
        xy = start + (end - start) * np.linspace(0, 1, 50)[:, None]
        paths.append(np.column_stack([t, xy, np.full(50, 0.05), (t > 0.5).astype(float)]))
    if swap is not None:
        a, b = swap
        paths[a], paths[b] = paths[b], paths[a]
    with DemoFolderWriter(folder, "generated", s.camera, image_format="png") as w:
        for m in range(5):
            w.add(s.images[m], paths[m])
        w.set_split([1, 2, 3, 4], [5])
    return s


def test_inspect_writes_one_png_per_demonstration(tmp_path, capsys):
    s = _write_folder(tmp_path / "demos")
    out = tmp_path / "out"
    assert main(["inspect", str(tmp_path / "demos"), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "candidate frames in 4 training images" in text and "wrote 5 PNGs" in text
    for i in range(1, 6):
        img = cv2.imread(str(out / f"demo_{i}.png"))
        assert img is not None and img.shape == s.images[0].shape
        assert np.abs(img.astype(int) - s.images[i - 1]).sum() > 0  # something was drawn
    assert "localised: seen" in text  # demo 5 is not a training demonstration
    assert not list(out.glob("*.tmp"))


def test_consistency_flags_swapped_paths(tmp_path):
    _write_folder(tmp_path / "ok")
    assert check_consistency(load_demonstrations(tmp_path / "ok")).flagged == []
    _write_folder(tmp_path / "bad", swap=(1, 3))
    report = check_consistency(load_demonstrations(tmp_path / "bad"))
    assert report.flagged == [2, 4]
    assert "mm" in report.reasons[2]


def test_inspect_reports_a_missing_folder(tmp_path, capsys):
    assert main(["inspect", str(tmp_path / "nowhere"), "-o", str(tmp_path / "o")]) == 2
    assert "inspect" in capsys.readouterr().err


def test_inspect_draws_the_gripper_states_in_the_reports_colours():
    """Blue where the gripper is open, red where it is closed, in inspect as in the report."""
    from genlfd.cli.inspect import _draw_path
    from genlfd.report.sim_report import CLOSED_COLOUR, OPEN_COLOUR

    s = make_scenes(n_images=1, n_objects=1, seed=3)
    cam = s.camera
    img = np.zeros((cam.height, cam.width, 3), np.uint8)
    centre = s.world_poses[0, 0, :2]  # an object's place: in view
    t = np.linspace(0.01, 2.0, 40)
    x = centre[0] + np.linspace(-0.05, 0.05, 40)
    path = np.column_stack([t, x, np.full(40, centre[1]), np.zeros(40), (np.arange(40) >= 20).astype(float)])
    _draw_path(img, cam, path, ["t", "x", "y", "z", "g"])
    px = np.rint(np.asarray(cam.world_to_pixel(np.column_stack([x, np.full(40, centre[1]), np.full(40, cam.plane_z)])))).astype(int)
    assert tuple(img[px[8, 1], px[8, 0]]) == OPEN_COLOUR
    assert tuple(img[px[30, 1], px[30, 0]]) == CLOSED_COLOUR
