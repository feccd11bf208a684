"""Reference semantics against hand-computed truth tables for every operator."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from logic_strategies import SEM_ATOMS, formulas, lassos, traces
from ltlplan.logic.parser import parse
from ltlplan.logic.semantics import holds_lasso, holds_ltlf, truth_lasso, truth_ltlf
from tiers import examples

# W1 = {a} {a,b} {} ({a} {b})^ω : positions 0..4, the successor of 4 is 3
W1 = ([{"a"}, {"a", "b"}, set()], [{"a"}, {"b"}])

LASSO_TABLE = [
    ("a", [1, 1, 0, 1, 0]),
    ("b", [0, 1, 0, 0, 1]),
    ("true", [1, 1, 1, 1, 1]),
    ("false", [0, 0, 0, 0, 0]),
    ("!a", [0, 0, 1, 0, 1]),
    ("a & b", [0, 1, 0, 0, 0]),
    ("a | b", [1, 1, 0, 1, 1]),
    ("a -> b", [0, 1, 1, 0, 1]),
    ("a <-> b", [0, 1, 1, 0, 0]),
    ("a xor b", [1, 0, 0, 1, 1]),
    ("X a", [1, 0, 1, 0, 1]),
    ("X b", [1, 0, 0, 1, 0]),
    ("F a", [1, 1, 1, 1, 1]),
    ("G a", [0, 0, 0, 0, 0]),
    ("G (a | b)", [0, 0, 0, 1, 1]),
    ("F (a & b)", [1, 1, 0, 0, 0]),
    ("a U b", [1, 1, 0, 1, 1]),
    ("a R b", [0, 1, 0, 0, 0]),
    ("a W b", [1, 1, 0, 1, 1]),
    ("a M b", [0, 1, 0, 0, 0]),
    ("!b U a", [1, 1, 1, 1, 0]),
    ("G F a", [1, 1, 1, 1, 1]),
    ("F G b", [0, 0, 0, 0, 0]),
]


@pytest.mark.parametrize("text, expected", LASSO_TABLE)
def test_lasso_truth_table(text, expected):
    assert truth_lasso(parse(text), *W1) == [bool(x) for x in expected]


# words that separate the strong and weak operators: b forever, a never
@pytest.mark.parametrize("text, prefix, loop, expected", [
    ("a R b", [], [{"b"}], True),
    ("a M b", [], [{"b"}], False),
    ("b W a", [], [{"b"}], True),
    ("b U a", [], [{"b"}], False),
    ("G b", [{"b"}], [{"b"}], True),
    ("F a", [{"b"}], [{"b"}], False),
    ("X X X a", [{"b"}], [set(), {"a"}], False),      # positions: 0 1 2 1 2 ... -> 3rd is index 1
    ("X X a", [{"b"}], [set(), {"a"}], True),
    ("G F a", [], [set(), {"a"}], True),
    ("F G a", [], [set(), {"a"}], False),
    ("F G a", [set()], [{"a"}], True),
    ("a U b", [{"a"}] * 4, [{"b"}], True),
    ("a U b", [{"a"}] * 4, [set(), {"b"}], False),
    ("a M b", [{"b"}], [{"a", "b"}], True),
])
def test_lasso_cases(text, prefix, loop, expected):
    assert holds_lasso(parse(text), prefix, loop) is expected


# T = {a} {a,b} {} {b}
T = [{"a"}, {"a", "b"}, set(), {"b"}]

LTLF_TABLE = [
    ("a", [1, 1, 0, 0]),
    ("!a", [0, 0, 1, 1]),
    ("a -> b", [0, 1, 1, 1]),
    ("a <-> b", [0, 1, 1, 0]),
    ("a xor b", [1, 0, 0, 1]),
    ("X a", [1, 0, 0, 0]),
    ("X true", [1, 1, 1, 0]),
    ("!X true", [0, 0, 0, 1]),
    ("F a", [1, 1, 0, 0]),
    ("F b", [1, 1, 1, 1]),
    ("G a", [0, 0, 0, 0]),
    ("G b", [0, 0, 0, 1]),
    ("a U b", [1, 1, 0, 1]),
    ("b U a", [1, 1, 0, 0]),
    ("a R b", [0, 1, 0, 1]),
    ("b W a", [1, 1, 0, 1]),
    ("a W b", [1, 1, 0, 1]),
    ("a M b", [0, 1, 0, 0]),
    ("b M a", [1, 1, 0, 0]),
]


@pytest.mark.parametrize("text, expected", LTLF_TABLE)
def test_ltlf_truth_table(text, expected):
    assert truth_ltlf(parse(text), T) == [bool(x) for x in expected]


@pytest.mark.parametrize("text, word, expected", [
    ("X b", [{"b"}], False),           # strong next: false at the last position
    ("!X b", [{"b"}], True),
    ("G b", [{"b"}], True),
    ("G false", [{"b"}], False),
    ("F b", [set()], False),
    ("a R b", [{"b"}], True),          # weak: b up to the end suffices
    ("a M b", [{"b"}], False),         # strong: a must occur
    ("a W b", [{"a"}], True),
    ("a U b", [{"a"}], False),
    ("F(!p & (X q | X !q))", [set()], False),   # informative prefixes need two letters
    ("F(!p & (X q | X !q))", [set(), set()], True),
])
def test_ltlf_cases(text, word, expected):
    assert holds_ltlf(parse(text), word) is expected


def test_empty_trace_is_rejected():
    with pytest.raises(ValueError, match="non-empty"):
        holds_ltlf(parse("G p"), [])


def test_empty_loop_is_rejected():
    with pytest.raises(ValueError, match="non-empty"):
        holds_lasso(parse("G p"), [{"p"}], [])


def test_letters_must_be_sets_not_strings():
    with pytest.raises(TypeError, match="set of atom names"):
        holds_lasso(parse("p"), [], ["p"])


def test_unrolling_the_loop_changes_nothing():
    f = parse("G (a -> F b) & (a U (b R !a))")
    prefix, loop = [{"a"}], [{"b"}, {"a"}, set()]
    for k in range(3):
        assert holds_lasso(f, prefix + loop * k, loop) == holds_lasso(f, prefix, loop)
        assert holds_lasso(f, prefix, loop * (k + 1)) == holds_lasso(f, prefix, loop)


@pytest.mark.slow
@settings(max_examples=examples(200), deadline=None, derandomize=True)
@given(f=formulas(SEM_ATOMS, max_leaves=8), w=lassos)
def test_lasso_unrolling_invariance_random(f, w):
    prefix, loop = w
    v = holds_lasso(f, prefix, loop)
    assert holds_lasso(f, prefix + loop, loop) == v
    assert holds_lasso(f, prefix[:0] + prefix + loop[:1], loop[1:] + loop[:1]) == v


@pytest.mark.slow
@settings(max_examples=examples(200), deadline=None, derandomize=True)
@given(w=traces)
def test_finite_trace_identities(w):
    # identities that hold in LTLf (strong next, weak operators as the duals)
    for text in ["F p <-> !G !p", "(p R q) <-> !(!p U !q)", "(p W q) <-> ((p U q) | G p)",
                 "(p M q) <-> (q U (p & q))", "(p U q) <-> (q | (p & X (p U q)))",
                 "(p R q) <-> (q & (p | !X !(p R q)))"]:
        assert holds_ltlf(parse(text), w), text
