"""Every Examples section in the installed package runs as a doctest."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import ltlplan

MODULES = sorted(
    m.name for m in pkgutil.walk_packages(ltlplan.__path__, prefix="ltlplan.")
    if not m.name.endswith("__main__")
)


def test_modules_found():
    assert "ltlplan.logic.syntax" in MODULES
    assert "ltlplan.cli" in MODULES


#: modules whose examples run controllers for seconds: the slow tier (tests/conftest.py)
SLOW = {"ltlplan.control.actor_critic", "ltlplan.control.critic", "ltlplan.campaign.spec"}


@pytest.mark.parametrize("name", [pytest.param(m, marks=pytest.mark.slow) if m in SLOW else m
                                  for m in MODULES])
def test_doctests(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                             verbose=False)
    assert result.failed == 0, f"{result.failed} doctest(s) failed in {name}"
