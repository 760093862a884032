"""The simulator's side of demonstration folders: what it records, in the shared ``genlfd-demos/1``
format (``genlfd.demos``: task.json with the camera, demo_N.jpg, demo_N.csv ``t,x,y,z,g,yaw``,
demo_N_depth.npy and the task objects' true frames), one demonstration at a time, each written at once.
"""

from __future__ import annotations

import numpy as np

from genlfd.observation import Observation

PATH_COLUMNS = ("t", "x", "y", "z", "g", "yaw")


def open_folder(folder, task, camera, seed: int, append: bool = False):
    """A ``genlfd.demos.DemoFolderWriter`` for a simulated task (``append``: go on with the set
    already there); fails at once if the folder is unusable."""
    from genlfd.demos import DemoFolderWriter

    return DemoFolderWriter(
        folder, task.name, camera, columns=PATH_COLUMNS, image_format="jpg", append=append,
        metadata={"description": task.description,
                  "source": {"generator": "genlfd teach (scripted teacher in the simulated workcell)",
                             "task": task.name, "seed": int(seed), "scenes_tried": 0}},
    )


def add_demonstration(writer, observation: Observation, path: np.ndarray, poses: dict, scene, task) -> int:
    """Write one demonstration: its image, depth, path (with the yaw) and, as known frames, the task
    objects' true poses (top-face centre and yaw; for scoring and ``--frames known``, never read
    by image training). Distractors vary in number between scenes and carry no known frame."""
    frames = {name: (poses[name].x, poses[name].y, scene.object_top_height(name), poses[name].yaw)
              for name in task.objects}
    return writer.add(observation.bgr, path, depth=observation.depth, frames=frames)
