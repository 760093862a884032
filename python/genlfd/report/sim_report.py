"""The simulated run's report folder: camera images with paths and frames drawn over them, and an
``index.html`` that shows them with the figures.

Paths are drawn by projecting their x-y-z points through the scene's calibrated camera, so a point
drawn on an object is where the arm went over it.
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from genlfd._atomic import atomic_write
from genlfd.errors import InvalidInput
from genlfd.report.table import RATIO_METRICS

# BGR colours (images are converted from RGB before drawing). The gripper's two states are drawn
# alike in every picture genlfd makes (report, inspect, workbench): blue open, red closed.
OPEN_COLOUR, CLOSED_COLOUR = (230, 160, 40), (40, 40, 230)
_OPEN, _CLOSED = OPEN_COLOUR, CLOSED_COLOUR
_TRUTH = (200, 200, 200)
_OK, _FAIL = (60, 170, 60), (40, 40, 220)


def _write_png(path: Path, bgr: np.ndarray) -> None:
    import cv2

    ok, data = cv2.imencode(".png", bgr)
    if not ok:  # pragma: no cover
        raise InvalidInput(f"could not encode {path} as PNG")
    atomic_write(path, data.tobytes())


def draw_path(bgr: np.ndarray, camera, path: np.ndarray, thickness: int = 2, colour=None) -> None:
    """Draw a path (T, 5) over an image: open-gripper samples blue, closed red (or one colour)."""
    import cv2

    uv = camera.world_to_pixel(path[:, 1:4])
    pts = np.round(uv).astype(int)
    for i in range(len(pts) - 1):
        c = colour or (_CLOSED if path[i, 4] >= 0.5 else _OPEN)
        cv2.line(bgr, tuple(pts[i]), tuple(pts[i + 1]), c, thickness, cv2.LINE_AA)
    cv2.circle(bgr, tuple(pts[0]), 4, colour or (0, 200, 0), -1, cv2.LINE_AA)
    cv2.drawMarker(bgr, tuple(pts[-1]), colour or (0, 0, 0), cv2.MARKER_TILTED_CROSS, 10, 2)


def draw_frames(bgr: np.ndarray, camera, frames, length: float = 0.05) -> None:
    """Draw each frame at its origin (at its z): an oriented frame with its x axis (red) and y axis
    (green); an orientation-less frame as a yellow ring with a tick at its known angle."""
    import cv2

    for f in frames:
        o = np.array([f.x, f.y, f.z])
        ex = o + length * np.array([np.cos(f.angle), np.sin(f.angle), 0.0])
        ey = o + length * np.array([-np.sin(f.angle), np.cos(f.angle), 0.0])
        uo, ux, uy = np.round(camera.world_to_pixel(np.array([o, ex, ey]))).astype(int)
        lead = getattr(f, "lead", None)
        if lead is not None:  # the keypoint the frame was found at, joined to its anchor
            ul = np.round(camera.world_to_pixel(np.array([[lead[0], lead[1], f.z]]))[0]).astype(int)
            cv2.line(bgr, tuple(ul), tuple(uo), (255, 255, 255), 1, cv2.LINE_AA)
            cv2.circle(bgr, tuple(ul), 3, (255, 255, 255) if getattr(f, "seen", True) else (128, 128, 128), -1)
        if getattr(f, "oriented", True):
            cv2.arrowedLine(bgr, tuple(uo), tuple(ux), (0, 0, 255), 2, cv2.LINE_AA, tipLength=0.25)
            cv2.arrowedLine(bgr, tuple(uo), tuple(uy), (0, 180, 0), 2, cv2.LINE_AA, tipLength=0.25)
        else:
            radius = int(round(np.linalg.norm(ux - uo)))
            cv2.circle(bgr, tuple(uo), radius, (0, 220, 255), 2, cv2.LINE_AA)
            cv2.line(bgr, tuple(uo), tuple(ux), (0, 220, 255), 1, cv2.LINE_AA)
        label = f.name if getattr(f, "seen", True) else f"{f.name} (via group)"
        cv2.putText(bgr, label, tuple(uo + (6, -6)), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1, cv2.LINE_AA)


def _caption(bgr: np.ndarray, text: str, colour=(255, 255, 255)) -> None:
    import cv2

    cv2.rectangle(bgr, (0, 0), (bgr.shape[1], 24), (0, 0, 0), -1)
    cv2.putText(bgr, text, (6, 17), cv2.FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv2.LINE_AA)


def write_sim_report(folder, camera, demos: Sequence[dict], trials: Sequence, summary: dict,
                     train_frames: Optional[Sequence[Sequence]] = None,
                     title: str = "genlfd: simulated pick-and-place") -> Path:
    """Write the report folder and return the path of its ``index.html``.

    Parameters
    ----------
    demos : list of dict with ``image`` (RGB), ``path`` (T, >= 5)
    trials : list of evaluation TrialOutcome (with ``image`` kept)
    summary : dict
        The figures printed by the run (success rates, failures, metrics); also saved as JSON.
    train_frames : list (one per demonstration) of lists of frames, optional
        Frames drawn over each demonstration (the model's frames found in its image:
        :func:`genlfd.sim.frames.training_frames`); each has ``name``, ``x``, ``y``, ``z``,
        ``angle`` and optionally ``oriented``, ``seen``, ``lead``.
    """
    train_frames = [list(f) for f in train_frames] if train_frames is not None else [[] for _ in demos]
    if len(train_frames) != len(demos):
        raise InvalidInput(f"train_frames: expected one list per demonstration ({len(demos)}), got {len(train_frames)}")
    folder = Path(folder)
    (folder / "demos").mkdir(parents=True, exist_ok=True)
    (folder / "tests").mkdir(parents=True, exist_ok=True)
    demo_cells = []
    for i, d in enumerate(demos, 1):
        bgr = np.ascontiguousarray(d["image"][:, :, ::-1])
        draw_path(bgr, camera, d["path"])
        draw_frames(bgr, camera, train_frames[i - 1])
        _caption(bgr, f"demonstration {i}")
        name = f"demos/demo_{i}.png"
        _write_png(folder / name, bgr)
        demo_cells.append((name, f"demonstration {i}"))
    test_cells = []
    for o in trials:
        if o.image is None:
            continue
        bgr = np.ascontiguousarray(o.image[:, :, ::-1])
        if o.path is not None:
            draw_path(bgr, camera, o.path)
        draw_frames(bgr, camera, o.frames)
        verdict = "success" if o.success else f"failed: {o.failure}"
        _caption(bgr, f"test scene {o.scene_index}: {verdict}", _OK if o.success else _FAIL)
        name = f"tests/scene_{o.scene_index}.png"
        _write_png(folder / name, bgr)
        extra = "" if o.success else html.escape(o.detail)
        metrics = ", ".join(f"{k} {v * 1000:.1f} mm" for k, v in o.metrics.items() if k in ("d_start", "d_end", "d_grasp"))
        test_cells.append((name, f"scene {o.scene_index}: {verdict}. {metrics} {extra}"))
    atomic_write(folder / "summary.json", (json.dumps(summary, indent=2, sort_keys=True) + "\n").encode())

    def gallery(cells):
        return "\n".join(
            f'<figure><img src="{html.escape(src)}" width="480"><figcaption>{cap}</figcaption></figure>' for src, cap in cells
        )

    # The page is read by people: every distance in millimetres, labelled, as in the captions and
    # the terminal's tables; summary.json beside it keeps metres (what programs read).
    labels = {"metrics": f"metrics (mm; {', '.join(RATIO_METRICS)}: ratios)", "success_rate": "success_rate (TP-GMM)",
              "fixed_path_success_rate": "fixed_path_success_rate (baseline)"}
    rows = "\n".join(f"<tr><td>{html.escape(labels.get(k, _label(k)))}</td><td>{html.escape(_fmt(v, k))}</td></tr>"
                      for k, v in summary.items())
    olf_html = ""
    page = f"""<!doctype html>
<html><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;margin:1em 2em}} figure{{display:inline-block;margin:6px}}
figcaption{{max-width:480px;font-size:13px}} td{{padding:2px 10px;border-bottom:1px solid #ddd}}</style></head>
<body><h1>{html.escape(title)}</h1>
<p>Paths are drawn through the calibrated overhead camera: blue where the gripper is open, red where it is
closed; green dot = first sample, black cross = last sample. Frames: red arrow = x axis, green = y axis;
a yellow ring marks a frame training found orientation-less (drawn at its learnt anchor; the model uses
world-aligned axes there; the tick shows the keypoint's angle, which still turns the grasp). A frame whose
own keypoint was hidden, found through its redundant group, is labelled "(via group)".</p>
<h2>Summary</h2><table>{rows}</table>
{olf_html}
<h2>Demonstrations</h2>
{gallery(demo_cells)}
<h2>Test scenes (reproduced paths)</h2>
{gallery(test_cells)}
</body></html>
"""
    index = folder / "index.html"
    atomic_write(index, page.encode())
    return index


def _label(key) -> str:
    """A summary key for the page: a metre value (key ending ``_m``) is shown in mm."""
    key = str(key)
    return f"{key[:-2]} (mm)" if key.endswith("_m") else key


def _fmt(v, key="", metres: bool = False) -> str:
    """A summary value for the page. ``metres``: the value is a distance in metres (a key ending
    ``_m``, or a path metric other than a ratio) and is shown in mm."""
    metres = metres or str(key).endswith("_m")
    if isinstance(v, bool) or not isinstance(v, (int, float, dict, list, tuple)):
        return str(v)
    if isinstance(v, dict):
        in_metrics = key == "metrics"
        return ", ".join(f"{_label(k)} {_fmt(x, k, metres or (in_metrics and k not in RATIO_METRICS))}"
                         for k, x in v.items())
    if isinstance(v, (list, tuple)):
        return "(" + ", ".join(_fmt(x, "", metres) for x in v) + ")"
    if metres:
        return f"{v * 1000:.1f} mm"
    return f"{v:.4g}" if isinstance(v, float) else str(v)
