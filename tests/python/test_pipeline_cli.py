"""genlfd train / reproduce / validate from the command line, bad input, and one thesis task."""

import json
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
from genlfd.pipeline import reproduce, train  # noqa: E402
from genlfd.task_model import TaskModel  # noqa: E402

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "thesis-tasks"


@pytest.fixture(scope="module")
def scenes():
    return make_scenes(n_images=6, n_objects=2, seed=3)


@pytest.fixture(scope="module")
def folder(scenes, tmp_path_factory):
    return write_scene_demos(tmp_path_factory.mktemp("demos") / "scenes", scenes)


@pytest.fixture(scope="module")
def models(folder, tmp_path_factory):
    out = tmp_path_factory.mktemp("models")
    for mode in ("known", "image"):
        assert main(["train", str(folder), "-o", str(out / f"{mode}.json"), "--frames", mode, "--json"]) == 0
    return out


def _one_line_error(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    return err[0]


def test_train_prints_a_summary_and_json(folder, tmp_path, capsys):
    assert main(["train", str(folder), "-o", str(tmp_path / "m.json"), "--json"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    summary = json.loads(out[-1])
    assert summary["frames"] == "image"  # the default, although the generated folder has known frames too
    assert "held-out" in "\n".join(out)  # the choice of frames and orientations is said
    assert summary["training_d_total"] < 0.05 and (tmp_path / "m.json").is_file()


def test_reproduce_writes_csv_starting_at_the_object(models, scenes, folder, tmp_path, capsys):
    val = 5
    x, y, a = scenes.world_poses[val, 0]
    x1, y1, a1 = scenes.world_poses[val, 1]
    out = tmp_path / "path.csv"
    assert main(["reproduce", str(models / "known.json"), "--frame", f"object0={x},{y},{a}",
                 "--frame", f"object1={x1},{y1},{a1}", "-o", str(out)]) == 0
    header, *rows = out.read_text().splitlines()
    assert header == "t,x,y,z,g" and len(rows) == 200
    first = np.array(rows[0].split(","), float)
    assert np.hypot(first[1] - x, first[2] - y) < 0.005
    out2 = tmp_path / "path_image.csv"
    assert main(["reproduce", str(models / "image.json"), "--image", str(Path(folder) / "demo_6.png"), "-o", str(out2)]) == 0
    first = np.array(out2.read_text().splitlines()[1].split(","), float)
    assert np.hypot(first[1] - x, first[2] - y) < 0.005


def test_validate_json_last_line(models, folder, capsys):
    assert main(["validate", str(folder), str(models / "image.json"), "--json"]) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert [r["demo"] for r in result["rows"]] == [6]
    assert result["mean"]["d_start"] < 0.005


def test_bad_frames_arguments(models, capsys):
    m = str(models / "known.json")
    assert "expected NAME=x,y,angle" in _one_line_error(capsys, ["reproduce", m, "--frame", "object0=1,2"])
    assert "expected NAME=x,y,angle" in _one_line_error(capsys, ["reproduce", m, "--frame", "object0=a,b,c"])
    msg = _one_line_error(capsys, ["reproduce", m, "--frame", "object0=0,0,0", "--frame", "mug=0,0,0"])
    assert "InvalidInput" in msg and "mug" in msg and "object1" in msg
    msg = _one_line_error(capsys, ["reproduce", m, "--frame", "object0=0,0,0"])
    assert "FrameNotFound" in msg and "object1" in msg


def test_unknown_frame_name_is_a_typed_error(models):
    tm = TaskModel.load(models / "known.json")
    with pytest.raises(InvalidInput, match="unknown frame name"):
        reproduce(tm, known={"object0": (0, 0, 0), "object1": (0.1, 0, 0), "cup": (0, 0, 0)})


def test_a_newer_model_is_one_line_on_the_command_line(models, tmp_path, capsys):
    """The file's own damage cases are tests/python/test_task_model_file.py; here the CLI face."""
    data = (models / "known.json").read_bytes()
    (n,) = np.frombuffer(data[8:16], "<u8")
    header = json.loads(data[16:16 + int(n)])
    header["version"] = 99
    text = json.dumps(header).encode()
    newer = tmp_path / "newer.model"
    newer.write_bytes(data[:8] + np.uint64(len(text)).tobytes() + text + data[16 + int(n):])
    msg = _one_line_error(capsys, ["reproduce", str(newer), "--frame", "object0=0,0,0"])
    assert "ModelFormatError" in msg and "newer" in msg


def test_folder_without_training_demonstrations(folder, tmp_path, capsys):
    import shutil

    f = tmp_path / "f"
    shutil.copytree(folder, f)
    doc = json.loads((f / "task.json").read_text())
    doc["training"] = [1]
    doc["validation"] = [2]
    (f / "task.json").write_text(json.dumps(doc))
    with pytest.raises(InvalidInput, match="at least 2 training demonstrations"):
        train(f)
    assert "InvalidInput" in _one_line_error(capsys, ["train", str(f), "-o", str(tmp_path / "m.json")])
    assert "n-relevant" in _one_line_error(capsys, ["train", str(folder), "-o", str(tmp_path / "m.json"),
                                                    "--n-relevant", "two"])


def test_validate_on_thesis_handover_beats_the_thesis(tmp_path):
    """handoverOFOF (objects keep their orientation, chapter 3): the thesis's d_total with the
    relevant frames was 0.0236 m (Table 3.3, handover); the image pipeline must do at least as well
    on the validation demonstration, with frames localised in its image."""
    task = SHARED / "handoverOFOF"
    if not (task / "task.json").is_file():
        pytest.skip("../shared/data not present")
    from genlfd.pipeline import validate

    tm, summary = train(task, seed=0)
    assert summary["hand"] and "hand" in tm.frame_names  # the hand is a relevant frame of a handover
    result = validate(task, tm)
    assert result["mean"]["d_total"] < 0.0236


@pytest.mark.parametrize("command", [["evaluate", "--trials", "1"], ["teach", "-o", "never-written"],
                                     ["train", "never-read", "-o", "never-written.json"], ["demo"]])
@pytest.mark.parametrize("bad", ["-1", str(2**70), "seven"])
def test_a_bad_seed_is_refused_by_name_before_any_work(command, bad, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        main([*command, "--seed", bad])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "--seed" in err and "0 to 4294967295" in err and "Traceback" not in err
    assert not any(tmp_path.iterdir())  # nothing was written


def test_validate_fails_when_no_validation_demonstration_could_be_reproduced(models, folder, scenes, tmp_path, capsys):
    import shutil

    import cv2

    from genlfd.datasets.scenes import TABLE_BGR

    copy = tmp_path / "blank"
    shutil.copytree(folder, copy)
    image = next(p for p in copy.iterdir() if p.stem == "demo_6" and p.suffix in (".png", ".jpg"))
    blank = np.full_like(scenes.images[5], TABLE_BGR)  # the validation scene with every object gone
    cv2.imwrite(str(image), blank)
    assert main(["validate", str(copy), str(models / "image.json")]) == 1
    out = capsys.readouterr()
    assert "not found" in out.out and "no validation demonstration could be reproduced" in out.err
