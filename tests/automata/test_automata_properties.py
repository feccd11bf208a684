"""Property tests of translate() against the reference semantics on words.

Oracles (ltlplan.logic.semantics, independent of the translator):

- accepted ``w`` (good prefix): every lasso ``w . u . v^omega`` with short
  ``u``, ``v`` satisfies the formula (all of them, exhaustively, up to a bound);
- rejected ``w``: the automaton must *exhibit* a continuation that never gets
  accepted (a lasso through non-accepting states), and holds_lasso must confirm
  that this infinite word falsifies the formula;
- informative prefixes (holds_ltlf) are accepted; acceptance is kept by extension.

The same for ``prefixes="bad"`` on safe formulas (with satisfy/falsify swapped).
Plus, independently of the minimiser: completeness (guards partition the
letters and agree with step) and minimality (no two states have the same
language: a product breadth-first search per pair of states).
"""

from __future__ import annotations

import pytest

from collections import deque
from itertools import combinations, product

from hypothesis import given, settings, strategies as st

from ltlplan.automata import Automaton, translate
from ltlplan.logic.semantics import holds_lasso, holds_ltlf
from ltlplan.logic.syntax import (Always, Atom, Eventually, Next, Not, Release, StrongRelease,
                                  Until, WeakUntil, and_, or_)
from tiers import examples

ATOMS = ("a", "b", "c", "d")
SETTINGS = settings(max_examples=examples(70), deadline=None, derandomize=True)


@st.composite
def formulas(draw, size: int, safe: bool):
    """Random co-safe (or safe) formulas in NNF over up to 4 atoms, with ``size`` operators."""
    if size <= 0:
        a = Atom(draw(st.sampled_from(ATOMS)))
        return a if draw(st.booleans()) else Not(a)
    unary = [Next, Always] if safe else [Next, Eventually]
    binary = [Release, WeakUntil] if safe else [Until, StrongRelease]
    op = draw(st.sampled_from(["&", "|", "u", "b", "b"]))
    if op == "u":
        return draw(st.sampled_from(unary))(draw(formulas(size - 1, safe)))
    k = draw(st.integers(0, size - 1))
    left, right = draw(formulas(k, safe)), draw(formulas(size - 1 - k, safe))
    if op == "&":
        return and_(left, right)
    if op == "|":
        return or_(left, right)
    return draw(st.sampled_from(binary))(left, right)


def sized(safe: bool):
    return st.integers(0, 12).flatmap(lambda n: formulas(n, safe))


def all_letters(atoms):
    return [frozenset(c) for k in range(len(atoms) + 1) for c in combinations(atoms, k)]


words = st.lists(st.frozensets(st.sampled_from(ATOMS)), max_size=5)


def short_lassos(letters):
    """All (u, v) with |u| + |v| <= 2 (|v| >= 1) for up to 8 letters, fewer for 16."""
    bound = 2 if len(letters) <= 8 else 1
    for total in range(1, bound + 1):
        for k in range(1, total + 1):  # k = |v|
            for u in product(letters, repeat=total - k):
                for v in product(letters, repeat=k):
                    yield list(u), list(v)


def letter_of(a, q, s):
    """Some letter leading from q to s (the positive literals of the guard's first cube)."""
    from ltlplan.logic.syntax import And, Atom, Or

    g = a.guard(q, s)
    cube = g.operands[0] if isinstance(g, Or) else g
    lits = cube.operands if isinstance(cube, And) else (cube,)
    letter = frozenset(x.name for x in lits if isinstance(x, Atom))
    assert a.step(q, letter) == s
    return letter


def avoiding_lasso(a, q):
    """A lasso (u, v) from the non-accepting state q that never visits an accepting state."""
    path, index = [], {}
    while q not in index:
        index[q] = len(path)
        nxt = [s for s in a.successors(q) if s not in a.accepting]
        assert nxt, f"non-accepting state {q} with only accepting successors"
        s = nxt[0]
        path.append((q, letter_of(a, q, s)))
        q = s
    i = index[q]
    return [x for _, x in path[:i]], [x for _, x in path[i:]]


def check_word(f, a, w, want: bool):
    """``want``: the value of f on continuations of an accepted word (True: good, False: bad)."""
    letters = all_letters(sorted({x for x in a.atoms}))
    q = a.run(w)
    if q in a.accepting:
        for u, v in short_lassos(letters):
            assert holds_lasso(f, w + u, v) is want, (w, u, v)
    else:
        u, v = avoiding_lasso(a, q)
        assert holds_lasso(f, w + u, v) is (not want), (w, u, v)


@pytest.mark.slow
@SETTINGS
@given(sized(safe=False), st.lists(words, min_size=1, max_size=3))
def test_good_prefixes_match_semantics(f, ws):
    a = translate(f)
    for w in ws:
        w = list(w)
        check_word(f, a, w, True)
        if w and holds_ltlf(f, w):  # informative good prefixes are good prefixes
            assert a.accepts(w)
        if a.accepts(w):  # acceptance is kept by extension
            for x in all_letters(a.atoms)[:6]:
                assert a.accepts(w + [x])


@pytest.mark.slow
@SETTINGS
@given(sized(safe=True), st.lists(words, min_size=1, max_size=3))
def test_bad_prefixes_match_semantics(f, ws):
    a = translate(f, prefixes="bad")
    for w in ws:
        w = list(w)
        check_word(f, a, w, False)
        if w and not holds_ltlf(f, w) and _informative_bad(f, w):
            assert a.accepts(w)
        if a.accepts(w):
            for x in all_letters(a.atoms)[:6]:
                assert a.accepts(w + [x])


def _informative_bad(f, w):
    # for a safe f, ``w`` violates it informatively iff the LTLf reading of NNF(!f)
    # (strong next) holds; that is holds_ltlf(Not(f)) only when f has no X
    from ltlplan.logic.syntax import iter_subformulas
    return not any(isinstance(g, Next) for g in iter_subformulas(f))


def check_complete_and_minimal(a):
    letters = all_letters(a.atoms)
    for q in a.states:
        succ = a.successors(q)
        for x in letters:
            hits = [s for s in succ if holds_ltlf(a.guard(q, s), [x])]
            assert hits == [a.step(q, x)], (q, x, hits)
    # minimality: every pair of states is told apart by some word (product BFS)
    for q1, q2 in combinations(a.states, 2):
        seen = {(q1, q2)}
        todo = deque([(q1, q2)])
        found = False
        while todo and not found:
            x1, x2 = todo.popleft()
            if (x1 in a.accepting) != (x2 in a.accepting):
                found = True
                break
            for x in letters:
                nxt = (a.step(x1, x), a.step(x2, x))
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        assert found, f"states {q1} and {q2} have the same language"
    # every state is reachable (BFS numbering covers all states)
    reach, todo = {0}, [0]
    while todo:
        q = todo.pop()
        for s in a.successors(q):
            if s not in reach:
                reach.add(s)
                todo.append(s)
    assert reach == set(a.states)


@pytest.mark.slow
@settings(max_examples=examples(40), deadline=None, derandomize=True)
@given(sized(safe=False))
def test_random_cosafe_complete_and_minimal(f):
    check_complete_and_minimal(translate(f))


@pytest.mark.slow
@settings(max_examples=examples(25), deadline=None, derandomize=True)
@given(sized(safe=True))
def test_random_safe_complete_and_minimal(f):
    check_complete_and_minimal(translate(f, prefixes="bad"))


FAMILIES = [
    "F p1 & F p2 & F p3 & F p4 & F p5",
    "F(p1 & F(p2 & F(p3 & F(p4 & F p5))))",
    "p1 U (p2 U (p3 U (p4 U p5)))",
    "(((p1 U p2) U p3) U p4) U p5",
    "F(p1 & X(p2 & X(p3 & X(p4 & X p5))))",
    "F p2 & (!p2 U p1)",
    "F(!p & (X q | X !q))",
    "F(p1 & F(p2 & F p3)) & (!p2 U p1) & (!p3 U p2)",
]


@pytest.mark.slow
def test_families_complete_and_minimal():
    for text in FAMILIES:
        check_complete_and_minimal(translate(text))
    for text in ("G p", "G(p -> X q)", "G(a -> X(b W c)) & G !d"):
        check_complete_and_minimal(translate(text, prefixes="bad"))


def test_fixpoint_acceptance_beyond_informative():
    # ``F(!p & (X q | X !q))``: {} is good (any next letter does) but not informative
    a = translate("F(!p & (X q | X !q))")
    assert a.accepts([set()]) and not holds_ltlf(Eventually(and_(Not(Atom("p")), or_(
        Next(Atom("q")), Next(Not(Atom("q")))))), [set()])
    # ``X(p | !p)`` is valid after any first letter and so accepts every one-letter word
    b = translate("X(p | !p) & F q")
    assert b.accepts([{"q"}]) and not b.accepts([set()])


@pytest.mark.slow
@settings(max_examples=examples(60), deadline=None, derandomize=True)
@given(sized(safe=False))
def test_shortcuts_do_not_change_the_minimal_automaton(f):
    # The minimal DFA (with its canonical numbering) is unique, so the construction's
    # shortcuts must not change it: states merged by syntactic implications, and the
    # fingerprint-based initial partition of the minimiser.
    import importlib

    tr = importlib.import_module("ltlplan.automata.translate")
    reference = translate(f)
    saved = (tr._Progression._implication_closure, tr._fingerprint_blocks)
    try:
        tr._Progression._implication_closure = lambda self: ({}, {})
        tr._fingerprint_blocks = lambda nodes, roots, acc, m, max_iter=200: [int(a) for a in acc]
        plain = translate(f)
    finally:
        tr._Progression._implication_closure, tr._fingerprint_blocks = saved
    assert plain == reference
    # the search for implications used on large formulas (nearest temporal descendants,
    # a step budget per pair) finds fewer of them: the automaton is the same
    limit = tr._Progression.PAIRWISE_LIMIT
    try:
        tr._Progression.PAIRWISE_LIMIT = 1
        assert translate(f) == reference
    finally:
        tr._Progression.PAIRWISE_LIMIT = limit


def test_fingerprints_on_larger_automata_match_plain_moore():
    import importlib

    tr = importlib.import_module("ltlplan.automata.translate")
    texts = ["((((((p1 U p2) U p3) U p4) U p5) U p6) U p7) U p8",
             "F(p1 & X(p2 & X(p3 & X(p4 & X(p5 & X(p6 & X(p7 & X p8)))))))",
             "F p1 & F p2 & F p3 & F p4 & F p5 & (p6 U p7) & F(p8 & X p1)"]
    saved = tr._fingerprint_blocks
    for text in texts:
        a = translate(text)
        assert a.num_states > 64  # the fingerprint path is used
        try:
            tr._fingerprint_blocks = lambda nodes, roots, acc, m, max_iter=200: [int(x) for x in acc]
            b = translate(text)
        finally:
            tr._fingerprint_blocks = saved
        assert a == b


def _partition(block):
    groups = {}
    for q, b in enumerate(block):
        groups.setdefault(b, []).append(q)
    return sorted(map(tuple, groups.values()))


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 40), st.integers(0, 3), st.integers(1, 3), st.randoms(use_true_random=False))
def test_hopcroft_refinement_gives_moores_partition(n, atoms, blocks, rnd):
    # refine (Hopcroft with symbolic splitters) against refine_moore on random diagrams
    from ltlplan.automata._minimize import intern_node, refine, refine_hopcroft, refine_moore

    unique, nodes = {}, []

    def diagram(level):
        if level == atoms or rnd.random() < 0.2:
            return ~rnd.randrange(n)
        return intern_node(level, diagram(level + 1), diagram(level + 1), unique, nodes)

    roots = [diagram(0) for _ in range(n)]
    block = [rnd.randrange(blocks) for _ in range(n)]
    want = _partition(refine_moore(nodes, roots, list(block)))
    assert _partition(refine_hopcroft(nodes, roots, list(block))) == want
    assert _partition(refine(nodes, roots, list(block))) == want
    # the hand-over: one Moore round, then Hopcroft from the partition reached
    from ltlplan.automata import _minimize

    saved = _minimize.MOORE_ROUNDS, _minimize.HOPCROFT_STATES
    _minimize.MOORE_ROUNDS, _minimize.HOPCROFT_STATES = 1, 0
    try:
        assert _partition(refine(nodes, roots, list(block))) == want
    finally:
        _minimize.MOORE_ROUNDS, _minimize.HOPCROFT_STATES = saved


def test_a_long_hoa_chain_is_read_in_linear_time():
    # main: from_hoa of a 10,000-state chain (300 KB) took 63 s (Moore's rounds: quadratic)
    import time

    def chain(n):
        body = "".join(f"State: {i}{' {0}' if i == n - 1 else ''}\n[0] {min(i + 1, n - 1)}\n[!0] {i}\n"
                       for i in range(n))
        return f'HOA: v1\nStates: {n}\nStart: 0\nAP: 1 "p"\nAcceptance: 1 Inf(0)\n--BODY--\n{body}--END--\n'

    t0 = time.process_time()
    small = Automaton.from_hoa(chain(1000))
    t_small = time.process_time() - t0
    t0 = time.process_time()
    big = Automaton.from_hoa(chain(10000))
    t_big = time.process_time() - t0
    assert small.num_states == 1000 and big.num_states == 10000  # nothing merges in a chain
    assert big.accepts([{"p"}] * 9999) and not big.accepts([{"p"}] * 9998)
    assert t_big < 30 * max(t_small, 0.01)  # 10x the states: about 10x the time, not 100x
