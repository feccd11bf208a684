"""ltlplan/report/summary.py: report.json's content and the terminal's per-stage table."""

from __future__ import annotations

import json

import pytest

from ltlplan.report.summary import HEADER, format_table, report_dict, stage_row, summary_table


def test_format_table_pads_columns_to_the_widest_cell():
    assert format_table(["a", "bb"], [["1", "x"], ["22", "y"]]).splitlines() == [
        "a   bb", "--  --", "1   x", "22  y"]
    assert format_table(["name", "n"], []).splitlines() == ["name  n", "----  -"]
    # no trailing blanks on any line
    assert all(not line.endswith(" ") for line in format_table(["a", "b"], [["long", ""]]).splitlines())


def test_summary_table_has_one_row_per_segment(quick_run):
    lines = summary_table(quick_run).splitlines()
    assert lines[0].split() [:4] == ["#", "edge", "goal", "outcome"]
    assert len(lines) == 2 + len(quick_run.segments) == 4
    stage, hold = (line.split() for line in lines[2:])
    seg = quick_run.segments[0]
    assert stage[:4] == ["1", f"{seg.stage.source}->{seg.stage.target}", "p1", "accepted"]
    assert hold[:4] == ["2", "hold", "-", "held"]
    # events and solver steps are the segment's statistics
    assert stage[6:8] == [str(seg.stats["events"]), str(seg.stats["solver_steps"])]
    # the goal distance with the tolerance in brackets, closer than it
    dist, eps = float(stage[-2]), float(stage[-1].strip("()"))
    assert eps == 0.2 and dist < eps


def test_stage_row_has_a_cell_per_header_column(quick_run):
    for seg in quick_run.segments:
        assert len(stage_row(seg)) == len(HEADER)


def test_report_dict_is_json_and_agrees_with_the_run(quick_run):
    rep = report_dict(quick_run)
    rep = json.loads(json.dumps(rep, allow_nan=False))      # strict JSON: no NaN, no objects
    assert rep["satisfied"] is True and rep["complete"] is True and rep["accepted"] is True
    assert rep["verdict"] == quick_run.verdict and rep["verdict"].startswith("SATISFIED")
    assert rep["violation"] is None
    assert rep["mission"]["name"] == "replan_start_satisfies_second"
    assert rep["mission"]["states"] == ["x1", "x2"] and rep["mission"]["inputs"] == ["u"]
    assert rep["mission"]["cosafe"] == "F p1 & F p2"
    assert [s["phase"] for s in rep["stages"]] == ["stage", "hold"]
    assert rep["stages"][0]["goal"] == "p1" and rep["stages"][0]["outcome"] == "accepted"
    # the start satisfies p2: the executor planned again at t0
    assert len(rep["replans"]) == 1 and rep["replans"][0]["t"] == 0.0
    # totals are the sums and extremes of the segments' statistics
    segs = quick_run.segments
    tot = rep["totals"]
    assert tot["events"] == sum(s.stats["events"] for s in segs)
    assert tot["solver_steps"] == sum(s.stats["solver_steps"] for s in segs)
    assert tot["events_per_step"] == pytest.approx(tot["events"] / tot["solver_steps"])
    assert tot["min_safety_margin"] == min(s.stats["min_safety_margin"] for s in segs)
    assert tot["simulated_time"] == pytest.approx(segs[-1].t_final - segs[0].t0) == pytest.approx(2.5, abs=1e-3)
    assert tot["replans"] == 1
    # the automaton run: a letter at t0, times non-decreasing, ending accepted
    run = rep["automaton_run"]
    assert run[0]["t"] == 0.0 and "p2" in run[0]["letter"]
    assert all(a["t"] <= b["t"] for a, b in zip(run, run[1:]))
    assert rep["settings"]["simulation"]["hold_time"] == 1.0
    assert rep["settings"]["controller"]["params"]["Q"] == 100
