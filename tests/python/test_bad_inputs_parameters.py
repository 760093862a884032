"""Bad-input catalogue, family "parameters" (P cases of ../shared/notes/bad-inputs-found.md): command
options out of range, wrong in kind or at odds with the data. Every refusal comes before any
work (no simulator is started, no model trained)."""

from __future__ import annotations

import re

import numpy as np
import pytest

pytest.importorskip("genlfd._genlfd")
import genlfd  # noqa: E402

if not hasattr(genlfd._genlfd, "vision"):
    pytest.skip("needs the vision build", allow_module_level=True)

from bad_inputs_helpers import case, cli_error, cli_ok, models, scenes  # noqa: E402,F401
from genlfd.task_model import TaskModel  # noqa: E402

FRAMES = ["--frame", "object0=0.0,0.0,0.2", "--frame", "object1=0.05,0.05,0.0"]

# (id, argv after `train FOLDER -o MODEL`, message fragment)
TRAIN_CASES = [
    case("P01", ["--components", "0"], "--components: must be a positive integer, got 0"),
    case("P02", ["--components", "-3"], "--components: must be a positive integer, got -3"),
    case("P03", ["--components", "500", "--frames", "known"], "more than the data support"),
    case("P04", ["--n-relevant", "10"], "more than the"),
    case("P04b", ["--frames", "known", "--n-relevant", "5"], "more than the 2 candidate frames"),
    case("P05", ["--n-relevant", "0"], "--n-relevant must be a positive integer or 'auto', got 0"),
    case("P06", ["--n-relevant", "abc"], "--n-relevant must be a positive integer or 'auto', got 'abc'"),
    case("P07", ["--seed", "-1", "--frames", "known"], "seed"),
    case("P07b", ["--seed", "-1"], "seed"),
    case("P08", ["--seed", "nan"], "seed"),
    case("P08b", ["--seed", str(2 ** 70)], "seed"),
    case("P09", ["--min-group-size", "0"], "min_group_size must be a positive integer"),
    case("P09b", ["--min-group-size", "-4"], "min_group_size must be a positive integer"),
    case("P09c", ["--min-group-size", "100"], "no object found in the training images"),
]


@pytest.mark.parametrize("argv, fragment", TRAIN_CASES)
def test_train_refuses_a_parameter(scenes, tmp_path, capsys, argv, fragment):
    line = cli_error(capsys, ["train", scenes, "-o", tmp_path / "m.model", *argv])
    assert re.search(re.escape(fragment), line), line
    assert not (tmp_path / "m.model").exists()


@pytest.mark.parametrize("argv, check", [
    case("P03b", ["--frames", "known", "--components", "40"], lambda m: m.model.n_components == 40),
    case("P06b", ["--frames", "known", "--n-relevant", "auto"], lambda m: m.frame_names == ["object0", "object1"]),
    case("P09d", ["--frames", "known", "--model", "ring"], lambda m: m.kind == "ring"),
])
def test_train_takes_a_valid_parameter(scenes, tmp_path, capsys, argv, check):
    """P03b: the note tried K = 150 of 200 samples; 40 makes the same point (more components than
    the default, fewer than the data support) in a tenth of the time."""
    cli_ok(capsys, ["train", scenes, "-o", tmp_path / "m.model", *argv])
    assert check(TaskModel.load(tmp_path / "m.model"))


EVALUATE_CASES = [
    case("P10", ["--trials", "0"], "--trials must be at least 1, got 0"),
    case("P11", ["--trials", "-5"], "--trials must be at least 1, got -5"),
    case("P11b", ["--demos", "0", "--trials", "1"], "at least 2"),
    case("P11c", ["--demos", "1", "--trials", "1"], "at least 2"),
    case("P11d", ["--components", "0", "--trials", "1"], "--components: must be a positive integer, got 0"),
    case("P11e", ["--task", "nosuch"], "unknown task 'nosuch'"),
    case("P11f", ["--seed", "-1", "--trials", "1"], "seed"),
]


@pytest.mark.parametrize("argv, fragment", EVALUATE_CASES)
def test_evaluate_refuses_a_parameter_before_starting_the_simulator(capsys, argv, fragment):
    assert fragment in cli_error(capsys, ["evaluate", *argv])


TEACH_CASES = [
    case("P12", ["--demos", "0"], "--demos must be at least 1, got 0"),
    case("P13", ["--demos", "-1"], "--demos must be at least 1, got -1"),
    case("P14", ["--seed", "-1"], "seed"),
    case("P14b", ["--task", "nosuch"], "unknown task 'nosuch'"),
]


@pytest.mark.parametrize("argv, fragment", TEACH_CASES)
def test_teach_refuses_a_parameter_before_starting_the_simulator(tmp_path, capsys, argv, fragment):
    assert fragment in cli_error(capsys, ["teach", "-o", tmp_path / "demos", *argv])
    assert not (tmp_path / "demos").exists()


def test_P14c_teach_into_a_folder_that_holds_a_set(scenes, capsys):
    before = (scenes / "task.json").read_bytes()
    line = cli_error(capsys, ["teach", "-o", scenes, "--demos", "2"])
    assert "did not record" in line and "--overwrite" in line
    assert (scenes / "task.json").read_bytes() == before


@pytest.mark.parametrize("argv, fragment", [
    case("P20", ["--demos", "0"], "--demos: must be an integer >= 2, got 0"),
    case("P21", ["--scenes", "-1"], "--scenes: must be an integer >= 1, got -1"),
])
def test_demo_refuses_a_count(tmp_path, capsys, argv, fragment):
    assert fragment in cli_error(capsys, ["demo", "-o", tmp_path / "report", *argv])


REPRODUCE_CASES = [
    case("P15", ["--frame", "object0=nan,0,0", "--frame", "object1=0,0,0"], "three finite numbers"),
    case("P16", ["--frame", "object0=1e400,0,0", "--frame", "object1=0,0,0"], "three finite numbers"),
    case("P17", ["--frame", "object0=100,100,0", "--frame", "object1=100.1,100,0"], "beyond where the demonstrated paths ran"),
    case("P18", ["--frame", "object0=0,0,0", "--frame", "object0=0,0,0"], "--frame object0 given twice"),
    case("X03", ["--frame", "box=0,0,0", "--frame", "cube=0,0,0"], "unknown frame name 'box'; this model's frames are object0, object1"),
]


@pytest.mark.parametrize("argv, fragment", REPRODUCE_CASES)
def test_reproduce_refuses_a_frame(models, tmp_path, capsys, argv, fragment):
    line = cli_error(capsys, ["reproduce", models / "known.model", *argv, "-o", tmp_path / "p.csv"])
    assert fragment in line, line
    assert not (tmp_path / "p.csv").exists()


def path_of(capsys, model, *frames):
    out = cli_ok(capsys, ["reproduce", model, *frames, "-o", "-"])
    return np.array([[float(v) for v in line.split(",")] for line in out.strip().splitlines()[1:]])


def test_P17b_P19_frames_at_one_point_and_spaces_in_a_frame(models, capsys):
    same = path_of(capsys, models / "known.model", "--frame", "object0=0.02,0.01,0.3", "--frame", "object1=0.02,0.01,0.3")
    assert np.all(np.isfinite(same)) and len(same) > 10
    spaced = path_of(capsys, models / "known.model", "--frame", "object0=0.0, 0.0, 0.2", "--frame", "object1= 0.05,0.05 ,0")
    np.testing.assert_array_equal(spaced, path_of(capsys, models / "known.model", *FRAMES))
