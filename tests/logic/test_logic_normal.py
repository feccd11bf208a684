"""nnf, simplify, atoms: dualities checked on lasso words, soundness by property tests."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings

from logic_strategies import SEM_ATOMS, formulas, lassos
from ltlplan.logic.normal import atoms, is_nnf, nnf, simplify
from ltlplan.logic.parser import parse
from ltlplan.logic.printing import to_string
from ltlplan.logic.semantics import holds_lasso
from ltlplan.logic.syntax import And, Atom, Not, Or, iter_subformulas
from tiers import examples

DUALITIES = [
    ("!X a", "X !a"),
    ("!F a", "G !a"),
    ("!G a", "F !a"),
    ("!(a U b)", "!a R !b"),
    ("!(a R b)", "!a U !b"),
    ("!(a W b)", "!a M !b"),
    ("!(a W b)", "!b U (!a & !b)"),
    ("!(a M b)", "!a W !b"),
    ("!(a M b)", "!b R (!a | !b)"),
    ("a W b", "b R (a | b)"),
    ("a M b", "b U (a & b)"),
    ("a W b", "(a U b) | G a"),
    ("a R b", "!(!a U !b)"),
    ("!(a & b)", "!a | !b"),
    ("!(a -> b)", "a & !b"),
    ("!(a <-> b)", "a xor b"),
]

ALL_LETTERS = [frozenset(s) for k in range(3) for s in itertools.combinations("ab", k)]


def _all_lassos(max_prefix=2, max_loop=2):
    for n in range(max_prefix + 1):
        for m in range(1, max_loop + 1):
            for word in itertools.product(ALL_LETTERS, repeat=n + m):
                yield list(word[:n]), list(word[n:])


@pytest.mark.parametrize("lhs, rhs", DUALITIES)
def test_duality_on_every_small_lasso(lhs, rhs):
    f, g = parse(lhs), parse(rhs)
    checked = 0
    for prefix, loop in _all_lassos():
        assert holds_lasso(f, prefix, loop) == holds_lasso(g, prefix, loop), (prefix, loop)
        checked += 1
    assert checked == 420  # sum over prefix 0..2, loop 1..2 of 4 ** (prefix + loop)


@pytest.mark.parametrize("text, expected", [
    ("!X a", "X !a"),
    ("!F a", "G !a"),
    ("!G a", "F !a"),
    ("!(a U b)", "(!a) R (!b)"),
    ("!(a R b)", "(!a) U (!b)"),
    ("!(a W b)", "(!a) M (!b)"),
    ("!(a M b)", "(!a) W (!b)"),
    ("a -> b", "!a | b"),
    ("!(a -> b)", "a & !b"),
    ("a <-> b", "(a & b) | (!a & !b)"),
    ("!(a <-> b)", "(a & !b) | (!a & b)"),
    ("a xor b", "(a & !b) | (!a & b)"),
    ("!(a xor b)", "(a & b) | (!a & !b)"),
    ("!!a", "a"),
    ("!true", "false"),
    ("!(a & (b | !c))", "!a | (!b & c)"),
    ("!(a | b) & c", "!a & !b & c"),
])
def test_nnf_golden(text, expected):
    assert to_string(nnf(parse(text))) == expected


def test_nnf_keeps_source_spans():
    text = "p & !F q"
    g = nnf(parse(text))
    assert isinstance(g, And)
    always = g.operands[1]
    assert to_string(always) == "G !q"
    assert always.span.column == 5            # the `!F q` it came from
    assert always.operand.operand.span.column == 8   # the atom q
    h = nnf(parse("!(a U G b)"))
    assert h.right.span.column == 7           # `F !b` comes from the `G b` at column 7


@pytest.mark.slow
@settings(max_examples=examples(300), deadline=None, derandomize=True)
@given(f=formulas(SEM_ATOMS, max_leaves=8), w=lassos)
def test_nnf_is_equivalent_and_normal(f, w):
    g = nnf(f)
    assert is_nnf(g)
    for h in iter_subformulas(g):
        if isinstance(h, (And, Or)):
            assert not any(isinstance(o, type(h)) for o in h.operands)  # still flat
    assert holds_lasso(g, *w) == holds_lasso(f, *w)


@pytest.mark.slow
@settings(max_examples=examples(300), deadline=None, derandomize=True)
@given(f=formulas(SEM_ATOMS, max_leaves=8), w=lassos)
def test_simplify_is_sound(f, w):
    assert holds_lasso(simplify(f), *w) == holds_lasso(f, *w)


@pytest.mark.parametrize("text, expected", [
    ("!!a", "a"),
    ("a & a", "a"),
    ("a | a | b", "a | b"),
    ("a & !a", "false"),
    ("a | !a", "true"),
    ("F F a", "F a"),
    ("G G a", "G a"),
    ("F G F a", "G F a"),
    ("G F G a", "F G a"),
    ("true U a", "F a"),
    ("false R a", "G a"),
    ("a W false", "G a"),
    ("a M true", "F a"),
    ("X true", "true"),
    ("X false", "false"),
    ("G true", "true"),
    ("F false", "false"),
    ("a U true", "true"),
    ("a U false", "false"),
    ("false U a", "a"),
    ("a R false", "false"),
    ("true R a", "a"),
    ("true W a", "true"),
    ("false M a", "false"),
    ("a U a", "a"),
    ("a & true & (b | false)", "a & b"),
    ("a & false", "false"),
    ("true -> a", "a"),
    ("a -> false", "!a"),
    ("false -> a", "true"),
    ("a <-> true", "a"),
    ("a xor true", "!a"),
    ("a xor a", "false"),
    ("!!(true U F F p) & p", "(F p) & p"),
    ("p U (q & !!q)", "p U q"),
])
def test_simplify_golden(text, expected):
    assert to_string(simplify(parse(text))) == expected


def test_simplify_keeps_spans_and_is_idempotent_on_examples():
    f = parse("p & (true U q)")
    s = simplify(f)
    assert to_string(s) == "p & (F q)"
    assert s.operands[1].span.column == 6
    assert simplify(s) == s


def test_atoms():
    assert atoms(parse('F p1 & (!p2 U "x > 3") & G true')) == frozenset({"p1", "p2", "x > 3"})
    assert atoms(parse("true")) == frozenset()
    assert isinstance(atoms(parse("p")), frozenset)


def test_rewrites_are_iterative():
    f = Atom("p")
    for _ in range(3000):
        f = Not(f)
    assert nnf(f) == Atom("p") and simplify(f) == Atom("p")
    assert atoms(f) == {"p"}
