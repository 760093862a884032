"""Photos uploaded to the workbench: kept in memory under a random id until they are saved as a
demonstration (or tested), and the camera that maps their pixels to the work plane."""

from __future__ import annotations

import math
import secrets
import threading
from typing import Any, Mapping

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.workbench import paths

MAX_PHOTOS = 40
#: What task.json says about a folder of photos (its ``workbench`` entry).
NOTE = ("2-D paths drawn on photos: x, y on the work plane; z is the work plane's height and g is 0 "
        "(a photo shows neither the height nor the gripper)")


class PhotoStore:
    """Decoded uploads by id; the oldest goes when more than :data:`MAX_PHOTOS` wait."""

    def __init__(self):
        self._lock = threading.Lock()
        self._photos: dict[str, np.ndarray] = {}

    def add(self, image: np.ndarray) -> dict:
        with self._lock:
            if len(self._photos) >= MAX_PHOTOS:
                self._photos.pop(next(iter(self._photos)))
            pid = secrets.token_hex(8)
            self._photos[pid] = image
        return {"id": pid, "width": int(image.shape[1]), "height": int(image.shape[0])}

    def get(self, pid: str) -> np.ndarray:
        with self._lock:
            image = self._photos.get(pid)
        if image is None:
            raise InvalidInput(f"no uploaded photo {pid!r}; upload it again")
        return image

    def discard(self, pid: str) -> None:
        with self._lock:
            self._photos.pop(pid, None)


def photo_camera(spec: Any, width: int, height: int):
    """The camera of a photo: ``{"type": "simple", "height_m", "view_angle_deg"}`` (the thesis's
    downward model over the image centre, the view angle across the longer side), or a
    calibration as in task.json (``pinhole``, ``downward-ideal``) of the photo's size."""
    from genlfd.camera import Camera

    if not isinstance(spec, Mapping):
        raise InvalidInput("give the photo's camera: the simple downward model or a calibration")
    if spec.get("type") == "simple":
        h = paths.number(spec.get("height_m"), "camera height")
        a = paths.number(spec.get("view_angle_deg"), "view angle")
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


def drawn_path(image: np.ndarray, points: Any, camera_spec: Any) -> tuple:
    """The camera and the 2-D path (200, 5) of a stroke drawn on ``image`` (pixels (n, 2))."""
    cam = photo_camera(camera_spec, image.shape[1], image.shape[0])
    px = np.asarray(points if points is not None else [], float)
    if px.ndim != 2 or px.shape[1] != 2:
        raise InvalidInput(f"the drawn path must be pixels (n, 2), got shape {px.shape}")
    xy = cam.pixel_to_plane(px)[:, :2] if len(px) else np.zeros((0, 2))
    return cam, paths.stroke_path(xy, cam.plane_z)


__all__ = ["PhotoStore", "photo_camera", "drawn_path", "NOTE", "MAX_PHOTOS"]
