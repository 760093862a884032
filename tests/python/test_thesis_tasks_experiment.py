"""``genlfd experiment thesis-tasks``: its JSON contract on one real task, with the thesis's figure."""

from __future__ import annotations

import json

import pytest

from pathlib import Path

from genlfd.cli import main

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "thesis-tasks"


@pytest.mark.skipif(not (DATA / "handover").is_dir(), reason="../shared/data not present")
def test_thesis_tasks_prints_a_table_and_the_json_the_issue_names(capsys):
    assert main(["experiment", "thesis-tasks", "--data", str(DATA), "--tasks", "handover", "--no-loo", "--json"]) == 0
    out = capsys.readouterr().out
    data = json.loads(out.strip().splitlines()[-1])
    entry = data["tasks"]["handover"]
    assert entry["thesis_d_total"] == 0.0097
    assert 0 < entry["demo6"]["d_total"] < 0.1 and "hand" in entry["demo6"]["frames"]
    assert "thesis d_total" in out and "handover" in out
    # the table in millimetres, as every table (the JSON keeps metres): the thesis's 0.0097 m is 9.7
    row = next(line for line in out.splitlines() if line.startswith("handover "))
    assert "in millimetres" in out and "9.7" in row.split()


@pytest.mark.skipif(not (DATA / "obstacleavoid").is_dir(), reason="../shared/data not present")
def test_obstacle_outlines_fit_their_images_and_no_demonstration_crosses_its_own():
    """The committed outlines against the data they were marked on: each demonstration's path,
    drawn through the task's camera, goes round the obstacle (the teacher did), while the straight
    line from its start to its end would cross it in at least one image (the obstacle was in the way)."""
    import numpy as np

    from genlfd.demos import load_demonstrations
    from genlfd.experiments.thesis_tasks import _clearance, _outlines

    outlines = _outlines("obstacleavoid")
    ds = load_demonstrations(DATA / "obstacleavoid")
    assert sorted(outlines) == [f"demo_{i}.jpg" for i in ds.indices]
    straight_crosses = 0
    for pos, index in enumerate(ds.indices):
        path = np.asarray(ds.paths[pos], float)[:, [list(ds.columns).index("x"), list(ds.columns).index("y")]]
        assert _clearance(path, ds.camera, outlines[f"demo_{index}.jpg"]) > 0.0, index
        line = np.linspace(path[0], path[-1], 200)
        straight_crosses += _clearance(line, ds.camera, outlines[f"demo_{index}.jpg"]) <= 0.0
    assert straight_crosses >= 1


@pytest.mark.skipif(not (DATA / "cubeinbox3OFOF").is_dir(), reason="../shared/data not present")
def test_cubeinbox3OFOF_finds_the_tray_in_demonstration_6_through_its_floor(tmp_path):
    """With default settings the tray was two groups (rim, floor: parallax) and the rim's, chosen,
    is not matched in demonstration 6, so validation stopped with FrameNotFound. Now the tray is
    one group with members at two heights: demonstration 6 is found, and a saved model keeps the
    heights and finds it identically."""
    import shutil

    import numpy as np

    from genlfd.demos import load_demonstrations
    from genlfd.pipeline import reproduce, train
    from genlfd.task_model import TaskModel

    folder = tmp_path / "cubeinbox3OFOF"
    shutil.copytree(DATA / "cubeinbox3OFOF", folder)
    tm, summary = train(folder)
    # The teacher moved at constant speed and left the cube after 48-78 of 200 samples: the
    # held-out demonstrations ask for the path re-timed at constant speed (genlfd::Timing).
    assert summary["choices"]["timing"]["value"] == tm.timing == "constant-speed"
    groups = tm.image.groups
    tray = [s.group for s in tm.frames if s.kind == "group" and np.ptp(groups.heights_m[groups.members[s.group]]) > 0.015]
    assert tray, "a relevant frame is the tray, with members at two heights"
    ds = load_demonstrations(folder)
    image = ds.images[ds.position_of(6)]
    path, found = reproduce(tm, image=image)
    tm.save(tmp_path / "m.model")
    loaded = TaskModel.load(tmp_path / "m.model")
    np.testing.assert_array_equal(loaded.image.groups.heights_m, groups.heights_m)
    assert loaded.timing == "constant-speed"
    again, found_again = reproduce(loaded, image=image)
    np.testing.assert_array_equal(again, path)
    np.testing.assert_array_equal(found_again.poses, found.poses)
    truth = np.asarray(ds.paths[ds.position_of(6)], float)[:, [ds.columns.index("x"), ds.columns.index("y")]]
    # d_total at equal t against the demonstration, at most the thesis's 12.4 mm (Table 3.3): a
    # tray found in the wrong place would put the path's end centimetres off; as regressed
    # (before the timing was chosen) it was 12.8 mm
    assert np.mean(np.linalg.norm(path[:, 1:3] - truth, axis=1)) <= 0.0124
