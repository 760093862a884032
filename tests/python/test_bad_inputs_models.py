"""Bad-input catalogue, family "model files" (M and C cases of ../shared/notes/bad-inputs-found.md).

The note's M cases were found on the version 1-2 model (JSON + .frames.npz). Since then a task
model is one file (magic, header, arrays; docs/task-model-format.md): each case is made on that
file (the header's embedded core model is edited the way the note edited the JSON), and the
sidecar cases (M30-M32) on the version 2 fixtures of tests/python/data/task-model-v2, which still
load. Core TP-GMM files (genlfd-tpgmm, TPGMM.load) are the same C++ loader the C++ example uses (C
cases)."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("genlfd._genlfd")
import genlfd  # noqa: E402

if not hasattr(genlfd._genlfd, "vision"):
    pytest.skip("needs the vision build", allow_module_level=True)

from bad_inputs_helpers import case, cli_error, edited_model, models, scenes  # noqa: E402,F401
from genlfd.errors import GenlfdError, InvalidInput, ModelFormatError  # noqa: E402

V2 = Path(__file__).parent / "data" / "task-model-v2"
FRAMES = ["--frame", "object0=0.0,0.0,0.2", "--frame", "object1=0.05,0.05,0.0"]


@pytest.fixture
def folder(scenes):
    return scenes


def core_of(header):
    return header["model"]["json"]


def set_core(key, value):
    return lambda h: core_of(h).__setitem__(key, value)


def nan_literal(where: str):
    """The header text with one number replaced by a NaN or Infinity literal (JSON has neither)."""
    def edit(h):
        if where == "covariance":
            core_of(h)["frames"][0]["covariances"][0][0][0] = float("nan")
        else:
            core_of(h)["frames"][0]["means"][0][1] = float("inf")
        return json.dumps(h, allow_nan=True)
    return edit


def scale_cov(h, factor):
    c = core_of(h)["frames"][0]["covariances"][0]
    core_of(h)["frames"][0]["covariances"][0] = (np.asarray(c) * factor).tolist()


def asymmetric(h):
    c = np.asarray(core_of(h)["frames"][0]["covariances"][0])
    c[0, 1] += 1.0
    core_of(h)["frames"][0]["covariances"][0] = c.tolist()


def priors_times(h, factor):
    core_of(h)["priors"] = [p * factor for p in core_of(h)["priors"]]


def huge_mean(h):
    core_of(h)["frames"][0]["means"][0] = [1e308] * len(core_of(h)["frames"][0]["means"][0])


# (id, header edit, message fragment): the known-frames model, reproduced by the CLI.
HEADER_CASES = [
    case("M07", nan_literal("covariance"), "not valid JSON"),
    case("M08", nan_literal("mean"), "not valid JSON"),
    case("M09", set_core("n_components", 10 ** 9), "n_components: must be at most 100000, got 1000000000"),
    case("M09b", set_core("n_components", 2 ** 63 + 5), "n_components"),
    case("M09c", set_core("n_components", 2 ** 64 + 6), "n_components"),
    case("M09d", set_core("n_components", 2 ** 32 + 6), "n_components"),
    case("M09e", set_core("n_components", 9223372036854775814), "n_components"),
    case("M10", set_core("n_frames", -1), "n_frames"),
    case("M10b", set_core("n_dims", -5), "n_dims"),
    case("M11", lambda h: h.__setitem__("version", 99), "newer"),
    case("M11b", set_core("version", 99), "newer than this genlfd supports"),
    case("M12", lambda h: h.__setitem__("version", "1"), "version"),
    case("M14", lambda h: priors_times(h, 1.5), "priors sum to 1.5"),
    case("M15", lambda h: scale_cov(h, -1.0), "not positive definite"),
    case("M16", asymmetric, "not symmetric"),
    case("M17", lambda h: h["frames"]["list"].pop(), "frame"),
    case("M18", set_core("time_grid", []), "time_grid"),
    case("M18b", lambda h: core_of(h)["time_grid"].__setitem__(2, None), r"time_grid\[2\]"),
    case("M21", lambda h: h.__setitem__("columns", ["t", "x", "y"]), "columns"),
    case("M22", lambda h: h["frames"].__setitem__("source", "lidar"), r"expected \"known\" or \"image\", got \"lidar\""),
    case("M25", lambda h: core_of(h)["options"].__setitem__("random_state", -1), "random_state"),
    case("M26", lambda h: core_of(h)["options"].__setitem__("reg", -1), "reg"),
]


@pytest.mark.parametrize("edit, fragment", HEADER_CASES)
def test_an_edited_task_model_is_refused_by_reproduce_naming_the_field(models, tmp_path, capsys, edit, fragment):
    bad = edited_model(models / "known.model", tmp_path / "bad.model", edit)
    line = cli_error(capsys, ["reproduce", bad, *FRAMES, "-o", tmp_path / "p.csv"])
    assert "ModelFormatError" in line and str(bad) in line
    assert re.search(fragment, line), line
    assert not (tmp_path / "p.csv").exists()


def test_M23_a_finite_but_absurd_mean_gives_a_typed_error_not_a_path(models, tmp_path, capsys):
    bad = edited_model(models / "known.model", tmp_path / "bad.model", huge_mean)
    line = cli_error(capsys, ["reproduce", bad, *FRAMES, "-o", tmp_path / "p.csv"])
    assert line.startswith("genlfd reproduce: ") and not (tmp_path / "p.csv").exists()


def damaged(kind: str, good: bytes) -> bytes:
    if kind == "empty":
        return b""
    if kind == "half":
        return good[: len(good) // 2]
    if kind == "random":
        return bytes(np.random.default_rng(0).integers(0, 256, 4000, dtype=np.uint8))
    if kind == "schema":
        return b'{"a": 1}'
    if kind == "list":
        return b"[1, 2, 3]"
    if kind == "bom":
        return b"\xef\xbb\xbf" + good
    if kind == "deep-array":
        return b"[" * 200000 + b"]" * 200000
    if kind == "deep-object":  # legacy JSON path: Python's decoder recurses once per level
        return b'{"a": ' + b"[" * 200000 + b"]" * 200000 + b"}"
    raise AssertionError(kind)


FILE_CASES = [
    case("M02", "empty", "ModelFormatError"),
    case("M03", "half", "ModelFormatError"),
    case("M04", "random", "ModelFormatError"),
    case("M05", "schema", "ModelFormatError"),
    case("M06", "list", "ModelFormatError"),
    case("M24", "bom", "ModelFormatError"),
    case("M19", "deep-array", "ModelFormatError"),
    case("C10", "deep-object", "ModelFormatError"),
]


@pytest.mark.parametrize("kind, error", FILE_CASES)
def test_a_damaged_model_file_is_refused_by_reproduce(models, tmp_path, capsys, kind, error):
    bad = tmp_path / "bad.model"
    bad.write_bytes(damaged(kind, (models / "known.model").read_bytes()))
    line = cli_error(capsys, ["reproduce", bad, *FRAMES])
    assert error in line and str(bad) in line


def test_M01_M20_a_missing_model_or_a_folder(models, tmp_path, capsys):
    assert "does not exist" in cli_error(capsys, ["reproduce", tmp_path / "nope.model", *FRAMES])
    (tmp_path / "dir.model").mkdir()
    assert "not a regular file" in cli_error(capsys, ["reproduce", tmp_path / "dir.model", *FRAMES])


def test_M13_M35_a_bare_core_model_where_a_task_model_belongs(models, folder, capsys):
    for argv in (["reproduce", models / "core.json", *FRAMES], ["validate", folder, models / "core.json"]):
        line = cli_error(capsys, argv)
        assert "ModelFormatError" in line and "genlfd-tpgmm" in line and "TPGMM.load" in line


def test_M36_validate_with_a_truncated_model(models, folder, tmp_path, capsys):
    bad = tmp_path / "half.model"
    bad.write_bytes(damaged("half", (models / "known.model").read_bytes()))
    assert "truncated" in cli_error(capsys, ["validate", folder, bad])


def test_M33_M34_frames_given_the_way_the_other_kind_of_model_takes_them(models, folder, capsys):
    line = cli_error(capsys, ["reproduce", models / "known.model", "--image", folder / "demo_5.png"])
    assert "uses known frames" in line and "--frame NAME=x,y,angle" in line
    line = cli_error(capsys, ["reproduce", models / "image.model", *FRAMES])
    assert "finds its frames in the image" in line and "--image" in line


# --- the version 2 sidecar (JSON + .frames.npz): M30-M32 -----------------------------------------
def _v2(tmp_path: Path) -> Path:
    dst = tmp_path / "v2"
    shutil.copytree(V2, dst)
    return dst


SIDECAR_CASES = [
    case("M30", lambda d: (d / "image.frames.npz").unlink(), "image.json", "missing"),
    case("M31r", lambda d: shutil.copy(d / "image.json", d / "renamed.json"), "renamed.json", "missing"),
    case("M32r", lambda d: shutil.copy(d / "image.json", d / "other.json"), "other.json", "missing"),
    case("M31", lambda d: (d / "image.frames.npz").write_bytes((d / "image.frames.npz").read_bytes()[:500]),
         "image.json", "checksum differs"),
    case("M32", lambda d: (d / "image.frames.npz").write_bytes(bytes(range(256)) * 8), "image.json", "checksum differs"),
    case("M32b", lambda d: (d / "image.frames.npz").write_bytes(b""), "image.json", "checksum differs"),
]


@pytest.mark.parametrize("damage, name, fragment", SIDECAR_CASES)
def test_a_version_2_model_with_its_arrays_lost_or_damaged(tmp_path, capsys, damage, name, fragment):
    d = _v2(tmp_path)
    damage(d)
    if name != "image.json":  # the copy's arrays are recorded under the old name: remove them
        (d / "image.frames.npz").unlink()
    line = cli_error(capsys, ["reproduce", d / name, "--image", d / "scene.png"])
    assert "ModelFormatError" in line and fragment in line


# --- core TP-GMM files through the API (M40-M48, C01-C09) -------------------------------------
def core_text(path: Path, edit) -> str:
    doc = json.loads(path.read_text())
    edit(doc)
    return json.dumps(doc, allow_nan=True)


CORE_CASES = [
    case("M40", lambda p: "", "not valid JSON"),
    case("M44", lambda p: "[" * 100000 + "]" * 100000, "expected a JSON object"),
    case("C03", lambda p: "[" * 100000 + "]" * 100000, "expected a JSON object"),
    case("C08", lambda p: "[" * 2000000 + "]" * 2000000, "expected a JSON object"),
    case("C07", lambda p: '{"format": ' + "[" * 2000000 + "]" * 2000000 + "}", "format"),
    case("C09", lambda p: '{"format": ' + "[" * 2000000 + "]" * 2000000 + "}", "format"),
    case("C02", lambda p: bytes(np.random.default_rng(1).integers(0, 256, 3000, dtype=np.uint8)), "core.json: "),
    case("M45", lambda p: core_text(p, lambda d: d.__setitem__("n_components", 100000)), "n_components: 100000 disagrees"),
    case("C06", lambda p: core_text(p, lambda d: d.__setitem__("n_components", 2 ** 32 + 4)), "n_components"),
    case("M46", lambda p: core_text(p, lambda d: d["priors"].__setitem__(0, float("nan"))), "not valid JSON"),
    case("M47", lambda p: core_text(p, lambda d: d.__setitem__("n_dims", -3)), "n_dims"),
    case("M48", lambda p: core_text(p, lambda d: d.__setitem__("version", 9)), "newer than this genlfd supports"),
]


@pytest.mark.parametrize("make, fragment", CORE_CASES)
def test_a_damaged_core_model_file_is_a_model_format_error(models, tmp_path, make, fragment):
    bad = tmp_path / "core.json"
    text = make(models / "core.json")
    bad.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(ModelFormatError, match=fragment):
        genlfd.TPGMM.load(bad)


def test_M42_M43_M49_a_task_model_a_missing_file_and_a_folder_given_to_the_loaders(models, tmp_path):
    with pytest.raises(ModelFormatError, match=r"a task model file \(genlfd-task-model\).*genlfd.TaskModel.load"):
        genlfd.TPGMM.load(models / "known.model")
    with pytest.raises(GenlfdError, match="nope.json"):
        genlfd.TPGMM.load(tmp_path / "nope.json")
    with pytest.raises(GenlfdError, match="nope.json"):  # C01: the C++ example's loader is this one
        genlfd.RingTPGMM.load(tmp_path / "nope.json")
    (tmp_path / "dir.model").mkdir()
    with pytest.raises(InvalidInput, match="not a regular file"):
        genlfd.TaskModel.load(tmp_path / "dir.model")


def test_C04_C05_frames_a_controller_gets_wrong(models):
    m = genlfd.TPGMM.load(models / "core.json")
    with pytest.raises(InvalidInput, match="must be finite"):
        genlfd.Frame.planar(float("nan"), 0.0)
    with pytest.raises(InvalidInput, match="got 1 frames but the model has 2"):
        m.reproduce([genlfd.Frame.planar(0.0, 0.0)])
