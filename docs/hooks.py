"""MkDocs hook: expand ``<!-- api: PACKAGE -->`` into one mkdocstrings block per public name.

The public names of a package are its ``__all__`` (for a package without one, the names of the
top-level ``ltlplan.__all__`` that it defines).  Each name is documented where it is defined,
found by importing it, so an API page follows the code when a name moves between modules and
lists a new public name without an edit.  A name that cannot be located fails the build.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
MARKER = re.compile(r"^<!-- api: (?P<package>[\w.]+) -->$", re.M)


def public_names(package: str) -> list[str]:
    """The public names of ``package``, in the order of its ``__all__``."""
    module = importlib.import_module(package)
    names = list(getattr(module, "__all__", []))
    if not names:
        top = importlib.import_module("ltlplan")
        names = [n for n in top.__all__ if _defined_in(top, n, package)]
    return names


def _defined_in(top: Any, name: str, package: str) -> bool:
    where = getattr(top, "_LAZY", {}).get(name, "")
    return where == package or where.startswith(package + ".")


def definition_path(package: str, name: str) -> str:
    """``module.qualname`` of the definition of ``package.name``."""
    module = importlib.import_module(package)
    obj = getattr(module, name) if hasattr(module, name) else getattr(importlib.import_module("ltlplan"), name)
    if inspect.isclass(obj) or inspect.isfunction(obj):
        return f"{obj.__module__}.{obj.__qualname__}"
    # a constant: the module of the package that assigns it
    pattern = re.compile(rf"^{re.escape(name)}\s*(:[^=\n]*)?=", re.M)
    for mod in sorted(m for m in list(sys.modules) if m == package or m.startswith(package + ".")):
        file = getattr(sys.modules[mod], "__file__", None)
        if file and pattern.search(Path(file).read_text(encoding="utf-8")):
            return f"{mod}.{name}"
    raise LookupError(f"docs/hooks.py: cannot find where {package}.{name} is defined")


def api_block(package: str) -> str:
    blocks = []
    for name in public_names(package):
        blocks.append(f"::: {definition_path(package, name)}\n")
    return "\n".join(blocks)


def on_startup(**kwargs: Any) -> None:
    if str(ROOT) not in sys.path:   # the checkout, installed or not
        sys.path.insert(0, str(ROOT))


def on_page_markdown(markdown: str, **kwargs: Any) -> str:
    return MARKER.sub(lambda m: api_block(m.group("package")), markdown)
