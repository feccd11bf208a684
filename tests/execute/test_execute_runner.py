"""ltlplan/execute/runner.py: test missions run end to end through the CLI (real loader, planner,
controller and monitor).

The missions in tests/execute/missions/ are designed to exercise one behaviour each: a replan
because the start already satisfies the predicate planned second, a time-out on an unreachable
second target, and a reference that crosses a forbidden region.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ltlplan.cli import main
from ltlplan.report import read_trace_csv

HERE = Path(__file__).parent / "missions"


def _run(name, tmp_path, *extra):
    out = tmp_path / name
    code = main(["run", str(HERE / f"{name}.yaml"), "--out", str(out), "--quiet", *extra])
    rep = json.loads((out / "report.json").read_text())
    return code, rep, out


def test_replan_when_start_satisfies_second_predicate(tmp_path):
    code, rep, out = _run("replan_start_satisfies_second", tmp_path, "--no-plots")
    assert code == 0 and rep["satisfied"] is True and rep["complete"] is True
    # the first plan went for p1 first; the first letter {p2, safe} took an unplanned edge
    assert rep["plan"]["stages"][0]["goal"] == "p1"
    assert len(rep["replans"]) == 1
    r = rep["replans"][0]
    assert r["t"] == 0.0 and r["from"]["cosafe"] != 0
    assert [s["goal"] for s in r["stages"]] == ["p1"]
    first = rep["automaton_run"][0]
    assert first["kind"] == "initial" and "p2" in first["letter"]
    assert first["cosafe"][1] == r["from"]["cosafe"]
    # only p1 was learned for: one stage, then the hold
    assert [s["phase"] for s in rep["stages"]] == ["stage", "hold"]
    assert rep["stages"][0]["goal"] == "p1"


def test_unreachable_second_target_times_out(tmp_path):
    code, rep, out = _run("unreachable_second_target", tmp_path, "--no-plots")
    assert code == 1
    assert rep["satisfied"] is False and rep["complete"] is True and rep["reason"] == "timeout"
    last = rep["stages"][-1]
    assert last["goal"] == "p2" and last["outcome"] == "timeout"
    assert last["duration"] == pytest.approx(1.5)
    assert last["final_goal_distance"] > last["epsilon"]
    assert last["final_goal_distance"] == pytest.approx(last["final_tracking_error"])  # S = all
    assert "final distance to the goal" in rep["verdict"]
    assert "did not reach its goal within 1.5 s" in rep["verdict"]
    assert rep["stages"][0]["outcome"] == "reached"


@pytest.mark.slow
def test_reference_crossing_avoid_set_is_a_violation(tmp_path):
    code, rep, out = _run("reference_crosses_avoid", tmp_path)
    assert code == 1 and rep["reason"] == "violation"
    v = rep["violation"]
    assert v["automaton"] == "safe" and v["became_true"] == ["obs"]
    # the state where it happened is in the band (closed) and the letter says so
    assert 0.3 <= v["x"][0] <= 0.6
    assert "obs" in v["letter"]
    assert "obs became true" in rep["verdict"]
    # the stage's monitored predicates say which one failed, and when
    mon = rep["stages"][0]["monitored"]
    assert mon["obs"]["held"] is False and mon["obs"]["first_violated_at"] == pytest.approx(v["t"])
    assert mon["inbox"]["held"] is True
    # the trace ends at the violation; the run never left the box (barrier) before
    tr = read_trace_csv(out / "trace.csv")
    assert tr["t"][-1] == pytest.approx(v["t"])
    assert np.all(np.abs(np.c_[tr["x_x1"], tr["x_x2"]]) < 5)
    # before the violation time the state was outside the band at every sample
    inside = (tr["x_x1"] >= 0.3) & (tr["x_x1"] <= 0.6)
    assert not inside[:-1].any() and inside[-1]
    assert (out / "control.png").stat().st_size > 10_000


@pytest.mark.slow
def test_face_of_a_planned_corridor_is_not_reported_as_a_region_violation(tmp_path):
    """A workspace stage's safe set is a corridor the planner made (rows `cell edge i`) plus
    the other rows of the kept regions; reaching a corridor face must not say that the kept
    region (`in_arena`) became false while the state is well inside it."""
    code, rep, out = _run("planner_face", tmp_path, "--no-plots")
    assert code == 1 and rep["satisfied"] is False and rep["reason"] == "stage-face"
    verdict = rep["verdict"]
    assert "cell edge" in verdict and "a bound the planner made" in verdict
    assert "in_arena became false" not in verdict and rep["violation"] is None
    # what the controller applied, against the bound (the drift 2 beats 0.5: the bound is used)
    assert "the largest |u| in this stage was 0.5, input_bound 0.5" in verdict
    assert rep["stages"][0]["outcome"] == "stage-face"
    # the state at the stop is inside the arena: the safe part did hold
    trace = read_trace_csv(out / "trace.csv")
    x_last = np.array([trace["x_px"][-1], trace["x_py"][-1]])
    assert np.all(np.abs(x_last) < 5 - 0.5)


def test_a_hold_from_acceptance_deploys_the_warm_start_with_the_model_based_hold(tmp_path):
    """No stage ran (the first letter accepted F p1): the hold deploys the LQR warm start, not a
    learning run, so the model-based hold applies (one sample where its prediction is certified;
    <= 10 % of the hold's solver steps) and the state stays in the safe set."""
    code, rep, out = _run("accepted_at_start", tmp_path, "--no-plots")
    assert code == 0 and rep["satisfied"] is True
    assert [s["phase"] for s in rep["stages"]] == ["hold"]
    hold = rep["stages"][0]
    assert hold["outcome"] == "held"
    assert hold["events"] <= 0.1 * hold["solver_steps"]
    assert hold["min_safety_margin"] > 0


@pytest.mark.slow
def test_a_chattering_held_input_is_reported_and_a_lower_q_removes_it(tmp_path):
    """Issue 10 on a set outside missions/: the paper's Q = 800 in a hexagon of half-width 2.5
    gives a nearly bang-bang policy whose held input chatters (events on most solver steps);
    the run still satisfies the mission, and the report says why and what to change.  The same
    mission with Q = 10 has no chatter and no warning (and needs far fewer events)."""
    code, rep, out = _run("hexagon_chatter", tmp_path, "--no-plots")
    assert code == 0 and rep["satisfied"] is True
    stage = rep["stages"][1]
    assert stage["events"] >= 0.5 * stage["solver_steps"] and stage["max_abs_u"] >= 0.99 * 3
    warn = [w for w in rep["warnings"] if "the held input chatters" in w]
    assert len(warn) == 1 and warn[0].startswith("stage 2: ") and "lower controller.params.Q" in warn[0]

    text = (HERE / "hexagon_chatter.yaml").read_text().replace("params: {Q: 800}", "params: {Q: 10}")
    low = tmp_path / "hexagon_q10.yaml"
    low.write_text(text)
    assert main(["run", str(low), "--out", str(tmp_path / "q10"), "--quiet", "--no-plots"]) == 0
    rep10 = json.loads((tmp_path / "q10" / "report.json").read_text())
    assert rep10["satisfied"] is True and not [w for w in rep10["warnings"] if "chatters" in w]
    s10 = rep10["stages"][1]
    assert s10["events"] < 0.5 * s10["solver_steps"] and s10["events"] < 0.25 * stage["events"]


@pytest.mark.slow
def test_a_hold_whose_goal_the_policy_cannot_keep_is_certified_on_the_safe_set(tmp_path):
    """The hold after acceptance on a reference the plant cannot follow within eps: the model's
    prediction (the policy's own closed loop) leaves eps, so the goal's tolerance cannot be
    certified; the prediction is certified on the safe set alone (one sample, its tube half the
    safe set's margin), the run says so, and the goal is kept no worse than by the sampled hold
    (hold_predict: false, the peer)."""
    code, rep, out = _run("vdp_circle_hold", tmp_path, "--no-plots")
    assert code == 0 and rep["satisfied"] is True
    hold = rep["stages"][-1]
    assert hold["phase"] == "hold" and hold["outcome"] == "held"
    assert hold["events"] <= 0.1 * hold["solver_steps"] and hold["min_safety_margin"] > 0
    assert any("certified on the safe set alone" in n for n in hold["controller_notes"])

    text = (HERE / "vdp_circle_hold.yaml").read_text().replace(
        "params: {Q: 50, input_bound: 5}", "params: {Q: 50, input_bound: 5, hold_predict: false}")
    peer = tmp_path / "peer.yaml"
    peer.write_text(text)
    assert main(["run", str(peer), "--out", str(tmp_path / "peer"), "--quiet", "--no-plots"]) == 0
    prep = json.loads((tmp_path / "peer" / "report.json").read_text())
    phold = prep["stages"][-1]
    assert phold["events"] > 3 * hold["events"]

    def worst(folder):
        tr = read_trace_csv(folder / "trace.csv")
        seg = np.asarray(tr["phase"]) == "hold"
        x = np.column_stack([tr["x_x1"], tr["x_x2"]])[seg]
        z = np.column_stack([tr["z_x1"], tr["z_x2"]])[seg]
        return float(np.linalg.norm(x - z, axis=1).max())
    assert worst(out) <= worst(tmp_path / "peer") + 1e-9


@pytest.mark.slow
def test_a_model_that_overflows_ends_as_a_diverged_controller_not_an_internal_error(tmp_path):
    code, rep, out = _run("overflowing_drift", tmp_path, "--no-plots")
    assert code == 1 and rep["exit_code"] == 1 and rep["satisfied"] is False
    assert rep["reason"] == "diverged" and rep["stages"][0]["outcome"] == "diverged"
    assert "last finite state" in rep["verdict"]
