"""No import cycles: at import time in the whole package; in automata/ not even lazily."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2] / "ltlplan"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _top_level(tree: ast.Module):
    """The statements run at import time (``if TYPE_CHECKING:`` blocks left out)."""
    stack = list(tree.body)
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            stack.extend(node.orelse)
            continue
        yield node
        if isinstance(node, (ast.If, ast.Try)):
            stack.extend(node.body + node.orelse + getattr(node, "finalbody", []))
            for h in getattr(node, "handlers", []):
                stack.extend(h.body)


def _imports(path: Path, modules: set[str], lazy: bool = True) -> set[str]:
    """Modules of ``modules`` that ``path`` imports (with ``lazy``, also inside functions)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out: set[str] = set()
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in (ast.walk(tree) if lazy else _top_level(tree)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:  # `from . import translate` names a module
                sub = f"{target}.{alias.name}"
                out.add(sub if sub in modules else target)
        elif isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
    return {m for m in out if m in modules and m != name}


def _graph(*packages: str, lazy: bool = True) -> dict[str, set[str]]:
    files = [p for pkg in packages for p in (ROOT / pkg).glob("*.py")]
    modules = {_module_name(p) for p in files}
    return {_module_name(p): _imports(p, modules, lazy) for p in files}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    for start in sorted(graph):
        if state.get(start):
            continue
        stack = [(start, iter(sorted(graph[start])))]
        path = [start]
        state[start] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[node] = 2
                stack.pop()
                path.pop()
            elif state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            elif not state.get(nxt):
                state[nxt] = 1
                stack.append((nxt, iter(sorted(graph[nxt]))))
                path.append(nxt)
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycles_in_automata_even_lazy_ones():
    graph = _graph("automata")
    assert graph and _cycle(graph) is None, _cycle(graph)


@pytest.mark.slow
def test_no_import_cycles_at_import_time():
    packages = sorted({str(p.parent.relative_to(ROOT)) for p in ROOT.rglob("*.py")})
    graph = _graph(*packages, lazy=False)
    assert len(graph) > 40 and _cycle(graph) is None, _cycle(graph)


def test_automaton_and_translate_do_not_import_each_other():
    graph = _graph("automata")
    assert "ltlplan.automata.automaton" in graph["ltlplan.automata.translate"]
    assert "ltlplan.automata.translate" not in graph["ltlplan.automata.automaton"]
