"""Demonstration folders: round trips, every reader validation error, writer atomicity."""

import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest

from genlfd import Camera, InvalidInput, ModelFormatError
from genlfd.demos import DemoFolderWriter, load_demonstrations, save_demonstrations
from genlfd.demos import _files

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "thesis-tasks"
TASKS = ["cubeinbox3", "cubeinbox3OFOF", "handover", "handoverOFOF"]
W, H, T = 64, 48, 20


def camera():
    return Camera.from_intrinsics_pose(80.0, 80.0, 31.5, 23.5, W, H, [[0, -1, 0], [-1, 0, 0], [0, 0, -1]],
                                       [0.4, 0.0, 1.0], plane_z=0.0)


def demo(k, n=T, extra=0):
    rng = np.random.default_rng(k)
    img = rng.integers(0, 256, size=(H, W, 3), dtype=np.uint8)
    t = np.linspace(0.01, 2.0, n)
    path = np.column_stack([t, rng.normal(size=(n, 3)), (t > 1.0).astype(float), rng.normal(size=(n, extra))])
    return img, path


def write_folder(folder, n=3, **kw):
    w = DemoFolderWriter(folder, "toy", camera(), image_format="png", **kw)
    for k in range(n):
        w.add(*demo(k), frames={"cube": (0.1 * k, 0.2, 0.03, 0.5), "box": (0.3, -0.1 * k, 0.0, -1.0)})
    return w


def edit_index(folder, fn):
    p = folder / "task.json"
    data = json.loads(p.read_text())
    fn(data)
    p.write_text(json.dumps(data))


@pytest.fixture
def folder(tmp_path):
    write_folder(tmp_path / "demos")
    return tmp_path / "demos"


# --- round trips -------------------------------------------------------------------------------
def test_round_trip_with_frames_depth_and_extra_columns(tmp_path):
    cam = camera()
    w = DemoFolderWriter(tmp_path / "d", "toy", cam, columns=["t", "x", "y", "z", "g", "yaw"], image_format="png",
                         metadata={"seed": 3})
    written = []
    for k in range(3):
        img, path = demo(k, extra=1)
        depth = np.full((H, W), 1.0 + k, np.float32)
        w.add(img, path, depth=depth, frames=[{"name": "cube", "x": k, "y": 0.5, "z": 0.02, "angle": 0.1 * k}])
        written.append((img, path, depth))
    w.set_split([1, 2], [3])
    ds = load_demonstrations(tmp_path / "d")
    assert ds.format == "genlfd-demos/1" and ds.name == "toy" and ds.metadata == {"seed": 3}
    assert ds.indices == [1, 2, 3] and ds.training == [1, 2] and ds.validation == [3]
    assert ds.columns == ["t", "x", "y", "z", "g", "yaw"]
    for k, (img, path, depth) in enumerate(written):
        assert np.array_equal(ds.images[k], img)
        assert np.array_equal(ds.paths[k], path)  # repr() round-trips every double
        assert np.array_equal(ds.depth[k], depth)
    assert np.allclose(ds.known_frames["cube"], [[k, 0.5, 0.02, 0.1 * k] for k in range(3)])
    assert ds.camera.to_dict() == cam.to_dict()
    v = ds.validation_set()
    assert v.indices == [3] and v.known_frames["cube"].shape == (1, 4)


def test_jpg_images_by_default(tmp_path):
    w = DemoFolderWriter(tmp_path / "d", "toy", camera())
    img, path = demo(0)
    w.add(np.full_like(img, 120), path)
    ds = load_demonstrations(tmp_path / "d")
    assert (tmp_path / "d" / "demo_1.jpg").exists() and np.abs(ds.images[0].astype(int) - 120).max() <= 2
    assert ds.known_frames is None and ds.depth == [None]


# --- writer ------------------------------------------------------------------------------------
def test_interrupted_recording_keeps_finished_demonstrations(tmp_path, monkeypatch):
    w = write_folder(tmp_path / "d", n=2)
    real = _files.atomic_write

    def dying(path, data):
        if path.name == "demo_3.csv":
            raise KeyboardInterrupt  # the recording is killed half-way through demonstration 3
        real(path, data)

    monkeypatch.setattr(_files, "atomic_write", dying)
    with pytest.raises(KeyboardInterrupt):
        w.add(*demo(2), frames={"cube": (0, 0, 0, 0), "box": (0, 0, 0, 0)})
    ds = load_demonstrations(tmp_path / "d")
    assert ds.indices == [1, 2] and len(ds.images) == 2
    assert not list((tmp_path / "d").glob(".*.tmp"))


def test_writer_refuses_unwritable_folder(tmp_path):
    (tmp_path / "afile").write_text("x")
    with pytest.raises(InvalidInput, match=str(tmp_path / "afile")):
        DemoFolderWriter(tmp_path / "afile" / "demos", "toy", camera())


def test_writer_refuses_full_disk_at_once(tmp_path, monkeypatch):
    monkeypatch.setattr(shutil, "disk_usage", lambda p: shutil._ntuple_diskusage(100, 99, 1))
    with pytest.raises(InvalidInput, match=r"only 1 bytes free"):
        DemoFolderWriter(tmp_path / "d", "toy", camera())


def test_writer_names_path_when_disk_fills_mid_recording(tmp_path, monkeypatch):
    w = write_folder(tmp_path / "d", n=1)
    import os

    def full(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(InvalidInput, match=r"demo_2\.png: No space left"):
        w.add(*demo(1), frames={"cube": (0, 0, 0, 0), "box": (0, 0, 0, 0)})
    monkeypatch.undo()
    assert load_demonstrations(tmp_path / "d").indices == [1]
    assert not list((tmp_path / "d").glob(".*.tmp"))


def test_writer_refuses_existing_set_and_appends_on_request(tmp_path):
    write_folder(tmp_path / "d", n=2)
    with pytest.raises(InvalidInput, match="already holds"):
        DemoFolderWriter(tmp_path / "d", "toy", camera())
    w = DemoFolderWriter(tmp_path / "d", "toy", camera(), image_format="png", append=True)
    assert w.add(*demo(5), frames={"cube": (0, 0, 0, 0), "box": (0, 0, 0, 0)}) == 3
    assert load_demonstrations(tmp_path / "d").indices == [1, 2, 3]


def test_writer_validates_each_demonstration(tmp_path):
    w = write_folder(tmp_path / "d", n=1)
    img, path = demo(1)
    frames = {"cube": (0, 0, 0, 0), "box": (0, 0, 0, 0)}
    with pytest.raises(InvalidInput, match="image must be uint8"):
        w.add(img[:10], path, frames=frames)
    bad = path.copy()
    bad[3, 2] = np.nan
    with pytest.raises(InvalidInput, match="NaN"):
        w.add(img, bad, frames=frames)
    with pytest.raises(InvalidInput, match="samples"):
        w.add(*demo(1, n=T + 1), frames=frames)
    with pytest.raises(InvalidInput, match="frames"):
        w.add(img, path, frames={"cube": (0, 0, 0, 0)})
    with pytest.raises(InvalidInput, match="every demonstration or for none"):
        w.add(img, path)
    g = path.copy()
    g[0, 4] = 2.0
    with pytest.raises(InvalidInput, match="gripper"):
        w.add(img, g, frames=frames)
    assert load_demonstrations(tmp_path / "d").indices == [1]


# --- reader errors, one each -------------------------------------------------------------------
def test_missing_folder(tmp_path):
    with pytest.raises(InvalidInput, match="does not exist"):
        load_demonstrations(tmp_path / "nothing")


def test_missing_index(tmp_path):
    with pytest.raises(ModelFormatError, match=r"task\.json: missing"):
        load_demonstrations(tmp_path)


def test_index_not_json(folder):
    (folder / "task.json").write_text("{ not json")
    with pytest.raises(ModelFormatError, match="not valid JSON"):
        load_demonstrations(folder)


def test_unknown_format(folder):
    edit_index(folder, lambda d: d.update(format="someone-else/1"))
    with pytest.raises(ModelFormatError, match="unknown format 'someone-else/1'"):
        load_demonstrations(folder)


def test_newer_version(folder):
    edit_index(folder, lambda d: d.update(format="genlfd-demos/2"))
    with pytest.raises(ModelFormatError, match="newer than this genlfd reads"):
        load_demonstrations(folder)


def test_missing_image(folder):
    (folder / "demo_2.png").unlink()
    with pytest.raises(ModelFormatError, match=r"demo_2\.png: image file missing"):
        load_demonstrations(folder)


def test_unreadable_image(folder):
    (folder / "demo_3.png").write_bytes(b"\x89PNG but not really")
    with pytest.raises(ModelFormatError, match=r"demo_3\.png: unreadable image"):
        load_demonstrations(folder)


def test_images_of_different_sizes(folder):
    cv2.imwrite(str(folder / "demo_2.png"), np.zeros((H, W + 2, 3), np.uint8))
    with pytest.raises(ModelFormatError, match=r"demo_2\.png: image is 66x48"):
        load_demonstrations(folder)


def test_missing_path(folder):
    (folder / "demo_1.csv").unlink()
    with pytest.raises(ModelFormatError, match=r"demo_1\.csv: path file missing"):
        load_demonstrations(folder)


def test_wrong_csv_columns(folder):
    p = folder / "demo_2.csv"
    p.write_text(p.read_text().replace("t,x,y,z,g", "t,x,y,z,gripper", 1))
    with pytest.raises(ModelFormatError, match=r"demo_2\.csv: wrong columns t,x,y,z,gripper; expected t,x,y,z,g"):
        load_demonstrations(folder)


def test_nan_in_path(folder):
    p = folder / "demo_3.csv"
    lines = p.read_text().splitlines()
    lines[4] = ",".join(lines[4].split(",")[:2] + ["nan"] + lines[4].split(",")[3:])
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(ModelFormatError, match=r"demo_3\.csv: line 5, column 'y' is not finite"):
        load_demonstrations(folder)


def test_empty_cell_in_path(folder):
    p = folder / "demo_1.csv"
    lines = p.read_text().splitlines()
    lines[2] = ",".join(lines[2].split(",")[:3] + [""] + lines[2].split(",")[4:])
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(ModelFormatError, match=r"demo_1\.csv: line 3, column 'z' is not finite \(empty\)"):
        load_demonstrations(folder)


def test_text_in_path(folder):
    p = folder / "demo_1.csv"
    p.write_text(p.read_text().replace("\n0.01,", "\nzero,", 1))
    with pytest.raises(ModelFormatError, match=r"demo_1\.csv: line 2, column 't': not a number 'zero'"):
        load_demonstrations(folder)


def test_paths_of_different_lengths(folder):
    p = folder / "demo_2.csv"
    p.write_text("\n".join(p.read_text().splitlines()[:-3]) + "\n")
    with pytest.raises(ModelFormatError, match=r"demo_2\.csv: 17 samples but demo_1\.csv has 20"):
        load_demonstrations(folder)


def test_gripper_out_of_range(folder):
    img, path = demo(0)
    path[5, 4] = 1.5
    (folder / "demo_1.csv").write_bytes(_files.encode_csv(path, ["t", "x", "y", "z", "g"]))
    with pytest.raises(ModelFormatError, match=r"demo_1\.csv: line 7: gripper 1.5 outside \[0, 1\]"):
        load_demonstrations(folder)


def test_bad_camera(folder):
    edit_index(folder, lambda d: d["camera"].pop("fx"))
    with pytest.raises(ModelFormatError, match="camera: missing number 'fx'"):
        load_demonstrations(folder)


def test_image_size_differs_from_camera(folder):
    edit_index(folder, lambda d: d["camera"].update(width=100))
    with pytest.raises(ModelFormatError, match=r"demo_1\.png: image is 64x48 but the camera"):
        load_demonstrations(folder)


def test_inconsistent_frames(folder):
    edit_index(folder, lambda d: d["demonstrations"][1]["frames"].pop())
    with pytest.raises(ModelFormatError, match="demonstration 2 has frames"):
        load_demonstrations(folder)


def test_unknown_training_demonstration(folder):
    edit_index(folder, lambda d: d.update(training=[1, 2, 7]))
    with pytest.raises(ModelFormatError, match="'training' must list demonstration numbers"):
        load_demonstrations(folder)


def test_file_name_escaping_the_folder(folder):
    edit_index(folder, lambda d: d["demonstrations"][0].update(image="../demo_1.png"))
    with pytest.raises(ModelFormatError, match="must be a file name inside the folder"):
        load_demonstrations(folder)


def test_bad_depth(folder):
    np.save(folder / "d1.npy", np.ones((H, W + 1), np.float32))
    edit_index(folder, lambda d: d["demonstrations"][0].update(depth="d1.npy"))
    with pytest.raises(ModelFormatError, match=r"d1\.npy: depth must be a float array of shape \(48, 64\)"):
        load_demonstrations(folder)


def test_thesis_folder_with_wrong_columns(tmp_path):
    src = SHARED / "handover"
    if not src.exists():
        pytest.skip("../shared/data not present")
    dst = tmp_path / "handover"
    shutil.copytree(src, dst)
    p = dst / "demo_4.csv"
    p.write_text(p.read_text().replace("rz,gripper", "rz,grip", 1))
    with pytest.raises(ModelFormatError, match=r"demo_4\.csv: wrong columns"):
        load_demonstrations(dst)


# --- shared data -------------------------------------------------------------------------------
@pytest.mark.parametrize("task", TASKS)
def test_reads_the_shared_thesis_tasks(task):
    src = SHARED / task
    if not src.exists():
        pytest.skip("../shared/data not present")
    ds = load_demonstrations(src)
    info = json.loads((src / "task.json").read_text())
    assert ds.format == "genlfd-thesis-task/1" and ds.name == task
    assert ds.indices == [1, 2, 3, 4, 5, 6] and ds.training == [1, 2, 3, 4, 5] and ds.validation == [6]
    assert ds.columns == ["t", "x", "y", "z", "g", "rx", "ry", "rz"]
    assert ds.image_size == (912, 1216) and all(im.shape == (1216, 912, 3) for im in ds.images)
    assert "known_issues" not in ds.metadata and "original_matlab_results" in ds.metadata
    for k, d in enumerate(info["demonstrations"]):
        raw = np.genfromtxt(src / d["path"], delimiter=",", names=True)
        p = ds.paths[k]
        assert p.shape == (200, 8)
        assert np.array_equal(p[:, 4], raw["gripper"]) and np.array_equal(p[:, 1], raw["x"])
        assert np.array_equal(p[:, 7], raw["rz"])
        changes = [i + 1 for i in range(1, 200) if p[i, 4] != p[i - 1, 4]]
        assert changes == [c for c in d["gripper"]["changes_at_sample"] if c > 1]
        # verification.end_uv (MATLAB pixels) is the path end through the camera.
        end = next(v for v in info["verification"]["start_end_pixels"] if v["demo"] == d["index"])["end_uv"]
        uv = ds.camera.world_to_pixel(np.r_[p[-1, 1:3], ds.camera.plane_z]) + 1
        assert np.allclose(uv, end, atol=1e-6)


def test_thesis_task_converts_to_genlfd_demos(tmp_path):
    src = SHARED / "cubeinbox3"
    if not src.exists():
        pytest.skip("../shared/data not present")
    ds = load_demonstrations(src)
    again = load_demonstrations(save_demonstrations(ds, tmp_path / "c"))
    assert again.format == "genlfd-demos/1" and again.training == ds.training and again.validation == ds.validation
    assert all(np.array_equal(a, b) for a, b in zip(ds.images, again.images))
    assert all(np.array_equal(a, b) for a, b in zip(ds.paths, again.paths))
    assert again.camera.to_dict() == ds.camera.to_dict()


def test_known_frames_become_tpgmm_demonstrations(tmp_path):
    write_folder(tmp_path / "d")
    ds = load_demonstrations(tmp_path / "d")
    demos = ds.training_set().to_demonstrations(["box", "cube"])
    assert len(demos) == 3 and demos[0].n_frames == 2 and demos[0].path.shape == (T, 5)
    box = demos[2].frames[0]
    assert np.allclose(box.b, [0.3, -0.2]) and np.allclose(box.A, [[np.cos(-1), -np.sin(-1)], [np.sin(-1), np.cos(-1)]])
    assert np.array_equal(demos[1].path, ds.paths[1][:, :5])
    with pytest.raises(InvalidInput, match="no known frames named"):
        ds.to_demonstrations(["hand"])


def _planar_copy(tmp_path, blank=(3, 7), rows=None):
    """cubeinbox3 as the original tool wrote photo tasks: z (column 3) and gripper (7) empty."""

    dst = tmp_path / "planar"
    if not SHARED.is_dir():
        pytest.skip("../shared/data not present")
    shutil.copytree(SHARED / "cubeinbox3", dst)
    for f in sorted(dst.glob("demo_*.csv")):
        lines = f.read_text().splitlines()
        out = [lines[0]]
        for i, line in enumerate(lines[1:]):
            cells = line.split(",")
            for c in blank:
                if rows is None or i in rows:
                    cells[c] = ""
            out.append(",".join(cells))
        f.write_text("\n".join(out) + "\n")
    return dst


def test_2d_paths_drawn_on_photos_lie_on_the_work_plane_with_the_gripper_open(tmp_path):
    ds = load_demonstrations(_planar_copy(tmp_path))
    assert ds.metadata["planar_paths"] == ["z", "g"]
    for p in ds.paths:
        assert np.all(p[:, ds.column("z")] == ds.camera.plane_z) and np.all(p[:, ds.column("g")] == 0)
    original = load_demonstrations(SHARED / "cubeinbox3")
    np.testing.assert_array_equal(ds.paths[0][:, 1:3], original.paths[0][:, 1:3])  # x, y untouched


def test_a_column_empty_in_some_rows_only_is_still_refused(tmp_path):
    with pytest.raises(ModelFormatError, match="'z' is not finite"):
        load_demonstrations(_planar_copy(tmp_path, blank=(3,), rows={5}))


def test_2d_photo_paths_train_and_validate(tmp_path, capsys):
    from genlfd.cli import main

    folder = _planar_copy(tmp_path)
    assert main(["train", str(folder), "-o", str(tmp_path / "m.model")]) == 0
    assert "2-D paths (drawn on photos): z and g not demonstrated" in capsys.readouterr().out
    assert main(["validate", str(folder), str(tmp_path / "m.model")]) == 0
