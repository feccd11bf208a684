"""Budgets: every run ends within its wall-clock and solver-step budgets, with a reason that names
the budget and what to change (exit 1); references that are not finite are refused with the time."""

from __future__ import annotations

import pytest

import ltlplan.budget as budget

from .robust_fixtures import QUICK_TEXT, cli, report, write_mission

STIFF = """
system:
  states: [x1, x2]
  inputs: [u]
  f: ["-1e7*x1 + x2", "-x2"]
  g: [["0"], ["1"]]
initial_state: [0.0, 0.0]
trajectories:
  z1: {type: constant, point: [0.0, 1.0]}
regions:
  box: {type: box, bounds: {x1: [-5, 5], x2: [-5, 5]}}
predicates:
  p1: {track: z1, epsilon: 0.05}
  safe: {inside: box}
specification: {cosafe: F p1, safe: G safe}
controller: {name: barrier-actor-critic, params: {Q: 100, rtol: 1.0e-4, atol: 1.0e-6}}
simulation: {stage_time: 30, total_time: 60, hold_time: 1.0, horizon: 50}
"""


def _quick(**replace) -> str:
    text = QUICK_TEXT
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    return text


@pytest.mark.parametrize("case, text, extra", [
    ("stiff plant", STIFF, []),
    ("tiny max_step", _quick(**{"atol: 1.0e-6}": "atol: 1.0e-6, max_step: 1.0e-9}"}), []),
    ("tiny period", _quick(**{"atol: 1.0e-6}": "atol: 1.0e-6, sampling: periodic, period: 1.0e-9}"}), []),
])
@pytest.mark.slow
def test_step_budget_ends_the_run(tmp_path, capsys, case, text, extra):
    m = write_mission(tmp_path, text)
    out = tmp_path / "out"
    code, o, err = cli(capsys, m, "--out", out, "-q", "--no-plots", "--set", "simulation.max_steps=150", *extra)
    assert code == 1, (case, err)
    assert "solver-step budget of 150 steps" in o and "simulation.max_steps" in o, o
    rep = report(out)
    assert rep["complete"] is True and rep["reason"] == "step-budget" and rep["satisfied"] is False


@pytest.mark.slow
def test_wall_time_ends_a_huge_hold(tmp_path, capsys):
    m = write_mission(tmp_path, _quick(**{"hold_time: 1.0": "hold_time: 1.0e9"}))
    out = tmp_path / "out"
    code, o, err = cli(capsys, m, "--out", out, "-q", "--no-plots", "--set", "simulation.wall_time=2",
                       "--set", "simulation.max_steps=null")
    assert code == 1, err
    assert "wall-clock budget of 2 s (simulation.wall_time)" in o and "the hold phase" in o, o
    rep = report(out)
    assert rep["reason"] == "wall-time" and rep["complete"] is True


def test_fast_reference_hits_the_reference_budget(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(budget, "REFERENCE_MAX_STEPS", 300)
    m = write_mission(tmp_path, _quick(**{"z1: {type: constant, point: [1.0, 1.0]}":
                                          "z1: {type: circle, center: [1, 1], radius: 0.5, omega: 1.0e9}"}))
    code, o, err = cli(capsys, m, "--out", tmp_path / "out", "-q", "--no-plots")
    assert code == 2, err
    assert "reference 'z1' needs more than 300 solver steps" in err and "changes too fast" in err
    assert report(tmp_path / "out")["complete"] is False


def test_wall_time_covers_planning(tmp_path, capsys, monkeypatch):
    # a reference that takes long to integrate: the wall-clock budget stops the planner too
    import time

    from ltlplan.systems import dynamics

    real = dynamics.Reference._solve

    def slow(self, t_end):
        time.sleep(0.05)
        budget.check_wall("a slow reference")
        return real(self, t_end)

    monkeypatch.setattr(dynamics.Reference, "_solve", slow)
    m = write_mission(tmp_path, _quick(**{"z1: {type: constant, point: [1.0, 1.0]}":
                                          "z1: {type: circle, center: [1, 1], radius: 0.5, omega: 1}"}))
    code, o, err = cli(capsys, m, "--out", tmp_path / "out", "-q", "--no-plots",
                       "--set", "simulation.wall_time=0.01")
    assert code == 1 and "wall-clock budget of 0.01 s" in o and "a slow reference" in o, (o, err)
    assert report(tmp_path / "out")["reason"] == "wall-time"


def test_nan_reference_is_refused_with_the_time(tmp_path, capsys):
    m = write_mission(tmp_path, _quick(**{"z1: {type: constant, point: [1.0, 1.0]}":
                                          "z1: {type: expression, h: [\"sqrt(2 - t_)\", \"0\"], z0: [1, 1]}"})
                      .replace("t_", "x1"))
    # z1' = sqrt(2 - z1): finite until z1 reaches 2 ... then NaN past it
    code, o, err = cli(capsys, "check", m)
    assert code == 2, err
    assert "reference 'z1' is not finite at t = " in err and "NaN" in err


@pytest.mark.parametrize("setting", ["simulation.wall_time=0", "simulation.wall_time=-1",
                                     "simulation.max_steps=0", "simulation.max_steps=1.5"])
def test_budget_settings_are_checked(tmp_path, capsys, setting):
    from .robust_fixtures import QUICK

    code, o, err = cli(capsys, "check", QUICK, "--set", setting)
    assert code == 2 and setting.split("=")[0] in err
