"""The ``run`` command line: options, outputs, exit codes (real modules, small missions)."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest

import ltlplan.execute as ex
from ltlplan.cli.run import ProgressLine
from ltlplan.mission.overrides import parse_override
from ltlplan.cli import main
from ltlplan.report import read_trace_csv

HERE = Path(__file__).parent / "missions"
QUICK = str(HERE / "replan_start_satisfies_second.yaml")


@pytest.mark.slow
def test_json_prints_the_report(tmp_path, capsys):
    code = main([QUICK, "--out", str(tmp_path), "--json", "--no-plots"])
    cap = capsys.readouterr()
    rep = json.loads(cap.out)  # stdout is pure JSON
    assert code == 0 and rep["satisfied"] is True
    assert rep == json.loads((tmp_path / "report.json").read_text())
    assert "SATISFIED" in cap.err  # the table and verdict went to stderr


@pytest.mark.slow
def test_table_and_verdict_on_stdout(tmp_path, capsys):
    code = main(["run", QUICK, "--out", str(tmp_path), "--no-plots"])
    out = capsys.readouterr().out
    assert code == 0
    assert "goal dist (eps)" in out and "hold" in out
    assert out.strip().splitlines()[-1].startswith("SATISFIED:")
    assert not list(tmp_path.glob("*.png"))


@pytest.mark.slow
def test_quiet_prints_the_verdict_only(tmp_path, capsys):
    code = main([QUICK, "--out", str(tmp_path), "--quiet", "--no-plots"])
    out = capsys.readouterr().out
    assert code == 0 and out.strip().count("\n") == 0 and out.startswith("SATISFIED")


def test_plan_only_default_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code = main([QUICK, "--plan-only"])
    assert code == 0
    d = tmp_path / "ltlplan-out" / "replan_start_satisfies_second"
    assert (d / "plan.json").exists() and (d / "automaton.hoa").read_text().startswith("HOA: v1")
    assert (d / "automaton.dot").exists() and (d / "safe_automaton.hoa").exists()
    assert not (d / "trace.csv").exists()
    rep = json.loads((d / "report.json").read_text())  # says what the folder holds
    assert rep["reason"] == "plan-only" and rep["exit_code"] == 0
    assert sorted(rep["files"]) == sorted(p.name for p in d.iterdir())
    plan = json.loads((d / "plan.json").read_text())
    assert plan["stages"][0]["goal"] == "p1"


@pytest.mark.parametrize("argv", [
    ["does-not-exist.yaml"],
    [QUICK, "--set", "simulation.no_such_key=1"],
    [QUICK, "--set", "novalue"],
])
def test_bad_input_exits_2(argv, tmp_path, capsys):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ltlplan: error:") and "Traceback" not in err


def test_ctrl_c_exits_130_with_incomplete_report(tmp_path, monkeypatch, capsys):
    real = ex.PredicateMonitor.__call__

    def interrupting(self, t, x):
        if t > 0.3:
            raise KeyboardInterrupt
        return real(self, t, x)

    monkeypatch.setattr(ex.PredicateMonitor, "__call__", interrupting)
    path = str(HERE / "unreachable_second_target.yaml")
    code = main([path, "--out", str(tmp_path), "--no-plots"])
    assert code == 130
    rep = json.loads((tmp_path / "report.json").read_text())
    assert rep["complete"] is False and rep["reason"] == "interrupted"
    assert rep["verdict"].startswith("INTERRUPTED")
    tr = read_trace_csv(tmp_path / "trace.csv")
    # the samples up to the interruption were kept: the last one is the last accepted step
    # before t = 0.3, at most max_step (0.2, the default) before it
    assert 0.3 - 0.2 < tr["t"][-1] <= 0.3 + 1e-9
    assert np.all(np.diff(tr["t"]) <= 0.2 + 1e-9)
    assert "INTERRUPTED" in capsys.readouterr().err
    assert not list(tmp_path.glob(".*.tmp"))


def test_progress_line_and_overrides():
    buf = io.StringIO()
    line = ProgressLine(buf)
    stage = type("S", (), {"source": 0, "target": 1, "goal": "p1"})()
    line(ex.Progress(segment=1, phase="stage", stage=stage, t=1.5, t_segment=1.5, duration=60,
                     checks=42, letter=frozenset({"p3"}), cosafe_state=0, safe_state=0))
    text = buf.getvalue()
    assert text.startswith("\r") and "stage 1: 0->1 (p1)" in text and "steps     42" in text
    line.clear()
    assert buf.getvalue().endswith("\r")
    line(ex.Progress(segment=1, phase="done", stage=stage, t=2.0, t_segment=2.0, duration=60,
                     checks=50, letter=frozenset(), cosafe_state=1, safe_state=0, events=7,
                     outcome="reached", segment_phase="stage"))
    assert buf.getvalue().endswith("stage 1: 0->1: reached at t = 2.00 s after 2.00 s, "
                                   "7 events / 50 steps\n")
    assert parse_override("simulation.stage_time=5") == ("simulation.stage_time", 5)
    assert parse_override("controller.params.input_bound=null") == ("controller.params.input_bound", None)


def test_ctrl_c_while_drawing_plots(tmp_path, monkeypatch):
    import ltlplan.report.plots as plots

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(plots, "write_plots", boom)
    assert main([QUICK, "--out", str(tmp_path), "--quiet"]) == 130
    rep = json.loads((tmp_path / "report.json").read_text())
    assert rep["complete"] is False and rep["reason"] == "interrupted"
    assert "while writing the outputs" in rep["verdict"]
    assert rep["satisfied"] is True  # the run itself had ended satisfied; only outputs are cut
    assert (tmp_path / "trace.csv").exists()


def test_bad_controller_setting_exits_2_and_says_so(tmp_path, capsys):
    code = main([QUICK, "--out", str(tmp_path), "--set", "controller.params.Q=-1", "--quiet"])
    assert code == 2
    assert "Q" in capsys.readouterr().err
    rep = json.loads((tmp_path / "report.json").read_text())
    assert rep["complete"] is False and rep["reason"] == "error" and "Q" in rep["error"]


@pytest.mark.slow
def test_progress_says_stage_k_of_n():
    # the progress line named only the segment; a run of many stages did not say how far it was
    buf = io.StringIO()
    line = ProgressLine(buf)
    stage = type("S", (), {"source": 2, "target": 3, "goal": "p2"})()
    line(ex.Progress(segment=3, phase="stage", stage=stage, t=1.5, t_segment=1.5, duration=60,
                     checks=42, letter=frozenset(), cosafe_state=2, safe_state=0, stage_of=(2, 5)))
    assert "stage 2/5: 2->3 (p2)" in buf.getvalue()
    # a real run: the paper example's two stages report 1/2 then 2/2, the hold none
    import ltlplan
    from ltlplan.mission.loader import load_mission

    seen = []
    m = load_mission(Path(__file__).resolve().parents[2] / "missions" / "paper_example.yaml",
                     overrides={"simulation.hold_time": 0.5})
    ltlplan.run(m, progress=lambda p: seen.append((p.segment_phase, p.stage_of)))
    assert [s for s in dict.fromkeys(seen)] == [("stage", (1, 2)), ("stage", (2, 2)), ("hold", None)]
