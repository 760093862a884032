"""The one-file task model (docs/task-model-format.md, version 3): round trips, every kind of
damage refused by name, the version 1-2 upgrade path. The layout is read here independently of
the core (magic, little-endian u64 header length, JSON header, array section)."""

import json
import os
import shutil
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("genlfd._genlfd")
import genlfd  # noqa: E402

if not hasattr(genlfd._genlfd, "vision"):
    pytest.skip("needs the vision build", allow_module_level=True)

from genlfd.cli import main  # noqa: E402
from genlfd.datasets.scenes import make_scenes, write_scene_demos  # noqa: E402
from genlfd.errors import InvalidInput, ModelFormatError  # noqa: E402
from genlfd.pipeline import regress, reproduce, train  # noqa: E402
from genlfd.task_model import TaskModel  # noqa: E402

V2 = Path(__file__).parent / "data" / "task-model-v2"


@pytest.fixture(scope="module")
def scenes():
    return make_scenes(n_images=5, n_objects=2, seed=3)


@pytest.fixture(scope="module")
def saved(scenes, tmp_path_factory):
    folder = write_scene_demos(tmp_path_factory.mktemp("demos") / "scenes", scenes)
    out = tmp_path_factory.mktemp("models")
    tm, _ = train(folder, frames="image", seed=0)
    tm.save(out / "image.model")
    return tm, out / "image.model"


def _split(data: bytes):
    assert data[:8] == b"GENLFDTM"
    (n,) = struct.unpack("<Q", data[8:16])
    return json.loads(data[16:16 + n]), data[16 + n:]


def _join(header: dict, arrays: bytes) -> bytes:
    text = json.dumps(header).encode()
    return b"GENLFDTM" + struct.pack("<Q", len(text)) + text + arrays


def test_one_file_round_trips_exactly(saved, scenes, tmp_path):
    tm, path = saved
    assert sorted(p.name for p in path.parent.iterdir()) == ["image.model"]  # no sidecar, no temporary file
    loaded = TaskModel.load(path)
    loaded.save(tmp_path / "again.model")
    assert (tmp_path / "again.model").read_bytes() == path.read_bytes()
    a, fa = reproduce(tm, image=scenes.images[-1])
    b, fb = reproduce(loaded, image=scenes.images[-1])
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(fa.poses, fb.poses)
    assert loaded.frames == tm.frames and loaded.info == tm.info and loaded.yaw_order == tm.yaw_order
    assert tm.yaw_fusion == loaded.yaw_fusion == "apart"  # what train writes


def test_a_file_without_yaw_fusion_loads_fused_with_the_position_as_files_written_before_it(saved, scenes, tmp_path):
    tm, path = saved
    header, arrays = _split(path.read_bytes())
    assert header["yaw_fusion"] == "apart"
    del header["yaw_fusion"]
    (tmp_path / "old.model").write_bytes(_join(header, arrays))
    old = TaskModel.load(tmp_path / "old.model")
    assert old.yaw_fusion == "with-position"
    joint = TaskModel(tm.model, tm.frames, tm.source, tm.image, tm.info, tm.name, tm.yaw_order, tm.workspace,
                      tm.obstacles, yaw_fusion="with-position", timing=tm.timing, smoothness=tm.smoothness)
    np.testing.assert_array_equal(reproduce(old, image=scenes.images[-1])[0],
                                  reproduce(joint, image=scenes.images[-1])[0])
    header["yaw_fusion"] = "sum"
    (tmp_path / "bad.model").write_bytes(_join(header, arrays))
    with pytest.raises(ModelFormatError, match="yaw_fusion"):
        TaskModel.load(tmp_path / "bad.model")
    with pytest.raises(InvalidInput, match="yaw_fusion must be one of"):
        TaskModel(tm.model, tm.frames, tm.source, tm.image, yaw_fusion="together")


def test_header_and_arrays_follow_the_documented_layout(saved):
    tm, path = saved
    header, arrays = _split(path.read_bytes())
    assert header["format"] == "genlfd-task-model" and header["version"] == 3
    assert header["data"]["bytes"] == len(arrays)
    import zlib

    assert header["data"]["crc32"] == zlib.crc32(arrays)
    d = header["arrays"]["descriptors"]
    M, n, D = d["shape"]
    assert d["dtype"] == "<f4" and d["offset"] % 8 == 0 and d["bytes"] == M * n * D * 4
    stored = np.frombuffer(arrays, "<f4", M * n * D, d["offset"]).reshape(M, n, D)
    np.testing.assert_array_equal(stored[0], np.asarray(tm.image.groups.frames.descriptors[0]))
    assert [f["name"] for f in header["frames"]["list"]] == tm.frame_names


@pytest.mark.parametrize("edit, match", [
    (lambda h: h.update(version=99), "newer than this genlfd reads"),
    (lambda h: h.update(format="something-else"), "format"),
    (lambda h: h["model"]["json"].update(n_components=2 ** 32 + 6), "n_components"),
    (lambda h: h["frames"]["list"][0].update(group=10 ** 6), "names group"),
    (lambda h: h["arrays"]["pixels"].update(offset=10 ** 9), "arrays.pixels"),
    (lambda h: h.pop("training"), "training"),
    (lambda h: h["image"]["groups"].update(parallax={"x": 0.0, "y": 0.0, "height": -1.0}), "image.groups.parallax"),
])
def test_an_edited_header_is_refused_by_name(saved, tmp_path, edit, match):
    header, arrays = _split(saved[1].read_bytes())
    edit(header)
    bad = tmp_path / "bad.model"
    bad.write_bytes(_join(header, arrays))
    with pytest.raises(ModelFormatError, match=match):
        TaskModel.load(bad)


def test_truncated_extended_or_damaged_files_are_refused(saved, tmp_path):
    data = saved[1].read_bytes()
    bad = tmp_path / "bad.model"
    for cut, match in ((len(data) - 100, "truncated"), (12, "not a genlfd task model"), (400, "truncated")):
        bad.write_bytes(data[:cut])
        with pytest.raises(ModelFormatError, match=match):
            TaskModel.load(bad)
    bad.write_bytes(data + b"\0")
    with pytest.raises(ModelFormatError, match="trailing bytes"):
        TaskModel.load(bad)
    flipped = bytearray(data)
    flipped[-5] ^= 0x40
    bad.write_bytes(bytes(flipped))
    with pytest.raises(ModelFormatError, match="checksum"):
        TaskModel.load(bad)


def test_a_bare_tpgmm_json_is_named(saved, tmp_path):
    saved[0].model.save(tmp_path / "bare.json")
    with pytest.raises(ModelFormatError, match="genlfd-tpgmm"):
        TaskModel.load(tmp_path / "bare.json")


def test_paths_that_are_not_model_files(tmp_path):
    with pytest.raises(InvalidInput, match="does not exist"):
        TaskModel.load(tmp_path / "none.model")
    with pytest.raises(InvalidInput, match="not a regular file"):
        TaskModel.load(tmp_path)
    os.mkfifo(tmp_path / "fifo")
    with pytest.raises(InvalidInput, match="not a regular file"):  # would block on open
        TaskModel.load(tmp_path / "fifo")


def test_save_refuses_a_folder_before_writing(saved, tmp_path):
    with pytest.raises(InvalidInput, match="is a folder"):
        saved[0].save(tmp_path)
    with pytest.raises(InvalidInput, match="does not exist"):
        saved[0].save(tmp_path / "no" / "m.model")
    with pytest.raises(InvalidInput, match="file name is 300 characters"):
        saved[0].save(tmp_path / ("m" * 300))
    assert list(tmp_path.iterdir()) == []


def test_times_outside_the_trained_range_are_refused(saved):
    tm = saved[0]
    poses = np.zeros((len(tm.frames), 3))
    grid = tm.model.time_grid_
    path = regress(tm, poses, t=[grid[0], grid[-1]])
    assert path.shape == (2, 5)
    with pytest.raises(InvalidInput, match="trained time range"):
        regress(tm, poses, t=[grid[-1] + 1000.0])


def test_version_2_files_load_with_a_warning_and_reproduce_as_before():
    import cv2

    with pytest.warns(UserWarning, match="genlfd upgrade"):
        tm = TaskModel.load(V2 / "image.json")
    assert tm.yaw_fusion == "with-position"  # as version 2 reproduced
    path, _ = reproduce(tm, image=cv2.imread(str(V2 / "scene.png"), cv2.IMREAD_COLOR))
    np.testing.assert_allclose(path, np.load(V2 / "image_expected_path.npy"), rtol=0, atol=1e-9)
    with pytest.warns(UserWarning):
        assert TaskModel.load(V2 / "known.json").source == "known"


def test_genlfd_upgrade_rewrites_in_place_as_one_file(tmp_path, capsys):
    import cv2

    for name in ("image.json", "image.frames.npz"):
        shutil.copy(V2 / name, tmp_path / name)
    assert main(["upgrade", str(tmp_path / "image.json")]) == 0
    assert "no longer needed" in capsys.readouterr().out
    assert (tmp_path / "image.json").read_bytes()[:8] == b"GENLFDTM"
    (tmp_path / "image.frames.npz").unlink()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tm = TaskModel.load(tmp_path / "image.json")
    path, _ = reproduce(tm, image=cv2.imread(str(V2 / "scene.png"), cv2.IMREAD_COLOR))
    np.testing.assert_allclose(path, np.load(V2 / "image_expected_path.npy"), rtol=0, atol=1e-9)
    assert main(["upgrade", str(tmp_path / "image.json")]) == 0
    assert "nothing to do" in capsys.readouterr().out
