"""Büchi automata of LTL formulas: languages against the lasso semantics, sizes, HOA."""

from __future__ import annotations

import pathlib
import sys
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ltlplan.automata import BuchiAutomaton, translate_buchi
from ltlplan.errors import AutomatonTooLargeError, HOAError, InvalidArgumentError
from ltlplan.logic import holds_lasso, parse
from ltlplan.logic.printing import to_string

sys.path.insert(0, str(pathlib.Path(__file__).parent.parent / "logic"))
from logic_strategies import SEM_ATOMS, formulas, lassos  # noqa: E402
from tiers import examples  # noqa: E402

HC = list(HealthCheck)
WORDS = st.lists(lassos, min_size=8, max_size=8)


def _check_language(f, words, state_based):
    a = translate_buchi(f, state_based=state_based)
    assert (a.num_sets == 1) if state_based else True
    for u, v in words:
        want = holds_lasso(f, u, v)
        assert a.accepts_lasso(u, v) == want, (to_string(f), state_based, u, v, a.to_hoa())
    return a


# -- the language: the automaton accepts u v^omega iff the reference semantics says it holds ---
@settings(max_examples=examples(30), deadline=None, derandomize=True, suppress_health_check=HC)
@given(formulas(SEM_ATOMS, max_leaves=7), WORDS, st.booleans())
def test_language_fast_tier(f, words, state_based):
    """The fast tier's share: 240 formula/word pairs."""
    _check_language(f, words, state_based)


@pytest.mark.slow
@settings(max_examples=examples(150), deadline=None, derandomize=True, suppress_health_check=HC)
@given(formulas(SEM_ATOMS, max_leaves=9), WORDS)
def test_state_based_language(f, words):
    _check_language(f, words, True)


@pytest.mark.slow
@settings(max_examples=examples(150), deadline=None, derandomize=True, suppress_health_check=HC)
@given(formulas(SEM_ATOMS, max_leaves=9), WORDS)
def test_generalized_language_and_degeneralized(f, words):
    a = _check_language(f, words, False)
    d = a.degeneralize()
    assert d.state_based and d.num_sets == 1
    for u, v in words:
        assert d.accepts_lasso(u, v) == a.accepts_lasso(u, v)


@pytest.mark.slow
@settings(max_examples=examples(500), deadline=None, derandomize=True, suppress_health_check=HC)
@given(formulas(SEM_ATOMS, max_leaves=14), WORDS, st.booleans())
def test_language_large(f, words, state_based):
    """4,000 formula/word pairs on larger formulas (about 25 s)."""
    _check_language(f, words, state_based)


def _recurrence_formulas():
    """Random formulas rich in G F, F G, X F, X G and Boolean mixtures of them."""
    from ltlplan.logic.syntax import Always, Eventually, Next, Not, Release, Until, and_, or_

    leaves = st.sampled_from([parse(x) for x in ("p", "q", "r", "!p", "!q")])
    wrap = [lambda x: Always(Eventually(x)), lambda x: Eventually(Always(x)),
            lambda x: Next(Eventually(x)), lambda x: Next(Always(x)), Next, Eventually, Always,
            Not]

    def extend(children):
        return st.one_of(
            st.tuples(st.sampled_from(wrap), children).map(lambda t: t[0](t[1])),
            st.lists(children, min_size=2, max_size=3).map(lambda xs: and_(*xs)),
            st.lists(children, min_size=2, max_size=3).map(lambda xs: or_(*xs)),
            st.tuples(children, children).map(lambda t: Until(*t)),
            st.tuples(children, children).map(lambda t: Release(*t)),
            st.tuples(children, children).map(lambda t: or_(Always(t[0]), Until(*t))),
            st.tuples(children, children).map(lambda t: and_(Eventually(t[0]), Release(*t))),
        )

    return st.recursive(leaves, extend, max_leaves=7)


@pytest.mark.slow
@settings(max_examples=examples(150), deadline=None, derandomize=True, suppress_health_check=HC)
@given(_recurrence_formulas(), st.lists(lassos, min_size=20, max_size=20))
def test_recurrence_rewrites_and_language(f, words):
    """The rewrites of G F / F G / X keep the meaning, and so does the automaton."""
    from ltlplan.automata.buchi import _rewrite_suspendable
    from ltlplan.logic import nnf, simplify

    g = _rewrite_suspendable(simplify(nnf(f)))
    for u, v in words:
        assert holds_lasso(g, u, v) == holds_lasso(f, u, v), (to_string(f), to_string(g), u, v)
    _check_language(f, words[:8], True)
    _check_language(f, words[:8], False)


@pytest.mark.parametrize("text, rewritten", [
    ("G (p0 & X (F (p1 & X (F (p2 & X F p3)))))", "G p0 & G F p1 & G F p2 & G F p3"),
    ("G F a -> G F b", "F (G !a | G F b)"),
    ("F G a & F G b", "F G (a & b)"),
    ("X G F a", "G F a"),
    ("G F (a & X b)", "G F (a & X b)"),           # not split: X b is not eventual
    ("F G (a | X G b)", "F G a | F G b"),
    ("G (a & X F b)", "G a & G F b"),
    ("G a | (a U b) | c", "(a W b) | c"),
    ("F a & (a R b) & c", "(a M b) & c"),
    ("G a | (b U c)", "G a | (b U c)"),           # different left operands: kept
])
def test_recurrence_rewrites(text, rewritten):
    from ltlplan.automata.buchi import _rewrite_suspendable
    from ltlplan.logic import nnf, simplify

    got = _rewrite_suspendable(simplify(nnf(parse(text))))
    want = simplify(nnf(parse(rewritten)))
    assert sorted(map(to_string, got.operands if type(got) is type(want) and hasattr(got, "operands")
                      else [got])) == \
        sorted(map(to_string, want.operands if type(got) is type(want) and hasattr(want, "operands")
                   else [want]))


@pytest.mark.parametrize("text, accepted, rejected", [
    ("G F p", ([], [{"p"}, set()]), ([{"p"}], [set()])),
    ("F G p", ([set(), {"p"}], [{"p"}]), ([], [{"p"}, set()])),
    ("G (p -> F q)", ([{"p"}], [{"q"}, set()]), ([{"q"}], [{"p"}])),
    ("G F p -> G F q", ([], [{"p"}, {"q"}]), ([], [{"p"}])),
    ("p U q", ([{"p"}, {"q"}], [set()]), ([], [{"p"}])),
    ("p W q", ([], [{"p"}]), ([{"p"}, set()], [{"q"}])),
    ("p M q", ([{"q"}], [{"p", "q"}]), ([], [{"q"}])),
    ("X X p", ([set(), set(), {"p"}], [set()]), ([set(), {"p"}], [set()])),
])
def test_hand_checked_words(text, accepted, rejected):
    for sb in (True, False):
        a = translate_buchi(text, state_based=sb)
        assert a.accepts_lasso(*accepted) and holds_lasso(parse(text), *accepted)
        assert not a.accepts_lasso(*rejected) and not holds_lasso(parse(text), *rejected)


def test_atoms_outside_the_formula_are_ignored():
    a = translate_buchi("G F p")
    assert a.accepts_lasso([{"zz"}], [{"p", "other"}])
    assert a.successors(0, {"p", "zz"}) == a.successors(0, {"p"})


# -- sizes (Spot's ltl2tgba -B / ltl2tgba in the comments) ------------------------------------
@pytest.mark.parametrize("text, buchi, tgba", [
    ("G F a", 2, 1),            # Spot: 2, 1
    ("F G a", 2, 2),            # Spot: 2, 2
    ("G F a & G F b", 3, 1),    # Spot: 3, 1 (2 sets)
    ("G (a -> F b)", 2, 2),     # Spot: 2, 2
    ("G F a -> G F b", 4, 3),   # Spot: 4, 3
    ("F a", 2, 2),
    ("a U b", 2, 2),
    ("G a", 1, 1),
    ("true", 1, 1),
    ("false", 1, 1),
])
def test_sizes(text, buchi, tgba):
    assert translate_buchi(text).num_states <= buchi
    assert translate_buchi(text, state_based=False).num_states <= tgba


def test_generalized_sets():
    a = translate_buchi("G F a & G F b & G F c", state_based=False)
    assert (a.num_states, a.num_sets) == (1, 3)
    assert translate_buchi("G F a & G F b & G F c").num_states == 4


def test_empty_language():
    for text in ("false", "G a & F !a", "F G a & G F !a"):
        a = translate_buchi(text)
        assert a.is_empty() and a.num_states == 1 and a.num_edges == 0
    assert not translate_buchi("G F a").is_empty()
    # read from HOA (not trimmed): a cycle without the mark, an accepting state unreachable
    text = """HOA: v1
States: 3
Start: 0
AP: 1 "p"
Acceptance: 1 Inf(0)
--BODY--
State: 0
[0] 0
[!0] 1
State: 1
[t] 1
State: 2 {0}
[t] 2
--END--"""
    a = BuchiAutomaton.from_hoa(text)
    assert a.is_empty() and not a.accepts_lasso([], [{"p"}, set()])
    assert not BuchiAutomaton.from_hoa(text.replace("[t] 1", "[t] 2")).is_empty()


def test_ten_recurrences_under_a_second():
    f = " & ".join(f"G F p{i}" for i in range(10))
    # CPU time of this process: the machine running the suite may be shared
    t = time.process_time()
    g = translate_buchi(f, state_based=False)
    t1 = time.process_time()
    b = translate_buchi(f)
    t2 = time.process_time()
    assert t1 - t < 1.0 and t2 - t1 < 1.0, (t1 - t, t2 - t1)
    assert (g.num_states, g.num_sets) == (1, 10)
    assert b.num_states == 11
    everything = [{f"p{i}" for i in range(10)}]
    assert b.accepts_lasso([], everything) and g.accepts_lasso([], everything)
    assert not b.accepts_lasso([], [{f"p{i}" for i in range(9)}])


@pytest.mark.slow
def test_limits_and_bad_arguments():
    with pytest.raises(AutomatonTooLargeError) as e:
        translate_buchi(" & ".join(f"F p{i}" for i in range(8)), max_states=10)
    assert e.value.limit == 10
    with pytest.raises(InvalidArgumentError, match="max_states"):
        translate_buchi("F p", max_states=0)
    # 2**40 combinations in the first state: refused early, not enumerated
    t = time.process_time()
    with pytest.raises(AutomatonTooLargeError, match="edges"):
        translate_buchi(" & ".join(f"F p{i}" for i in range(40)))
    assert time.process_time() - t < 10
    with pytest.raises(InvalidArgumentError, match="nested"):
        translate_buchi("X " * 500 + "p")
    with pytest.raises(TypeError):
        translate_buchi(3)  # type: ignore[arg-type]
    with pytest.raises(InvalidArgumentError, match="loop"):
        translate_buchi("F p").accepts_lasso([{"p"}], [])
    with pytest.raises(TypeError, match="letter"):
        translate_buchi("F p").accepts_lasso([], ["p"])


# -- HOA ------------------------------------------------------------------------------------
def test_hoa_headers():
    b = translate_buchi("G F a & G F b").to_hoa()
    assert "acc-name: Buchi\nAcceptance: 1 Inf(0)\n" in b and "state-acc" in b
    assert "State: 0 {0}" in b or "{0}\n" in b
    g = translate_buchi("G F a & G F b", state_based=False).to_hoa()
    assert "acc-name: generalized-Buchi 2\nAcceptance: 2 Inf(0)&Inf(1)\n" in g
    assert "trans-acc" in g and "{0 1}" in g
    s = translate_buchi("G a", state_based=False).to_hoa()
    assert "acc-name: all\nAcceptance: 0 t\n" in s


@pytest.mark.slow
@settings(max_examples=examples(80), deadline=None, derandomize=True, suppress_health_check=HC)
@given(formulas(SEM_ATOMS, max_leaves=8), st.booleans(), WORDS)
def test_hoa_round_trip(f, state_based, words):
    a = translate_buchi(f, state_based=state_based)
    b = BuchiAutomaton.from_hoa(a.to_hoa())
    assert b.to_hoa() == a.to_hoa()
    assert (b.num_states, b.num_sets, b.state_based, b.formula) == \
        (a.num_states, a.num_sets, a.state_based, a.formula)
    for u, v in words:
        assert b.accepts_lasso(u, v) == a.accepts_lasso(u, v)


SPOT_STYLE = """HOA: v1
name: "G F a -> G F b"
States: 3
Start: 0
AP: 2 "b" "a"
Alias: @b 0
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels state-acc complete
--BODY--
State: 0
[t] 0
[!1] 1
[@b] 2
State: 1 /* FG !a */
[!1] 1
State: 2 {0}
[@b] 2
[!@b] 0
--END--
"""


def test_reads_a_nondeterministic_spot_style_automaton():
    a = BuchiAutomaton.from_hoa(SPOT_STYLE)
    assert a.atoms == ("a", "b") and a.num_states == 3 and a.state_based
    assert a.accepting == frozenset({1, 2}) or a.accepting == frozenset({2})
    f = parse("G F a -> G F b")
    for u, v in [([], [{"a"}]), ([], [{"a"}, {"b"}]), ([{"a"}], [set()]), ([], [{"a", "b"}])]:
        # state 1 has no mark: only b-recurrence is accepted by this (weaker) automaton
        assert a.accepts_lasso(u, v) == holds_lasso(parse("G F b"), u, v)
    assert a.formula == f


def test_reads_several_initial_states_and_implicit_labels():
    text = """HOA: v1
States: 2
Start: 0
Start: 1
AP: 1 "p"
Acceptance: 2 Inf(1) & Inf(0)
--BODY--
State: 0 {0 1}
0
1
State: 1
[0] 1 {0}
[!0] 1 {1}
--END--"""
    a = BuchiAutomaton.from_hoa(text)
    assert a.num_sets == 2 and not a.state_based
    assert a.accepts_lasso([], [set()])           # from state 0: !p loops on 0 with both sets
    assert a.accepts_lasso([], [{"p"}, set()])    # state 1 alternating
    assert not a.accepts_lasso([{"p"}], [{"p"}])  # p goes to 1, which then needs !p


@pytest.mark.parametrize("text, message", [
    ("HOA: v1\nStates: 10000000000000\nStart: 0\nAcceptance: 1 Inf(0)\n--BODY--\n--END--",
     "exceed the limit"),
    ("HOA: v1\nStart: 0\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[t] 99999999999\n--END--",
     "exceed the limit"),
    ("HOA: v1\nStates: 1\nStart: 0\nAcceptance: 1 Fin(0)\n--BODY--\nState: 0\n--END--",
     "generalized Büchi"),
    ("HOA: v1\nStates: 1\nStart: 0\nAcceptance: 2 Inf(0) | Inf(1)\n--BODY--\n--END--",
     "generalized Büchi"),
    ("HOA: v1\nStates: 1\nStart: 0 & 1\nAcceptance: 1 Inf(0)\n--BODY--\n--END--",
     "alternating"),
    ("HOA: v2\n", "version"),
    ("HOA: v1\nStates: 0\nStart: 0\nAcceptance: 1 Inf(0)\n--BODY--\n--END--", "out of range"),
    ("HOA: v1\nStates: 1\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n--END--", "no initial"),
])
def test_hoa_errors(text, message):
    with pytest.raises(HOAError, match=message):
        BuchiAutomaton.from_hoa(text)


def _chain(n: int) -> str:
    body = "\n".join(f"State: {q}{' {0}' if q == n - 1 else ''}\n[0] {(q + 1) % n}\n[!0] {q}"
                     for q in range(n))
    return (f"HOA: v1\nStates: {n}\nStart: 0\nAP: 1 \"p\"\nAcceptance: 1 Inf(0)\n"
            f"--BODY--\n{body}\n--END--\n")


@pytest.mark.slow
def test_from_hoa_is_linear():
    times = []
    for n in (3_000, 12_000):
        text = _chain(n)
        t = time.process_time()
        a = BuchiAutomaton.from_hoa(text)
        times.append(time.process_time() - t)
        assert a.num_states == n
    assert times[1] < 3.0, times  # 12,000 states, 350 KB
    assert times[1] < 8 * times[0] + 0.05, times  # 4x the text: linear is ~4x, quadratic ~16x
    with pytest.raises(HOAError, match="limit"):
        BuchiAutomaton.from_hoa(_chain(100), max_states=99)


def test_bench_table(capsys):
    """bench/translate_buchi.py: the usual patterns within 2x of Spot's -B counts, checked."""
    import importlib.util

    path = pathlib.Path(__file__).resolve().parents[2] / "bench" / "translate_buchi.py"
    spec = importlib.util.spec_from_file_location("bench_translate_buchi", path)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    assert bench.main(["--only", "usual", "--check", "5"]) == 0
    out = capsys.readouterr().out
    assert "0 wrong" in out and "7 formulas with a Spot count: 7 within 2x" in out
    for name, text, spot_b, _ in bench.USUAL:
        if spot_b:
            assert translate_buchi(text).num_states <= 2 * spot_b, name


def test_text_and_dot():
    a = translate_buchi('G F "x > 3" & G (a -> F b)')
    text = list(a.iter_text())
    assert text[0].startswith("Büchi automaton of") and "(state-based)" in text[0]
    assert f"{a.num_states} states, {a.num_edges} edges" in text[1]
    assert len(text) == 4 + a.num_states
    for q in a.states:  # a state's line shows its mark exactly when it is accepting
        assert text[4 + q].split()[1] == ("{0}" if q in a.accepting else "-")
    assert '"x > 3"' in "\n".join(text)
    dot = a.to_dot()
    assert dot.count(" -> ") == a.num_edges + 1  # and init -> 0
    assert dot.count("doublecircle") == len(a.accepting)
    g = translate_buchi("G F p & G F q", state_based=False)
    assert "{0 1}" in "\n".join(g.iter_text()) and "{0 1}" in g.to_dot()


_FUZZ_BASE = None


@settings(max_examples=examples(150), deadline=None, derandomize=True, suppress_health_check=HC)
@given(st.lists(st.tuples(st.integers(0, 10_000), st.integers(0, 4),
                          st.sampled_from(list("0123456789{}[]!&|t f\n\"@:-()/*SAIabc"))),
                min_size=1, max_size=4))
def test_mutated_hoa_raises_only_hoa_errors(edits):
    global _FUZZ_BASE
    if _FUZZ_BASE is None:
        _FUZZ_BASE = translate_buchi("G F a & (b U c)", state_based=False).to_hoa()
    text = _FUZZ_BASE
    for pos, cut, ch in edits:
        k = pos % len(text)
        text = text[:k] + ch + text[k + cut:]
    try:
        a = BuchiAutomaton.from_hoa(text)
    except HOAError:
        return
    a.accepts_lasso([], [{"a"}, {"b", "c"}])  # what was read is usable
