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


@pytest.mark.slow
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


# ---- citations: every file and section the repository cites exists -----------------------------

CITING = ["ltlplan/**/*.py", "tests/**/*.py", "tests/**/*.yaml", "missions/**/*.yaml", "bench/**/*.py",
          "bench/**/*.md", "examples/**/*.py", "docs/**/*.md", "README.md", ".ci/run", "mkdocs.yml",
          "pyproject.toml"]
_MD_FILE = re.compile(r"(?<![\w/.-])((?:[\w-]+/)*[\w-]+\.md)\b")
# a path into the repository's own folders (ltlplan/grammar/ is where the wheel installs grammar/)
_REPO_PATH = re.compile(r"(?<![\w/.-])((?:ltlplan|tests|bench|missions|examples|grammar|docs)/[\w/.-]*[\w-]"
                        r"\.(?:py|yaml|lark|json|md|txt))\b")
_SECTION = r"""(?:[,:]?\s+(?:section\s+)?|\s*\()["“]([^"”\n]{3,80})["”]"""
_DOCS_SECTION = re.compile(r"(docs/(?:[\w-]+/)*[\w-]+\.md)" + _SECTION)
_README_SECTION = re.compile(r"README(?:\.md)?" + _SECTION)


def _headings(path: Path) -> set[str]:
    text = path.read_text(encoding="utf-8")
    text = re.sub(r"^```.*?^```", "", text, flags=re.M | re.S)
    out = set()
    for title in re.findall(r"^#{1,6} (.+?)\s*$", text, re.M):
        title = re.sub(r"\s*\{#[^}]*\}$", "", title)
        out.add(title.replace("`", "").strip().lower())
    return out


def broken_citations(text: str, where: Path) -> list[str]:
    """The citations in ``text`` (of the file ``where``) of files or sections that do not exist."""
    problems = []
    text = re.sub(r"[ \t]*\n[ \t]*(?:#[ \t]*)?", " ", text)   # a citation may run over lines
    for name in _MD_FILE.findall(text):
        if not any((base / name).is_file() for base in (ROOT, where.parent, DOCS)):
            problems.append(f"{name}: no such file in the repository")
    for name in _REPO_PATH.findall(text):
        if not name.startswith("ltlplan/grammar/") and not (ROOT / name).exists() and not (where.parent / name).exists():
            problems.append(f"{name}: no such file in the repository")
    for page, section in _DOCS_SECTION.findall(text):
        path = ROOT / page
        if path.is_file() and section.replace("`", "").strip().lower() not in _headings(path):
            problems.append(f'{page} "{section}": no such section')
    for section in _README_SECTION.findall(text):
        if section.replace("`", "").strip().lower() not in _headings(ROOT / "README.md"):
            problems.append(f'README "{section}": no such section of README.md')
    return problems


def test_every_cited_file_and_section_exists():
    problems = []
    for pattern in CITING:
        for path in sorted(ROOT.glob(pattern)):
            if path.is_file() and ".venv" not in path.parts and path != Path(__file__).resolve():
                text = path.read_text(encoding="utf-8", errors="replace")
                problems += [f"{path.relative_to(ROOT)}: {p}" for p in broken_citations(text, path)]
    assert not problems, "citations of files or sections that are not in the repository:\n" + "\n".join(problems)


def test_the_citation_check_fails_on_a_broken_citation():
    here = ROOT / "ltlplan" / "control" / "x.py"
    missing_note = "controller" + "-math.md"          # spelled apart so that this file does not cite it
    assert broken_citations(f"see ``{missing_note}`` section 3", here)
    assert broken_citations('docs/theory/trigger.md, "A section that is not there"', here)
    assert broken_citations('docs/theory/nope.md "How the trigger is derived"', here)
    assert broken_citations('(README "How the trigger is derived")', here)
    assert not broken_citations('docs/theory/trigger.md, "How the trigger is derived"', here)
    assert not broken_citations('docs/theory/holds.md "Events that chatter"; docs/cli.md', here)
    assert not broken_citations('README.md, "Quick start"', here)
    assert broken_citations("the layout of ``ltlplan/cli.py``", here)
    assert not broken_citations("``ltlplan/control/trigger.py``, missions/paper_example.yaml", here)
    assert broken_citations('(docs/theory/trigger.md "How the\n    # trigger is not derived")', here)
    assert not broken_citations('(docs/theory/trigger.md "How the\n    # trigger is derived")', here)


def test_the_reference_example_is_the_shipped_mission(tmp_path):
    import ltlplan

    page = (DOCS / "missions.md").read_text(encoding="utf-8")
    block = re.findall(r"^```yaml\n(.*?)^```", page, re.M | re.S)[0]
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert block in readme, "the README's example mission and docs/missions.md's differ"
    path = tmp_path / "paper_example.yaml"
    path.write_text(block, encoding="utf-8")
    documented, shipped = ltlplan.load_mission(path), ltlplan.load_mission(ROOT / "missions" / "paper_example.yaml")
    assert documented.name == shipped.name
    assert documented.specification.cosafe_text == shipped.specification.cosafe_text
    assert documented.specification.safe_text == shipped.specification.safe_text
    assert documented.simulation == shipped.simulation
    # the shipped file also spells out some defaults: the controllers built are the same
    assert documented.controller.name == shipped.controller.name
    built, built_shipped = documented.controller.build().get_params(), shipped.controller.build().get_params()
    assert built.keys() == built_shipped.keys()
    for key, value in built_shipped.items():
        if key == "exploration":   # a mapping in the file, the default Exploration in the docs
            assert (built[key].amplitude, built[key].until) == (value["amplitude"], value["until"])
        else:
            assert repr(built[key]) == repr(value) or built[key] == value, key
    assert list(documented.initial_state) == list(shipped.initial_state)


def test_the_tests_the_pages_cite_exist():
    defined = set()
    for path in (ROOT / "tests").rglob("*.py"):
        defined |= set(re.findall(r"^\s*def (test_\w+)", path.read_text(encoding="utf-8"), re.M))
    cited = set()
    for page in [*DOCS.rglob("*.md"), ROOT / "README.md"]:
        cited |= set(re.findall(r"`(test_\w+)`", page.read_text(encoding="utf-8")))
    assert cited, "the pages cite no test by name"
    assert not cited - defined, f"the pages cite tests that do not exist: {sorted(cited - defined)}"


def _command_blocks() -> list[tuple[str, str, str]]:
    """(page, command, output) of every ```text block that starts with ``$ ltlplan``."""
    out = []
    for page in sorted(DOCS.rglob("*.md")):
        for block in re.findall(r"^```text\n(\$ ltlplan .*?)^```", page.read_text(encoding="utf-8"), re.M | re.S):
            command, _, output = block.partition("\n")
            out.append((str(page.relative_to(DOCS)), command[2:], output))
    return out


def test_the_pages_show_commands_with_their_output():
    assert len(_command_blocks()) >= 3


@pytest.mark.slow
@pytest.mark.parametrize("page, command, output", _command_blocks() if DOCS.exists() else [])
def test_a_command_on_a_page_prints_what_the_page_shows(page, command, output):
    import shlex

    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    proc = subprocess.run([sys.executable, "-m", "ltlplan", *shlex.split(command)[1:]], cwd=ROOT,
                          capture_output=True, text=True, timeout=120, env=env)
    printed = [line.rstrip() for line in (proc.stdout + proc.stderr).splitlines()]
    assert printed == [line.rstrip() for line in output.splitlines()], f"docs/{page}: `{command}` prints otherwise"


@pytest.mark.slow
@pytest.mark.parametrize("command", ["parse", "translate", "schema", "check", "plan", "run", "sweep"])
def test_the_cli_page_documents_every_option(command):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    proc = subprocess.run([sys.executable, "-m", "ltlplan", command, "--help"], cwd=ROOT, capture_output=True,
                          text=True, timeout=60, env=env)
    assert proc.returncode == 0, proc.stderr
    options = set(re.findall(r"^\s+(?:-\w, )?(--[\w-]+)", proc.stdout, re.M)) - {"--help"}
    assert options, proc.stdout
    pages = (DOCS / "cli.md").read_text(encoding="utf-8") + (DOCS / "campaigns.md").read_text(encoding="utf-8")
    assert not {o for o in options if not re.search(rf"(?<![\w-]){o}(?![\w-])", pages)}, \
        f"options of `ltlplan {command}` that docs/cli.md does not document"


def _schema_keys(node) -> set[str]:
    keys: set[str] = set()
    if isinstance(node, dict):
        keys |= set(node.get("properties", {}))
        for value in node.values():
            keys |= _schema_keys(value)
    elif isinstance(node, list):
        for value in node:
            keys |= _schema_keys(value)
    return keys


@pytest.mark.parametrize("schema, page", [("mission", "missions.md"), ("campaign", "campaigns.md")])
def test_the_reference_documents_every_key_of_the_schema(schema, page):
    from ltlplan.campaign import campaign_json_schema
    from ltlplan.mission import json_schema

    keys = _schema_keys(json_schema() if schema == "mission" else campaign_json_schema())
    assert len(keys) > 5
    text = (DOCS / page).read_text(encoding="utf-8")
    assert not {k for k in keys if f"`{k}`" not in text}, f"keys of the {schema} schema that docs/{page} does not document"


def test_the_campaign_example_is_a_valid_campaign():
    from ltlplan.campaign import load_campaign_text

    page = (DOCS / "campaigns.md").read_text(encoding="utf-8")
    block = next(b for b in re.findall(r"^```yaml\n(.*?)^```", page, re.M | re.S) if b.startswith("mission:"))
    campaign = load_campaign_text(block, base=str(ROOT / "missions" / "campaigns"))
    assert campaign.n_runs == 20 * 20 * 4          # the grid's product times the samples
    assert set(campaign.keys) >= {"initial_state.x1", "initial_state.x2"}
