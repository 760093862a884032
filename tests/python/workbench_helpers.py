"""Shared by the workbench tests: where a person would click for a pick-and-place demonstration,
and thesis photos as upload fixtures."""

from __future__ import annotations

from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
THESIS = ROOT.parent / "shared" / "data" / "thesis-tasks" / "cubeinbox3"
# The endpoint tests use a smaller workcell camera than the default 960x720: training still finds
# the cube and the box there (measured: 3 of 3 test scenes succeed). The browser test keeps the
# default, shown scaled down, so its clicks go through the display scale (it costs ~3 s more).
TEST_IMAGE_SIZE = (640, 480)


def teacher_waypoints(bench) -> list[dict]:
    """The four waypoints the scripted teacher uses, as ``{u, v, z, g}`` clicks on the camera image:
    above the cube (open), at it (closed), midway (closed), above the box (open)."""
    from genlfd.sim.tasks import DROP_CLEARANCE, GRASP_HEIGHT, MIDWAY_HEIGHT, PRE_GRASP_CLEARANCE
    from genlfd.sim.workcell import BOX_FLOOR, BOX_HEIGHT, CUBE_SIZE

    cam, poses = bench.workcell.scene.camera, bench.workcell.poses
    cube, box = poses["cube"], poses["box"]
    cube_px = cam.world_to_pixel(np.array([cube.x, cube.y, CUBE_SIZE]))
    box_px = cam.world_to_pixel(np.array([box.x, box.y, BOX_FLOOR]))
    mid_px = cam.world_to_pixel(np.array([(cube.x + box.x) / 2, (cube.y + box.y) / 2, 0.0]))
    return [
        {"u": float(cube_px[0]), "v": float(cube_px[1]), "z": CUBE_SIZE + PRE_GRASP_CLEARANCE, "g": 0},
        {"u": float(cube_px[0]), "v": float(cube_px[1]), "z": GRASP_HEIGHT, "g": 1},
        {"u": float(mid_px[0]), "v": float(mid_px[1]), "z": MIDWAY_HEIGHT, "g": 1},
        {"u": float(box_px[0]), "v": float(box_px[1]), "z": BOX_HEIGHT + DROP_CLEARANCE, "g": 0},
    ]


def thesis_strokes(n_points: int = 14) -> list[tuple[Path, list[list[float]]]]:
    """The thesis task's demonstration photos with each demonstrated path as pixels (what a person
    would trace on the photo), ``n_points`` clicks along it."""
    from genlfd.demos import load_demonstrations

    ds = load_demonstrations(THESIS)
    out = []
    for index, path in zip(ds.indices, ds.paths):
        px = ds.camera.world_to_pixel(np.asarray(path, float)[:, 1:4])
        keep = np.linspace(0, len(px) - 1, n_points).round().astype(int)
        out.append((THESIS / f"demo_{index}.jpg", px[keep].round(1).tolist()))
    return out


THESIS_CAMERA = {"type": "simple", "height_m": 0.383, "view_angle_deg": 60.0}
