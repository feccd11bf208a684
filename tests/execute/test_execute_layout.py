"""The execute package's layout: no import cycles between the runner and the report."""

from __future__ import annotations

import pytest

import ast
import subprocess
import sys
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parents[2]
PKG = ROOT / "ltlplan"


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _import_graph() -> nx.DiGraph:
    """Every import that runs (also inside functions; not ``if TYPE_CHECKING:`` ones) between modules.

    ``from a.b import c`` counts as an edge to ``a.b`` (and to ``a.b.c`` when that is a module),
    and importing a submodule runs its packages' ``__init__`` too, so edges to those are added.
    """
    modules = {_module_name(p): p for p in PKG.rglob("*.py")}
    g = nx.DiGraph()
    for name, path in modules.items():
        g.add_node(name)
        is_pkg = path.name == "__init__.py"
        base = name.split(".") if is_pkg else name.split(".")[:-1]
        tree = ast.parse(path.read_text(encoding="utf-8"))
        typing_only = {id(n) for blk in ast.walk(tree) if isinstance(blk, ast.If)
                       and "TYPE_CHECKING" in ast.unparse(blk.test) for n in ast.walk(blk)}
        for node in ast.walk(tree):
            if id(node) in typing_only:
                continue
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    head = base[: len(base) - (node.level - 1)]
                    mod = ".".join(head + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                targets = [mod] + [f"{mod}.{a.name}" for a in node.names]
            for t in targets:
                parts = t.split(".")
                for k in range(1, len(parts) + 1):
                    dep = ".".join(parts[:k])
                    if dep in modules and dep != name and not name.startswith(dep + "."):
                        g.add_edge(name, dep)
    return g


@pytest.mark.slow
def test_report_imports_nothing_of_execute():
    """The report reads results (:mod:`ltlplan.results`), never the runner's package."""
    g = _import_graph()
    for mod in g.nodes:
        if not mod.startswith("ltlplan.report"):
            continue
        bad = [d for d in g.successors(mod) if d.startswith("ltlplan.execute")]
        assert not bad, f"{mod} imports {bad}"


def test_results_import_neither_execute_nor_report_at_module_level():
    g = _import_graph()
    for mod in [n for n in g.nodes if n.startswith("ltlplan.results")]:
        bad = [d for d in g.successors(mod) if d.startswith(("ltlplan.execute", "ltlplan.report"))
               and not (mod == "ltlplan.results.records" and d in ("ltlplan.report", "ltlplan.report.summary"))]
        assert not bad, f"{mod} imports {bad}"


@pytest.mark.slow
def test_no_cycle_between_execute_and_report():
    g = _import_graph()
    sub = g.subgraph([n for n in g.nodes if n.startswith(("ltlplan.execute", "ltlplan.report"))])
    cycles = [c for c in nx.simple_cycles(sub)
              if any(n.startswith("ltlplan.execute") for n in c)]
    assert cycles == [], f"import cycles: {cycles}"


def test_importing_stats_does_not_load_the_runner():
    code = ("import sys, ltlplan.results.stats, ltlplan.report.plots; "
            "print('ltlplan.execute.runner' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def test_public_names_still_importable():
    import ltlplan
    import ltlplan.execute as ex
    from ltlplan.execute import (MAX_REPLANS, AutomatonStep, MissionInterrupted,  # noqa: F401
                                 MissionResult, Progress, Replan, Segment, Violation,
                                 apply_overrides, run, verdict_line)

    assert ltlplan.run is run and ltlplan.MissionResult is MissionResult
    assert ex.Segment.__module__ == "ltlplan.results.records"
    assert ex.run.__module__ == "ltlplan.pipeline"
