"""Bad-input catalogue, family "demonstration folders" (D cases of ../shared/notes/bad-inputs-found.md):
a copy of a good folder with one thing wrong, given to `genlfd train` (and validate, inspect).
The note's folders held JPEGs (demo_N.jpg); this one holds PNGs, so the image cases damage those."""

from __future__ import annotations

import json
import re
import shutil

import cv2
import numpy as np
import pytest

pytest.importorskip("genlfd._genlfd")
import genlfd  # noqa: E402

if not hasattr(genlfd._genlfd, "vision"):
    pytest.skip("needs the vision build", allow_module_level=True)

from bad_inputs_helpers import case, cli_error, cli_ok, edited_folder, models, rewrite_csv, scenes  # noqa: E402,F401
from genlfd.task_model import TaskModel  # noqa: E402


def index(fn):
    return dict(edit_index=fn)


def files(fn):
    return dict(edit_files=fn)


def demo(i):
    return lambda d: d["demonstrations"][i - 1]


def set_demo(i, key, value):
    return index(lambda d: d["demonstrations"][i - 1].__setitem__(key, value))


def image_bytes(i, edit):
    def go(folder):
        p = folder / f"demo_{i}.png"
        p.write_bytes(edit(p.read_bytes()))
    return files(go)


def image(i, edit):
    def go(folder):
        p = folder / f"demo_{i}.png"
        cv2.imwrite(str(p), edit(cv2.imread(str(p))))
    return files(go)


def csv(i, edit):
    return files(lambda folder: rewrite_csv(folder / f"demo_{i}.csv", edit))


def all_csv(edit):
    def go(folder):
        for i in range(1, 6):
            rewrite_csv(folder / f"demo_{i}.csv", edit)
    return files(go)


def cell(row, col, value):
    def edit(rows):
        rows[row][col] = value
    return edit


def depth(i, array=None, raw=None):
    def go(folder):
        name = f"demo_{i}_depth.npy"
        if raw is not None:
            (folder / name).write_bytes(raw)
        else:
            np.save(folder / name, array, allow_pickle=True)
    return dict(edit_files=go, edit_index=lambda d: d["demonstrations"][i - 1].__setitem__("depth", f"demo_{i}_depth.npy"))


def identical(d):
    first = d["demonstrations"][0]
    d["demonstrations"] = [dict(first, index=i + 1) for i in range(len(d["demonstrations"]))]


def copy_demo_1_as_2(folder):
    for ext in ("png", "csv"):
        shutil.copy(folder / f"demo_1.{ext}", folder / f"demo_2.{ext}")


def swap_rows(rows):
    rows[6], rows[7] = rows[7], rows[6]


# (id, edits of the folder, error class, message fragment): `genlfd train` must refuse with it.
TRAIN_CASES = [
    case("D02", files(lambda f: (f / "task.json").unlink()), "ModelFormatError", "task.json: missing"),
    case("D29", files(lambda f: ((f / "task.json").unlink(), (f / "task.json").mkdir())), "ModelFormatError",
         "task.json: missing"),
    case("D03", index(lambda d: '{"format": "genlfd-demos/1", bad}'), "ModelFormatError", "not valid JSON"),
    case("D23", index(lambda d: "[1, 2]"), "ModelFormatError", "must hold a JSON object, got list"),
    case("D35", index(lambda d: "[" * 100000 + "]" * 100000), "ModelFormatError", "nested too deeply"),
    case("D17", index(lambda d: d.__setitem__("format", "genlfd-demos/2")), "ModelFormatError", "is newer than"),
    case("D17b", index(lambda d: d.__setitem__("format", "rosbag/1")), "ModelFormatError", "unknown format 'rosbag/1'"),
    case("D27", index(lambda d: d.__setitem__("demonstrations", [])), "ModelFormatError",
         "'demonstrations' must be a non-empty list"),
    case("D18", index(lambda d: d.__setitem__("training", [1, 2, 9])), "ModelFormatError",
         "'training' must list demonstration numbers"),
    case("D15b", index(lambda d: d.__setitem__("training", [1, 1, 2, 3])), "ModelFormatError", "more than once"),
    case("D16", index(lambda d: (d.__setitem__("training", [1]), d.__setitem__("validation", [2]))), "InvalidInput",
         "needs at least 2 training demonstrations"),
    case("D19", set_demo(1, "image", "../../etc/passwd"), "ModelFormatError", "must be a file name inside the folder"),
    case("D19b", set_demo(1, "image", "/etc/hostname"), "ModelFormatError", "must be a file name inside the folder"),
    case("D21", index(lambda d: d["demonstrations"][2].pop("frames")), "ModelFormatError",
         "demonstration 3 has frames"),
    case("D21b", index(lambda d: d["demonstrations"][2]["frames"][0].__setitem__("name", "mug")), "ModelFormatError",
         r"demonstration 3 has frames \['mug', 'object1'\]"),
    case("D25", index(lambda d: d["camera"].__setitem__("width", -640)), "ModelFormatError",
         "'width' must be a positive integer"),
    case("D25b", index(lambda d: (d["camera"].__setitem__("fx", float("nan")), json.dumps(d))[1]), "ModelFormatError",
         "'fx' must be a finite number"),
    case("D25c", index(lambda d: d["camera"].__setitem__("rotation", [[1.5, 0, 0], [0, 1, 0], [0, 0, 1]])),
         "ModelFormatError", "rotation must be a proper rotation"),
    case("D04", files(lambda f: (f / "demo_3.png").unlink()), "ModelFormatError", "demo_3.png: image file missing"),
    case("D05", image(2, lambda im: cv2.resize(im, (320, 240))), "ModelFormatError", "image is 320x240 but the camera"),
    case("D06", image_bytes(2, lambda b: b[: len(b) // 3]), "ModelFormatError", "unreadable image"),
    case("D06b", image_bytes(2, lambda b: b[:40] + bytes(200) + b[240:]), "ModelFormatError", "unreadable image"),
    case("D09", files(lambda f: (f / "demo_2.csv").write_text("")), "ModelFormatError", "empty file"),
    case("D09b", files(lambda f: (f / "demo_2.csv").write_text("t,x,y,z,g\n")), "ModelFormatError", "no data rows"),
    case("D10", csv(2, cell(10, 1, "")), "ModelFormatError", r"line 11, column 'x' is not finite \(empty\)"),
    case("D10b", csv(2, cell(10, 2, "inf")), "ModelFormatError", r"line 11, column 'y' is not finite \(inf\)"),
    case("D11", csv(2, lambda rows: [r.append("0") for r in rows[1:]]), "ModelFormatError", "has 6 cells, expected 5"),
    case("D11b", csv(2, lambda rows: rows[0].__setitem__(slice(1, 3), ["y", "x"])),
         "ModelFormatError", "wrong columns t,y,x,z,g"),
    case("D12", csv(2, lambda rows: rows.__delitem__(slice(-20, None))), "ModelFormatError",
         "180 samples but demo_1.csv has 200"),
    case("D13", csv(2, swap_rows), "ModelFormatError", "t must increase"),
    case("D22", csv(2, cell(10, 4, "2.0")), "ModelFormatError", r"gripper 2.0 outside \[0, 1\]"),
    case("D24", files(lambda f: ((f / "demo_2.csv").unlink(), (f / "demo_2.csv").mkdir())), "ModelFormatError",
         "path file missing"),
    case("D28", files(lambda f: (f / "demo_2.csv").write_bytes((f / "demo_2.csv").read_bytes() + b"0.5\xe9\n")),
         "ModelFormatError", "cannot be read"),
    case("D14", all_csv(lambda rows: rows.__delitem__(slice(2, None))), "InvalidInput",
         "has 1 sample; a demonstrated path needs at least 3"),
    case("D14b", all_csv(lambda rows: rows.__delitem__(slice(3, None))), "InvalidInput",
         "has 2 samples; a demonstrated path needs at least 3"),
    case("D26", csv(2, cell(10, 1, "1e308")), "NumericalError|InvalidInput", ""),
    case("D20", depth(2, np.ones((10, 10), np.float32)), "ModelFormatError", r"shape \(480, 640\)"),
    case("D20b", depth(2, np.full((480, 640), np.nan, np.float32)), "ModelFormatError", "must be finite and > 0"),
    case("D20c", depth(2, np.array([{"a": 1}] * 4, dtype=object)), "ModelFormatError", "unreadable depth file"),
    case("D20d", depth(2, raw=b""), "ModelFormatError", "unreadable depth file"),  # found by the atheris harness
]


@pytest.mark.parametrize("edits, error, fragment", TRAIN_CASES)
@pytest.mark.parametrize("frames", ["known"])
def test_train_refuses_a_damaged_folder_naming_what_is_wrong(scenes, tmp_path, capsys, edits, error, fragment, frames):
    bad = edited_folder(scenes, tmp_path / "bad", **edits)
    line = cli_error(capsys, ["train", bad, "-o", tmp_path / "m.model", "--frames", frames])
    assert line.startswith("genlfd train: ") and re.search(f"({error}):", line), line
    assert re.search(fragment, line), line
    assert not (tmp_path / "m.model").exists()


@pytest.mark.parametrize("edits, fragment", [
    case("D15i", index(identical), "all the same path"),
    case("D16i", index(lambda d: (d.__setitem__("training", [1]), d.__setitem__("validation", [2]))),
         "needs at least 2 training demonstrations"),
    case("D14i", all_csv(lambda rows: rows.__delitem__(slice(2, None))), "has 1 sample; a demonstrated path needs"),
])
def test_train_with_image_frames_refuses_the_same(scenes, tmp_path, capsys, edits, fragment):
    bad = edited_folder(scenes, tmp_path / "bad", **edits)
    assert re.search(fragment, cli_error(capsys, ["train", bad, "-o", tmp_path / "m.model", "--frames", "image"]))


def test_D01_D30_D31_a_missing_folder_and_damaged_folders_in_the_other_commands(scenes, models, tmp_path, capsys):
    assert "does not exist" in cli_error(capsys, ["train", tmp_path / "nope", "-o", tmp_path / "m.model"])
    no_index = edited_folder(scenes, tmp_path / "no_index", **files(lambda f: (f / "task.json").unlink()))
    assert "task.json: missing" in cli_error(capsys, ["validate", no_index, models / "known.model"])
    corrupt = edited_folder(scenes, tmp_path / "corrupt", **image_bytes(2, lambda b: b[: len(b) // 3]))
    assert "unreadable image" in cli_error(capsys, ["inspect", corrupt, "-o", tmp_path / "out"])


def test_D15_six_identical_demonstrations_are_refused(scenes, tmp_path, capsys):
    bad = edited_folder(scenes, tmp_path / "bad", **index(identical))
    assert "all the same path" in cli_error(capsys, ["train", bad, "-o", tmp_path / "m.model", "--frames", "known"])


def d_total(model):
    return TaskModel.load(model).info["training_d_total"]


@pytest.mark.parametrize("edits, frames", [
    case("D07", image(1, lambda im: cv2.cvtColor(im, cv2.COLOR_BGR2GRAY)), "known"),
    case("D08", files(lambda f: cv2.imwrite(str(f / "demo_1.png"), cv2.imread(str(f / "demo_1.png")).astype(np.uint16) * 257)),
         "known"),
    case("D07i", image(1, lambda im: cv2.cvtColor(im, cv2.COLOR_BGR2GRAY)), "image"),
    case("D08i", files(lambda f: cv2.imwrite(str(f / "demo_1.png"), cv2.imread(str(f / "demo_1.png")).astype(np.uint16) * 257)),
         "image"),
])
def test_grey_and_16_bit_images_train_the_same_model_as_colour(scenes, models, tmp_path, capsys, edits, frames):
    """A grey image is read as colour (its three channels equal) and a 16-bit one scaled to 8
    bits: the keypoints are found on the grey values, which are the same, so the model is too."""
    folder = edited_folder(scenes, tmp_path / "f", **edits)
    cli_ok(capsys, ["train", folder, "-o", tmp_path / "m.model", "--frames", frames])
    assert d_total(tmp_path / "m.model") == pytest.approx(d_total(models / f"{frames}.model"), rel=1e-9)


def test_D15c_one_duplicate_among_five_trains(scenes, tmp_path, capsys):
    folder = edited_folder(scenes, tmp_path / "f", **files(copy_demo_1_as_2))
    out = cli_ok(capsys, ["train", folder, "-o", tmp_path / "m.model", "--frames", "known"])
    # which of the two objects the held-out choice keeps is its own business here: it trains
    names = TaskModel.load(tmp_path / "m.model").frame_names
    assert "wrote" in out and names and set(names) <= {"object0", "object1"}


def test_D32_inspect_draws_single_point_paths(scenes, tmp_path, capsys):
    folder = edited_folder(scenes, tmp_path / "f", **all_csv(lambda rows: rows.__delitem__(slice(2, None))))
    cli_ok(capsys, ["inspect", folder, "-o", tmp_path / "out"])
    assert any((tmp_path / "out").iterdir())


def test_evaluate_from_a_folder_of_another_task_is_refused_before_anything_runs(scenes, capsys):
    """Trained on one task's demonstrations and tested in another's scenes, every trial failed
    without a word of why; the folder's task must be the one tested, and the message says which."""
    from genlfd.cli import main

    code = main(["evaluate", "--task", "sorting", "--from", str(scenes), "--trials", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err  # no progress line before it
    assert "holds demonstrations of 'scenes-seed3', not of 'sorting'" in err[0]


@pytest.mark.parametrize("edits, fragment", [
    case("D33", index(identical), "all the same path"),
    case("D34", index(lambda d: (d.__setitem__("training", [1]), d.__setitem__("validation", [2]))),
         "needs at least 2 training demonstrations"),
])
def test_evaluate_from_a_folder_keeps_its_split_and_refuses_what_train_refuses(scenes, tmp_path, capsys, edits, fragment):
    """evaluate --from trains on the folder's training demonstrations, as train does (it used to
    train on all of them), so it refuses the same folders. Its progress lines come first; the
    message is the last line."""
    from genlfd.cli import main

    bad = edited_folder(scenes, tmp_path / "bad", **edits)
    # named as the task evaluate tests, so that what is refused is what train refuses
    doc = json.loads((bad / "task.json").read_text())
    (bad / "task.json").write_text(json.dumps({**doc, "name": "pick-and-place"}))
    code = main(["evaluate", "--from", str(bad), "--trials", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and "Traceback" not in "\n".join(err) and err[-1].startswith("genlfd evaluate: InvalidInput: ")
    assert re.search(fragment, err[-1])
