"""Exit codes that never lie, and one run per output folder."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess

import pytest

from ltlplan.cli import main
from ltlplan.report.files import LOCK_NAME, OutputWriter

from verdict_fixtures import (ENDLESS, LEAVING, cli_process, read_report, run_cli, wait_for,
                              write_mission)


def _leaving(tmp_path):
    return write_mission(tmp_path, LEAVING.format(cosafe="true", hold=2.0))


@pytest.mark.slow
@pytest.mark.parametrize("extra", [["-q"], ["--json"], []])
def test_closed_stdout_keeps_the_exit_code(tmp_path, extra):
    # main: `ltlplan run M -q | true` exited 0 (BrokenPipeError mapped to success) for a run
    # whose report said satisfied: false
    m = _leaving(tmp_path)
    out = tmp_path / "out"
    p = cli_process("run", str(m), "--out", str(out), "--no-plots", *extra)
    p.stdout.close()  # the reader is gone before the run prints anything
    err = p.stderr.read().decode()
    p.stderr.close()
    code = p.wait(timeout=120)
    rep = read_report(out)
    assert rep["satisfied"] is False and rep["exit_code"] == 1
    assert code == 1, err
    assert "Traceback" not in err and "BrokenPipe" not in err


@pytest.mark.slow
def test_report_exit_code_agrees(tmp_path):
    m = _leaving(tmp_path)
    code, rep = run_cli(m, tmp_path / "a")
    assert code == rep["exit_code"] == 1
    m2 = write_mission(tmp_path, LEAVING.format(cosafe="true", hold=1.0).replace(
        'f: ["x1", "x2"]', 'f: ["-x1", "-x2"]'), "ok.yaml")
    code, rep = run_cli(m2, tmp_path / "b")
    assert code == rep["exit_code"] == 0 and rep["satisfied"] is True


@pytest.mark.slow
def test_second_run_into_a_locked_folder_is_refused(tmp_path, capsys):
    m = write_mission(tmp_path, ENDLESS)
    out = tmp_path / "out"
    first = cli_process("run", str(m), "--out", str(out), "--no-plots", "-q")
    try:
        assert wait_for(lambda: (read_report(out) or {}).get("reason") == "running"), \
            first.stderr.read().decode() if first.poll() is not None else "no report"
        lock = json.loads((out / LOCK_NAME).read_text())
        assert lock["pid"] == first.pid
        before = (out / "report.json").read_bytes()
        code = main(["run", str(_leaving(tmp_path)), "--out", str(out), "--quiet", "--no-plots"])
        err = capsys.readouterr().err
        assert code == 2
        assert f"pid {first.pid}" in err and "another ltlplan run" in err and "m.yaml" in err
        assert (out / "report.json").read_bytes() == before  # the other run's folder untouched
        assert first.poll() is None
    finally:
        first.terminate()
        first.wait(timeout=60)
    assert first.returncode == 143
    rep = read_report(out)
    assert rep["complete"] is False and rep["reason"] == "terminated" and rep["exit_code"] == 143
    assert not (out / LOCK_NAME).exists()


@pytest.mark.slow
def test_stale_lock_of_a_dead_process_is_taken_over(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    dead = subprocess.Popen(["true"])
    dead.wait()
    (out / LOCK_NAME).write_text(json.dumps({"pid": dead.pid, "host": os.uname().nodename}))
    code, rep = run_cli(_leaving(tmp_path), out)
    assert code == 1 and rep["complete"] is True
    assert not (out / LOCK_NAME).exists()


def test_lock_held_in_this_process_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    w = OutputWriter(out)
    w.acquire()
    try:
        assert main(["run", str(_leaving(tmp_path)), "--out", str(out), "-q", "--no-plots"]) == 2
        assert f"pid {os.getpid()}" in capsys.readouterr().err
    finally:
        w.release()


@pytest.mark.slow
def test_folder_holds_only_the_current_run_with_a_manifest(tmp_path):
    out = tmp_path / "out"
    # an earlier run of another mission: its report, trace, plots and plan
    code = main(["run", str(write_mission(tmp_path, LEAVING.format(cosafe="true", hold=1.0).replace("name: leaving", "name: old"), "old.yaml")),
                 "--out", str(out), "--quiet"])
    assert code == 1
    old = json.loads((out / "report.json").read_text())
    assert any(n.endswith(".png") for n in old["files"])
    (out / "notes.txt").write_text("mine")  # not ltlplan's: kept, listed
    code, rep = run_cli(_leaving(tmp_path), out)  # --no-plots this time
    assert code == 1
    names = sorted(p.name for p in out.iterdir())
    assert not [n for n in names if n.endswith(".png")], names  # the old run's plots are gone
    listed = sorted(e["name"] for e in rep["manifest"])
    assert listed == sorted(n for n in names if n not in ("report.json", "notes.txt"))
    assert rep["other_files"] == ["notes.txt"]
    for e in rep["manifest"]:
        data = (out / e["name"]).read_bytes()
        assert e["bytes"] == len(data) and e["sha256"] == hashlib.sha256(data).hexdigest()
    assert rep["mission"]["name"] == "leaving"


@pytest.mark.slow
def test_plan_only_over_an_old_run_leaves_no_old_report(tmp_path):
    out = tmp_path / "out"
    m = _leaving(tmp_path)
    run_cli(m, out)
    assert (out / "trace.csv").exists()
    assert main(["run", str(m), "--out", str(out), "--plan-only", "--quiet"]) == 0
    rep = json.loads((out / "report.json").read_text())
    assert rep["reason"] == "plan-only" and rep["exit_code"] == 0
    assert not (out / "trace.csv").exists()
    assert sorted(rep["files"]) == sorted(p.name for p in out.iterdir())


@pytest.mark.slow
def test_no_output_path_may_be_an_input(tmp_path, capsys):
    m = _leaving(tmp_path)
    text = m.read_text()
    # main overwrote the mission file with the plan
    assert main(["plan", str(m), "--json", str(m)]) == 2
    assert "is the input" in capsys.readouterr().err
    assert m.read_text() == text
    # the mission inside the output folder under an output name
    inside = tmp_path / "o"
    inside.mkdir()
    m2 = inside / "plan.json"
    m2.write_text(text)
    assert main(["run", str(m2), "--out", str(inside), "-q", "--no-plots"]) == 2
    assert m2.read_text() == text
    # the mission inside the folder under another name is an input: kept
    m3 = inside / "mission.yaml"
    m3.write_text(text)
    m2.unlink()
    assert main(["run", str(m3), "--out", str(inside), "-q", "--no-plots"]) == 1
    assert m3.read_text() == text


@pytest.mark.slow
def test_report_exit_code_agrees_on_errors(tmp_path, monkeypatch, capsys):
    import ltlplan.execute.runner as runner

    m = _leaving(tmp_path)
    out = tmp_path / "out"
    run_cli(m, out)  # an earlier, complete run in the folder
    # bad input refused before the run: the folder's report says so, with the same code
    code = main(["run", str(m), "--out", str(out), "-q", "--set", "simulation.stage_time=abc"])
    rep = read_report(out)
    assert code == 2 == rep["exit_code"] and rep["complete"] is False and not (out / LOCK_NAME).exists()

    def bug(*a, **k):
        raise RuntimeError("boom")

    monkeypatch.setattr(runner.Runner, "execute", bug)
    code = main(["run", str(m), "--out", str(out), "-q", "--no-plots"])
    rep = read_report(out)
    assert code == 3 == rep["exit_code"] and rep["reason"] == "internal-error"
    assert not (out / LOCK_NAME).exists()
    assert "Traceback" not in capsys.readouterr().err


# ------------------------------------------------------- never overwrite what ltlplan did not write
def test_a_folder_with_the_users_own_outputs_is_refused_and_left_alone(tmp_path, capsys):
    # main: --out into a folder that never held a run deleted the user's trace.csv and map.png
    out = tmp_path / "mine"
    out.mkdir()
    (out / "trace.csv").write_text("my measurements\n")
    (out / "map.png").write_bytes(b"my map")
    (out / "notes.txt").write_text("mine too")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(["run", str(_leaving(tmp_path)), "--out", str(out), "--quiet", "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "holds map.png, trace.csv, which no earlier run of ltlplan wrote" in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # nothing written, nothing removed
    # --plan-only too
    assert main(["run", str(_leaving(tmp_path)), "--out", str(out), "--plan-only", "--quiet"]) == 2
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_a_report_json_that_is_not_ltlplans_is_not_taken_for_an_earlier_run(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "report.json").write_text(json.dumps({"files": ["paper.tex"], "manifest": [{"name": "data.csv"}]}))
    (out / "paper.tex").write_text("\\documentclass{article}")
    assert main(["run", str(_leaving(tmp_path)), "--out", str(out), "--quiet", "--no-plots"]) == 2
    assert "holds report.json, which no earlier run of ltlplan wrote" in capsys.readouterr().err
    assert (out / "paper.tex").exists()


@pytest.mark.slow
def test_a_cosafe_hoa_input_inside_the_output_folder_is_never_overwritten(tmp_path, capsys):
    # main: a mission whose cosafe_hoa is the automaton.hoa an earlier run wrote into --out had
    # it overwritten by the run's own automaton.hoa
    out = tmp_path / "out"
    first = write_mission(tmp_path, LEAVING.format(cosafe="true | x", hold=1.0), "first.yaml")
    run_cli(first, out)
    hoa = out / "automaton.hoa"
    text = hoa.read_text()
    assert "HOA: v1" in text
    second = write_mission(tmp_path, LEAVING.format(cosafe="true", hold=1.0).replace(
        'cosafe: "true"', f"cosafe_hoa: {hoa}"), "second.yaml")
    assert main(["check", str(second)]) == 0  # the mission itself is fine
    for extra in ([], ["--plan-only"]):
        assert main(["run", str(second), "--out", str(out), "--quiet", "--no-plots", *extra]) == 2
        assert "is the input" in capsys.readouterr().err
        assert hoa.read_text() == text


@pytest.mark.slow
def test_a_killed_runs_folder_is_taken_over(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    # what a run killed with SIGKILL leaves: the "running" report and some outputs
    (out / "report.json").write_text(json.dumps({"complete": False, "reason": "running", "satisfied": False,
                                                 "verdict": "RUNNING", "mission": {"name": "x"}}))
    (out / "trace.csv").write_text("half")
    (out / "notes.txt").write_text("mine")
    code, rep = run_cli(_leaving(tmp_path), out)
    assert code == 1 and rep["complete"] is True
    assert (out / "trace.csv").read_text() != "half" and (out / "notes.txt").read_text() == "mine"


def test_a_plan_only_folder_is_ltlplans_own(tmp_path):
    # the --plan-only report has no "mission": the folder it wrote must still be reusable
    m = _leaving(tmp_path)
    out = tmp_path / "out"
    for _ in range(2):
        assert main(["run", str(m), "--out", str(out), "--plan-only", "--quiet"]) == 0
    code, rep = run_cli(m, out)
    assert code == 1 and rep["complete"] is True and (out / "trace.csv").exists()
