"""The house's measurements, read from the source with :mod:`ast` (the package is not imported).

Prints, for the package folder (default ``ltlplan/`` next to this script's parent):

- functions (and methods, nested ones included) longer than 150 lines;
- files longer than 800 lines;
- function-local imports of the package, counted per file (an ``import`` inside a ``def``
  whose target is the package: a relative import or ``ltlplan...``);
- private names imported across modules (``from .x import _name`` where ``_name`` is not a
  module and ``x`` is another module of the package);
- the cycles of the module-level import graph (``networkx.simple_cycles``), imports under
  ``if TYPE_CHECKING:`` and inside functions left out.

The graph has one node per module; ``from P import n`` is an edge to ``P.n`` when that is a
module of the package and to ``P`` otherwise; importing ``a.b.c`` is an edge to ``a.b.c`` only
(not to the packages that Python also initialises on the way).

    python bench/house.py [PACKAGE_DIR] [--json]

The numbers are also available to tests through :func:`measure` (``tests/test_house.py``).
"""

from __future__ import annotations

import ast
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import networkx as nx

FUNCTION_LIMIT = 150
FILE_LIMIT = 800
MAX_CYCLES_LISTED = 50
CYCLE_COUNT_CAP = 100_000


@dataclass
class House:
    """What :func:`measure` finds."""

    package: str
    long_functions: list[tuple[str, int, str, int]] = field(default_factory=list)  # file, line, name, length
    long_files: list[tuple[str, int]] = field(default_factory=list)
    local_imports: dict[str, int] = field(default_factory=dict)  # file -> count
    local_import_sites: list[tuple[str, int, str]] = field(default_factory=list)  # file, line, target
    private_imports: list[tuple[str, int, str, str]] = field(default_factory=list)  # file, line, module, name
    cycles: list[list[str]] = field(default_factory=list)
    cycle_count: int = 0
    graph: nx.DiGraph = field(default_factory=nx.DiGraph)
    all_edges: set[tuple[str, str]] = field(default_factory=set)  # function-local imports too

    @property
    def local_import_total(self) -> int:
        return sum(self.local_imports.values())


def _module_name(root: Path, path: Path) -> str:
    rel = path.relative_to(root.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def _resolve_from(module: str, is_pkg: bool, node: ast.ImportFrom) -> str | None:
    """The absolute module name of ``from X import ...`` in ``module`` (None for a relative
    import that goes above the top)."""
    if node.level == 0:
        return node.module
    base = module.split(".") if is_pkg else module.split(".")[:-1]
    up = node.level - 1
    if up > len(base) - 1:
        return None
    base = base[: len(base) - up] if up else base
    return ".".join(base + ([node.module] if node.module else []))


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


class _Visitor(ast.NodeVisitor):
    def __init__(self) -> None:
        self.depth = 0  # function nesting
        self.imports: list[tuple[ast.Import | ast.ImportFrom, bool]] = []  # node, in a function
        self.functions: list[tuple[int, str, int]] = []
        self.names: list[str] = []

    def _function(self, node: ast.FunctionDef | ast.AsyncFunctionDef) -> None:
        end = getattr(node, "end_lineno", node.lineno) or node.lineno
        self.names.append(node.name)
        self.functions.append((node.lineno, ".".join(self.names), end - node.lineno + 1))
        self.depth += 1
        self.generic_visit(node)
        self.depth -= 1
        self.names.pop()

    visit_FunctionDef = _function
    visit_AsyncFunctionDef = _function

    def visit_ClassDef(self, node: ast.ClassDef) -> None:
        self.names.append(node.name)
        self.generic_visit(node)
        self.names.pop()

    def visit_If(self, node: ast.If) -> None:
        if _is_type_checking(node.test):
            for child in node.orelse:
                self.visit(child)
            return
        self.generic_visit(node)

    def visit_Import(self, node: ast.Import) -> None:
        self.imports.append((node, self.depth > 0))

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        self.imports.append((node, self.depth > 0))


def measure(package_dir: str | Path) -> House:
    """Measure the package in ``package_dir`` (a folder with an ``__init__.py``)."""
    root = Path(package_dir).resolve()
    top = root.name
    files = sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts)
    modules = {_module_name(root, p): p for p in files}
    house = House(package=top)
    graph = house.graph
    graph.add_nodes_from(modules)

    def inside(name: str | None) -> bool:
        return name is not None and (name == top or name.startswith(top + "."))

    for mod, path in modules.items():
        text = path.read_text(encoding="utf-8")
        rel = str(path.relative_to(root.parent))
        lines = text.count("\n") + (0 if text.endswith("\n") or not text else 1)
        if lines > FILE_LIMIT:
            house.long_files.append((rel, lines))
        visitor = _Visitor()
        visitor.visit(ast.parse(text, filename=str(path)))
        for line, name, length in visitor.functions:
            if length > FUNCTION_LIMIT:
                house.long_functions.append((rel, line, name, length))
        for node, local in visitor.imports:
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names if inside(a.name)]
            else:
                base = _resolve_from(mod, _is_package(path), node)
                if not inside(base):
                    continue
                assert base is not None
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    if sub in modules:
                        targets.append(sub)
                    else:
                        targets.append(base)
                        if (alias.name.startswith("_") and not alias.name.startswith("__")
                                and base != mod):
                            house.private_imports.append((rel, node.lineno, base, alias.name))
            if not targets:
                continue
            house.all_edges.update((mod, t) for t in targets if t != mod and t in modules)
            if local:
                house.local_imports[rel] = house.local_imports.get(rel, 0) + 1
                house.local_import_sites.append((rel, node.lineno, ", ".join(sorted(set(targets)))))
            else:
                for target in targets:
                    if target != mod and target in modules:
                        graph.add_edge(mod, target)
    house.long_functions.sort(key=lambda f: -f[3])
    house.long_files.sort(key=lambda f: -f[1])
    count = 0
    for cycle in nx.simple_cycles(graph):
        count += 1
        if len(house.cycles) < MAX_CYCLES_LISTED:
            house.cycles.append(cycle)
        if count >= CYCLE_COUNT_CAP:
            break
    house.cycles.sort(key=len)
    house.cycle_count = count
    return house


def report(house: House) -> str:
    """The printed tables."""
    out: list[str] = []
    out.append(f"functions over {FUNCTION_LIMIT} lines: {len(house.long_functions)}")
    for rel, line, name, length in house.long_functions:
        out.append(f"  {length:5d}  {rel}:{line}  {name}")
    out.append(f"files over {FILE_LIMIT} lines: {len(house.long_files)}")
    for rel, lines in house.long_files:
        out.append(f"  {lines:5d}  {rel}")
    out.append(f"function-local imports of the package: {house.local_import_total} "
               f"in {len(house.local_imports)} files")
    for rel, n in sorted(house.local_imports.items(), key=lambda kv: (-kv[1], kv[0])):
        out.append(f"  {n:5d}  {rel}")
    out.append(f"private names imported across modules: {len(house.private_imports)}")
    for rel, line, module, name in sorted(house.private_imports):
        out.append(f"         {rel}:{line}  {module}.{name}")
    capped = "+" if house.cycle_count >= CYCLE_COUNT_CAP else ""
    out.append(f"cycles in the module-level import graph: {house.cycle_count}{capped} "
               f"({house.graph.number_of_nodes()} modules, {house.graph.number_of_edges()} edges)")
    for cycle in house.cycles:
        out.append("         " + " -> ".join(cycle + [cycle[0]]))
    if house.cycle_count > len(house.cycles):
        out.append(f"         ... {house.cycle_count - len(house.cycles)} more")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    as_json = "--json" in args
    args = [a for a in args if a != "--json"]
    package = Path(args[0]) if args else Path(__file__).resolve().parents[1] / "ltlplan"
    house = measure(package)
    if as_json:
        print(json.dumps({
            "long_functions": house.long_functions, "long_files": house.long_files,
            "local_imports": house.local_imports, "local_import_total": house.local_import_total,
            "private_imports": house.private_imports, "cycle_count": house.cycle_count,
            "cycles": house.cycles,
        }, indent=1))
    else:
        print(report(house))
    return 0


if __name__ == "__main__":
    sys.exit(main())
