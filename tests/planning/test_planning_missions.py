"""The missions shipped in missions/, planned through the loader and the command line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import ltlplan
from ltlplan.cli import main
from ltlplan.planning.weights import STAGE_COST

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
    # x0 -> the circle of radius 0.5, then the circle -> z2 (a point), each minus eps = 0.6
    x0, z2 = m.initial_state, m.trajectories["z2"].sample(0.0)
    assert s1.weight == pytest.approx(STAGE_COST + np.linalg.norm(x0) - 0.5 - 0.6, abs=5e-3)
    assert s2.weight == pytest.approx(STAGE_COST + np.linalg.norm(z2) - 0.5 - 0.6, abs=5e-3)


def test_search_and_rescue_yaml():
    p = _plan("search_and_rescue.yaml")
    m = p.mission
    assert [s.goal for s in p.stages] == ["search", "charge", "base"]
    assert [s.trajectory for s in p.stages] == ["orbit", "station", "home"]
    for st in p.stages:
        assert st.inside == ("inside_arena",) and st.avoid == ()
        assert st.safe_set.is_full_rank
    # independent distances: x0 -> orbit (radius 3), orbit -> station, station -> home
    x0 = m.initial_state[:2]
    station = m.trajectories["station"].sample(0.0)[:2]
    home = m.trajectories["home"].sample(0.0)[:2]
    eps = {n: m.predicates[n].epsilon for n in ("search", "charge", "base")}
    expected = [np.linalg.norm(x0) - 3 - eps["search"],
                np.linalg.norm(station) - 3 - eps["charge"],
                np.linalg.norm(station - home) - eps["base"]]
    for st, d in zip(p.stages, expected):
        assert st.weight == pytest.approx(STAGE_COST + d, abs=5e-3)
    # after the search, replanning gives the remaining two stages
    s2 = p.stages[1]
    rest = ltlplan.plan(m, start=(s2.source, s2.safe_source),
                        x0=m.trajectories["orbit"].sample(20.0), t0=20.0)
    assert [s.goal for s in rest.stages] == ["charge", "base"]


def test_regulation_yaml():
    p = _plan("regulation.yaml")
    m = p.mission
    assert [s.goal for s in p.stages] == ["at_first", "at_second"]
    assert [s.trajectory for s in p.stages] == ["first", "second"]
    first = m.trajectories["first"].sample(0.0)
    second = m.trajectories["second"].sample(0.0)
    assert p.stages[0].weight == pytest.approx(
        STAGE_COST + np.linalg.norm(m.initial_state - first) - 0.2, abs=1e-9)
    assert p.stages[1].weight == pytest.approx(
        STAGE_COST + np.linalg.norm(first - second) - 0.2, abs=1e-9)
    assert p.hold_letter == frozenset({"at_second", "safe_box"})


@pytest.mark.slow
def test_every_shipped_mission_plans():
    files = sorted(MISSIONS.glob("*.yaml"))
    assert files, "no missions shipped"
    for f in files:
        p = ltlplan.plan(ltlplan.load_mission(f))
        assert p.stages, f.name
        assert p.final[0] in p.cosafe.accepting
        d = json.loads(p.to_json())
        assert len(d["stages"]) == len(p.stages) and d["mission"] == p.mission.name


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


def test_cli_json_on_stdout_and_warnings(tmp_path, capsys):
    assert main(["plan", str(MISSIONS / "regulation.yaml"), "--json", "-"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert [s["goal"] for s in d["stages"]] == ["at_first", "at_second"]
    src = (MISSIONS / "paper_example.yaml").read_text()
    withx = tmp_path / "with_x.yaml"
    withx.write_text(src.replace('safe: "G p3"', 'safe: "G p3 & G(p1 -> X !p2)"'))
    assert main(["plan", str(withx)]) == 0
    out = capsys.readouterr().out
    assert "warning: formula uses X" in out and "3 states, bad prefixes" in out
