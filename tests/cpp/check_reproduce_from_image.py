"""ctest step: the installed C++ example and ``genlfd reproduce`` give the same path (1e-9 m) from
the same task model and image, and a model re-saved by C++ is the same file and loads in Python.

Usage: check_reproduce_from_image.py EXAMPLE RESAVE MODEL IMAGE WORKDIR
"""

import subprocess
import sys
from pathlib import Path

import numpy as np


def csv(text: str) -> tuple:
    lines = text.strip().splitlines()
    return lines[0], np.array([[float(v) for v in line.split(",")] for line in lines[1:]])


def main(example: str, resave: str, model: str, image: str, work: str) -> int:
    work_dir = Path(work)
    work_dir.mkdir(parents=True, exist_ok=True)
    cpp = subprocess.run([example, model, image], capture_output=True, text=True, check=True)
    python_csv = work_dir / "python-path.csv"
    subprocess.run([sys.executable, "-m", "genlfd", "reproduce", model, "--image", image, "-o", str(python_csv)],
                   check=True, capture_output=True, text=True)
    cpp_header, cpp_path = csv(cpp.stdout)
    py_header, py_path = csv(python_csv.read_text())
    assert cpp_header == py_header, (cpp_header, py_header)
    assert cpp_path.shape == py_path.shape and len(cpp_path) > 10, (cpp_path.shape, py_path.shape)
    diff = float(np.max(np.abs(cpp_path - py_path)))
    assert diff <= 1e-9, f"C++ and Python paths differ by {diff} m"
    copy = work_dir / "resaved.model"
    subprocess.run([resave, model, str(copy)], check=True)
    assert copy.read_bytes() == Path(model).read_bytes(), "C++ re-saved the model differently"
    from genlfd.pipeline import reproduce
    from genlfd.task_model import TaskModel
    from genlfd import _genlfd

    again, _ = reproduce(TaskModel.load(copy), image=_genlfd.vision.read_image(image))
    assert float(np.max(np.abs(again - py_path))) <= 1e-9
    print(f"C++ and Python agree on {len(cpp_path)} points (max difference {diff:.1e} m)")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
