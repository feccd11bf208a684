"""Syntactic guarantee / safety classes and the messages of require_*."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from logic_strategies import formulas
from ltlplan.errors import FormulaClassError
from ltlplan.logic.classes import formula_class, is_cosafe, is_safe, require_cosafe, require_safe
from ltlplan.logic.normal import nnf
from ltlplan.logic.parser import parse
from ltlplan.logic.printing import to_string
from ltlplan.logic.syntax import (Always, Eventually, Release, StrongRelease, Until, WeakUntil,
                                  iter_subformulas)
from tiers import examples


@pytest.mark.parametrize("text, cls", [
    ("p & !q", "both"),
    ("X (p | X q)", "both"),
    ("p -> q", "both"),
    ("F p", "co-safe"),
    ("F p2 & (!p2 U p1)", "co-safe"),
    ("F(p1 & F(p2 & F p3))", "co-safe"),
    ("p M q", "co-safe"),
    ("!G p", "co-safe"),
    ("!(p R q)", "co-safe"),
    ("!(p W q)", "co-safe"),
    ("G p", "safe"),
    ("G (p -> X q)", "safe"),
    ("p W q", "safe"),
    ("p R q", "safe"),
    ("!F p", "safe"),
    ("!(p U q)", "safe"),
    ("!(p M q)", "safe"),
    ("G F p", "neither"),
    ("F p & G q", "neither"),
    ("F p <-> q", "neither"),     # <-> puts F under both polarities
    ("p xor X q", "both"),
    ("G true", "safe"),           # syntactic: G is not allowed in the co-safe class
])
def test_classes(text, cls):
    f = parse(text)
    assert formula_class(f) == cls
    assert is_cosafe(f) == (cls in ("co-safe", "both"))
    assert is_safe(f) == (cls in ("safe", "both"))


def test_require_cosafe_message_names_subformula_operator_and_column():
    with pytest.raises(FormulaClassError) as info:
        require_cosafe(parse("F p1 & (G q)"))
    e = info.value
    assert str(e) == "`G q` at column 9 is not allowed in the co-safe part: G is a safety operator"
    assert (e.operator, e.column, e.line) == ("G", 9, 1)
    assert to_string(e.subformula) == "G q"
    assert isinstance(e, ValueError)


@pytest.mark.parametrize("text, message", [
    ("F p & (q R r)",
     "`q R r` at column 8 is not allowed in the co-safe part: R is a safety operator"),
    ("p W q",
     "`p W q` at column 1 is not allowed in the co-safe part: W is a safety operator"),
    ("F (a & !F b)",
     "`G !b` at column 8 is not allowed in the co-safe part: G is a safety operator"),
    ("F a &\n  G b",
     "`G b` at line 2, column 3 is not allowed in the co-safe part: G is a safety operator"),
])
def test_require_cosafe_messages(text, message):
    with pytest.raises(FormulaClassError, match="^") as info:
        require_cosafe(parse(text))
    assert str(info.value) == message


@pytest.mark.parametrize("text, message", [
    ("G (p -> F q)",
     "`F q` at column 9 is not allowed in the safe part: F is a guarantee operator"),
    ("G p & (a U b)",
     "`a U b` at column 8 is not allowed in the safe part: U is a guarantee operator"),
    ("!(a W b)",
     "`(!a) M (!b)` at column 1 is not allowed in the safe part: M is a guarantee operator"),
])
def test_require_safe_messages(text, message):
    with pytest.raises(FormulaClassError) as info:
        require_safe(parse(text))
    assert str(info.value) == message


def test_require_returns_the_nnf():
    assert require_safe(parse("!(p U !q)")) == nnf(parse("!(p U !q)")) == parse("!p R q")
    assert require_cosafe(parse("X !G r")) == parse("X F !r")


def test_double_negation_keeps_the_inner_column():
    with pytest.raises(FormulaClassError) as info:
        require_cosafe(parse("!G r -> F s"))
    assert info.value.column == 2


def test_unparsed_formula_without_spans_has_no_column():
    with pytest.raises(FormulaClassError) as info:
        require_cosafe(Always(parse("p")))
    e = info.value
    assert e.column is None and str(e).startswith("`G p` is not allowed")


@pytest.mark.slow
@settings(max_examples=examples(300), deadline=None, derandomize=True)
@given(f=formulas(["p", "q"], max_leaves=8))
def test_classes_match_the_grammar_on_the_nnf(f):
    g = nnf(f)
    types = {type(h) for h in iter_subformulas(g)}
    assert is_cosafe(f) == (not types & {Always, Release, WeakUntil})
    assert is_safe(f) == (not types & {Eventually, Until, StrongRelease})
