"""The pictures the workbench shows: camera images with frames and paths drawn over them.

Paths and frames are drawn by the report package (:func:`genlfd.report.sim_report.draw_path`,
:func:`~genlfd.report.sim_report.draw_frames`); only the candidate keypoints, coloured by their
group, and a legend are drawn here.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from genlfd.errors import InvalidInput
from genlfd.report.sim_report import draw_frames, draw_path

#: The demonstrated path, drawn under the reproduced one.
DEMONSTRATED = (200, 200, 200)
_PALETTE = [(75, 25, 230), (75, 180, 60), (25, 225, 255), (200, 130, 0), (48, 130, 245), (180, 30, 145),
            (240, 240, 70), (230, 50, 240), (60, 245, 210), (212, 190, 250), (128, 128, 0), (255, 190, 220)]


def encode(bgr: np.ndarray, kind: str = ".png") -> bytes:
    import cv2

    ok, data = cv2.imencode(kind, bgr, [cv2.IMWRITE_JPEG_QUALITY, 90] if kind == ".jpg" else [])
    if not ok:  # pragma: no cover
        raise InvalidInput(f"could not encode an image as {kind}")
    return data.tobytes()


def group_colour(group: int) -> tuple:
    return (128, 128, 128) if group < 0 else _PALETTE[group % len(_PALETTE)]


def legend(bgr: np.ndarray, lines: Sequence[tuple[str, tuple]]) -> None:
    """Coloured lines of text in the top-left corner, on a dark band."""
    import cv2

    h = 18 * len(lines) + 8
    band = bgr[:h, :min(bgr.shape[1], 330)]
    band[:] = (band * 0.35).astype(np.uint8)
    for i, (text, colour) in enumerate(lines):
        cv2.putText(bgr, text, (6, 18 * (i + 1)), cv2.FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv2.LINE_AA)


def training_picture(bgr: np.ndarray, camera, *, keypoints: Optional[np.ndarray] = None,
                     group_of: Optional[np.ndarray] = None, frames=(), demonstrated: Optional[np.ndarray] = None,
                     reproduced: Optional[np.ndarray] = None) -> np.ndarray:
    """One training image: candidate keypoints (small dots, one colour per group; grey: in no group
    kept), the relevant frames kept (report's frame glyphs: arrows oriented, yellow ring OLF), the
    demonstrated path (grey) and the model's reproduction (blue open, red closed)."""
    import cv2

    out = np.ascontiguousarray(bgr.copy())
    if keypoints is not None:
        for k, (u, v) in enumerate(np.asarray(keypoints, float)):
            if not (np.isfinite(u) and np.isfinite(v)):  # a partly seen frame, not seen in this image
                continue
            g = int(group_of[k]) if group_of is not None else -1
            cv2.circle(out, (int(round(u)), int(round(v))), 3 if g >= 0 else 2, group_colour(g), -1, cv2.LINE_AA)
    if demonstrated is not None:
        draw_path(out, camera, np.asarray(demonstrated, float), thickness=4, colour=DEMONSTRATED)
    if reproduced is not None:
        draw_path(out, camera, np.asarray(reproduced, float), thickness=2)
    draw_frames(out, camera, list(frames))
    legend(out, [("dots: candidate frames, colour = group", (255, 255, 255)),
                 ("grey: demonstrated   blue/red: reproduced", (255, 255, 255))])
    return out


def scene_picture(bgr: np.ndarray, camera, frames=(), path: Optional[np.ndarray] = None, caption: str = "",
                 ok: Optional[bool] = None, expected: Sequence[tuple[str, np.ndarray]] = ()) -> np.ndarray:
    """A new scene: the frames found and the path planned; ``expected``: (name, world point) of
    frames that were not found, marked where training saw them on average."""
    import cv2

    out = np.ascontiguousarray(bgr.copy())
    if path is not None:
        draw_path(out, camera, np.asarray(path, float), thickness=2)
    draw_frames(out, camera, list(frames))
    for name, point in expected:
        u, v = np.round(camera.world_to_pixel(np.asarray(point, float))).astype(int)
        cv2.drawMarker(out, (int(u), int(v)), (0, 0, 255), cv2.MARKER_SQUARE, 28, 2)
        cv2.putText(out, f"{name} expected about here", (int(u) + 16, int(v)), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    (0, 0, 255), 1, cv2.LINE_AA)
    if caption:
        colour = (255, 255, 255) if ok is None else ((60, 200, 60) if ok else (60, 60, 240))
        legend(out, [(caption, colour)])
    return out


__all__ = ["encode", "training_picture", "scene_picture", "group_colour"]
