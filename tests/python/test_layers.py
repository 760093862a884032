"""The import contract of pyproject.toml ([tool.importlinter], checked by ``lint-imports`` in
``make test``): the tree keeps it, a copy of the tree that breaks it fails, every module has a layer,
and the one import the contract cannot see (the package root's re-exports) is checked here."""

from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "python" / "genlfd"
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
LAYERS = next(c for c in CONFIG["contracts"] if c["type"] == "layers")["layers"]
# The layers whose modules would reach the pipeline through the root's re-exports (the root imports
# genlfd.orientation): file formats and everything below them.


def _layer_names(layers) -> set[str]:
    return {name.strip() for layer in layers for name in layer.replace("|", ":").split(":")}


BELOW_PIPELINE = LAYERS[next(i for i, layer in enumerate(LAYERS) if "task_model" in _layer_names([layer])):]


def lint_imports(project: Path) -> subprocess.CompletedProcess:
    """``lint-imports`` on ``project``'s pyproject.toml and its ``python/genlfd`` (not an installed copy)."""
    env = {**os.environ, "PYTHONPATH": str(project / "python"), "COLUMNS": "200"}  # no wrapped lines
    code = "import sys; from importlinter.cli import lint_imports_command; sys.exit(lint_imports_command())"
    return subprocess.run([sys.executable, "-c", code, "--no-cache", "--no-logo", str(project / "pyproject.toml")],
                          cwd=project, env=env, capture_output=True, text=True, timeout=300)


def root_reexport_uses(package: Path, layers) -> list[str]:
    """``file:line`` of every ``import genlfd`` / ``from genlfd import NAME`` (NAME neither the
    compiled ``_genlfd`` nor a submodule) in the modules of ``layers``."""
    names = _layer_names(layers)
    files = [p for p in sorted(package.rglob("*.py")) if p.relative_to(package).parts[0].removesuffix(".py") in names]
    found = []
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                bad = [a.name for a in node.names if a.name == "genlfd"]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module == "genlfd":
                bad = [a.name for a in node.names if a.name != "_genlfd" and not (
                    (package / f"{a.name}.py").exists() or (package / a.name / "__init__.py").exists())]
            else:
                bad = []
            found += [f"{path.relative_to(package.parent)}:{node.lineno}: {name}" for name in bad]
    return found


@pytest.fixture
def tree_copy(tmp_path) -> Path:
    """A copy of pyproject.toml and the package sources (no compiled module: lint-imports reads
    sources only)."""
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    shutil.copytree(PACKAGE, tmp_path / "python" / "genlfd",
                    ignore=shutil.ignore_patterns("__pycache__", "*.so", "*.pyd", "*.pyi"))
    return tmp_path


def test_the_tree_keeps_the_contract():
    run = lint_imports(ROOT)
    assert run.returncode == 0, run.stdout + run.stderr
    assert " 0 broken" in run.stdout


BREAKS = {
    # A core facade importing the command line: upward across every layer.
    "core imports cli": ("tpgmm.py", "import genlfd.cli\n", "genlfd.tpgmm is not allowed to import genlfd.cli"),
    # Lazy imports count too: the simulator reaching up into a command, inside a function.
    "lazy sim -> cli": ("sim/run.py", "\n\ndef _late():\n    from genlfd.cli import teach\n",
                        "genlfd.sim is not allowed to import genlfd.cli"),
    # A file format importing the pipeline that reads it.
    "demos -> pipeline": ("demos/folder.py", "from genlfd.pipeline import train\n",
                          "genlfd.demos is not allowed to import genlfd.pipeline"),
    # The maths knowing about images (both in the core layer: the forbidden contract).
    "maths -> camera": ("metrics.py", "from genlfd.camera import Camera\n",
                        "genlfd.metrics is not allowed to import genlfd.camera"),
    "maths -> cv2": ("rings.py", "import cv2\n", "genlfd.rings is not allowed to import cv2"),
    # Two modules of one package importing each other.
    "cycle in sim": ("sim/workcell.py", "\n\ndef _late():\n    from genlfd.sim import scene\n",
                     "No cycles are allowed in genlfd.sim"),
    # Another package's private module (the layers allow cli -> bench).
    "private module": ("cli/demo.py", "from genlfd.bench._timing import median_ms\n",
                       "genlfd.cli.demo -> genlfd.bench._timing"),
}


@pytest.mark.parametrize("case", sorted(BREAKS))
def test_a_broken_contract_fails(tree_copy, case):
    module, code, message = BREAKS[case]
    path = tree_copy / "python" / "genlfd" / module
    path.write_text(path.read_text() + code)
    run = lint_imports(tree_copy)
    assert run.returncode != 0, run.stdout
    assert message in run.stdout, run.stdout


def test_every_module_has_a_layer():
    modules = {p.stem for p in PACKAGE.glob("*.py") if p.name != "__init__.py"}
    modules |= {p.parent.name for p in PACKAGE.glob("*/__init__.py")}
    assert sorted(modules - _layer_names(LAYERS)) == [], "add each new module to a layer in pyproject.toml"
    assert sorted(_layer_names(LAYERS) - modules) == []


def test_below_the_pipeline_no_module_uses_the_root_reexports():
    # `from genlfd import _genlfd` reads as an import of the package root to lint-imports, which
    # therefore ignores imports of the root; a real use of its re-exports is caught here.
    assert root_reexport_uses(PACKAGE, BELOW_PIPELINE) == []


def test_a_root_reexport_below_the_pipeline_is_found(tree_copy):
    path = tree_copy / "python" / "genlfd" / "demos" / "dataset.py"
    path.write_text(path.read_text() + "\n\ndef _late():\n    from genlfd import TaskModel, _genlfd, metrics\n")
    found = root_reexport_uses(tree_copy / "python" / "genlfd", BELOW_PIPELINE)
    assert [f.rsplit(": ", 1)[1] for f in found] == ["TaskModel"] and found[0].startswith("genlfd/demos/dataset.py:")
