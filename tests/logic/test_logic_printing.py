"""Printing: exact golden output and the round trip parse(to_string(f, style)) == f."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from logic_strategies import formulas
from ltlplan.logic.parser import parse
from ltlplan.logic.printing import STYLES, atom_to_string, to_string
from ltlplan.logic.syntax import Atom, Const, Not, Until, and_
from tiers import examples


@pytest.mark.parametrize("text, ascii_, unicode_, spot", [
    ("F p U q", "(F p) U q", "(◇p) U q", "(F p) U q"),
    ("a -> b -> c", "a -> (b -> c)", "a → (b → c)", "a -> (b -> c)"),
    ("a U b U c", "a U (b U c)", "a U (b U c)", "a U (b U c)"),
    ("!a U b", "(!a) U b", "(¬a) U b", "(!a) U b"),
    ("!a & b", "!a & b", "¬a ∧ b", "!a & b"),
    ("a & b | c", "(a & b) | c", "(a ∧ b) ∨ c", "(a & b) | c"),
    ("X F p", "X F p", "○◇p", "X F p"),
    ("[]<> p", "G F p", "□◇p", "G F p"),
    ("G (p -> X q)", "G (p -> (X q))", "□(p → (○q))", "G (p -> (X q))"),
    ("!(a & b) xor c", "(!(a & b)) xor c", "(¬(a ∧ b)) ⊕ c", "(!(a & b)) xor c"),
    ("true R false", "true R false", "true R false", "1 R 0"),
    ("a W (b M c)", "a W (b M c)", "a W (b M c)", "a W (b M c)"),
    ("a <-> !b", "a <-> !b", "a ↔ ¬b", "a <-> !b"),
    ('"x > 3" & "xor"', '"x > 3" & "xor"', '"x > 3" ∧ "xor"', '"x > 3" & "xor"'),
])
def test_golden_printing(text, ascii_, unicode_, spot):
    f = parse(text)
    assert (to_string(f), to_string(f, "unicode"), to_string(f, "spot")) == (ascii_, unicode_, spot)


def test_atom_quoting():
    assert [atom_to_string(n) for n in ["p", "p_1", "_q", "pUq", "true", "false", "xor", "F",
                                        "Goal", "1a", "x > 3", 'a"b', "a\\b", "",
                                        "tRUE", "first_match"]] == [
        "p", "p_1", "_q", "pUq", '"true"', '"false"', '"xor"', '"F"',
        '"Goal"', '"1a"', '"x > 3"', '"a\\"b"', '"a\\\\b"', '""', '"tRUE"',
        '"first_match"']


def test_unknown_style_lists_the_valid_ones():
    with pytest.raises(ValueError, match="ascii, unicode, spot"):
        to_string(Atom("p"), style="latex")


def test_printing_is_not_recursive():
    f = Atom("p")
    for _ in range(5000):
        f = Until(Not(f), Const(True))
    s = to_string(f)
    assert s.count("U") == 5000


@pytest.mark.slow
@pytest.mark.parametrize("style", STYLES)
@settings(max_examples=examples(300), deadline=None, derandomize=True)
@given(f=formulas())
def test_round_trip(style, f):
    assert parse(to_string(f, style)) == f


@settings(max_examples=examples(100), deadline=None, derandomize=True)
@given(f=formulas())
def test_styles_agree(f):
    assert parse(to_string(f, "unicode")) == parse(to_string(f, "spot")) == parse(to_string(f))


def test_flat_and_round_trips_flat():
    f = and_(Atom("a"), and_(Atom("b"), Atom("c")))
    assert to_string(f) == "a & b & c" and parse(to_string(f)) == f
