"""The obstacle-free counterpart of a recorded obstacle set (``genlfd experiment obstacle-beside``):
the same images and scenes, the teacher's paths without the obstacle."""

import json

import numpy as np

from genlfd.demos import load_demonstrations
from genlfd.experiments.obstacle_beside import obstacle_free_copy
from genlfd.sim.tasks import get_task
from genlfd.sim.teacher import record_demonstrations


def test_the_obstacle_free_copy_keeps_images_and_scenes_and_goes_straight(tmp_path):
    task = get_task("obstacle")
    folder, free = tmp_path / "demos", tmp_path / "free"
    recorded = record_demonstrations(task, folder, 3, seed=1)
    obstacle_free_copy(task, folder, free)
    a, b = load_demonstrations(folder).training_set(), load_demonstrations(free).training_set()
    assert json.loads((free / "task.json").read_text()) == json.loads((folder / "task.json").read_text())
    for m, demo in enumerate(recorded):
        assert np.array_equal(a.images[m], b.images[m])
        path = np.asarray(b.paths[m], float)
        pick, place = demo["poses"]["cube"], demo["poses"]["box"]
        # Straight in x-y from the cube to the box (independent of the teacher's code: the line).
        d = np.array([place.x - pick.x, place.y - pick.y])
        off = (path[:, 1:3] - (pick.x, pick.y)) @ np.array([-d[1], d[0]]) / np.linalg.norm(d)
        assert np.abs(off).max() < 1e-9
        assert np.allclose(path[0, 1:3], (pick.x, pick.y))
        assert np.allclose(path[-1, 1:3], (place.x, place.y))
        if task.in_the_way(demo["poses"]):  # the recorded path went round; the copy does not
            assert np.abs(((np.asarray(a.paths[m], float)[:, 1:3] - (pick.x, pick.y)) @ np.array([-d[1], d[0]])
                           / np.linalg.norm(d))).max() > 0.1
