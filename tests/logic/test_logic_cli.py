"""`ltlplan parse`, `--help`, `--version` through cli.main and through the installed script."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import ltlplan
from ltlplan.cli import main


def test_parse_command(capsys):
    assert main(["parse", "F p2 & (!p2 U p1)"]) == 0
    out, err = capsys.readouterr()
    assert out == "formula: (F p2) & ((!p2) U p1)\natoms:   p1, p2\nclass:   co-safe\n"
    assert err == ""


@pytest.mark.parametrize("formula, style, printed, cls", [
    ("G (p -> X q)", "ascii", "G (p -> (X q))", "safe"),
    ("[]<>p", "unicode", "□◇p", "neither"),
    ("p & X q", "spot", "p & (X q)", "both"),
    ("true U \"x > 3\"", "spot", '1 U "x > 3"', "co-safe"),
])
def test_parse_styles_and_classes(capsys, formula, style, printed, cls):
    assert main(["parse", formula, "--style", style]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"formula: {printed}"
    assert lines[2] == f"class:   {cls}"


def test_parse_without_atoms(capsys):
    assert main(["parse", "true"]) == 0
    assert capsys.readouterr().out.splitlines()[1] == "atoms:   (none)"


def test_syntax_error_prints_caret_on_stderr_and_exits_2(capsys):
    assert main(["parse", "p U"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err == ("ltlplan: error: missing right operand for `U`: expected a formula, found end "
                   "of input (line 1, column 4)\n"
                   "  p U\n"
                   "     ^\n")
    assert "Traceback" not in err


def test_glued_operator_error_in_cli(capsys):
    assert main(["parse", "GFp"]) == 2
    err = capsys.readouterr().err
    assert "did you mean `G F p`?" in err and err.splitlines()[1:3] == ["  GFp", "  ^^^"]


def test_bad_style_is_a_usage_error(capsys):
    assert main(["parse", "p", "--style", "latex"]) == 2  # main(argv) returns the code
    assert "invalid choice: 'latex'" in capsys.readouterr().err


def test_help_lists_parse(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "parse" in out and "usage: ltlplan" in out


def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"ltlplan {ltlplan.__version__}"


def _ltlplan_command() -> list[str]:
    """The console script of the environment the tests run in (or ``python -m ltlplan``)."""
    here = Path(sys.executable).parent / ("ltlplan.exe" if sys.platform == "win32" else "ltlplan")
    if here.exists():
        return [str(here)]
    found = shutil.which("ltlplan")
    return [found] if found else [sys.executable, "-m", "ltlplan"]


@pytest.mark.slow
def test_installed_console_script():
    cmd = _ltlplan_command()
    ok = subprocess.run([*cmd, "parse", "a -> b -> c"], capture_output=True, text=True,
                        timeout=60)
    assert (ok.returncode, ok.stderr) == (0, "")
    assert ok.stdout.splitlines()[0] == "formula: a -> (b -> c)"
    bad = subprocess.run([*cmd, "parse", "p $ q"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr.splitlines() == [
        "ltlplan: error: unknown character `$`: expected a binary operator or end of input "
        "(line 1, column 3)",
        "  p $ q",
        "    ^",
    ]
