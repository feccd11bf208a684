"""The executor's monitoring rules, with a fake planner and controller (exact, fast)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ltlplan.execute as ex
from ltlplan.errors import MissionError
from ltlplan.execute import MissionInterrupted, run
from ltlplan.report import read_trace_csv

from execute_fixtures import dfa_always_not, dfa_paper, dfa_visit_both, make_mission


def order_p1_then_p2(q):
    return {0: [(0, 1, "p1"), (1, 3, "p2")], 1: [(1, 3, "p2")], 2: [(2, 3, "p1")]}[q]


@pytest.mark.slow
def test_two_stages_satisfied(fake_env, tmp_path):
    m = make_mission([(1.0, 0.0), (1.0, 1.0)])
    fake_env.use(m, dfa_visit_both(), None, order_p1_then_p2)
    seen = []
    res = run(m, out_dir=tmp_path, progress=seen.append)
    assert res.satisfied and res.complete and res.exit_code == 0
    done = [p for p in seen if p.phase == "done"]
    assert [p.segment_phase for p in done] == ["stage", "stage", "hold"]
    assert [p.events for p in done] == [s.stats["events"] for s in res.segments]
    assert all(p.phase in ("stage", "hold", "done") for p in seen)
    assert [s.phase for s in res.segments] == ["stage", "stage", "hold"]
    assert [s.outcome for s in res.segments] == ["reached", "accepted", "held"]
    kinds = [s.kind for s in res.steps]
    assert kinds[0] == "initial" and "planned" in kinds and "accept" in kinds
    assert not res.replans
    # the first stage stopped when p1 became true: ||x - z1|| <= eps at its end
    s1 = res.segments[0]
    assert np.linalg.norm(s1.x[-1] - [1.0, 0.0]) <= 0.2 + 1e-12
    assert np.linalg.norm(s1.x[-2] - [1.0, 0.0]) > 0.2
    # continuity: the next segment starts where the previous ended
    for a, b in zip(res.segments, res.segments[1:]):
        assert b.t0 == a.t_final and np.array_equal(b.x[0], a.x[-1])
    # warm start passed to the second stage (same dimensions)
    learners = [c for c in fake_env.controllers if c.learn_calls]
    assert learners[0].learn_calls == [None]
    wc, wa = learners[1].learn_calls[0]
    assert np.array_equal(wc, res.segments[0].result.critic_weights)
    rep = json.loads((tmp_path / "report.json").read_text())
    assert rep["complete"] is True and rep["satisfied"] is True
    assert rep["verdict"].startswith("SATISFIED")
    assert len(rep["stages"]) == 3 and rep["stages"][0]["events"] > 0
    tr = read_trace_csv(tmp_path / "trace.csv")
    assert set(np.unique(tr["stage"])) == {1, 2, 3}
    assert tr["cosafe_state"][0] == "0" and tr["cosafe_state"][-1] == "3"
    assert tr["event"].sum() > 0
    for f in ("plan.json", "automaton.hoa", "automaton.dot", "states.png", "tracking_error.png",
              "control.png", "critic.png", "automaton.png"):
        assert (tmp_path / f).exists(), f
    assert not list(tmp_path.glob("*.tmp")) and not list(tmp_path.glob(".*tmp"))


def test_second_target_reached_first_replans(fake_env):
    # z2 lies on the straight way to z1: p2 becomes true first, an unplanned edge 0 -> 2
    m = make_mission([(2.0, 0.0), (1.0, 0.0)])
    planner = fake_env.use(m, dfa_visit_both(), None, order_p1_then_p2)
    res = run(m)
    assert res.satisfied
    assert len(res.replans) == 1
    r = res.replans[0]
    assert r.cosafe_state == 2 and r.expected == 1
    assert planner.calls[1]["start"] == (2, None)
    assert planner.calls[1]["t0"] == pytest.approx(r.t)
    assert np.allclose(planner.calls[1]["x0"], r.x)
    assert [s.outcome for s in res.segments] == ["unplanned", "accepted", "held"]
    assert any(s.kind == "unplanned" for s in res.steps)


def test_initial_letter_replans(fake_env):
    # the start already satisfies p2 (planned second): the first letter moves the automaton
    m = make_mission([(1.0, 0.0), (0.0, 0.0)])
    fake_env.use(m, dfa_visit_both(), None, order_p1_then_p2)
    res = run(m)
    assert res.satisfied
    assert res.steps[0].kind == "initial" and res.steps[0].cosafe == (0, 2)
    assert len(res.replans) == 1 and "initial letter" in res.replans[0].reason
    assert res.segments[0].stage.goal == "p1"


@pytest.mark.slow
def test_cosafe_rejecting_sink_is_a_violation(fake_env, tmp_path):
    # !p2 U p1: z2 lies on the way to z1, so p2 becomes true first
    m = make_mission([(2.0, 0.0), (1.0, 0.0)], cosafe_text="F p2 & (!p2 U p1)")
    fake_env.use(m, dfa_paper(), None, lambda q: {0: [(0, 1, "p1"), (1, 2, "p2")], 1: [(1, 2, "p2")]}[q])
    res = run(m, out_dir=tmp_path)
    assert not res.satisfied and res.exit_code == 1 and res.reason == "violation"
    v = res.violation
    assert v.automaton == "cosafe" and v.became_true == ("p2",) and v.target == 3
    assert np.linalg.norm(np.array(v.x) - [1.0, 0.0]) <= 0.2 + 1e-12
    rep = json.loads((tmp_path / "report.json").read_text())
    assert rep["violation"]["became_true"] == ["p2"] and rep["satisfied"] is False
    assert "p2 became true" in rep["verdict"]


def test_safe_violation_of_avoid_region(fake_env):
    m = make_mission([(2.0, 0.0), (2.0, 2.0)], avoid_box=([0.9, -0.5], [1.1, 0.5]),
                     safe_text="G !obs")
    fake_env.use(m, dfa_visit_both(), dfa_always_not("obs"), order_p1_then_p2)
    res = run(m)
    assert res.reason == "violation" and res.violation.automaton == "safe"
    assert res.violation.became_true == ("obs",)
    assert 0.9 <= res.violation.x[0] <= 1.1
    assert res.exit_code == 1


def test_timeout(fake_env):
    m = make_mission([(1.0, 0.0), (4.0, 4.0)], stage_time=2.0)
    fake_env.use(m, dfa_visit_both(), None, order_p1_then_p2)
    res = run(m)
    assert res.reason == "timeout" and not res.satisfied
    assert res.segments[-1].outcome == "timeout"
    assert res.segments[-1].t_final - res.segments[-1].t0 == pytest.approx(2.0, abs=0.011)
    assert "did not reach" in res.verdict


def test_total_time_limits_the_stage(fake_env):
    m = make_mission([(1.0, 0.0), (4.0, 4.0)], stage_time=20.0, total_time=3.0)
    fake_env.use(m, dfa_visit_both(), None, order_p1_then_p2)
    res = run(m)
    assert res.reason == "timeout"
    assert res.segments[-1].t_final == pytest.approx(3.0, abs=0.011)
    assert "total time" in res.verdict


def test_interrupt_leaves_consistent_folder(fake_env, tmp_path):
    m = make_mission([(1.0, 0.0), (4.0, 4.0)])
    fake_env.use(m, dfa_visit_both(), None, order_p1_then_p2)
    fake_env.interrupt_at = 1.5
    with pytest.raises(MissionInterrupted) as info:
        run(m, out_dir=tmp_path)
    res = info.value.result
    assert not res.complete and res.exit_code == 130
    rep = json.loads((tmp_path / "report.json").read_text())
    assert rep["complete"] is False and rep["reason"] == "interrupted"
    tr = read_trace_csv(tmp_path / "trace.csv")
    assert tr["t"].max() >= 1.4  # the monitor's samples of the cut stage were kept
    assert np.isnan(tr["u_u1"][-1])


def test_overrides_and_unknown_key():
    m = make_mission([(1.0, 0.0)])
    m2 = ex.apply_overrides(m, {"simulation.stage_time": 3, "controller.params.gain": 5.0}, seed=7)
    assert m2.simulation.stage_time == 3 and m2.simulation.seed == 7
    assert m2.controller.params["gain"] == 5.0 and m.controller.params["gain"] == 2.0
    with pytest.raises(MissionError):
        ex.apply_overrides(m, {"simulation.nope": 1})
