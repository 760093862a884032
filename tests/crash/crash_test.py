"""Crash safety: kill `genlfd teach`, `genlfd train` and a task-model save with SIGKILL at seeded
moments, and check that nothing a user made is lost or half-written.

After every kill:
- every demonstration that task.json lists is complete and the folder loads (or it lists none);
- no partial file sits under a final name (temporary files are dot-named ``*.tmp`` or
  ``*.tmp-*`` and never read);
- a model file that existed before the kill still loads, as the old model or a complete new one;
- the next run goes on: teach resumes the stopped recording, train and save write a loadable model.

Usage: python tests/crash/crash_test.py [--kills N] [--seed S] [--work DIR]
Exit 0 when every kill was survived; prints the counts either way (``make crash-test`` runs 100,
CI 20).
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SAVE_LOOP = """
import sys
from genlfd.task_model import TaskModel
model = TaskModel.load(sys.argv[1])
print("ready", flush=True)
while True:
    model.save(sys.argv[2])
"""


def genlfd(*args: str) -> list[str]:
    return [sys.executable, "-m", "genlfd", *args]


def run_killed(cmd: list[str], delay: float, wait_for: str | None = None) -> bool:
    """Start ``cmd``, SIGKILL it ``delay`` seconds later (after ``wait_for`` appears on stdout when
    given). Returns whether it was still running when killed."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    if wait_for is not None:
        for line in proc.stdout:
            if wait_for in line:
                break
    time.sleep(delay)
    alive = proc.poll() is None
    if alive:
        proc.send_signal(signal.SIGKILL)
    proc.wait()
    return alive


def check_folder(folder: Path) -> str:
    """'' when the folder is sound after a kill, else what is wrong."""
    from genlfd.demos import load_demonstrations
    from genlfd.demos._files import read_index

    if not (folder / "task.json").exists():
        return ""  # killed before the folder had an index: nothing was recorded yet
    data = read_index(folder)
    if data["demonstrations"]:
        try:
            ds = load_demonstrations(folder)
        except Exception as e:  # noqa: BLE001 - any failure to load is what this test looks for
            return f"folder does not load: {e}"
        if len(ds.paths) != len(data["demonstrations"]):
            return "task.json lists demonstrations that did not load"
    listed = {v for d in data["demonstrations"] for k, v in d.items() if k in ("image", "path", "depth")}
    for p in folder.iterdir():
        final = not (p.name.startswith(".") or ".tmp" in p.name)
        if final and p.name != "task.json" and p.name not in listed:
            return f"file {p.name} sits under a final name but task.json does not list it"
    return ""


def check_model(path: Path) -> str:
    """'' when the model file loads: the old model or a complete new one (its length and checksum
    are checked on load, so a mix of the two cannot load)."""
    from genlfd.task_model import TaskModel

    try:
        TaskModel.load(path)
    except Exception as e:  # noqa: BLE001
        return f"model does not load: {e}"
    return ""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--kills", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--work", type=Path, default=None)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    work = Path(args.work or tempfile.mkdtemp(prefix="genlfd-crash-"))
    work.mkdir(parents=True, exist_ok=True)
    base = work / "base"
    if not (base / "task.json").exists():
        subprocess.run(genlfd("teach", "-o", str(base), "--demos", "2", "--seed", "0"), check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    model = work / "task.model"
    subprocess.run(genlfd("train", str(base), "-o", str(model), "--frames", "known", "--components", "3"),
                   check=True, stdout=subprocess.DEVNULL)
    counts = {"teach": 0, "train": 0, "save": 0}
    failures = []
    for k in range(args.kills):
        what = ("teach", "train", "save")[int(rng.integers(3))]
        counts[what] += 1
        if what == "teach":
            folder = work / f"teach-{k % 4}"  # killed recordings are gone on with later
            run_killed(genlfd("teach", "-o", str(folder), "--demos", "2", "--seed", "1"), float(rng.uniform(1.0, 12.0)))
            problem = check_folder(folder)
        elif what == "train":
            run_killed(genlfd("train", str(base), "-o", str(model), "--frames", "known", "--components", "3",
                              "--seed", str(int(rng.integers(3)))), float(rng.uniform(0.5, 4.0)))
            problem = check_model(model)
        else:
            run_killed([sys.executable, "-c", SAVE_LOOP, str(model), str(model)], float(rng.uniform(0.0, 0.3)),
                       wait_for="ready")
            problem = check_model(model)
        if problem:
            failures.append(f"kill {k} ({what}): {problem}")
    # The next run goes on: every stopped recording completes, and a last train writes a model.
    for folder in sorted(work.glob("teach-*")):
        done = subprocess.run(genlfd("teach", "-o", str(folder), "--demos", "2", "--seed", "1"),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if done.returncode != 0:
            failures.append(f"{folder.name}: teach did not go on after its kills: {done.stderr.strip()[-300:]}")
        elif problem := check_folder(folder):
            failures.append(f"{folder.name}: {problem}")
    subprocess.run(genlfd("train", str(base), "-o", str(model), "--frames", "known", "--components", "3"), check=True,
                   stdout=subprocess.DEVNULL)
    if problem := check_model(model):
        failures.append(f"final train: {problem}")
    print(f"crash test: {args.kills} SIGKILLs (teach {counts['teach']}, train {counts['train']}, "
          f"model save {counts['save']}), seed {args.seed}: {args.kills - len(failures)} survived")
    for f in failures:
        print("  " + f)
    if args.work is None:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
