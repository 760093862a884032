"""The bad-input catalogue (../shared/notes/bad-inputs-found.md): each case that once crashed, hung
or gave a silently wrong result, with the typed error (or, for the CLI, exit code 2 and one line
without a traceback) it gets now. Cases by family: model files, demonstration folders, parameters,
numpy inputs, odd paths."""

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("genlfd._genlfd")
import genlfd  # noqa: E402

if not hasattr(genlfd._genlfd, "vision"):
    pytest.skip("needs the vision build", allow_module_level=True)

from genlfd.cli import main  # noqa: E402
from genlfd.datasets import make_two_frame_task  # noqa: E402
from genlfd.datasets.scenes import make_scenes, write_scene_demos  # noqa: E402
from genlfd.errors import GenlfdError, InvalidInput, ModelFormatError  # noqa: E402
from genlfd.pipeline import train  # noqa: E402


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return write_scene_demos(tmp_path_factory.mktemp("demos") / "scenes", make_scenes(n_images=5, n_objects=2, seed=3))


@pytest.fixture(scope="module")
def known_model(folder, tmp_path_factory):
    out = tmp_path_factory.mktemp("m") / "known.model"
    assert main(["train", str(folder), "-o", str(out), "--frames", "known"]) == 0
    return out


def one_line_error(capsys, argv) -> str:
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "Traceback" not in err[0], (code, err)
    return err[0]


def _copy_with(folder: Path, tmp_path: Path, edit) -> Path:
    dst = tmp_path / "edited"
    shutil.copytree(folder, dst)
    doc = json.loads((dst / "task.json").read_text())
    edit(doc)
    (dst / "task.json").write_text(json.dumps(doc))
    return dst


# --- model files -------------------------------------------------------------------------------
def test_M41_random_bytes_as_a_tpgmm_file_is_a_model_format_error(tmp_path):
    bad = tmp_path / "random.json"
    bad.write_bytes(bytes(np.random.default_rng(0).integers(0, 256, 4000, dtype=np.uint8)))
    with pytest.raises(ModelFormatError):
        genlfd.TPGMM.load(bad)


def test_H04_a_fifo_is_refused_without_blocking(tmp_path):
    os.mkfifo(tmp_path / "fifo")
    for load in (genlfd.TPGMM.load, genlfd.RingTPGMM.load, genlfd.TaskModel.load):
        with pytest.raises(InvalidInput, match="not a regular file"):
            load(tmp_path / "fifo")


def test_N33_a_path_that_is_not_a_path(tmp_path):
    with pytest.raises(InvalidInput, match="expected a file name"):
        genlfd.TPGMM.load(None)


def test_M19_json_nested_deep_in_a_task_index_is_named(folder, tmp_path, capsys):
    dst = tmp_path / "deep"
    shutil.copytree(folder, dst)
    (dst / "task.json").write_text("[" * 100000 + "]" * 100000)
    assert "nested too deeply" in one_line_error(capsys, ["train", str(dst), "-o", str(tmp_path / "m.model")])


# --- demonstration folders ---------------------------------------------------------------------
def test_D15b_a_training_index_listed_twice_is_refused(folder, tmp_path):
    dst = _copy_with(folder, tmp_path, lambda d: d.update(training=[1, 1, 2, 3]))
    with pytest.raises(ModelFormatError, match=r"lists demonstration\(s\) \[1\] more than once"):
        train(dst, frames="known")


def test_D15_identical_demonstrations_are_refused_with_the_reason(folder, tmp_path):
    def same(doc):
        first = doc["demonstrations"][0]
        doc["demonstrations"] = [dict(first, index=i + 1) for i in range(len(doc["demonstrations"]))]
        doc.pop("training", None)
        doc.pop("validation", None)
    dst = _copy_with(folder, tmp_path, same)
    with pytest.raises(InvalidInput, match="all the same path"):
        train(dst, frames="image")


# --- parameters --------------------------------------------------------------------------------
def test_P04_more_relevant_frames_than_candidates(folder):
    with pytest.raises(InvalidInput, match="more than the 2 candidate frames"):
        train(folder, frames="known", n_relevant=5)


@pytest.mark.parametrize("size", [0, -4])
def test_P09_min_group_size_below_one(folder, size, capsys):
    msg = one_line_error(capsys, ["train", str(folder), "-o", "/tmp/unused.model", "--min-group-size", str(size)])
    assert "min_group_size must be a positive integer" in msg


def test_N07b_random_state_beyond_64_bits():
    demos = make_two_frame_task("OF-OF", n_demos=3, random_state=0).demonstrations
    with pytest.raises(InvalidInput, match="64-bit"):
        genlfd.TPGMM(random_state=2 ** 70).fit(demos)


@pytest.mark.parametrize("kwargs", [dict(n_demos=0), dict(variant="bogus")])
def test_N38_dataset_arguments_raise_genlfd_errors(kwargs):
    args = dict(variant="OF-OF", n_demos=3) | kwargs
    variant = args.pop("variant")
    with pytest.raises(GenlfdError):
        make_two_frame_task(variant, **args)


def test_I18_depth_with_a_known_frame_model(known_model, tmp_path, capsys):
    np.save(tmp_path / "d.npy", np.ones((480, 640)))
    msg = one_line_error(capsys, ["reproduce", str(known_model), "--frame", "object0=0,0,0", "--frame",
                                  "object1=0.1,0,0", "--depth", str(tmp_path / "d.npy")])
    assert "read no image or depth" in msg


def test_N23c_reproducing_outside_the_trained_time_range(known_model):
    from genlfd.pipeline import regress

    tm = genlfd.TaskModel.load(known_model)
    with pytest.raises(InvalidInput, match="trained time range"):
        regress(tm, np.zeros((2, 3)), t=[1000.0])


# --- odd paths ---------------------------------------------------------------------------------
def test_O01_a_name_too_long_is_refused_before_training(folder, tmp_path, capsys):
    msg = one_line_error(capsys, ["train", str(folder), "-o", str(tmp_path / ("a" * 300))])
    assert "300 characters" in msg


def test_P22_inspect_onto_an_existing_file(folder, tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    assert "is a file" in one_line_error(capsys, ["inspect", str(folder), "-o", str(tmp_path / "file")])


def test_O05_inspect_into_a_folder_name_too_long(folder, tmp_path, capsys):
    assert "characters" in one_line_error(capsys, ["inspect", str(folder), "-o", str(tmp_path / ("c" * 300))])


@pytest.mark.parametrize("command", [["inspect", "FOLDER", "-o", "/"], ["teach", "-o", "/"]])
def test_writing_into_the_root_is_refused(folder, command, capsys):
    argv = [str(folder) if a == "FOLDER" else a for a in command]
    assert "a folder of its own" in one_line_error(capsys, argv)


# --- faces -------------------------------------------------------------------------------------
def test_the_progress_bar_stops_where_the_run_stopped_and_writes_lines_into_logs():
    import io

    from genlfd.sim.progress import ProgressBar

    log = io.StringIO()
    bar = ProgressBar(10, stream=log)
    bar.set_stage("teaching")
    with pytest.raises(KeyboardInterrupt):
        try:
            bar.advance(3)
            raise KeyboardInterrupt
        finally:
            bar.close()
    text = log.getvalue()
    assert "\r" not in text and "100%" not in text
    assert text.splitlines()[-1].lstrip().startswith("30%") and "stopped (KeyboardInterrupt)" in text
    done = io.StringIO()
    ok = ProgressBar(4, stream=done)
    ok.advance(4, "work")
    ok.close()
    assert done.getvalue().splitlines()[-1].lstrip().startswith("100%")


def test_version_flag(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"genlfd {genlfd.__version__}"


def test_reproduce_dash_output_is_stdout(known_model, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", str(known_model), "--frame", "object0=0,0,0", "--frame", "object1=0.1,0,0",
                 "-o", "-"]) == 0
    assert capsys.readouterr().out.startswith("t,x,y,z,g\n") and not (tmp_path / "-").exists()


def test_fuzz_reproducers_are_model_format_errors_in_python():
    """The fuzzers' findings (tests/fuzz/crashes): a number beyond double escaped the loader as a
    RuntimeError (C++: std::terminate)."""
    crashes = Path(__file__).resolve().parents[1] / "fuzz" / "crashes"
    for f in sorted(crashes.glob("fuzz_model-*")) + sorted(crashes.glob("fuzz_ring_model-*")):
        with pytest.raises(ModelFormatError):
            (genlfd.RingTPGMM if f.name.startswith("fuzz_ring") else genlfd.TPGMM).load(f)


def test_atheris_reproducers_are_genlfd_errors(tmp_path):
    """The atheris harnesses' findings (tests/fuzz/crashes/atheris_*), replayed on the harness's
    own folder: an empty depth file escaped the folder reader as numpy's EOFError."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("fuzz_demo_folder", Path(__file__).resolve().parents[1] / "fuzz" /
                                                  "fuzz_demo_folder.py")
    harness = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(harness)
    files = harness.template()
    for name, content in files.items():
        (tmp_path / name).write_bytes(content)
    genlfd.load_demonstrations(tmp_path)  # the template itself is valid
    crashes = sorted((Path(__file__).resolve().parents[1] / "fuzz" / "crashes").glob("atheris_*"))
    assert crashes
    for f in crashes:
        target = "task_json" if f.name.startswith("atheris_task_json") else "demo_folder"
        with pytest.raises(GenlfdError):
            harness.load(tmp_path, files, target, f.read_bytes())


def test_an_output_name_ending_in_a_slash_is_a_folder_not_a_file(folder, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        main(["train", str(folder), "-o", "newdir/"])
    assert info.value.code == 2 and "names a folder" in capsys.readouterr().err
    assert not (tmp_path / "newdir").exists()


def test_demos_counts_in_every_command_and_a_folder_comes_with_from(tmp_path, capsys):
    """`--demos N` is a count in teach, demo and evaluate alike; evaluate reads a folder with
    `--from DIR` (it was `--demos DIR` there, a count everywhere else)."""
    assert "at least 2" in one_line_error(capsys, ["evaluate", "--demos", "1", "--trials", "1"])
    assert "--from" in one_line_error(capsys, ["evaluate", "--task", "all", "--from", str(tmp_path)])
    with pytest.raises(SystemExit) as stop:  # argparse's own usage message and exit code 2
        main(["evaluate", "--demos", str(tmp_path)])
    assert stop.value.code == 2 and "--demos: invalid int value" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["train", "evaluate", "teach", "reproduce", "validate", "inspect", "demo", "upgrade",
                                     "workbench", "bench", "experiment"])
def test_help_shows_plain_words_not_markup(command, capsys):
    with pytest.raises(SystemExit) as stop:
        main([command, "--help"])
    out = capsys.readouterr().out
    assert stop.value.code == 0 and "usage: genlfd" in out
    for markup in ("``", ":func:", ":class:", ":data:", ":meth:", ":mod:"):
        assert markup not in out, (command, markup)


def test_N23d_frames_far_from_where_the_task_was_taught_give_no_path(known_model, tmp_path, capsys):
    """Frames 100 m away gave a path 100 m away; now the path is refused, naming the region the
    demonstrations covered (a model trained before this check has no region and is not checked)."""
    from genlfd.task_model import TaskModel

    tm = TaskModel.load(known_model)
    assert tm.workspace is not None and np.all(tm.workspace[0] <= tm.workspace[1])
    argv = ["reproduce", str(known_model), "-o", str(tmp_path / "p.csv")]
    for name in tm.frame_names:
        argv += ["--frame", f"{name}=100.4,100.1,0"]
    line = one_line_error(capsys, argv)
    assert "beyond where the demonstrated paths ran" in line and not (tmp_path / "p.csv").exists()


def test_distances_are_millimetres_in_tables_and_pages_and_metres_in_json(folder, known_model, tmp_path, capsys):
    """One unit per medium, every number labelled: what people read (the commands' tables, the
    report page) in mm, what programs read (--json, summary.json) in metres."""
    assert main(["validate", str(folder), str(known_model), "--json"]) == 0
    out = capsys.readouterr().out.splitlines()
    result = json.loads(out[-1])
    header = next(line for line in out if line.startswith("demo "))
    assert "d_total mm" in header and "d_start mm" in header and "d_end mm" in header
    mean = next(line for line in out if line.startswith("mean ")).split()
    assert float(mean[1]) == pytest.approx(result["mean"]["d_total"] * 1000, abs=0.051)
    assert 0 < result["mean"]["d_total"] < 1.0  # metres: centimetres off, not tens of millimetres

    from genlfd.report.sim_report import _fmt, _label

    assert _fmt({"d_start": 0.0123, "efficiency": 0.8125, "length_ratio": 1.25}, "metrics") == \
        "d_start 12.3 mm, efficiency 0.8125, length_ratio 1.25"
    assert _label("median_m") == "median (mm)" and _fmt(0.0042, "median_m") == "4.2 mm"
    assert _fmt({"g0": [0.01, -0.002]}, "anchors_m") == "g0 (10.0 mm, -2.0 mm)"
    assert _fmt(0.5, "success_rate") == "0.5" and _fmt(True, "x") == "True"

    assert main(["demo", "--synthetic", "--demos", "3", "--scenes", "2", "-o", str(tmp_path / "report")]) == 0
    text = capsys.readouterr().out
    assert "d_total mm" in text and " mm; bound 3 sigma" in text and " m;" not in text
