"""Shared pieces of the bad-input catalogue (tests/python/test_bad_inputs_*.py): the folder and
models the cases start from, and ways to damage them.

The case ids are those of ../shared/notes/bad-inputs-found.md (M model files, D demonstration
folders, I images and depth, P parameters, N numpy inputs, O/H odd paths, X another task's
files, C the C++ loader). A case's expected outcome is what the note asks for: a typed genlfd
error naming the problem (for the CLI exit code 2 and one line without a traceback), or, for an
input that is valid, the right result.
"""

from __future__ import annotations

import json
import shutil
import struct
from pathlib import Path
from typing import Any, Callable, Optional

import pytest

from genlfd.cli import main


def cli_error(capsys, argv) -> str:
    """Run the CLI in-process; it must exit 2 with one line on stderr and no traceback."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as stop:  # argparse's own refusals (usage line + message) exit 2 too
        code = stop.code
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and err and "Traceback" not in "\n".join(err), (code, err)
        return err[-1]
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "Traceback" not in err[0], (code, err)
    return err[0]


def cli_ok(capsys, argv) -> str:
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    assert code == 0, (code, out.err)
    return out.out


# --- task model files (docs/task-model-format.md: magic, header length, JSON header, arrays) ----
def model_parts(path: Path) -> tuple[dict[str, Any], bytes]:
    raw = Path(path).read_bytes()
    (h,) = struct.unpack("<Q", raw[8:16])
    return json.loads(raw[16:16 + h]), raw[16 + h:]


def model_bytes(header: Any, data: bytes, *, raw_header: Optional[str] = None) -> bytes:
    text = (raw_header if raw_header is not None else json.dumps(header)).encode()
    return b"GENLFDTM" + struct.pack("<Q", len(text)) + text + data


def edited_model(src: Path, dst: Path, edit: Callable[[dict], Any]) -> Path:
    """``src`` with its header changed by ``edit`` (the header dict; a returned string replaces
    the header text, e.g. to write a NaN literal)."""
    header, data = model_parts(src)
    raw = edit(header)
    dst.write_bytes(model_bytes(header, data, raw_header=raw if isinstance(raw, str) else None))
    return dst


# --- demonstration folders ------------------------------------------------------------------
def edited_folder(src: Path, dst: Path, edit_index: Optional[Callable[[dict], Any]] = None,
                  edit_files: Optional[Callable[[Path], Any]] = None) -> Path:
    """A copy of the folder ``src`` with task.json changed by ``edit_index`` (the dict; a
    returned string replaces the file's text) and files changed by ``edit_files(folder)``."""
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(src, dst)
    if edit_index is not None:
        doc = json.loads((dst / "task.json").read_text())
        text = edit_index(doc)
        (dst / "task.json").write_text(text if isinstance(text, str) else json.dumps(doc))
    if edit_files is not None:
        edit_files(dst)
    return dst


def rewrite_csv(path: Path, edit: Callable[[list[list[str]]], Any]) -> None:
    rows = [line.split(",") for line in path.read_text().splitlines()]
    edit(rows)
    path.write_text("\n".join(",".join(r) for r in rows) + "\n")


def case(id_: str, *values, **kw):
    return pytest.param(*values, id=id_, **kw)


# --- what the cases start from (session-wide: every family shares one folder and its models) -
@pytest.fixture(scope="session")
def scenes(tmp_path_factory) -> Path:
    """A genlfd-demos/1 folder: 5 synthetic 640 x 480 scenes with two known frames (object0,
    object1), demonstrations 1-4 training and 5 validation."""
    from genlfd.datasets.scenes import make_scenes, write_scene_demos

    return write_scene_demos(tmp_path_factory.mktemp("demos") / "scenes", make_scenes(n_images=5, n_objects=2, seed=3))


@pytest.fixture(scope="session")
def models(scenes, tmp_path_factory) -> Path:
    """known.model and image.model trained on ``scenes``, and core.json, a bare TP-GMM."""
    import genlfd
    from genlfd.datasets import make_two_frame_task

    out = tmp_path_factory.mktemp("models")
    for source in ("known", "image"):
        assert main(["train", str(scenes), "-o", str(out / f"{source}.model"), "--frames", source]) == 0
    core = make_two_frame_task("OF-OF", n_demos=3, random_state=0)
    genlfd.TPGMM(n_components=4, random_state=0).fit(core.demonstrations).save(out / "core.json")
    return out
