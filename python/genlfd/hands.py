"""Hand frames (GENLFD.md 1.4): detect the hand in an image, one frame at the best detection.

The default detector, :class:`SkinHandDetector`, has no learned weights (OpenCV in the C++ core:
grey-world colour balance, a YCrCb skin gate with a luminance floor that rejects wood, opening and
closing, then shape checks: blob area and a finger gap). Any object with a
``detect(image) -> list`` of detections that carry ``box`` ``(x, y, w, h)`` and ``confidence``
can stand in for it (:class:`HandDetector`).

The hand frame is at the centre of the most confident box with a zero image angle, mapped
through the camera like a keypoint.
"""

from __future__ import annotations

from typing import Any, Optional, Protocol, Sequence

import numpy as np

from genlfd import _genlfd
from genlfd.camera import Camera
from genlfd.errors import InvalidInput

HandDetection = _genlfd.HandDetection

_P = _genlfd.SkinHandParams()  # the core's defaults (genlfd/hands.hpp), written once there


class HandDetector(Protocol):
    """What a hand detector offers: detections, most confident first."""

    def detect(self, image: np.ndarray) -> list: ...


class SkinHandDetector:
    """Skin-colour hand detector without learned weights.

    Parameters
    ----------
    grey_world : bool, default True
        Balance each colour channel so its image median equals ``table_bgr`` first (assumes a
        neutral table fills most of the image; removes colour casts and brightness changes).
    table_bgr : (float, float, float)
        The table's reference colour after balancing.
    y_min, cr_min, cr_max, cb_min, cb_max : float
        YCrCb gate (8-bit levels). The luminance floor ``y_min`` is what rejects wooden boxes,
        whose chroma overlaps skin.
    open_kernel, close_kernel : int
        Morphology sizes (pixels at 912 x 1216; scaled with the image).
    min_area : float
        Smallest hand blob (pixels at 912 x 1216; scaled).
    min_defect_depth : float
        Smallest depth of the deepest gap in the blob's outline (between fingers), pixels at
        912 x 1216; 0 disables the shape check.
    max_working_pixels : float
        Larger images are shrunk by a whole factor to about this size first; 0 disables.
    """

    def __init__(self, *, grey_world: bool = _P.grey_world, table_bgr: Sequence[float] = _P.table_bgr,
                 y_min: float = _P.y_min, cr_min: float = _P.cr_min, cr_max: float = _P.cr_max,
                 cb_min: float = _P.cb_min, cb_max: float = _P.cb_max, open_kernel: int = _P.open_kernel,
                 close_kernel: int = _P.close_kernel, min_area: float = _P.min_area,
                 min_defect_depth: float = _P.min_defect_depth, max_working_pixels: float = _P.max_working_pixels):
        p = _genlfd.SkinHandParams()
        p.grey_world = bool(grey_world)
        p.table_bgr = [float(v) for v in table_bgr]
        p.y_min, p.cr_min, p.cr_max, p.cb_min, p.cb_max = map(float, (y_min, cr_min, cr_max, cb_min, cb_max))
        p.open_kernel, p.close_kernel = int(open_kernel), int(close_kernel)
        p.min_area, p.min_defect_depth = float(min_area), float(min_defect_depth)
        p.max_working_pixels = float(max_working_pixels)
        self._cpp = _genlfd.SkinHandDetector(p)

    @classmethod
    def for_camera(cls, camera: Camera, *, hand_area_m2: Optional[float] = None, gap_depth_m: Optional[float] = None,
                   open_m: Optional[float] = None, close_m: Optional[float] = None,
                   **colour: Any) -> "SkinHandDetector":
        """A detector whose size thresholds are set in metres on the camera's work plane
        (``genlfd::skin_hand_params_for_camera``).

        The pixel thresholds otherwise scale with the image size only, which is right for the
        thesis camera but not for a camera that sees the table at another scale (a simulator's
        640 x 480 camera sees 1.7 mm per pixel, the thesis camera 0.36 mm). The defaults are the
        thesis thresholds converted to metres (smallest hand 0.0020 m^2, finger gap 3.6 mm,
        kernels 1.8 and 5.5 mm; ``genlfd::HandSizes``). ``colour`` passes the colour keywords
        of the constructor.
        """
        sizes = {k: float(v) for k, v in (("hand_area_m2", hand_area_m2), ("gap_depth_m", gap_depth_m),
                                          ("open_m", open_m), ("close_m", close_m)) if v is not None}
        params = _genlfd.vision.skin_hand_params_for_camera(camera.core, colour=cls(**colour)._cpp.params, **sizes)
        out = cls.__new__(cls)
        out._cpp = _genlfd.SkinHandDetector(params)
        return out

    def detect(self, image: np.ndarray) -> list:
        """Hands in a (H, W, 3) uint8 BGR image, most confident first.

        Each :class:`HandDetection` has ``box`` ``(x, y, w, h)`` (0-based pixels), ``centre``,
        ``centroid``, ``area`` (pixels), ``confidence`` in (0, 1] and ``axis_angle_deg`` (the
        long axis pointing from the wrist towards the fingers, OpenCV angle sense; NaN when the
        blob does not touch the border or is round).
        """
        return self._cpp.detect(np.ascontiguousarray(image))

    def skin_mask(self, image: np.ndarray) -> np.ndarray:
        """The (H, W) uint8 skin mask (0 or 255) the detection starts from."""
        return self._cpp.skin_mask(np.ascontiguousarray(image))


def hand_frame(image: np.ndarray, camera: Camera, detector: Optional[Any] = None,
               z: Optional[float] = None) -> Optional[np.ndarray]:
    """The hand frame ``(x, y, z, yaw)`` of an image, or None if no hand is found.

    Placed at the centre of the most confident detection with a zero image angle, on the plane
    at height ``z`` (default the camera's work plane). The default detector is
    ``SkinHandDetector.for_camera(camera)``.
    """
    det = detector if detector is not None else SkinHandDetector.for_camera(camera)
    found = det.detect(image)
    if not found:
        return None
    best = max(found, key=lambda d: d.confidence)
    x, y, w, h = best.box
    if w <= 0 or h <= 0:
        raise InvalidInput(f"hand detector returned an empty box {best.box}")
    return camera.keypoint_frames([x + w / 2.0, y + h / 2.0], 0.0, z=z)


def hand_frames(images: Sequence[np.ndarray], camera: Camera, detector: Optional[Any] = None,
                z: Optional[float] = None) -> list:
    """:func:`hand_frame` of each image (None where no hand is found)."""
    det = detector if detector is not None else SkinHandDetector.for_camera(camera)
    return [hand_frame(im, camera, det, z) for im in images]


__all__ = ["HandDetection", "HandDetector", "SkinHandDetector", "hand_frame", "hand_frames"]
