"""What a robot sees of a scene before it moves: the one input of the test-time policy.

An :class:`Observation` is the overhead camera's colour image, its depth image and the camera
model, nothing else. The path from an observation to an executed path
(:func:`genlfd.pipeline.plan`) takes only this type, so it cannot reach a simulator's object
poses: a simulator may use its truth to score an episode, never to steer it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from genlfd.errors import InvalidInput


@dataclass(frozen=True)
class Observation:
    """The camera's view of one scene.

    Attributes
    ----------
    rgb : ndarray, shape (H, W, 3), uint8
        Colour image, RGB channel order.
    depth : ndarray, shape (H, W), float32, or None
        Camera-frame depth Z in metres (None for a camera without depth).
    camera : genlfd.Camera
        Intrinsics and pose; its image size must be (W, H).

    The arrays are copied and made read-only, so a policy cannot alter what it was shown.
    """

    rgb: np.ndarray
    depth: Optional[np.ndarray]
    camera: object

    def __post_init__(self):
        from genlfd.camera import Camera

        if not isinstance(self.camera, Camera):
            raise InvalidInput(f"Observation.camera must be a genlfd.Camera, got {type(self.camera).__name__}")
        if not isinstance(self.rgb, np.ndarray) or self.rgb.dtype != np.uint8 or self.rgb.ndim != 3 \
                or self.rgb.shape[2] != 3:
            raise InvalidInput("Observation.rgb must be an (H, W, 3) uint8 array, got "
                               f"{getattr(self.rgb, 'shape', type(self.rgb).__name__)} "
                               f"{getattr(self.rgb, 'dtype', '')}")
        h, w = self.rgb.shape[:2]
        if (w, h) != (self.camera.width, self.camera.height):
            raise InvalidInput(f"Observation.rgb is {w} x {h} pixels but the camera is "
                               f"{self.camera.width} x {self.camera.height}")
        rgb = self.rgb.copy()
        rgb.setflags(write=False)
        object.__setattr__(self, "rgb", rgb)
        if self.depth is not None:
            if not isinstance(self.depth, np.ndarray) or self.depth.shape != (h, w) \
                    or not np.issubdtype(self.depth.dtype, np.floating):
                raise InvalidInput(f"Observation.depth must be an ({h}, {w}) float array in metres or None, got "
                                   f"{getattr(self.depth, 'shape', type(self.depth).__name__)}")
            depth = self.depth.astype(np.float32)  # a copy
            depth.setflags(write=False)
            object.__setattr__(self, "depth", depth)

    @property
    def bgr(self) -> np.ndarray:
        """The colour image in OpenCV's channel order (what the keypoint detector reads)."""
        return np.ascontiguousarray(self.rgb[:, :, ::-1])


__all__ = ["Observation"]
