"""Packaging: typed public API, licence and citation files, supported Python versions."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

try:  # Python 3.11+
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    tomllib = None  # type: ignore[assignment]


def _pyproject() -> dict:
    if tomllib is None:
        pytest.skip("tomllib is Python 3.11+")
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def test_every_lazy_name_is_imported_for_type_checkers():
    tree = ast.parse((ROOT / "ltlplan" / "__init__.py").read_text(encoding="utf-8"))
    lazy: dict[str, str] = {}
    typed: dict[str, str] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "_LAZY"
                                                for t in node.targets):
            lazy = ast.literal_eval(node.value)
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            for imp in node.body:
                assert isinstance(imp, ast.ImportFrom)
                for alias in imp.names:
                    typed[alias.name] = "ltlplan." + (imp.module or "")
    assert lazy and typed == lazy


def test_py_typed_is_package_data():
    assert (ROOT / "ltlplan" / "py.typed").is_file()
    assert "py.typed" in _pyproject()["tool"]["setuptools"]["package-data"]["ltlplan"]


def test_licence_metadata_and_citation():
    meta = _pyproject()["project"]
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License") and meta["license"] == {"text": "MIT"}
    assert "License :: OSI Approved :: MIT License" in meta["classifiers"]
    assert meta["authors"]
    cff = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    assert re.search(r"^cff-version: 1\.2\.0$", cff, re.M)
    assert f"version: {meta['version']}" in cff and "license: MIT" in cff
    assert "Temporal-Logic-Based Intermittent, Optimal, and Safe Continuous-Time" in cff
    import yaml

    data = yaml.safe_load(cff)
    assert data["preferred-citation"]["authors"][0]["family-names"] == "Kanellopoulos"


def test_python_versions_agree():
    meta = _pyproject()["project"]
    assert meta["requires-python"] == ">=3.10"
    versions = {c.rsplit(" ", 1)[1] for c in meta["classifiers"]
                if re.fullmatch(r"Programming Language :: Python :: 3\.\d+", c)}
    assert versions == {"3.10", "3.11", "3.12", "3.13"}
    assert _pyproject()["tool"]["mypy"]["python_version"] == "3.10"


_PY311 = [  # (pattern, what) of Python 3.11+ features that break 3.10
    (re.compile(r"^\s*except\s*\*"), "except* (3.11)"),
    (re.compile(r"\bfrom typing import [^\n]*\b(Self|LiteralString|Never|assert_never|"
                r"reveal_type|TypeVarTuple|Unpack|Required|NotRequired)\b"), "typing name (3.11)"),
    (re.compile(r"^\s*import tomllib|^\s*from tomllib"), "tomllib without a fallback (3.11)"),
    (re.compile(r"\bdatetime\.UTC\b|from datetime import [^\n]*\bUTC\b"), "datetime.UTC (3.11)"),
    (re.compile(r"\basyncio\.TaskGroup\b|\bExceptionGroup\b"), "3.11 stdlib"),
    (re.compile(r"\benum\.StrEnum\b|from enum import [^\n]*\bStrEnum\b"), "StrEnum (3.11)"),
    (re.compile(r"\.add_note\("), "BaseException.add_note (3.11)"),
    (re.compile(r"^\s*type\s+\w+\s*=", re.M), "type statement (3.12)"),
]


def test_no_python_311_only_features_in_the_package():
    # the suite is also run under Python 3.10 by hand (see docs/development.md); this catches
    # the usual 3.11-only syntax and names statically on every run
    bad = []
    for path in sorted((ROOT / "ltlplan").rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        for k, line in enumerate(text.splitlines(), 1):
            for pattern, what in _PY311:
                if pattern.search(line):
                    if "tomllib" in what and "except" in text[text.find(line):][:400]:
                        continue  # guarded by try/except
                    bad.append(f"{path.relative_to(ROOT)}:{k}: {what}: {line.strip()}")
        ast.parse(text, str(path), feature_version=(3, 10))  # 3.10 grammar (best effort)
    assert not bad, "\n".join(bad)


def test_the_checker_catches_311_features(tmp_path):
    assert any(p.search("    except* ValueError:") for p, _ in _PY311)
    assert any(p.search("from typing import Any, Self") for p, _ in _PY311)


def test_every_subpackage_is_installed():
    # a subpackage missing from [tool.setuptools] packages is absent from the wheel (CI's install):
    # control/holds and control/triggers were, and every test of the wheel failed to import them
    root = Path(__file__).resolve().parents[1]
    listed = set(_pyproject()["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(root).parts) for p in (root / "ltlplan").rglob("__init__.py")}
    assert found - {"ltlplan.grammar"} <= listed, sorted(found - listed)


def test_every_import_is_a_dependency():
    import ast

    root = Path(__file__).resolve().parents[1]
    deps = {d.split(">")[0].split("[")[0].split("=")[0].strip().lower()
            for d in _pyproject()["project"]["dependencies"]}
    third = set()
    for py in (root / "ltlplan").rglob("*.py"):
        for node in ast.walk(ast.parse(py.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                third |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                third.add(node.module.split(".")[0])
    import sys as _sys

    third -= set(_sys.stdlib_module_names) | {"ltlplan", "mypy_extensions", "typing_extensions"}
    names = {"yaml": "pyyaml", "distributed": "dask"}
    assert {names.get(m, m) for m in third} <= deps, sorted({names.get(m, m) for m in third} - deps)
