"""The README is the front page: its Python example runs, its example mission loads, its two
set-up commands are the ones CI runs (and the ones docs/getting-started.md shows), it stays under
400 lines, and every page it links to exists.  The manual's examples are checked in
tests/test_docs.py."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

pytestmark = pytest.mark.skipif(not README.exists(), reason="no README.md beside the tests")


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```", README.read_text(encoding="utf-8"), re.M | re.S)


def test_readme_has_python_examples():
    assert len(_blocks("python")) >= 1


def test_readme_is_a_front_page_that_links_to_pages_that_exist():
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 400, "README.md is the front page: the manual is docs/"
    links = re.findall(r"\]\((?!https?:|#)([^)#\s]+)(?:#[^)]*)?\)", text)
    assert any(link.startswith("docs/") for link in links)
    missing = [link for link in links if not (ROOT / link).exists()]
    assert not missing, f"README.md links to files that are not in the repository: {missing}"


@pytest.mark.slow
@pytest.mark.parametrize("index", range(len(_blocks("python")) if README.exists() else 0))
def test_readme_python_example_runs(index, tmp_path):
    code = _blocks("python")[index]
    script = tmp_path / f"readme_example_{index}.py"
    script.write_text(code, encoding="utf-8")
    # the checkout under test comes first, installed or not
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    proc = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True,
                          timeout=300, env=env)
    assert proc.returncode == 0, f"README example {index} failed:\n{code}\n{proc.stderr}"


def test_ci_runs_the_readme_test_command():
    sh = _blocks("sh")
    test_cmd = next(b.strip() for b in sh if "pytest" in b)
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert test_cmd in ci, "the README's test command and .ci/run differ"
    run_cmd = next(b.strip() for b in sh if "ltlplan missions/" in b)
    assert run_cmd.startswith("python3 -m venv .venv && .venv/bin/pip install . && ")
    assert (ROOT / run_cmd.split()[-1]).exists()
    # the getting-started page shows the same two commands
    page = (ROOT / "docs" / "getting-started.md").read_text(encoding="utf-8")
    page_sh = [b.strip() for b in re.findall(r"^```sh\n(.*?)^```", page, re.M | re.S)]
    assert test_cmd in page_sh and run_cmd in page_sh, "docs/getting-started.md and README.md differ"


def test_readme_example_mission_is_valid(tmp_path):
    import ltlplan

    block = _blocks("yaml")[0]
    path = tmp_path / "paper_example.yaml"
    path.write_text(block, encoding="utf-8")
    mission = ltlplan.load_mission(path)
    assert mission.name == "paper_example"
    assert [s.goal for s in ltlplan.plan(mission).stages] == ["p1", "p2"]
