"""``genlfd inspect DIR -o OUT``: look at the frames found in a demonstration folder.

Writes one PNG per demonstration into OUT: the image with its candidate frames coloured by
redundant-frame group (the largest group, the table, in grey), the lead frames with their
orientation, the hand box, and the demonstrated path drawn over it (world -> pixel through the
camera). Training demonstrations show the frames found across them; the others show where the
localiser finds the leads in their image. Prints a short summary.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from genlfd._arguments import description
from genlfd._atomic import atomic_write
from genlfd.report.table import format_table


def register(subparsers) -> None:
    parser = subparsers.add_parser("inspect", help="draw the frames, groups, hand and paths of a demonstration folder",
                                   description=description(__doc__))
    parser.add_argument("folder", type=Path, help="demonstration folder (task.json + images + paths)")
    parser.add_argument("-o", "--output", type=Path, required=True, help="folder for the PNGs (created)")
    parser.add_argument("--detector", default="sift", choices=("sift", "orb", "akaze"))
    parser.add_argument("--rule", default="tolerance", choices=("tolerance", "thesis"))
    parser.set_defaults(func=main)


def _palette(n: int) -> list[tuple[int, int, int]]:
    import cv2

    hsv = np.zeros((1, max(n, 1), 3), np.uint8)
    hsv[0, :, 0] = (np.arange(max(n, 1)) * 180 * 0.618034) % 180  # golden-ratio hues stay apart
    hsv[0, :, 1] = 230
    hsv[0, :, 2] = 255
    return [tuple(int(c) for c in px) for px in cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)[0]]


def _write_png(path: Path, image: np.ndarray) -> None:
    import cv2

    ok, buf = cv2.imencode(".png", image)
    if not ok:  # pragma: no cover - OpenCV always encodes uint8 BGR
        raise RuntimeError(f"could not encode {path}")
    atomic_write(path, buf.tobytes())


def _draw_path(img, camera, path, columns):
    import cv2

    from genlfd.report.sim_report import CLOSED_COLOUR, OPEN_COLOUR

    ix, iy = columns.index("x"), columns.index("y")
    xyz = np.column_stack([path[:, ix], path[:, iy], np.full(len(path), camera.plane_z)])
    px = np.asarray(camera.world_to_pixel(xyz))
    pts = np.rint(px).astype(np.int32)
    closed = path[:, columns.index("g")] >= 0.5 if "g" in columns else np.zeros(len(path), bool)
    for k in range(len(pts) - 1):
        colour = CLOSED_COLOUR if closed[k] else OPEN_COLOUR  # as the report draws it: blue open, red closed
        cv2.line(img, tuple(pts[k]), tuple(pts[k + 1]), colour, 2, cv2.LINE_AA)
    for thickness, colour in ((4, (0, 0, 0)), (2, (255, 255, 255))):
        cv2.circle(img, tuple(pts[0]), 8, colour, thickness, cv2.LINE_AA)
        cv2.drawMarker(img, tuple(pts[-1]), colour, cv2.MARKER_TILTED_CROSS, 18, thickness, cv2.LINE_AA)


def _draw_lead(img, px, angle_deg, colour, label):
    import cv2

    p = tuple(int(round(v)) for v in px)
    a = math.radians(angle_deg)
    q = (int(round(px[0] + 28 * math.cos(a))), int(round(px[1] + 28 * math.sin(a))))
    cv2.circle(img, p, 9, (0, 0, 0), 4, cv2.LINE_AA)
    cv2.circle(img, p, 9, colour, 2, cv2.LINE_AA)
    cv2.arrowedLine(img, p, q, (0, 0, 0), 4, cv2.LINE_AA, tipLength=0.3)
    cv2.arrowedLine(img, p, q, colour, 2, cv2.LINE_AA, tipLength=0.3)
    cv2.putText(img, label, (p[0] + 11, p[1] - 11), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 0, 0), 4, cv2.LINE_AA)
    cv2.putText(img, label, (p[0] + 11, p[1] - 11), cv2.FONT_HERSHEY_SIMPLEX, 0.55, colour, 1, cv2.LINE_AA)


def _draw_hand(img, detector):
    import cv2

    found = detector.detect(img) if detector is not None else []
    if found:
        x, y, w, h = (int(round(v)) for v in found[0].box)
        cv2.rectangle(img, (x, y), (x + w, y + h), (255, 0, 255), 2)
        cv2.putText(img, f"hand {found[0].confidence:.2f}", (x + 4, y + 18), cv2.FONT_HERSHEY_SIMPLEX, 0.55,
                    (255, 0, 255), 1, cv2.LINE_AA)
    return bool(found)


def _title(img, text, colour=(255, 255, 255)):
    import cv2

    cv2.rectangle(img, (0, 0), (img.shape[1], 26), (0, 0, 0), -1)
    cv2.putText(img, text, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.55, colour, 1, cv2.LINE_AA)


def inspect_folder(folder: Path, output: Path, detector: str = "sift", rule: str = "tolerance") -> dict:
    """Draw every demonstration of ``folder`` into ``output``; return the summary numbers."""
    import cv2

    from genlfd.demos import load_demonstrations
    from genlfd.errors import FrameNotFound
    from genlfd.frames_from_images import CandidateFrames, Localiser, check_consistency

    ds = load_demonstrations(folder)
    output.mkdir(parents=True, exist_ok=True)
    training = ds.training_set()
    frames = CandidateFrames.from_images(training.images, training.camera, detector)
    groups = frames.group(rule)
    table = int(np.argmax(groups.sizes))
    colours = _palette(groups.n_groups)
    colours[table] = (70, 70, 70)
    report = check_consistency(ds, detector=detector) if len(ds) >= 3 else None
    try:
        from genlfd.hands import SkinHandDetector

        hands = SkinHandDetector.for_camera(ds.camera)
    except ImportError:  # a build without genlfd::vision has no hand detector
        hands = None
    # One localiser per object, so that one object not found does not hide the others.
    localisers = {g: Localiser(groups, [g]) for g in range(groups.n_groups) if g != table}
    written, hand_count, rows = [], 0, []
    for pos, index in enumerate(ds.indices):
        img = ds.images[pos].copy()
        flagged = report is not None and index in report.flagged
        if index in training.indices:
            m = training.indices.index(index)
            for f in range(frames.n_frames):
                g = groups.group_of[f]
                if g < 0:
                    continue
                p = tuple(int(round(v)) for v in frames.pixels[m, f])
                cv2.circle(img, p, 2 if g == table else 3, colours[g], -1, cv2.LINE_AA)
            for g, lead in enumerate(groups.leads):
                if g != table:
                    _draw_lead(img, frames.pixels[m, lead], frames.keypoint_angles_deg[m, lead], colours[g], f"g{g}")
            note = "training"
        else:
            seen, inferred, missing = [], [], []
            kps = None
            for g, localiser in localisers.items():
                kps = localiser.detect(img) if kps is None else kps
                try:
                    loc = localiser.localise(img, keypoints=kps)
                except FrameNotFound:
                    missing.append(f"g{g}")
                    continue
                for s in loc.scene_keypoints[0]:
                    cv2.circle(img, tuple(int(round(v)) for v in kps.pixels[s]), 3, colours[g], -1, cv2.LINE_AA)
                angle = float(ds.camera.yaw_to_keypoint_angle(loc.pixels[0], loc.poses[0, 2]))
                _draw_lead(img, loc.pixels[0], angle, colours[g], f"g{g}" + ("" if loc.seen[0] else " (inferred)"))
                (seen if loc.seen[0] else inferred).append(f"g{g}")
            note = "localised: seen " + (",".join(seen) or "-") + " inferred " + (",".join(inferred) or "-")
            if missing:
                note += " not found " + ",".join(missing)
        hand = _draw_hand(img, hands)
        hand_count += hand
        _draw_path(img, ds.camera, ds.paths[pos], ds.columns)
        _title(img, f"{ds.name} demo {index} ({note})" + ("  FLAGGED: image does not match path" if flagged else ""),
               (80, 80, 255) if flagged else (255, 255, 255))
        path = output / f"demo_{index}.png"
        _write_png(path, img)
        written.append(str(path))
        rows.append((index, note, "yes" if hand else "no", "FLAGGED" if flagged else "ok"))
    sizes = groups.sizes
    summary = {
        "task": ds.name, "frames": frames.n_frames, "groups": groups.n_groups,
        "object_groups": [int(g) for g in range(groups.n_groups) if g != table],
        "group_sizes": sizes.tolist(), "leads": groups.leads.tolist(), "table_group": table,
        "matches_per_image": frames.matches_per_image, "hands": hand_count,
        "flagged": [] if report is None else report.flagged, "written": written,
    }
    print(f"{ds.name}: {frames.n_frames} candidate frames in {frames.n_images} training images "
          f"(matches per image {frames.matches_per_image}); {groups.n_groups} groups ({rule} rule), "
          f"sizes {sizes.tolist()}, leads {groups.leads.tolist()} (group {table} = table)")
    print(format_table(["demo", "frames", "hand", "image/path"], rows))
    if report is not None:
        for index, why in report.reasons.items():
            print(f"demo {index} flagged (consistency check on the frames of all {len(ds)} images): {why}")
    print(f"wrote {len(written)} PNGs to {output}")
    return summary


def main(args: argparse.Namespace) -> int:
    from genlfd._arguments import output_folder

    inspect_folder(args.folder, output_folder(args.output), args.detector, args.rule)
    return 0
