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
