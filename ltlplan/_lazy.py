"""Lazy public names of a package: ``__getattr__`` and ``__dir__`` for its ``__init__``.

A package lists its public names with the module that defines each; the module is imported the
first time the name is used (PEP 562), so ``import ltlplan`` stays cheap.

Examples
--------
>>> getattr_, dir_ = lazy_names("pkg", {"dumps": "json"}, ["dumps"])
>>> getattr_("dumps").__name__
'dumps'
>>> dir_()
['dumps']
>>> getattr_("nothing")
Traceback (most recent call last):
...
AttributeError: module 'pkg' has no attribute 'nothing'
"""

from __future__ import annotations

import importlib
import sys
from typing import Any, Callable, Iterable, Mapping

__all__ = ["lazy_names"]


def lazy_names(package: str, names: Mapping[str, str], listed: Iterable[str]
               ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for the package ``package``.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    names : mapping
        Public name -> the module that defines it (absolute, or relative to ``package`` when it
        starts with a dot).
    listed : iterable of str
        What ``dir(package)`` shows.
    """
    shown = sorted(set(listed))

    def __getattr__(name: str) -> Any:
        try:
            module = names[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        value = getattr(importlib.import_module(module, package if module.startswith(".") else None),
                        name)
        owner = sys.modules.get(package)
        if owner is not None:
            setattr(owner, name, value)  # the next use is a plain attribute
        return value

    def __dir__() -> list[str]:
        return list(shown)

    return __getattr__, __dir__
