"""Every mission in missions/ runs end to end from the command line and is satisfied.

Same code path as a user's ``ltlplan MISSION.yaml``: the real loader, planner, controller and
monitor, with the controller's solver tolerances relaxed (``--set``) to keep the suite fast.
The checks read the files the run wrote: report.json (satisfied, per-stage statistics) and
trace.csv (the state strictly inside every safety set it was given, ``|u_j| <= lambda``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import ltlplan
import ltlplan.campaign
from ltlplan.cli import main
from ltlplan.report import read_trace_csv

ROOT = Path(__file__).resolve().parents[1]
# campaign files (ltlplan sweep) are not missions: tests/campaign/test_campaign.py checks them
MISSIONS = sorted(p for p in (ROOT / "missions").glob("*.yaml")
                  if not ltlplan.campaign.is_campaign_file(p))
FAST = ["--set", "controller.params.rtol=1e-4", "--set", "controller.params.atol=1e-6"]


def test_there_are_missions():
    assert len(MISSIONS) >= 2
    assert (ROOT / "missions" / "paper_example.yaml") in MISSIONS


@pytest.mark.slow
@pytest.mark.parametrize("path", MISSIONS, ids=[p.stem for p in MISSIONS])
def test_mission_runs_and_is_satisfied(path, tmp_path, capsys):
    out = tmp_path / path.stem
    plots = [] if path.stem == "paper_example" else ["--no-plots"]
    code = main([str(path), "--out", str(out), *FAST, *plots])
    printed = capsys.readouterr().out
    rep = json.loads((out / "report.json").read_text())
    assert code == 0, rep["verdict"]
    assert rep["complete"] is True and rep["satisfied"] is True
    assert rep["verdict"].startswith("SATISFIED") and rep["verdict"] in printed
    assert rep["violation"] is None
    # the automaton run ends in an accepting state of the co-safe automaton
    mission = ltlplan.load_mission(path)
    plan = ltlplan.plan(mission)
    last_q = rep["automaton_run"][-1]["cosafe"][1]
    assert last_q in set(plan.cosafe.accepting)
    # per-stage statistics are there, one row per segment, the last is the hold phase
    stages = rep["stages"]
    if mission.simulation.hold_time > 0:
        assert stages[-1]["phase"] == "hold"
        assert stages[-1]["duration"] == pytest.approx(mission.simulation.hold_time)
    else:
        stages = stages + [stages[-1]]  # (no hold: check the last stage twice below)
    assert all(s["phase"] == "stage" for s in stages[:-1])
    for s in stages:
        assert s["solver_steps"] > 0 and s["events"] >= 1
        assert s["min_safety_margin"] is None or s["min_safety_margin"] > 0
    for s in stages[:-1]:
        assert s["outcome"] in ("reached", "accepted", "unplanned")
    # trace.csv: strictly inside the safety set of each segment, |u| <= lambda everywhere
    tr = read_trace_csv(out / "trace.csv")
    names = list(mission.system.state_names)
    X = np.column_stack([tr[f"x_{n}"] for n in names])
    U = np.column_stack([tr[f"u_{n}"] for n in mission.system.input_names])
    assert np.all(np.isfinite(X)) and np.all(np.isfinite(U))
    lam = rep["input_bound"]
    if lam is not None:
        assert np.max(np.abs(U)) <= lam
    # each segment's safety set, rebuilt by the planner's stages (the hold keeps the last one)
    seg_sets = {}
    stage_by_goal = {}
    for st in plan.stages:
        stage_by_goal.setdefault(st.goal, st)
    for s in stages:
        goal = s.get("goal") or stages[-2].get("goal")
        st = stage_by_goal.get(goal)
        if plan.workspace is not None and not rep["replans"]:  # one stage per move: by index
            st = plan.stages[s["index"] - 1]
        if st is not None and st.safe_set is not None:
            seg_sets[s["segment"]] = st.safe_set
    assert seg_sets, "no safety set to check"
    for seg, P in seg_sets.items():
        rows = tr["stage"] == seg
        assert np.all(P.margin(X[rows]) > 0), f"segment {seg} left its safety set"
    # the planned stages' goals were reached in order
    assert [s["goal"] for s in stages[:-1]] == [s.goal for s in plan.stages] or rep["replans"]
    if path.stem == "paper_example":
        for f in ("states.png", "tracking_error.png", "control.png", "critic.png", "automaton.png",
                  "automaton.hoa", "automaton.dot", "safe_automaton.hoa", "plan.json"):
            assert (out / f).stat().st_size > 0, f
