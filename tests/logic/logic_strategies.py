"""Hypothesis strategies shared by the logic tests (imported as a plain module)."""

from __future__ import annotations

from hypothesis import strategies as st

from ltlplan.logic.syntax import (FALSE, TRUE, Always, Atom, Equiv, Eventually, Implies, Next, Not,
                                  Release, StrongRelease, Until, WeakUntil, Xor, and_, or_)

#: names that exercise quoting: plain, keyword-like, operator-like, with spaces and escapes
ATOM_NAMES = ["p", "q", "r", "p1", "_x", "pUq", "xor", "true", "F", "x > 3", 'a"b', "back\\slash"]
#: the atoms used when formulas are evaluated on words
SEM_ATOMS = ["p", "q", "r"]

UNARY = [Not, Next, Eventually, Always]
BINARY = [Implies, Equiv, Xor, Until, Release, WeakUntil, StrongRelease]


def formulas(names=ATOM_NAMES, max_leaves=10):
    """Random formulas; And/Or built with and_/or_ so that they are flat."""
    leaves = st.one_of(st.sampled_from(names).map(Atom), st.sampled_from([TRUE, FALSE]))

    def extend(children):
        return st.one_of(
            st.tuples(st.sampled_from(UNARY), children).map(lambda t: t[0](t[1])),
            st.tuples(st.sampled_from(BINARY), children, children).map(lambda t: t[0](t[1], t[2])),
            st.lists(children, min_size=2, max_size=3).map(lambda xs: and_(*xs)),
            st.lists(children, min_size=2, max_size=3).map(lambda xs: or_(*xs)),
        )

    return st.recursive(leaves, extend, max_leaves=max_leaves)


letters = st.frozensets(st.sampled_from(SEM_ATOMS))
lassos = st.tuples(st.lists(letters, max_size=3), st.lists(letters, min_size=1, max_size=3))
traces = st.lists(letters, min_size=1, max_size=5)
