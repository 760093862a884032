"""The camera model: pixels to world points and back, keypoint angles to frame yaws.

Conventions (the C++ header ``genlfd/camera.hpp`` states the same):

* World: metres, z up, the work plane horizontal.
* Pixels ``(u, v) = (column, row)``, 0-based, the centre of the top-left pixel at ``(0, 0)``
  (OpenCV keypoints, numpy indices). MATLAB's 1-based pixels are ``(u + 1, v + 1)``.
* Camera frame: x right (+u), y down (+v), z forward along the optical axis;
  ``u = fx x / z + cx``, ``v = fy y / z + cy``; no distortion.
* Pose: ``rotation`` (3, 3) maps camera-frame vectors to the world (its columns are the camera
  axes in world coordinates); ``position`` (3,) is the optical centre.
* Depth: distance along the optical axis (camera-frame z) in metres, not the ray length.
* Keypoint angle: OpenCV ``KeyPoint.angle``, degrees from +u towards +v (clockwise on screen).
  Frame yaw: the world angle (radians, counter-clockwise about +z from +x) of the direction on
  the horizontal plane the keypoint points at; the frame rotation is ``Rot(yaw)``.

For the thesis data (:meth:`Camera.from_task_camera`) the original code's world rotation of a
keypoint frame was ``Rot(yaw + THESIS_YAW_OFFSET)`` (task.json ``frame_orientation_from_keypoint``
with MATLAB's angle ``a = -angle_deg * pi / 180``), a constant turn that does not change a model.
"""

from __future__ import annotations

import copy
import math
from typing import Any, Mapping

import numpy as np

from genlfd import _genlfd
from genlfd.errors import InvalidInput, ModelFormatError

#: The original code's keypoint-frame yaw minus genlfd's, for the downward camera of the thesis
#: data (radians). Its ``Rot(a + 90 deg)`` with ``a = -angle`` against our ``-angle - 90 deg``.
THESIS_YAW_OFFSET = math.pi

CAMERA_TYPES = ("downward-ideal", "pinhole")


def _points(a: Any, width: int, name: str) -> tuple[np.ndarray, bool]:
    arr = np.asarray(a, dtype=np.float64)
    single = arr.ndim == 1
    if single:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != width:
        raise InvalidInput(f"{name} must have shape (n, {width}) or ({width},), got {np.shape(a)}")
    return np.ascontiguousarray(arr), single


def _per_point(a: Any, n: int, name: str) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    arr = arr.reshape(-1)
    if arr.shape[0] != n:
        raise InvalidInput(f"{name} must be a scalar or have shape ({n},), got {np.shape(a)}")
    return arr


def _number(d: Mapping[str, Any], key: str, where: str) -> float:
    if key not in d:
        raise ModelFormatError(f"{where}: missing number '{key}'")
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ModelFormatError(f"{where}: '{key}' must be a finite number, got {v!r}")
    return float(v)


_MAX_INT = 2 ** 31 - 1  # image sizes are C++ ints in the core


def _integer(d: Mapping[str, Any], key: str, where: str) -> int:
    v = _number(d, key, where)
    if v != int(v) or not 0 < v <= _MAX_INT:
        raise ModelFormatError(f"{where}: '{key}' must be a positive integer of at most {_MAX_INT}, got {d[key]!r}")
    return int(v)


def _image_size(width: Any, height: Any) -> tuple[int, int]:
    """(width, height) as the core's ints; InvalidInput unless both are positive integers it holds."""
    try:
        ok = all(int(v) == v and 0 < int(v) <= _MAX_INT for v in (width, height))
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise InvalidInput(f"width and height must be positive integers of at most {_MAX_INT} pixels, "
                           f"got {width!r} x {height!r}")
    return int(width), int(height)


def _vector(d: Mapping[str, Any], key: str, shape: tuple[int, ...], where: str) -> np.ndarray:
    if key not in d:
        raise ModelFormatError(f"{where}: missing '{key}'")
    try:
        arr = np.asarray(d[key], dtype=np.float64)
    except (TypeError, ValueError):
        raise ModelFormatError(f"{where}: '{key}' must be numbers of shape {shape}") from None
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ModelFormatError(f"{where}: '{key}' must be finite numbers of shape {shape}, got {d[key]!r}")
    return arr


class Camera:
    """A pinhole camera over a horizontal work plane.

    Build it with :meth:`from_intrinsics_pose` (any pinhole, e.g. a simulator's camera),
    :meth:`downward_ideal` / :meth:`from_task_camera` (the thesis's camera), or
    :meth:`from_dict`. Every method takes one point ``(2,)``/``(3,)`` or many ``(n, 2)``/``(n, 3)``
    and returns the same form.

    Attributes
    ----------
    type : str
        ``"pinhole"`` or ``"downward-ideal"`` (how :meth:`to_dict` writes it).
    fx, fy, cx, cy : float
        Intrinsics in pixels (0-based principal point).
    width, height : int
        Image size in pixels.
    rotation : ndarray, shape (3, 3)
        Camera-to-world rotation.
    position : ndarray, shape (3,)
        Optical centre in world metres.
    plane_z : float
        Height of the work plane (world metres), used when no height is given.
    """

    def __init__(self, fx: float, fy: float, cx: float, cy: float, width: int, height: int, rotation: Any,
                 position: Any, plane_z: float = 0.0):
        """A general pinhole camera; the same as :meth:`from_intrinsics_pose`."""
        rot = np.asarray(rotation, dtype=np.float64)
        pos = np.asarray(position, dtype=np.float64)
        if rot.shape != (3, 3):
            raise InvalidInput(f"rotation must have shape (3, 3), got {rot.shape}")
        if pos.shape != (3,):
            raise InvalidInput(f"position must have shape (3,), got {pos.shape}")
        width, height = _image_size(width, height)
        self._cpp = _genlfd.Camera(
            _genlfd.Intrinsics(float(fx), float(fy), float(cx), float(cy), int(width), int(height)), rot, pos,
            float(plane_z))
        self._spec = {"type": "pinhole", "fx": float(fx), "fy": float(fy), "cx": float(cx), "cy": float(cy),
                      "width": int(width), "height": int(height), "rotation": rot.tolist(), "position": pos.tolist(),
                      "plane_z": float(plane_z)}

    @classmethod
    def _wrap(cls, cpp: Any, spec: dict[str, Any]) -> "Camera":
        self = cls.__new__(cls)
        self._cpp, self._spec = cpp, spec
        return self

    # --- constructors -------------------------------------------------------------------------
    @classmethod
    def from_intrinsics_pose(cls, fx: float, fy: float, cx: float, cy: float, width: int, height: int,
                             rotation: Any, position: Any, plane_z: float = 0.0) -> "Camera":
        """A general pinhole camera.

        Parameters
        ----------
        fx, fy : float
            Focal lengths in pixels (> 0).
        cx, cy : float
            Principal point in 0-based pixels.
        width, height : int
            Image columns and rows.
        rotation : array_like, shape (3, 3)
            Camera-to-world rotation; columns are the camera's x (right), y (down) and z
            (forward) axes in world coordinates.
        position : array_like, shape (3,)
            Optical centre, world metres.
        plane_z : float, default 0.0
            Height of the work plane, world metres.
        """
        return cls(fx, fy, cx, cy, width, height, rotation, position, plane_z)

    @classmethod
    def downward_ideal(cls, position_world: Any, distance_to_plane: float, perspective_angle: float,
                       width: int, height: int) -> "Camera":
        """The thesis's ideal downward camera (GENLFD.md 1.3) as a pinhole.

        Looks straight down from ``position_world``; image rows run along world -x and columns
        along world -y; ``f = max(W, H) / (2 tan(perspective_angle / 2))`` pixels; principal
        point ``(W/2 - 1, H/2 - 1)`` in 0-based pixels; work plane at
        ``position_world[2] - distance_to_plane``. On that plane it equals the formula
        ``X = x_cam + k (H/2 - v)``, ``Y = y_cam + k (W/2 - u)`` (1-based u, v).

        Parameters
        ----------
        position_world : array_like, shape (3,)
            Camera position, world metres (task.json ``position_world_m``).
        distance_to_plane : float
            Height above the work plane, metres (``distance_to_work_plane_m``).
        perspective_angle : float
            Full view angle across the longer image side, radians.
        width, height : int
            Image size in pixels.
        """
        pos = np.asarray(position_world, dtype=np.float64)
        if pos.shape != (3,):
            raise InvalidInput(f"position_world must have shape (3,), got {pos.shape}")
        width, height = _image_size(width, height)
        cpp = _genlfd.Camera.downward_ideal(pos, float(distance_to_plane), float(perspective_angle),
                                            int(width), int(height))
        spec = {"type": "downward-ideal", "position_world_m": pos.tolist(),
                "distance_to_work_plane_m": float(distance_to_plane),
                "perspective_angle_rad": float(perspective_angle),
                "image_width_px": int(width), "image_height_px": int(height)}
        return cls._wrap(cpp, spec)

    @classmethod
    def from_task_camera(cls, camera: Mapping[str, Any], where: str = "task.json camera") -> "Camera":
        """The camera of a ``genlfd-thesis-task/1`` task.json (its ``camera`` object).

        Only the numeric fields are read: ``position_world_m``, ``distance_to_work_plane_m``,
        ``perspective_angle_rad``, ``image_width_px``, ``image_height_px``.
        """
        if not isinstance(camera, Mapping):
            raise ModelFormatError(f"{where}: must be an object")
        pos = _vector(camera, "position_world_m", (3,), where)
        h = _number(camera, "distance_to_work_plane_m", where)
        angle = _number(camera, "perspective_angle_rad", where)
        w = _integer(camera, "image_width_px", where)
        hh = _integer(camera, "image_height_px", where)
        try:
            return cls.downward_ideal(pos, h, angle, w, hh)
        except InvalidInput as e:
            raise ModelFormatError(f"{where}: {e}") from None

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "camera") -> "Camera":
        """Inverse of :meth:`to_dict`. Raises ModelFormatError naming the bad field."""
        if not isinstance(d, Mapping):
            raise ModelFormatError(f"{where}: must be an object")
        kind = d.get("type")
        if kind == "downward-ideal":
            return cls.from_task_camera(d, where)
        if kind == "pinhole":
            args = {k: _number(d, k, where) for k in ("fx", "fy", "cx", "cy", "plane_z")}
            try:
                return cls.from_intrinsics_pose(
                    args["fx"], args["fy"], args["cx"], args["cy"], _integer(d, "width", where),
                    _integer(d, "height", where), _vector(d, "rotation", (3, 3), where),
                    _vector(d, "position", (3,), where), args["plane_z"])
            except InvalidInput as e:
                raise ModelFormatError(f"{where}: {e}") from None
        raise ModelFormatError(f"{where}: 'type' must be one of {list(CAMERA_TYPES)}, got {kind!r}")

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict of numbers (plus ``type``) that :meth:`from_dict` reads back."""
        return copy.deepcopy(self._spec)

    # --- properties ---------------------------------------------------------------------------
    @property
    def core(self):
        """The C++ ``genlfd::Camera``."""
        return self._cpp

    @property
    def type(self) -> str:
        return str(self._spec["type"])

    @property
    def fx(self) -> float:
        return float(self._cpp.intrinsics.fx)

    @property
    def fy(self) -> float:
        return float(self._cpp.intrinsics.fy)

    @property
    def cx(self) -> float:
        return float(self._cpp.intrinsics.cx)

    @property
    def cy(self) -> float:
        return float(self._cpp.intrinsics.cy)

    @property
    def width(self) -> int:
        return int(self._cpp.intrinsics.width)

    @property
    def height(self) -> int:
        return int(self._cpp.intrinsics.height)

    @property
    def K(self) -> np.ndarray:
        """The 3x3 intrinsic matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def rotation(self) -> np.ndarray:
        return np.array(self._cpp.rotation)

    @property
    def position(self) -> np.ndarray:
        return np.array(self._cpp.position).reshape(3)

    @property
    def plane_z(self) -> float:
        return float(self._cpp.plane_z)

    @property
    def metres_per_pixel(self) -> float:
        """Scale on the work plane at the image centre (exact everywhere for downward-ideal)."""
        return float(abs(self.position[2] - self.plane_z) / self.fx)

    # --- mappings -----------------------------------------------------------------------------
    def ray(self, pixels: Any) -> np.ndarray:
        """Unit world directions (n, 3) of the rays through ``pixels`` (n, 2)."""
        px, single = _points(pixels, 2, "pixels")
        out = self._cpp.rays(px)
        return out[0] if single else out

    def pixel_to_plane(self, pixels: Any, z: float | None = None) -> np.ndarray:
        """World points where the rays through ``pixels`` (n, 2) meet the plane at height ``z``.

        ``z`` defaults to :attr:`plane_z`. Returns (n, 3) metres ((3,) for one pixel).
        """
        px, single = _points(pixels, 2, "pixels")
        out = self._cpp.pixels_to_plane(px, self.plane_z if z is None else float(z))
        return out[0] if single else out

    def pixel_to_world(self, pixels: Any, depth: Any) -> np.ndarray:
        """World points at ``pixels`` (n, 2) with ``depth`` (scalar or (n,)), metres along the
        optical axis. Returns (n, 3) ((3,) for one pixel)."""
        px, single = _points(pixels, 2, "pixels")
        out = self._cpp.pixels_to_world(px, _per_point(depth, px.shape[0], "depth"))
        return out[0] if single else out

    def world_to_pixel(self, points: Any) -> np.ndarray:
        """Pixels (n, 2) of world points (n, 3) (in front of the camera)."""
        pts, single = _points(points, 3, "points")
        out = self._cpp.world_to_pixels(pts)
        return out[0] if single else out

    def depth_of(self, points: Any) -> np.ndarray | float:
        """Depth (camera-frame z, metres) of world points (n, 3); a float for one point."""
        pts, single = _points(points, 3, "points")
        out = np.asarray(self._cpp.depths_of(pts)).reshape(-1)
        return float(out[0]) if single else out

    def sample_depth(self, depth_image: Any, pixels: Any) -> np.ndarray:
        """Depth at the nearest pixel centre of each of ``pixels`` (n, 2) in a (H, W) depth image.

        Nearest rather than bilinear so an object's edge does not blend with the table.
        """
        d = np.asarray(depth_image, dtype=np.float64)
        if d.shape != (self.height, self.width):
            raise InvalidInput(f"depth image must have shape ({self.height}, {self.width}), got {d.shape}")
        px, _ = _points(pixels, 2, "pixels")
        cols = np.rint(px[:, 0]).astype(np.int64)
        rows = np.rint(px[:, 1]).astype(np.int64)
        outside = (cols < 0) | (cols >= self.width) | (rows < 0) | (rows >= self.height)
        if np.any(outside):
            i = int(np.flatnonzero(outside)[0])
            raise InvalidInput(f"pixel {px[i].tolist()} (row {i}) is outside the {self.width}x{self.height} depth image")
        return d[rows, cols]

    def keypoint_yaw(self, pixels: Any, angles_deg: Any, z: Any = None) -> np.ndarray:
        """World yaw (radians, (-pi, pi]) of keypoints at ``pixels`` (n, 2) with OpenCV angles
        ``angles_deg`` (n,) lying on the horizontal plane(s) at height ``z`` (scalar or (n,),
        default :attr:`plane_z`)."""
        px, single = _points(pixels, 2, "pixels")
        n = px.shape[0]
        out = np.asarray(self._cpp.keypoint_yaws(px, _per_point(angles_deg, n, "angles_deg"),
                                                 _per_point(self.plane_z if z is None else z, n, "z"))).reshape(-1)
        return out[0] if single else out

    def yaw_to_keypoint_angle(self, pixels: Any, yaws: Any, z: Any = None) -> np.ndarray:
        """Inverse of :meth:`keypoint_yaw`: OpenCV angles (degrees, [0, 360)) in the image."""
        px, single = _points(pixels, 2, "pixels")
        n = px.shape[0]
        yw = _per_point(yaws, n, "yaws")
        zz = _per_point(self.plane_z if z is None else z, n, "z")
        out = np.array([self._cpp.yaw_to_keypoint_angle(px[i], yw[i], zz[i]) for i in range(n)])
        return out[0] if single else out

    def keypoint_frames(self, pixels: Any, angles_deg: Any, z: Any = None,
                        depth_image: Any = None) -> np.ndarray:
        """Frame poses ``(x, y, z, yaw)`` (n, 4) of keypoints.

        With ``depth_image`` (H, W) each keypoint is placed at its measured depth (nearest
        pixel); otherwise on the plane at height ``z`` (default :attr:`plane_z`). The yaw is taken
        on the horizontal plane through the keypoint's own height.
        """
        px, single = _points(pixels, 2, "pixels")
        n = px.shape[0]
        ang = _per_point(angles_deg, n, "angles_deg")
        if depth_image is not None:
            xyz = self._cpp.pixels_to_world(px, self.sample_depth(depth_image, px))
        else:
            zz = _per_point(self.plane_z if z is None else z, n, "z")
            xyz = np.zeros((n, 3))
            for height in np.unique(zz):
                sel = zz == height
                xyz[sel] = self._cpp.pixels_to_plane(np.ascontiguousarray(px[sel]), float(height))
        yaw = np.asarray(self._cpp.keypoint_yaws(px, ang, np.ascontiguousarray(xyz[:, 2]))).reshape(-1)
        out = np.column_stack([xyz, yaw]) if n else np.zeros((0, 4))
        return out[0] if single else out

    def __repr__(self) -> str:
        return (f"Camera(type={self.type!r}, {self.width}x{self.height}, fx={self.fx:.6g}, fy={self.fy:.6g}, "
                f"cx={self.cx:.6g}, cy={self.cy:.6g}, position={self.position.tolist()}, plane_z={self.plane_z:.6g})")


__all__ = ["Camera", "CAMERA_TYPES", "THESIS_YAW_OFFSET"]
