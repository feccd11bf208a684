"""ltlplan/_lazy.py: the lazy public names of a package (PEP 562)."""

from __future__ import annotations

import sys
import types

import pytest

import ltlplan
from ltlplan._lazy import lazy_names


def test_a_name_is_imported_on_first_use_and_then_kept(monkeypatch):
    pkg = types.ModuleType("fakepkg")
    monkeypatch.setitem(sys.modules, "fakepkg", pkg)
    getattr_, dir_ = lazy_names("fakepkg", {"dumps": "json", "sqrt": "math"}, ["sqrt", "dumps", "sqrt"])
    import json

    assert getattr_("dumps") is json.dumps
    assert pkg.dumps is json.dumps                   # set on the package: the next use is plain
    assert dir_() == ["dumps", "sqrt"]                # sorted, once each
    with pytest.raises(AttributeError, match="module 'fakepkg' has no attribute 'loads'"):
        getattr_("loads")


def test_a_relative_module_is_resolved_against_the_package():
    getattr_, _ = lazy_names("ltlplan", {"translate": ".automata"}, ["translate"])
    from ltlplan.automata import translate

    assert getattr_("translate") is translate


def test_the_package_s_public_names_all_resolve():
    for name in ltlplan.__all__:
        assert getattr(ltlplan, name) is not None, name
    assert set(ltlplan.__all__) <= set(dir(ltlplan))
