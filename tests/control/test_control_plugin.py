"""A third-party controller returns LearningResult(t, x, u) and nothing else, and runs a mission."""

from __future__ import annotations

import numpy as np
import pytest

from ltlplan.control import base
from ltlplan.control.base import LearningResult
from ltlplan.errors import ControllerError

@pytest.fixture
def plugin_mission(two_targets_mission):
    """Visit a then b in the arena with the plugin controller below."""
    return two_targets_mission("plugin", '{cosafe: "F (pa & F pb)", safe: "G inside"}', """\
        controller: {name: test-minimal-pd, params: {gain: 4.0}}
        simulation: {stage_time: 8, total_time: 30, hold_time: 0.5}
        """)


class MinimalPD:
    """u = -k (p - p_ref) - 2 sqrt(k) (v - v_ref), Euler steps; returns only t, x, u."""

    def __init__(self, *, gain: float = 4.0) -> None:
        self.gain = gain

    def check_params(self) -> None:
        if not self.gain > 0:
            raise ControllerError(f"gain must be positive, not {self.gain}")

    def learn(self, problem, x0, duration, t0=0.0, *, monitor=None, initial_weights=None):
        return self.run(problem, x0, duration, t0, monitor=monitor)

    def run(self, problem, x0, duration, t0=0.0, *, monitor=None):
        dt, k = 0.01, self.gain
        x, t = np.array(x0, float), t0
        ts, xs, us = [t], [x.copy()], []
        while t < t0 + duration - 1e-12:
            z = problem.reference.sample(t)
            u = -k * (x[:2] - z[:2]) - 2 * np.sqrt(k) * (x[2:] - z[2:])
            us.append(u)
            x = x + dt * problem.system.xdot(x, u)
            t += dt
            ts.append(t)
            xs.append(x.copy())
            if monitor is not None and monitor(t, x):
                break
        us.append(us[-1])
        return LearningResult(np.array(ts), np.array(xs), np.array(us))


@pytest.fixture
def plugin(monkeypatch):
    monkeypatch.setitem(base._REGISTRY, "test-minimal-pd", MinimalPD)
    MinimalPD.registered_name = "test-minimal-pd"
    return MinimalPD


def test_only_t_x_u_are_required():
    t = np.linspace(0, 2, 21)
    r = LearningResult(t, np.c_[t, t ** 2], np.ones((21, 1)))
    assert (r.t_final, r.n_steps, r.n_events, r.stop_reason) == (2.0, 20, 0, "duration")
    assert r.x_final.tolist() == [2.0, 4.0] and r.max_abs_u == 1.0
    assert r.u_hat is r.u and r.z is None and r.critic_history is None and r.weights is None
    assert r.min_inter_event_time is None and r.cost is None
    r2 = LearningResult(t, np.c_[t, t], np.zeros((21, 1)), z=np.zeros((21, 2)),
                        event_times=[0.0, 0.5, 2.0])
    assert r2.n_events == 3 and r2.min_inter_event_time == 0.5
    assert r2.mean_inter_event_time == 1.0
    np.testing.assert_allclose(r2.tracking_error, np.sqrt(2) * t)
    assert len(repr(r2)) < 200


@pytest.mark.parametrize("kw, what", [
    (dict(t=[], x=np.zeros((0, 2)), u=np.zeros((0, 1))), "no samples"),
    (dict(t=[0, 1], x=np.zeros((3, 2)), u=np.zeros((2, 1))), "x must have one row per sample"),
    (dict(t=[0, 1], x=np.zeros((2, 2)), u=np.zeros((3, 1))), "u must have one row per sample"),
    (dict(t=[1, 0], x=np.zeros((2, 2)), u=np.zeros((2, 1))), "non-decreasing"),
    (dict(t=[0, 1], x=np.zeros((2, 2)), u=np.zeros((2, 1)), z=np.zeros((2, 3))), "shape of x"),
    (dict(t=["a"], x=[[0]], u=[[0]]), "numeric arrays"),
])
def test_wrong_shapes_are_controller_errors(kw, what):
    with pytest.raises(ControllerError, match=what):
        LearningResult(**kw)


@pytest.mark.slow
def test_a_plugin_controller_runs_a_mission_without_critic_png_or_warnings(plugin, plugin_mission,
                                                                          tmp_path, capfd):
    from ltlplan.cli import main

    mission = plugin_mission
    out = tmp_path / "out"
    code = main(["run", str(mission), "--out", str(out), "-q"])
    captured = capfd.readouterr()
    assert code == 0, captured.err
    assert "Warning" not in captured.err and "Traceback" not in captured.err
    names = {p.name for p in out.iterdir()}
    assert {"states.png", "tracking_error.png", "automaton.png", "report.json"} <= names
    assert "critic.png" not in names
    import json

    rep = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert rep["complete"] is True and rep["exit_code"] == 0


def test_short_reprs(plugin, plugin_mission, tmp_path):
    import ltlplan

    mission = ltlplan.load_mission(plugin_mission)
    plan = ltlplan.plan(mission)
    result = ltlplan.run(mission, out_dir=tmp_path / "out", plots=False)
    texts = {"mission": repr(mission), "spec": repr(mission.specification), "plan": repr(plan),
             "stage": repr(plan.stages[0]), "automaton": repr(plan.cosafe),
             "result": repr(result), "segment": repr(result.segments[0]),
             "learning": repr(result.segments[0].result)}
    for name, text in texts.items():
        assert len(text) < 250, (name, text)
    assert texts["mission"].startswith("Mission(name='plugin'") and "F (pa & F pb)" in texts["mission"]
    assert texts["plan"].startswith("Plan(mission='plugin', stages=2 [pa, pb]")
    assert "verdict=" in texts["result"] and "segments=" in texts["result"]


def test_warnings_and_controller_notes_are_logged(plugin, plugin_mission, tmp_path, caplog,
                                                 monkeypatch):
    import logging

    import ltlplan

    class Noted(MinimalPD):
        def run(self, problem, x0, duration, t0=0.0, *, monitor=None):
            r = super().run(problem, x0, duration, t0, monitor=monitor)
            return LearningResult(r.t, r.x, r.u, notes=("a note from the controller",))

    monkeypatch.setitem(base._REGISTRY, "test-minimal-pd", Noted)
    path = plugin_mission
    with caplog.at_level(logging.INFO, logger="ltlplan"):
        ltlplan.run(path, out_dir=tmp_path / "out", plots=False)
    notes = [r for r in caplog.records if r.name == "ltlplan.control"]
    assert notes and "a note from the controller" in notes[0].getMessage()
    assert notes[0].getMessage().startswith("segment 1 (stage)")  # segments count from 1


def test_the_library_prints_nothing_unless_logging_is_configured():
    import subprocess
    import sys

    code = ("import logging, ltlplan; "
            "logging.getLogger('ltlplan.execute').warning('should not be printed')")
    import os
    from pathlib import Path

    root = str(Path(__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONPATH": root + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=root,
                         env=env)
    assert out.returncode == 0 and out.stderr == ""
