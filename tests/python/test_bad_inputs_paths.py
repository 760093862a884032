"""Bad-input catalogue, family "odd paths" (O, H and the output-path P cases of
../shared/notes/bad-inputs-found.md, and the X cases: another task's files): output names that
cannot be written, FIFOs, folders where files belong, a model and a folder that do not belong
together. Outputs are checked before the work."""

from __future__ import annotations

import os

import pytest

pytest.importorskip("genlfd._genlfd")
import genlfd  # noqa: E402

if not hasattr(genlfd._genlfd, "vision"):
    pytest.skip("needs the vision build", allow_module_level=True)

from bad_inputs_helpers import case, cli_error, edited_folder, models, scenes  # noqa: E402,F401
from genlfd.datasets.scenes import make_scenes, write_scene_demos  # noqa: E402

FRAMES = ["--frame", "object0=0.0,0.0,0.2", "--frame", "object1=0.05,0.05,0.0"]


@pytest.mark.parametrize("output, fragment", [
    case("O03", "/", "'/' names a folder; give a file name such as /task.model"),
    case("P25", "DIR", "is a folder; give a model file name"),
    case("P23", "DIR/no/such/dir/m.model", "folder DIR/no/such/dir does not exist"),
    case("O01", "DIR/" + "a" * 300, "the file name is 300 characters"),
])
def test_train_refuses_an_output_it_cannot_write_before_training(scenes, tmp_path, capsys, output, fragment):
    out = output.replace("DIR", str(tmp_path))
    line = cli_error(capsys, ["train", scenes, "-o", out, "--frames", "known"])
    assert fragment.replace("DIR", str(tmp_path)) in line, line
    assert "training" not in capsys.readouterr().out


@pytest.mark.parametrize("output, fragment", [
    case("O02", "/", "/"),
    case("P24", "DIR/no/such/p.csv", "folder DIR/no/such does not exist"),
    case("O04", "DIR/" + "b" * 300, "cannot write"),
])
def test_reproduce_refuses_an_output_it_cannot_write(models, tmp_path, capsys, output, fragment):
    out = output.replace("DIR", str(tmp_path))
    assert fragment.replace("DIR", str(tmp_path)) in cli_error(capsys, ["reproduce", models / "known.model", *FRAMES,
                                                                        "-o", out])


def test_O06_demo_into_an_existing_file(models, capsys):
    for argv in (["--synthetic"], ["--demos", "2", "--scenes", "1"]):
        line = cli_error(capsys, ["demo", "-o", models / "known.model", *argv])
        assert f"{models / 'known.model'} is a file; give a folder" in line


def test_H01_H02_H04_fifos_are_refused_without_blocking(scenes, tmp_path, capsys):
    os.mkfifo(tmp_path / "fifo.model")
    assert "not a regular file" in cli_error(capsys, ["reproduce", tmp_path / "fifo.model", *FRAMES])
    folder = edited_folder(scenes, tmp_path / "f", edit_files=lambda f: ((f / "demo_2.csv").unlink(),
                                                                          os.mkfifo(f / "demo_2.csv")))
    assert "demo_2.csv: path file missing" in cli_error(capsys, ["train", folder, "-o", tmp_path / "m.model"])
    with pytest.raises(genlfd.errors.InvalidInput, match="not a regular file"):
        genlfd.TPGMM.load(tmp_path / "fifo.model")


def test_H03_more_kmeans_components_than_points_support():
    import numpy as np

    from genlfd.datasets import make_two_frame_task

    task = make_two_frame_task("OF-OF", n_demos=5, random_state=0)
    with pytest.raises(genlfd.errors.InvalidInput, match="k-means cluster .* holds 1 point"):
        genlfd.TPGMM(n_components=900, init="kmeans", random_state=0).fit(task.demonstrations)
    assert np.asarray(task.paths).shape[0] * np.asarray(task.paths).shape[1] == 1000


# --- another task's files (X) ---------------------------------------------------------------
@pytest.fixture(scope="module")
def other_task(tmp_path_factory):
    """Another set of scenes (other objects, other seed) with the same camera and frame names."""
    return write_scene_demos(tmp_path_factory.mktemp("other") / "scenes", make_scenes(n_images=4, n_objects=2, seed=11))


def test_X01_an_image_model_on_another_tasks_image(models, other_task, capsys):
    line = cli_error(capsys, ["reproduce", models / "image.model", "--image", other_task / "demo_4.png"])
    assert "FrameNotFound" in line and "object not found" in line


def test_X02_an_image_of_another_size(models, tmp_path, capsys):
    other = write_scene_demos(tmp_path / "small", make_scenes(n_images=2, n_objects=2, seed=4, width=320, height=240,
                                                                object_size=(50, 70)),
                              n_validation=0)
    line = cli_error(capsys, ["reproduce", models / "image.model", "--image", other / "demo_1.png"])
    assert "image is 320x240 px but the camera is 640x480 px" in line


def test_X04_X06_validate_with_frames_the_folder_does_not_have(models, scenes, tmp_path, capsys):
    def rename(d):
        for e in d["demonstrations"]:
            for f in e["frames"]:
                f["name"] = {"object0": "box", "object1": "cube"}[f["name"]]
    renamed = edited_folder(scenes, tmp_path / "renamed", edit_index=rename)
    line = cli_error(capsys, ["validate", renamed, models / "known.model"])
    assert "object0" in line and "object1" in line
    bare = edited_folder(scenes, tmp_path / "bare", edit_index=lambda d: [e.pop("frames") for e in d["demonstrations"]])
    assert "the model uses known frames but the folder has none" in cli_error(capsys, ["validate", bare, models / "known.model"])


@pytest.mark.parametrize("which", [case("X05", "image")])
def test_X05_X07_validate_where_no_validation_scene_is_found_is_not_a_pass(models, other_task, capsys, which):
    """Another task's image model finds no object in any validation image: exit code 1 (not 0)
    and a line saying nothing was validated."""
    from genlfd.cli import main

    code = main(["validate", str(other_task), str(models / f"{which}.model")])
    err = capsys.readouterr().err
    assert code == 1 and "no validation demonstration could be reproduced" in err
