"""The documentation site: every page of mkdocs.yml's nav exists, every page is in the nav, every
public name of the API pages can be located for mkdocstrings (docs/hooks.py), and every Python
example of the pages runs."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
API_PACKAGES = ["logic", "automata", "planning", "control", "mission", "execute", "campaign"]

pytestmark = pytest.mark.skipif(not (ROOT / "mkdocs.yml").exists(), reason="no mkdocs.yml beside the tests")


def _nav_pages(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    if isinstance(node, list):
        return [p for item in node for p in _nav_pages(item)]
    if isinstance(node, dict):
        return [p for value in node.values() for p in _nav_pages(value)]
    return []


def _config() -> dict:
    return yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))


def _hooks():
    spec = importlib.util.spec_from_file_location("ltlplan_docs_hooks", DOCS / "hooks.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_nav_pages_exist_and_every_page_is_in_the_nav():
    pages = _nav_pages(_config()["nav"])
    assert "index.md" in pages and len(pages) == len(set(pages))
    missing = [p for p in pages if not (DOCS / p).is_file()]
    assert not missing, f"mkdocs.yml's nav names pages that do not exist: {missing}"
    on_disk = sorted(str(p.relative_to(DOCS)) for p in DOCS.rglob("*.md"))
    assert sorted(pages) == on_disk, "a page in docs/ is not in mkdocs.yml's nav (or the reverse)"


@pytest.mark.parametrize("package", API_PACKAGES)
def test_api_page_documents_every_public_name(package):
    page = (DOCS / "api" / f"{package}.md").read_text(encoding="utf-8")
    assert f"<!-- api: ltlplan.{package} -->" in page
    hooks = _hooks()
    names = hooks.public_names(f"ltlplan.{package}")
    assert names, f"ltlplan.{package} has no public names"
    block = hooks.api_block(f"ltlplan.{package}")
    paths = re.findall(r"^::: (\S+)$", block, re.M)
    assert len(paths) == len(names)
    for path in paths:   # each one a module-level definition in the checkout
        module, _, name = path.rpartition(".")
        while module and importlib.util.find_spec(module) is None:
            module, _, outer = module.rpartition(".")
        assert module.startswith("ltlplan"), path


def test_api_hook_refuses_a_name_it_cannot_locate(monkeypatch):
    hooks = _hooks()
    import ltlplan.logic

    monkeypatch.setattr(ltlplan.logic, "NOT_A_NAME", 3, raising=False)
    with pytest.raises(LookupError, match="NOT_A_NAME"):
        hooks.definition_path("ltlplan.logic", "NOT_A_NAME")


def _python_blocks() -> list[tuple[str, int, str]]:
    """(page, index, code) of every ```python block of the pages."""
    out = []
    for page in sorted(DOCS.rglob("*.md")):
        blocks = re.findall(r"^```python\n(.*?)^```", page.read_text(encoding="utf-8"), re.M | re.S)
        out += [(str(page.relative_to(DOCS)), i, code) for i, code in enumerate(blocks)]
    return out


def test_the_pages_have_python_examples():
    pages = {page for page, _, _ in _python_blocks()}
    assert {"api/index.md", "planning/automata.md", "campaigns.md"} <= pages


@pytest.mark.parametrize("page, index, code", _python_blocks() if DOCS.exists() else [],
                         ids=lambda v: str(v) if not isinstance(v, str) or "\n" not in v else "code")
def test_docs_python_example_runs(page, index, code, tmp_path):
    script = tmp_path / f"docs_example_{index}.py"
    # the checkout under test comes first, installed or not; run from the repository root (the
    # examples name missions/...) and write outputs under tmp_path
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    code = code.replace('out_dir="ltlplan-out/', f'out_dir="{tmp_path}/')
    script.write_text(code, encoding="utf-8")
    proc = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True,
                          timeout=300, env=env)
    assert proc.returncode == 0, f"docs/{page}, example {index} failed:\n{code}\n{proc.stderr}"
