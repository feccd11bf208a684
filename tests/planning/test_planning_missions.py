"""The missions shipped in missions/, planned through the loader and the command line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import ltlplan
from ltlplan.cli import main

MISSIONS = Path(__file__).resolve().parents[2] / "missions"


def _plan(name):
    return ltlplan.plan(ltlplan.load_mission(MISSIONS / name))


def test_paper_example_yaml_two_stages():
    p = _plan("paper_example.yaml")
    m = p.mission
    assert len(p.stages) == 2
    s1, s2 = p.stages
    assert (s1.goal, s1.trajectory, s1.avoid) == ("p1", "z1", ("p2",))
    assert (s2.goal, s2.trajectory, s2.avoid) == ("p2", "z2", ())
    box = m.regions[m.predicates["p3"].region]
    for st in p.stages:
        assert st.inside == ("p3",)
        np.testing.assert_array_equal(st.safe_set.A, box.A)
        np.testing.assert_array_equal(st.safe_set.upper, box.upper)
    assert s2.target in p.cosafe.accepting
    assert p.hold_letter == frozenset({"p2", "p3"})


def test_every_shipped_mission_plans():
    files = sorted(MISSIONS.glob("*.yaml"))
    assert files, "no missions shipped"
    for f in files:
        p = ltlplan.plan(ltlplan.load_mission(f))
        assert p.stages, f.name
        assert p.final[0] in p.cosafe.accepting


def test_cli_plan_table_and_json(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", str(MISSIONS / "paper_example.yaml"), "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "stage  source -> target" in text and "4 states" in text
    lines = [ln for ln in text.splitlines() if ln[:2] in ("1 ", "2 ")]
    assert len(lines) == 2 and " p1 " in lines[0] and " z1 " in lines[0] and " p2" in lines[0]
    d = json.loads(out.read_text())
    assert [s["goal"] for s in d["stages"]] == ["p1", "p2"]


def test_cli_no_accepting_path_exit_code(tmp_path, capsys):
    src = (MISSIONS / "paper_example.yaml").read_text()
    assert 'cosafe: "F p2 & (!p2 U p1)"' in src
    bad = tmp_path / "impossible.yaml"
    bad.write_text(src.replace('cosafe: "F p2 & (!p2 U p1)"', 'cosafe: "F (p1 & p2)"'))
    assert main(["plan", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "no accepting path" in err and "allowed letters" in err and "Traceback" not in err
