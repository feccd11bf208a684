"""The grammar ships inside the wheel (non-editable installs must find it)."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_wheel_contains_the_grammar(tmp_path):
    if not (ROOT / "pyproject.toml").exists():
        pytest.skip("not running from a source checkout")
    # build from a copy, so that the shared checkout gets no build/ folder
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", ".venv*", "venv", "build", "dist", "*.egg-info", "__pycache__", ".hypothesis",
        ".pytest_cache", "out", "ltlplan-out"))
    out = tmp_path / "wheels"
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(src)],
        capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        lines = proc.stderr.strip().splitlines() or ["no output"]
        reason = next((ln.strip() for ln in reversed(lines) if "error" in ln.lower()), lines[-1])
        pytest.skip(f"pip cannot build the wheel here (offline, or no build backend): {reason}")
    wheels = list(out.glob("ltlplan-*.whl"))
    assert len(wheels) == 1, wheels
    names = zipfile.ZipFile(wheels[0]).namelist()
    assert "ltlplan/grammar/ltl.lark" in names
    assert "ltlplan/grammar/__init__.py" in names
    assert "ltlplan/logic/parser.py" in names
