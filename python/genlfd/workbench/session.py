"""The workbench's state over one demonstration folder: the folder and the lock that keeps two
tabs from writing it at once, the simulated workcell (optional), the photos uploaded, the trained
model and the last test.

Every file the workbench writes goes into the folder through :class:`genlfd.demos.DemoFolderWriter`
or :meth:`genlfd.TaskModel.save` (a temporary file and a rename), so killing the server at any
moment loses no saved demonstration and leaves a folder that loads.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Optional

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.workbench import paths, photos, results
from genlfd.workbench.jobs import Busy, Jobs
from genlfd.workbench.security import inside

MODEL_FILE = "task.model"
INDEX_FILE = "task.json"
SAVE_WAIT_S = 20.0
UNITS = {"t": "s", "x": "m", "y": "m", "z": "m", "g": "0 open .. 1 closed", "yaw": "rad"}


class Workbench:
    """State of one workbench server.

    Parameters
    ----------
    folder : path
        The demonstration folder (created on the first save).
    task : str, optional
        A simulated task (``genlfd.sim.tasks``); without it only photos can be used.
    image_size : (int, int), optional
        The workcell camera's (width, height); default the simulator's.
    seed : int
        Seed of the shuffled scenes.

    Attributes
    ----------
    workcell : Workcell or None
    photos : PhotoStore
    jobs : Jobs
        The one background job (training, a test in the workcell).
    model, summary : TaskModel, dict
        The last model trained (or found in the folder) and its training summary.
    test : dict
        The last test (:mod:`genlfd.workbench.results`).
    """

    def __init__(self, folder, task: Optional[str] = None, image_size: Optional[tuple] = None, seed: int = 0):
        self.folder = Path(folder).resolve()
        if self.folder.exists() and not self.folder.is_dir():
            raise InvalidInput(f"{self.folder} is a file, not a demonstration folder")
        self.jobs = Jobs()
        self.photos = photos.PhotoStore()
        self._save_lock = threading.Lock()
        self._state_lock = threading.Lock()
        self.model = self.summary = self.test = None
        self.training_pictures: dict[int, bytes] = {}
        self.workcell = None
        if task is not None:
            from genlfd.workbench.workcell import Workcell

            self.workcell = Workcell(task, image_size, seed)
        self._load_saved_model()

    # --- the folder -----------------------------------------------------------------------------
    def demonstrations(self):
        """The folder's demonstration set, or None while it has none."""
        from genlfd.demos import load_demonstrations

        index = self.folder / INDEX_FILE
        if not index.exists():
            return None
        try:
            data = json.loads(index.read_text())
        except (OSError, ValueError):
            data = {"demonstrations": True}  # let the loader name the problem
        if not data.get("demonstrations"):
            return None
        return load_demonstrations(self.folder)

    def listing(self) -> dict:
        """What the folder holds, for the page (an unreadable folder: its message)."""
        try:
            ds = self.demonstrations()
        except (InvalidInput, ValueError, OSError) as error:
            return {"demos": [], "error": f"{type(error).__name__}: {error}", "name": None}
        if ds is None:
            return {"demos": [], "error": None, "name": None}
        return {"name": ds.name, "error": None, "format": ds.format, "columns": list(ds.columns),
                "camera": ds.camera.to_dict(), "training": list(ds.training), "validation": list(ds.validation),
                "demos": [{"index": int(i), "samples": int(len(p))} for i, p in zip(ds.indices, ds.paths)],
                "two_d": bool(ds.metadata.get("workbench", {}).get("two_d", False))}

    def demo_image_file(self, index: int) -> Path:
        """The image file of demonstration ``index``, refused if task.json names one outside."""
        try:
            data = json.loads((self.folder / INDEX_FILE).read_text())
        except (OSError, ValueError):
            data = {}
        for d in data.get("demonstrations", []) if isinstance(data, dict) else []:
            if isinstance(d, dict) and d.get("index") == index:
                path = inside(self.folder, d.get("image"))
                if not path.is_file():
                    raise InvalidInput(f"demonstration {index}: its image {path.name} is missing")
                return path
        raise InvalidInput(f"the folder has no demonstration {index}")

    def _save(self, name: str, camera, metadata: dict, image, path, depth=None, frames=None) -> int:
        """Append one demonstration under the folder lock: two tabs saving at once both land, one
        after the other; one that waited too long is refused with a message."""
        from genlfd.demos import DemoFolderWriter

        if not self._save_lock.acquire(timeout=SAVE_WAIT_S):
            raise Busy("another save is still writing the folder; try again in a moment")
        try:
            writer = DemoFolderWriter(self.folder, name, camera, columns=("t", "x", "y", "z", "g"),
                                      image_format="jpg", append=(self.folder / INDEX_FILE).exists(),
                                      metadata=metadata)
            index = writer.add(image, path, depth=depth, frames=frames)
            # An appending writer keeps the split it found: the new demonstration trains too.
            writer.set_split([i for i in writer.indices if i not in writer.validation], writer.validation)
            return index
        finally:
            self._save_lock.release()

    # --- the simulated workcell -----------------------------------------------------------------
    def sim(self):
        """The workcell; refused (with how to start one) when the workbench has none."""
        if self.workcell is None:
            raise InvalidInput("the workbench was started without a simulated task (genlfd workbench DIR --task T)")
        return self.workcell

    def _not_testing(self, doing: str) -> None:
        job = self.jobs.snapshot()
        if job["state"] == "running" and job["kind"] == "test":
            raise Busy(f"a test is running in the workcell; wait for it to finish before you {doing}")

    def shuffle(self) -> dict:
        """New random object poses of the task."""
        self._not_testing("shuffle")
        cell = self.sim()
        cell.shuffle()
        return cell.info()

    def save_sim(self, waypoints) -> dict:
        """Write the current scene and the clicked path as the next demonstration."""
        cell = self.sim()
        self._not_testing("save (the objects move after it)")
        path = cell.path(waypoints)
        with cell.lock:
            obs, frames = cell.observation, cell.true_frames()
        meta = {"description": cell.task.description,
                "source": {"generator": "genlfd workbench (waypoints clicked in the simulated workcell)",
                           "task": cell.task.name}}
        index = self._save(cell.task.name, cell.scene.camera, meta, obs.bgr, path, depth=obs.depth, frames=frames)
        return {"index": index, "listing": self.listing()}

    # --- photos ---------------------------------------------------------------------------------
    def save_photo(self, pid: str, points, camera_spec, name: str = "photos") -> dict:
        """Write an uploaded photo and the path drawn on it as the next demonstration."""
        image = self.photos.get(pid)
        cam, path = photos.drawn_path(image, points, camera_spec)
        meta = {"description": "demonstrations drawn on photos in the genlfd workbench",
                "workbench": {"two_d": True, "note": photos.NOTE}}
        index = self._save(str(name or "photos"), cam, meta, image, path)
        self.photos.discard(pid)
        return {"index": index, "listing": self.listing()}

    # --- training -------------------------------------------------------------------------------
    def _load_saved_model(self) -> None:
        f = self.folder / MODEL_FILE
        if f.is_file():
            from genlfd.task_model import TaskModel

            try:
                self.model = TaskModel.load(f)
                self.summary = dict(self.model.info or {})
            except (InvalidInput, ValueError, OSError):
                self.model = None

    def start_training(self) -> dict:
        """Train on the folder in the background; the model is saved as task.model in it."""
        def work(report):
            from genlfd.pipeline import train

            report("training: finding frames in the images and fitting the model")
            ds = self.demonstrations()
            if ds is None or len(ds) < 2:
                raise InvalidInput("save at least 2 demonstrations before training")
            model, summary = train(self.folder)
            report("training: saving the task model")
            model.save(self.folder / MODEL_FILE)
            report("training: drawing the results")
            return model, summary, results.training_pictures(model, summary, ds)

        def done(result):
            with self._state_lock:
                self.model, self.summary, self.training_pictures = result

        return self.jobs.start("training", work, done)

    def training_result(self) -> Optional[dict]:
        return results.training_result(self.summary, self.training_pictures)

    # --- testing --------------------------------------------------------------------------------
    def _need_model(self):
        if self.model is None:
            raise InvalidInput("train a task model first")
        return self.model

    def start_sim_test(self) -> dict:
        """Find the frames in the current scene, plan, and run the arm (a background job)."""
        cell = self.sim()
        model = self._need_model()

        def work(report):
            report("test: finding the frames, planning the path and running the arm")
            return results.sim_test(model, cell.task, cell.scene.camera, cell.run_test(model))

        def done(result):
            with self._state_lock:
                self.test = result
            cell.shuffle()  # the scene is spent: the next recording or test needs fresh poses

        return self.jobs.start("test", work, done)

    def test_photo(self, pid: str) -> dict:
        """Find the model's frames in an uploaded photo and plan the path there."""
        model = self._need_model()
        image = self.photos.get(pid)
        ds = self.demonstrations()
        if ds is None:
            raise InvalidInput("the folder has no demonstrations, so its camera is unknown")
        cam = ds.camera
        if (image.shape[1], image.shape[0]) != (cam.width, cam.height):
            raise InvalidInput(f"the photo is {image.shape[1]} x {image.shape[0]} pixels but the task's camera is "
                               f"{cam.width} x {cam.height}; take it with the same camera")
        result = results.photo_test(model, image, cam)
        with self._state_lock:
            self.test = result
        return self.public_test()

    def public_test(self) -> Optional[dict]:
        return results.public_test(self.test)

    # --- export ---------------------------------------------------------------------------------
    def model_bytes(self) -> bytes:
        self._need_model()
        f = self.folder / MODEL_FILE
        if not f.is_file():
            raise InvalidInput("the task model file is missing; train again")
        return f.read_bytes()

    def path_export(self, kind: str) -> bytes:
        """The last planned path as CSV (header with units) or JSON (with a ``units`` object)."""
        t = self.test
        if t is None or t["path"] is None:
            raise InvalidInput("test a scene first: the path exported is the last one planned")
        header, lines = paths.path_table(t["path"], t["columns"])
        if kind == "csv":
            return ("\n".join([",".join(header), *lines]) + "\n").encode()
        return json.dumps({"columns": t["columns"], "units": {c: UNITS[c] for c in t["columns"]},
                           "frame": "world (metres, z up)", "where": t["where"], "success": t["success"],
                           "path": np.asarray(t["path"], float).tolist()}).encode()

    def close(self) -> None:
        self.jobs.wait(60)
        if self.workcell is not None:
            self.workcell.close()


__all__ = ["Workbench", "MODEL_FILE"]
