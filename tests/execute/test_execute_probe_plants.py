"""New plants with default controller settings, end to end (the issues say the defaults are
checked on systems not in them): a 1-state plant with a weak actuator and a tight eps, a
3-state chain of integrators with a velocity bound, Van der Pol tracking a circle then holding a
point.  Each run must be satisfied, hold its goal within eps, and the hold phase (no
exploration: the input is constant between trace rows) must replay in plain x with
``solve_ivp`` onto the trace and inside the mission's safe box."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import make_interp_spline

import ltlplan
from ltlplan.cli import main
from ltlplan.report import read_trace_csv

HERE = Path(__file__).parent / "missions"


def _run(name, tmp_path):
    out = tmp_path / name
    code = main(["run", str(HERE / f"{name}.yaml"), "--out", str(out), "--quiet", "--no-plots"])
    return code, json.loads((out / "report.json").read_text()), read_trace_csv(out / "trace.csv")


def _replay_hold(mission, trace):
    """Max deviation of the hold phase re-simulated with the recorded inputs, and the states.

    Between two events the input is constant (a held input on a constant reference) or, in
    the model-based hold (rule ``"predict"``), the policy at the model's prediction: smooth in
    time.  Either way the quintic spline through the inputs recorded at the solver steps of the
    interval (the event's own row starts the next interval) reproduces it (to ~6e-7 here; a
    cubic one leaves 1.3e-5 on the chain of three integrators)."""
    sys_ = mission.system
    hold = np.asarray(trace["phase"]) == "hold"
    t = np.asarray(trace["t"], float)[hold]
    X = np.stack([np.asarray(trace[f"x_{s}"], float)[hold] for s in sys_.state_names], axis=1)
    U = np.stack([np.asarray(trace[f"u_{u}"], float)[hold] for u in sys_.input_names], axis=1)
    ev = np.asarray(trace["event"], float)[hold] > 0
    starts = sorted(set(np.flatnonzero(ev).tolist()) | {0})
    interval = np.searchsorted(np.asarray(starts), np.arange(len(t)), side="right") - 1
    ends = starts[1:] + [len(t)]
    splines = {}
    for j, (a, b) in enumerate(zip(starts, ends)):
        tt, uu = t[a:b], U[a:b]
        keep = np.r_[True, np.diff(tt) > 0]
        npts = int(keep.sum())
        splines[j] = make_interp_spline(tt[keep], uu[keep], k=5 if npts >= 6 else 3 if npts >= 4 else 1) if npts >= 2 else None
    x, dev, xs = X[0].copy(), 0.0, [X[0]]
    for i in range(len(t) - 1):
        if t[i + 1] <= t[i]:
            continue
        cs = splines[interval[i]]
        sol = solve_ivp(lambda _t, y, u=U[i], cs=cs: sys_.f(y) + sys_.g(y) @ (u if cs is None else cs(_t)),
                        (t[i], t[i + 1]), x, rtol=1e-10, atol=1e-12)
        x = sol.y[:, -1]
        xs.append(x)
        dev = max(dev, float(np.max(np.abs(x - X[i + 1]))))
    return dev, np.array(xs)


@pytest.mark.slow
@pytest.mark.parametrize("name,region", [("probe_first_order", "range"),
                                         ("probe_chain3", "limits"), ("probe_vdp", "box")])
def test_new_plant_with_defaults_is_satisfied_and_holds_its_goal(tmp_path, name, region):
    code, rep, trace = _run(name, tmp_path)
    assert code == 0 and rep["satisfied"] is True, rep["verdict"]
    hold = rep["stages"][-1]
    assert hold["phase"] == "hold" and hold["outcome"] == "held"
    assert hold["final_goal_distance"] <= hold["epsilon"]
    assert rep["totals"]["max_abs_u"] <= rep["input_bound"]
    mission = ltlplan.load_mission(HERE / f"{name}.yaml")
    dev, xs = _replay_hold(mission, trace)
    assert dev < 1e-5
    box = mission.regions[region]
    assert min(float(box.margin(x)) for x in xs) > 0


# the lqr warm start was linearised at X = 0, the centre of the safe box (theta = 0, where
# gravity restores), not at the reference theta = 2 (where it destabilises): the feedback was too
# weak there (closed-loop eigenvalue +0.30) and the policy drifted 0.70 off in a 20 s hold, to
# the face theta = 4 with seeds 3-5.  Fixed: warm_start_at: reference (the default).
@pytest.mark.slow
def test_pendulum_holds_an_angle_past_horizontal(tmp_path):
    code, rep, _ = _run("probe_pendulum", tmp_path)
    assert code == 0 and rep["satisfied"] is True
    hold = rep["stages"][-1]
    assert hold["final_goal_distance"] <= hold["epsilon"]


@pytest.mark.slow
def test_a_target_that_needs_more_than_the_input_bound_says_so_in_the_timeout(tmp_path):
    """The verdict of a stage that cannot be held names the input and the bound (it said only
    "did not reach its goal within 30 s; final distance 0.127")."""
    code, rep, _ = _run("probe_weak", tmp_path)
    assert code == 1 and rep["reason"] == "timeout"
    assert "holding the reference needs u = 0.6, beyond the input bound 0.5" in rep["verdict"]


def test_a_reachable_target_gets_no_input_bound_hint(tmp_path):
    text = (HERE / "probe_weak.yaml").read_text().replace("point: [0.6]", "point: [0.4]").replace(
        "stage_time: 30, total_time: 30", "stage_time: 0.5, total_time: 0.5")
    path = tmp_path / "near.yaml"
    path.write_text(text)
    out = tmp_path / "near"
    assert main(["run", str(path), "--out", str(out), "--quiet", "--no-plots"]) == 1
    rep = json.loads((out / "report.json").read_text())
    assert rep["reason"] == "timeout" and "input bound" not in rep["verdict"]


# free states (identity rows, no bound) in the critic's model at the extrapolation points: they
# were mapped with the barrier formula (bounds -inf/inf, x NaN): the unicycle ended in exit 3
# (pinv(g(NaN))), the double integrator's points were all skipped (rank condition and Bellman RMS
# exactly 0).  Fixed in CriticEngine._model (identity rows pass through).


@pytest.mark.slow
def test_unicycle_with_a_free_heading_runs_without_an_internal_error(tmp_path):
    out = tmp_path / "uni"
    code = main(["run", str(HERE / "probe_unicycle.yaml"), "--out", str(out), "--quiet",
                 "--no-plots"])
    assert code in (0, 1)


@pytest.mark.slow
def test_free_velocity_states_leave_the_extrapolation_points_usable(tmp_path):
    code, rep, _ = _run("probe_di_free", tmp_path)
    diag = rep["stages"][0]["learning_diagnostics"]
    assert diag["rank_condition_min"] > 0 and diag["bellman_rms_final"] > 0


# an input that acts on nothing at a stage's target (a typo in system.g) used to show only as a
# stage that timed out after its whole stage time, with no hint; the runner now warns at the
# start (the PBH test on the linearisation at every constant target)
_ZERO_G = """
name: zero_g
system:
  states: [px, vx]
  inputs: [a]
  f: ["vx", "0"]
  g: [["0"], ["0*px"]]
initial_state: [-1, 0]
trajectories:
  goal: {type: constant, point: [1, 0]}
regions:
  box: {type: box, bounds: {px: [-3, 3], vx: [-2, 2]}}
predicates:
  there: {track: goal, epsilon: 0.2}
  in_box: {inside: box}
specification: {cosafe: "F there", safe: "G in_box"}
simulation: {stage_time: 2, total_time: 4, hold_time: 1}
"""


@pytest.mark.slow
def test_a_target_the_input_cannot_reach_is_warned_about_at_the_start(tmp_path):
    from ltlplan.execute.diagnostics import unreached_modes as _unreached_modes
    from ltlplan.execute.runner import _plan

    path = tmp_path / "zero_g.yaml"
    path.write_text(_ZERO_G)
    out = tmp_path / "zero_g"
    assert main(["run", str(path), "--out", str(out), "--quiet", "--no-plots"]) == 1
    rep = json.loads((out / "report.json").read_text())
    assert rep["reason"] == "timeout"
    warn = [w for w in rep["warnings"] if "cannot stabilise" in w]
    assert len(warn) == 1 and "g(z) = 0" in warn[0] and warn[0].startswith("stage 1 (goal at [1, 0])")
    # the same plant with the input on vx is stabilisable: no warning; nor in missions/
    from ltlplan.mission.loader import load_mission_text

    ok = load_mission_text(_ZERO_G.replace('["0*px"]', '["1"]'))
    assert _unreached_modes(ok, _plan(ok).stages) == []
    for p in sorted((Path(__file__).resolve().parents[2] / "missions").glob("*.yaml")):
        m = ltlplan.load_mission(p)
        assert _unreached_modes(m, _plan(m).stages) == [], p.name
    uni = ltlplan.load_mission(HERE / "probe_unicycle.yaml")   # nonholonomic: rightly flagged
    assert len(_unreached_modes(uni, _plan(uni).stages)) == 2
