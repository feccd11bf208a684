"""The house's targets (issue 21), measured by ``bench/house.py`` from the source: every one is
met; a change that breaks one fails here."""

from __future__ import annotations

import importlib.util
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _house():
    spec = importlib.util.spec_from_file_location("_bench_house", ROOT / "bench" / "house.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look the module up
    spec.loader.exec_module(module)
    return module


house = _house()


@pytest.fixture(scope="module")
def measured():
    return house.measure(ROOT / "ltlplan")


def _write(root: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")


def test_measures_a_known_package(tmp_path):
    long_body = "\n".join(f"    x{i} = {i}" for i in range(151))
    _write(tmp_path / "pkg", {
        "__init__.py": "from . import a\n",
        "a.py": "from .b import helper\nimport os\n",
        "b.py": ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import x\n"
                 "from .sub import c\n"
                 "def helper():\n    from . import a\n    from .a import _hidden\n    import json\n"),
        "sub/__init__.py": "",
        "sub/c.py": "from ..b import helper\nfrom .. import a\n",
        "long.py": f"def f():\n{long_body}\n" + "y = 1\n" * 700,
    })
    h = house.measure(tmp_path / "pkg")
    assert h.long_functions == [("pkg/long.py", 1, "f", 152)]
    assert h.long_files == [("pkg/long.py", 852)]
    assert h.local_imports == {"pkg/b.py": 2}  # `import json` is not the package
    assert h.private_imports == [("pkg/b.py", 7, "pkg.a", "_hidden")]
    # b -> sub.c -> b; a <- c but a -> b -> c -> a too; TYPE_CHECKING and local imports left out
    cycles = sorted(tuple(sorted(c)) for c in h.cycles)
    assert cycles == [("pkg.a", "pkg.b", "pkg.sub.c"), ("pkg.b", "pkg.sub.c")]
    assert h.cycle_count == 2
    assert ("pkg", "pkg.a") in h.graph.edges and ("pkg.b", "pkg.a") not in h.graph.edges


def test_at_most_one_cycle_of_module_level_imports(measured):
    assert measured.cycle_count <= 1, house.report(measured)


def test_at_most_40_function_local_imports_of_the_package(measured):
    assert measured.local_import_total <= 40, house.report(measured)


def test_no_function_over_150_lines(measured):
    assert measured.long_functions == [], house.report(measured)


def test_at_most_3_files_over_800_lines(measured):
    assert len(measured.long_files) <= 3, house.report(measured)


def test_the_cli_is_a_package_on_top(measured):
    """``ltlplan.cli`` is a package, and nothing outside it imports it (at any level)."""
    assert (ROOT / "ltlplan" / "cli" / "__init__.py").is_file()
    offenders = [(a, b) for a, b in measured.all_edges
                 if b.startswith("ltlplan.cli") and not a.startswith("ltlplan.cli")
                 and a not in ("ltlplan.__main__",)]
    assert offenders == []


def _calls(path: Path, name: str) -> list[int]:
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Call)
            and (getattr(n.func, "id", None) == name or getattr(n.func, "attr", None) == name)]


def test_one_pipeline_composes_a_run():
    """Only ``ltlplan/pipeline.py`` makes a :class:`Runner` (load -> plan -> execute -> report);
    the command line and the campaigns' runs call :func:`ltlplan.pipeline.run`."""
    makers = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "ltlplan").rglob("*.py")
                    if _calls(p, "Runner"))
    assert makers == ["ltlplan/pipeline.py"]
    for user in ("ltlplan/cli/run.py", "ltlplan/campaign/task.py"):
        text = (ROOT / user).read_text(encoding="utf-8")
        assert "from ..pipeline import run" in text, user


def test_no_module_function_changes_the_runner():
    """The runner's fields change only in its own methods: no module-level function of
    ``ltlplan.execute`` or the pipeline assigns to an attribute of an argument (37fa275 had
    ``_execute(runner, ...)`` setting six of them)."""
    import ast

    offenders = []
    for path in [*(ROOT / "ltlplan" / "execute").glob("*.py"), ROOT / "ltlplan" / "pipeline.py"]:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for fn in tree.body:
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            args = {a.arg for a in fn.args.args + fn.args.kwonlyargs}
            for node in ast.walk(fn):
                targets = node.targets if isinstance(node, ast.Assign) else \
                    [node.target] if isinstance(node, (ast.AugAssign, ast.AnnAssign)) else []
                flat = [e for t in targets for e in (t.elts if isinstance(t, ast.Tuple) else [t])]
                for t in flat:
                    if isinstance(t, ast.Attribute) and isinstance(t.value, ast.Name) \
                            and t.value.id in args:
                        offenders.append(f"{path.name}:{node.lineno} {fn.name} sets {t.value.id}.{t.attr}")
    assert offenders == []
