"""The ring experiments and benchmark keep their JSON contracts (tiny runs; the real ones are CLI commands)."""

import argparse
import json

import pytest

from genlfd.experiments import olf_identifier, ring_vs_plain


def test_olf_identifier_contract(capsys):
    out = olf_identifier.run(argparse.Namespace(seeds=1, angle_range=None, thesis_data=None))
    cells = out["cells"]
    assert len(cells) == 2 * 3 * 4 * 2 * 3  # K x M x L x smoothing x criterion
    assert {tuple(sorted(c)) for c in cells} == {("K", "L", "M", "criterion", "f1", "fn", "fp", "smoothing")}
    assert out["min_f1_with_smoothing"] == min(c["f1"] for c in cells if c["smoothing"] and c["criterion"] == "turns")
    assert out["min_f1_likelihood_with_smoothing"] == min(c["f1"] for c in cells
                                                          if c["smoothing"] and c["criterion"] == "likelihood")
    # The turns criterion uses no fit: the same verdicts whatever the smoothing.
    turns = {(c["K"], c["M"], c["L"], c["smoothing"]): c["f1"] for c in cells if c["criterion"] == "turns"}
    assert all(turns[(K, M, L, True)] == f1 for (K, M, L, sm), f1 in turns.items())
    assert out["min_f1_thesis_criteria"] == min(c["f1"] for c in cells if c["smoothing"] and c["criterion"] == "thesis")
    assert all(0.0 <= c["f1"] <= 1.0 for c in cells)
    json.dumps(out, allow_nan=False)
    assert "thesis 4.1" in capsys.readouterr().out


def test_f1_score_by_hand():
    assert olf_identifier.f1_score(3, 1, 1) == 2 * 3 / (2 * 3 + 2)
    assert olf_identifier.f1_score(0, 0, 0) == 1.0


def test_ring_vs_plain_contract(capsys):
    out = ring_vs_plain.run(argparse.Namespace(seeds=1, scenes=3))
    assert set(out["tasks"]) == {"OF-OF", "OF-OLF", "OLF-OLF"}
    for task in out["tasks"].values():
        for method in ("ring", "plain"):
            assert {"reachability_pct", "smoothness", "efficiency", "d_total", "turns", "turns_2mm"} <= set(task[method])
            assert task[method]["turns_2mm"] >= 0.0
            assert 0.0 <= task[method]["reachability_pct"] <= 100.0
            assert 0.0 < task[method]["efficiency"] <= 1.0
    assert out["tasks"]["OF-OF"]["identical"]  # no OLF in OF-OF at seed 0
    assert {"point rule", "point rule, true flags"} <= set(out["tasks"]["OF-OLF"]["alternatives"])
    for variant in ("OF-OLF", "OLF-OLF"):  # issue 9 item 3's goal is judged from the same numbers
        r, p = out["tasks"][variant]["ring"], out["tasks"][variant]["plain"]
        name = f"rings as close as plain with no more sharp turns on {variant}"
        assert out["goals"][name] == (r["d_total"] <= p["d_total"] and r["turns"] <= p["turns"])
    json.dumps(out, allow_nan=False)
    text = capsys.readouterr().out
    assert "thesis" in text and "d_total mm" in text  # tables in millimetres; the JSON keeps metres
    row = next(line for line in text.splitlines() if line.startswith("OF-OF") and " ring " in line)
    assert float(row.split()[-3]) == pytest.approx(out["tasks"]["OF-OF"]["ring"]["d_total"] * 1000, abs=0.051)
