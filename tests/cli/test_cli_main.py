"""``ltlplan`` itself: a bare call is a usage error, options may come before the mission."""

from __future__ import annotations

from pathlib import Path

from ltlplan.cli import main

PAPER = Path(__file__).resolve().parents[2] / "missions" / "paper_example.yaml"


def test_a_bare_ltlplan_prints_usage_and_exits_2(capsys):
    # main: a bare `ltlplan` printed the help and exited 0, as if something had run
    assert main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: ltlplan") and "no mission or command given" in err


def test_options_may_come_before_the_mission(tmp_path, capsys):
    # main: `ltlplan -q M.yaml` failed with "invalid choice"
    out = tmp_path / "o"
    assert main(["-q", "--plan-only", "--out", str(out), str(PAPER)]) == 0
    assert (out / "plan.json").exists()
    assert main(["--plan-only", "-q", str(PAPER), "--out", str(tmp_path / "o2")]) == 0
    # the top-level options keep their meaning, and a command named later is that command
    assert main(["--version"]) == 0
    assert main(["--debug", "check", str(PAPER)]) == 0
    capsys.readouterr()
    assert main(["-q", "nosuch.yaml"]) == 2
    assert "nosuch.yaml" in capsys.readouterr().err
