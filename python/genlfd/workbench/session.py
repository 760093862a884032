"""The workbench's state over one demonstration folder: the simulated workcell (optional), the
photos uploaded, the trained model and the last test, and the locks that keep two tabs from
writing the folder at once.

Every file the workbench writes goes into the folder through :class:`genlfd.demos.DemoFolderWriter`
or :func:`genlfd._atomic.atomic_write` (a temporary file and a rename), so killing the server at any
moment loses no saved demonstration and leaves a folder that loads.
"""

from __future__ import annotations

import json
import math
import secrets
import threading
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from genlfd.errors import FrameNotFound, InvalidInput
from genlfd.workbench import overlays, paths
from genlfd.workbench.jobs import Busy, Jobs
from genlfd.workbench.security import inside

MODEL_FILE = "task.model"
INDEX_FILE = "task.json"
MAX_PHOTOS = 40
SAVE_WAIT_S = 20.0
PHOTO_NOTE = ("2-D paths drawn on photos: x, y on the work plane; z is the work plane's height and g is 0 "
              "(a photo shows neither the height nor the gripper)")


#: Simulation steps (1/240 s) between two pictures of the arm while it executes a test: 30 path
#: samples of the executor's 12 steps each, 8 pictures over a 240-sample motion.
FILM_EVERY_STEPS = 360


class _Filmed:
    """The scene as the executor sees it: its client takes a camera picture every ``every``
    simulation steps, so the page can show the arm executing (IK and contact queries, which do not
    step, are not filmed)."""

    def __init__(self, scene, every: int):
        self._scene = scene
        self.frames: list[bytes] = []
        self.client = _SteppingCamera(scene, every, self.frames)

    def __getattr__(self, name):
        return getattr(self._scene, name)


class _SteppingCamera:
    def __init__(self, scene, every: int, frames: list):
        self._scene, self._every, self._frames, self._steps = scene, every, frames, 0

    def __getattr__(self, name):
        return getattr(self._scene.client, name)

    def stepSimulation(self, *args, **kwargs):  # noqa: N802 (pybullet's name)
        out = self._scene.client.stepSimulation(*args, **kwargs)
        self._steps += 1
        if self._steps % self._every == 0:
            self._frames.append(overlays.encode(self._scene.observe().bgr, ".jpg"))
        return out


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
    """

    def __init__(self, folder, task: Optional[str] = None, image_size: Optional[tuple] = None, seed: int = 0):
        self.folder = Path(folder).resolve()
        if self.folder.exists() and not self.folder.is_dir():
            raise InvalidInput(f"{self.folder} is a file, not a demonstration folder")
        self.jobs = Jobs()
        self._save_lock = threading.Lock()
        self._sim_lock = threading.RLock()
        self._state_lock = threading.Lock()
        self.photos: dict[str, np.ndarray] = {}
        self.model = None
        self.summary: Optional[dict] = None
        self.training_pictures: dict[int, bytes] = {}
        self.test: Optional[dict] = None
        self.task = self.scene = self.observation = self.poses = None
        self._scene_png = b""
        self.scene_version = 0
        self._rng = np.random.default_rng(seed)
        if task is not None:
            from genlfd.sim.scene import DEFAULT_IMAGE_SIZE, Scene
            from genlfd.sim.tasks import get_task

            self.task = get_task(task)
            self.scene = Scene(image_size=tuple(image_size or DEFAULT_IMAGE_SIZE))
            self.shuffle()
        self._load_saved_model()

    # --- the folder -----------------------------------------------------------------------------
    def demonstrations(self):
        """The folder's demonstration set, or None while it has none."""
        from genlfd.demos import load_demonstrations

        if not (self.folder / INDEX_FILE).exists():
            return None
        data = json.loads((self.folder / INDEX_FILE).read_text())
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
        data = json.loads((self.folder / INDEX_FILE).read_text()) if (self.folder / INDEX_FILE).exists() else {}
        for d in data.get("demonstrations", []):
            if isinstance(d, dict) and d.get("index") == index:
                path = inside(self.folder, d.get("image"))
                if not path.is_file():
                    raise InvalidInput(f"demonstration {index}: its image {path.name} is missing")
                return path
        raise InvalidInput(f"the folder has no demonstration {index}")

    def _writer(self, name: str, camera, metadata: dict):
        from genlfd.demos import DemoFolderWriter

        append = (self.folder / INDEX_FILE).exists()
        return DemoFolderWriter(self.folder, name, camera, columns=("t", "x", "y", "z", "g"), image_format="jpg",
                                append=append, metadata=metadata)

    def _save(self, name: str, camera, metadata: dict, image, path, depth=None, frames=None) -> int:
        """Append one demonstration under the folder lock: two tabs saving at once both land, one
        after the other; one that waited too long is refused with a message."""
        if not self._save_lock.acquire(timeout=SAVE_WAIT_S):
            raise Busy("another save is still writing the folder; try again in a moment")
        try:
            writer = self._writer(name, camera, metadata)
            index = writer.add(image, path, depth=depth, frames=frames)
            # An appending writer keeps the split it found: the new demonstration trains too.
            writer.set_split([i for i in writer.indices if i not in writer.validation], writer.validation)
            return index
        finally:
            self._save_lock.release()

    # --- the simulated workcell -----------------------------------------------------------------
    def _need_sim(self):
        if self.scene is None:
            raise InvalidInput("the workbench was started without a simulated task (genlfd workbench DIR --task T)")

    def shuffle(self) -> dict:
        """New random object poses of the task; the camera image is taken at once."""
        self._need_sim()
        job = self.jobs.snapshot()
        if job["state"] == "running" and job["kind"] == "test":
            raise Busy("a test is running in the workcell; wait for it to finish")
        return self._shuffle()

    def _shuffle(self) -> dict:
        with self._sim_lock:
            self.poses = self.task.sample(self._rng)
            self.scene.place(self.poses)
            self.scene.step(5)
            self.observation = self.scene.observe()
            self._scene_png = overlays.encode(self.observation.bgr, ".jpg")
            self.scene_version += 1
        return self.sim_info()

    def sim_info(self) -> Optional[dict]:
        if self.scene is None:
            return None
        cam = self.scene.camera
        return {"task": self.task.name, "description": self.task.description, "width": cam.width,
                "height": cam.height, "version": self.scene_version}

    def scene_image(self) -> bytes:
        self._need_sim()
        return self._scene_png

    def surface_point(self, u: float, v: float) -> np.ndarray:
        """The world point (3,) seen at pixel (u, v) of the current scene (the depth image's)."""
        self._need_sim()
        cam, obs = self.scene.camera, self.observation
        u, v = paths._number(u, "u"), paths._number(v, "v")
        if not (0 <= u <= cam.width - 1 and 0 <= v <= cam.height - 1):
            raise InvalidInput(f"pixel ({u:g}, {v:g}) is outside the {cam.width} x {cam.height} camera image")
        return cam.pixel_to_world([u, v], cam.sample_depth(obs.depth, [u, v]))

    def _waypoints(self, waypoints: Sequence[Mapping[str, Any]]) -> np.ndarray:
        """Waypoints ``{u, v, z, g}`` (pixel, height above the table in metres, gripper) -> path."""
        if not isinstance(waypoints, list):
            raise InvalidInput("waypoints must be a list of {u, v, z, g}")
        pts, g = [], []
        for k, w in enumerate(waypoints):
            if not isinstance(w, Mapping):
                raise InvalidInput(f"waypoint {k + 1} must be an object with u, v, z, g")
            p = self.surface_point(w.get("u"), w.get("v"))
            z = paths._number(w.get("z"), f"waypoint {k + 1} height")
            if not -0.05 <= z <= 1.0:
                raise InvalidInput(f"waypoint {k + 1}: height {z * 100:.1f} cm is outside -5 .. 100 cm above the table")
            pts.append((p[0], p[1], z))
            g.append(w.get("g", 0))
        return paths.waypoint_path(pts, g)

    def preview(self, waypoints) -> dict:
        """The path through the waypoints, projected into the image: pixels and gripper per sample."""
        path = self._waypoints(waypoints)
        uv = self.scene.camera.world_to_pixel(path[:, 1:4])
        return {"pixels": np.round(uv, 1).tolist(), "gripper": path[:, 4].tolist(), "samples": len(path)}

    def arm_view(self, waypoints, k) -> bytes:
        """The camera image with the arm posed at waypoint ``k`` (0-based) and its gripper state,
        reached through the waypoints before it (IK, gripper pointing down at the home yaw, as the
        executor moves); the arm goes back home afterwards and nothing in the scene moves."""
        from genlfd.sim import assets
        from genlfd.sim.executor import Executor
        from genlfd.sim.scene import HOME_YAW

        self._need_sim()
        if isinstance(k, bool) or not isinstance(k, int) or not isinstance(waypoints, list) \
                or not 0 <= k < len(waypoints):
            raise InvalidInput(f"point {k!r} is not one of the {len(waypoints) if isinstance(waypoints, list) else 0} "
                               "points")
        pts = []
        for i, w in enumerate(waypoints[: k + 1]):
            if not isinstance(w, Mapping):
                raise InvalidInput(f"waypoint {i + 1} must be an object with u, v, z, g")
            p = self.surface_point(w.get("u"), w.get("v"))
            pts.append((p[0], p[1], paths._number(w.get("z"), f"waypoint {i + 1} height")))
        closed = paths._number(waypoints[k].get("g", 0), "gripper") >= 0.5
        with self._sim_lock:
            scene, c = self.scene, self.scene.client
            try:
                q = Executor(scene).check_reach(np.array(pts, float), HOME_YAW)[-1]
            except InvalidInput as error:
                raise InvalidInput(f"the arm cannot get to point {k + 1}: {error}") from None
            try:
                for j, v in zip(scene.movable_joints, q):
                    c.resetJointState(scene.robot, j, v)
                for j in scene.finger_joints:
                    c.resetJointState(scene.robot, j, 0.0 if closed else assets.FINGER_TRAVEL)
                image = scene.observe().bgr
            finally:
                scene.reset_robot()
        return overlays.encode(image, ".jpg")

    def save_sim(self, waypoints) -> dict:
        """Write the current scene and the clicked path as the next demonstration."""
        self._need_sim()
        job = self.jobs.snapshot()
        if job["state"] == "running" and job["kind"] == "test":
            raise Busy("a test is running in the workcell, and the objects move after it; wait, shuffle and click again")
        path = self._waypoints(waypoints)
        with self._sim_lock:
            obs, poses = self.observation, self.poses
            frames = {n: (poses[n].x, poses[n].y, self.scene.object_top_height(n), poses[n].yaw)
                      for n in self.task.objects}
        meta = {"description": self.task.description,
                "source": {"generator": "genlfd workbench (waypoints clicked in the simulated workcell)",
                           "task": self.task.name}}
        index = self._save(self.task.name, self.scene.camera, meta, obs.bgr, path, depth=obs.depth, frames=frames)
        return {"index": index, "listing": self.listing()}

    # --- photos ---------------------------------------------------------------------------------
    def add_photo(self, image: np.ndarray) -> dict:
        with self._state_lock:
            if len(self.photos) >= MAX_PHOTOS:
                self.photos.pop(next(iter(self.photos)))
            pid = secrets.token_hex(8)
            self.photos[pid] = image
        return {"id": pid, "width": int(image.shape[1]), "height": int(image.shape[0])}

    def photo(self, pid: str) -> np.ndarray:
        try:
            return self.photos[pid]
        except KeyError:
            raise InvalidInput(f"no uploaded photo {pid!r}; upload it again") from None

    @staticmethod
    def photo_camera(spec: Any, width: int, height: int):
        """The camera of a photo: ``{"type": "simple", "height_m", "view_angle_deg"}`` (the thesis's
        downward model over the image centre), or a calibration as in task.json (pinhole,
        downward-ideal)."""
        from genlfd.camera import Camera

        if not isinstance(spec, Mapping):
            raise InvalidInput("give the photo's camera: the simple downward model or a calibration")
        if spec.get("type") == "simple":
            h = paths._number(spec.get("height_m"), "camera height")
            a = paths._number(spec.get("view_angle_deg"), "view angle")
            if not (0.05 <= h <= 10 and 5 <= a <= 170):
                raise InvalidInput(f"camera height must be 0.05 .. 10 m and view angle 5 .. 170 degrees, got "
                                   f"{h:g} m, {a:g} degrees")
            return Camera.downward_ideal([0.0, 0.0, h], h, math.radians(a), width, height)
        try:
            cam = Camera.from_dict(spec, "camera calibration")
        except ValueError as error:
            raise InvalidInput(str(error)) from None
        if (cam.width, cam.height) != (width, height):
            raise InvalidInput(f"the calibration is for {cam.width} x {cam.height} images but the photo is "
                               f"{width} x {height}")
        return cam

    def _photo_path(self, pid: str, points, camera_spec) -> tuple:
        image = self.photo(pid)
        cam = self.photo_camera(camera_spec, image.shape[1], image.shape[0])
        px = np.asarray(points, float)
        if px.ndim != 2 or px.shape[1] != 2:
            raise InvalidInput(f"the drawn path must be pixels (n, 2), got shape {px.shape}")
        xy = cam.pixel_to_plane(px)[:, :2] if len(px) else np.zeros((0, 2))
        return image, cam, paths.stroke_path(xy, cam.plane_z)

    def save_photo(self, pid: str, points, camera_spec, name: str = "photos") -> dict:
        """Write an uploaded photo and the path drawn on it as the next demonstration."""
        image, cam, path = self._photo_path(pid, points, camera_spec)
        meta = {"description": "demonstrations drawn on photos in the genlfd workbench",
                "workbench": {"two_d": True, "note": PHOTO_NOTE}}
        index = self._save(str(name or "photos"), cam, meta, image, path)
        with self._state_lock:
            self.photos.pop(pid, None)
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
            pictures = self._draw_training(model, summary, ds)
            return model, summary, pictures

        def done(result):
            with self._state_lock:
                self.model, self.summary, self.training_pictures = result

        return self.jobs.start("training", work, done)

    def _draw_training(self, model, summary: dict, ds) -> dict:
        from genlfd.observation import Observation
        from genlfd.pipeline import FoundFrames, regress
        from genlfd.sim.frames import located_frames

        pictures = {}
        groups = getattr(model.image, "groups", None)
        cand = getattr(groups, "frames", None)
        used = [s.group for s in model.frames if s.kind == "group"]
        leads = groups.lead_poses(used) if groups is not None and used else None
        for m, index in enumerate(summary.get("training", [])):
            pos = ds.indices.index(index)
            image, path = ds.images[pos], np.asarray(ds.paths[pos], float)[:, :5]
            frames, reproduced = [], None
            if leads is not None and len(used) == len(model.frames) and m < len(leads):
                depth = ds.depth[pos]
                obs = None if depth is None else Observation(np.ascontiguousarray(image[:, :, ::-1]), depth, ds.camera)
                frames = located_frames(model, FoundFrames(leads[m], np.ones(len(used), bool)), obs)
                reproduced = regress(model, leads[m])
            pictures[int(index)] = overlays.encode(overlays.training_picture(
                image, ds.camera, keypoints=None if cand is None else cand.pixels[m],
                group_of=None if groups is None else groups.group_of, frames=frames, demonstrated=path,
                reproduced=reproduced))
        return pictures

    def training_result(self) -> Optional[dict]:
        if self.summary is None:
            return None
        from genlfd.workbench.explain import explain_training

        s = self.summary
        return {"summary": _jsonable(s), "explanation": explain_training(s),
                "pictures": sorted(self.training_pictures), "loo": _loo_rows(s)}

    # --- testing --------------------------------------------------------------------------------
    def _need_model(self):
        if self.model is None:
            raise InvalidInput("train a task model first")
        return self.model

    def start_sim_test(self) -> dict:
        """Find the frames in the current scene, plan, and run the arm (a background job)."""
        self._need_sim()
        model = self._need_model()

        def work(report):
            from genlfd.sim.evaluation import run_trial
            from genlfd.sim.executor import Executor
            from genlfd.sim.policy import CameraPolicy

            report("test: finding the frames, planning the path and running the arm")
            policy = CameraPolicy(model)
            with self._sim_lock:
                before = self.observation
                filmed = _Filmed(self.scene, FILM_EVERY_STEPS)
                out = run_trial(self.scene, self.task, policy.plan, Executor(filmed), self.poses,
                                keep_image=True, task_model=model)
                after = self.scene.observe()
            result = self._sim_test_result(model, out, before, after)
            result["film"] = filmed.frames
            return result

        def done(result):
            with self._state_lock:
                self.test = result
            self._shuffle()  # the scene is spent: the next recording or test needs fresh poses

        return self.jobs.start("test", work, done)

    def _expected(self, model, message: str) -> list:
        """Where training saw the groups a FrameNotFound message names ("group 3 ..."), on average."""
        import re

        groups = getattr(model.image, "groups", None)
        named = {int(g) for g in re.findall(r"\bgroup (\d+)", message)}
        out = []
        for spec in model.frames:
            if spec.kind == "group" and groups is not None and spec.group in named:
                lead = groups.lead_poses([spec.group]).mean(axis=0)[0]
                out.append((spec.name, np.array([lead[0], lead[1], 0.0])))
        return out

    def _sim_test_result(self, model, out, before, after) -> dict:
        cam = self.scene.camera
        path = None if out.path is None else np.asarray(out.path, float)
        if out.success:
            words = f"Success: the {self.task.pick} is at rest in the {self.task.place}."
        elif out.failure == "object_not_found":
            words = f"The robot did not move: {out.detail}"
        else:
            words = f"It did not work ({out.failure.replace('_', ' ')}): {out.detail}."
        expected = self._expected(model, out.detail or "") if out.failure == "object_not_found" else []
        pics = {"before": overlays.encode(overlays.scene_picture(before.bgr, cam, out.frames or [], path,
                                                                 "frames found and the path planned",
                                                                 expected=expected)),
                "after": overlays.encode(overlays.scene_picture(after.bgr, cam, (), None, words, ok=out.success))}
        return {"where": "simulator", "success": bool(out.success), "words": words, "failure": out.failure,
                "path": path, "columns": _plan_columns(path), "pictures": pics,
                "frames": [f.name for f in (out.frames or [])]}

    def test_photo(self, pid: str) -> dict:
        """Find the model's frames in an uploaded photo and plan the path there."""
        from genlfd.pipeline import find_frames, regress
        from genlfd.sim.frames import located_frames

        model = self._need_model()
        image = self.photo(pid)
        ds = self.demonstrations()
        if ds is None:
            raise InvalidInput("the folder has no demonstrations, so its camera is unknown")
        cam = ds.camera
        if (image.shape[1], image.shape[0]) != (cam.width, cam.height):
            raise InvalidInput(f"the photo is {image.shape[1]} x {image.shape[0]} pixels but the task's camera is "
                               f"{cam.width} x {cam.height}; take it with the same camera")
        path, frames, expected = None, [], []
        try:
            found = find_frames(model, image=image)
            path = regress(model, found.poses)
            frames = located_frames(model, found)
            words, ok = f"Found {', '.join(found.names)}; the path is drawn over the photo.", True
        except FrameNotFound as error:
            words, ok = f"Not found: {error}", False
            expected = self._expected(model, str(error))
        pics = {"before": overlays.encode(overlays.scene_picture(image, cam, frames, path, words, ok=ok,
                                                                 expected=expected))}
        result = {"where": "photo", "success": ok, "words": words, "failure": None if ok else "object_not_found",
                  "path": path, "columns": _plan_columns(path), "pictures": pics,
                  "frames": [f.name for f in frames]}
        with self._state_lock:
            self.test = result
        return self.public_test()

    def public_test(self) -> Optional[dict]:
        t = self.test
        if t is None:
            return None
        return {k: v for k, v in t.items() if k not in ("path", "pictures", "film")} | {"film": len(t.get("film", [])),
            "pictures": [k for k in ("before", "after") if k in t["pictures"]], "has_path": t["path"] is not None}

    # --- export ---------------------------------------------------------------------------------
    def model_bytes(self) -> bytes:
        self._need_model()
        f = self.folder / MODEL_FILE
        if not f.is_file():
            raise InvalidInput("the task model file is missing; train again")
        return f.read_bytes()

    def path_export(self, kind: str) -> bytes:
        t = self.test
        if t is None or t["path"] is None:
            raise InvalidInput("test a scene first: the path exported is the last one planned")
        header, lines = paths.path_table(t["path"], t["columns"])
        if kind == "csv":
            return ("\n".join([",".join(header), *lines]) + "\n").encode()
        units = {"t": "s", "x": "m", "y": "m", "z": "m", "g": "0 open .. 1 closed", "yaw": "rad"}
        return json.dumps({"columns": t["columns"], "units": {c: units[c] for c in t["columns"]},
                           "frame": "world (metres, z up)", "where": t["where"], "success": t["success"],
                           "path": np.asarray(t["path"], float).tolist()}).encode()

    def close(self) -> None:
        self.jobs.wait(60)
        if self.scene is not None:
            self.scene.close()


def _plan_columns(path) -> list:
    if path is None:
        return []
    return ["t", "x", "y", "z", "g", "yaw"][: np.asarray(path).shape[1]]


def _loo_rows(s: dict) -> list:
    rows = s.get("frame_choice") or s.get("orientation_choice") or []
    return [{"frames": r.get("frames", [f["frame"] for f in s.get("relevant", [])]),
             "orientation_less": r.get("orientation_less", []), "error_mm": round(r["loo_cost_m"] * 1000, 1)}
            for r in sorted(rows, key=lambda r: r["loo_cost_m"]) if "loo_cost_m" in r]


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


__all__ = ["Workbench", "MODEL_FILE"]
