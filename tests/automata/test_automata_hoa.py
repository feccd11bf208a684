"""Automaton.from_hoa on HOA files written by hand from the format's specification.

The files in ``hoa/`` follow the examples of the HOA v1 specification (adl.github.io/hoaf)
and the output style of Spot (``ltl2tgba -D``: state-based Büchi, aliases, tool/properties
headers) and Owl (``ltl2dpa``: parity acceptance, transition-based marks, a start state that
is not 0): transition- and state-based acceptance, explicit and implicit labels, aliases,
comments, missing edges.  Each is compared with ltlplan's own translation of the formula
it encodes, or with the semantics when the formula is not co-safe.
"""

from __future__ import annotations

from itertools import product
from pathlib import Path

import pytest

from ltlplan.automata import Automaton, translate
from ltlplan.errors import HOAError, LtlplanError

HERE = Path(__file__).resolve().parent / "hoa"


def _read(name: str) -> str:
    return (HERE / name).read_text(encoding="utf-8")


@pytest.mark.parametrize("name, formula", [
    ("negated_inf_trans_a_until_b.hoa", "a U b"),
    ("negated_fin_state_f_b.hoa", "F b"),
    ("negated_rabin_pair_sequence.hoa", "F(a & X F b)"),
    ("rabin_trans_a_until_b.hoa", "a U b"),
    ("rabin_state_implicit_a_until_b.hoa", "a U b"),
    ("spot_buchi_seq_aliases.hoa", "F(a & F(b & F c))"),
    ("owl_parity_cosafe.hoa", "F p2 & (!p2 U p1)"),
])
def test_good_prefixes_equal_our_translation(name, formula):
    a = Automaton.from_hoa(_read(name))
    assert a == translate(formula)
    assert a.prefixes == "good"


def test_the_name_header_becomes_the_formula_when_it_parses():
    a = Automaton.from_hoa(_read("spot_buchi_seq_aliases.hoa"))
    assert a.formula == translate("F(a & F(b & F c))").formula
    b = Automaton.from_hoa(_read("rabin_trans_a_until_b.hoa"))  # no name: header
    assert b.formula is None and "read from HOA" in b.to_hoa()
    assert Automaton.from_json(b.to_json()) == b


def test_bad_prefixes_of_a_monitor_equal_our_translation():
    a = Automaton.from_hoa(_read("monitor_safe.hoa"), prefixes="bad")
    assert a == translate("G(req -> X !err)", prefixes="bad")


def test_a_formula_with_no_good_prefix():
    # GF a & GF b: every prefix can be continued both ways
    for prefixes in ("good", "bad"):
        a = Automaton.from_hoa(_read("tgba_gfa_gfb.hoa"), prefixes=prefixes)
        assert a.num_states == 1 and not a.accepting


def test_spec_example_without_states_header_mixed_acceptance():
    text = """HOA: v1
    name: "GFa | G(b <-> Xa)"
    Start: 0
    acc-name: Buchi
    Acceptance: 1 Inf(0)
    AP: 2 "a" "b"
    properties: explicit-labels trans-labels
    --BODY--
    State: 0
     [t] 1
     [1] 2
     [!1] 3
    State: 1 "GFa"
     [0] 1 {0}
     [!0] 1
    State: 2 "a & G(b <-> Xa)" {0}
     [0&1] 2
     [0&!1] 3
    State: 3 "!a & G(b <-> Xa)" {0}
     [!0&1] 2
     [!0&!1] 3
    --END--"""
    # not deterministic (state 0 has [t] and [1]): refused, with the line
    with pytest.raises(HOAError, match="not deterministic") as e:
        Automaton.from_hoa(text)
    assert e.value.line == 11


def test_state_labels_and_missing_edges():
    # G a as a state-labelled monitor: the letter !a has no edge (a bad prefix)
    text = 'HOA: v1 States: 1 Start: 0 AP: 1 "a" Acceptance: 0 t --BODY-- State: [0] 0 0 --END--'
    bad = Automaton.from_hoa(text, prefixes="bad")
    assert bad == translate("G a", prefixes="bad")
    good = Automaton.from_hoa(text)
    assert good.num_states == 1 and not good.accepting  # G a has no good prefix


def test_co_buchi_and_generalised_conditions_by_brute_force():
    # F G a (co-Büchi, Fin(0)) has no good prefix; a & X(b) as a generalised condition
    fga = """HOA: v1 States: 1 Start: 0 AP: 1 "a" Acceptance: 1 Fin(0)
    --BODY-- State: 0 [0] 0 [!0] 0 {0} --END--"""
    assert not Automaton.from_hoa(fga).accepting
    text = """HOA: v1 States: 3 Start: 0 AP: 2 "a" "b" Acceptance: 2 Inf(0) & (Inf(1) | t)
    --BODY-- State: 0 [0] 1 State: 1 [1] 2 State: 2 {0 1} [t] 2 --END--"""
    a = Automaton.from_hoa(text)
    b = translate("a & X b")
    letters = [frozenset(x for x, on in zip("ab", bits) if on) for bits in product((0, 1), repeat=2)]
    for w in product(letters, repeat=3):
        assert a.accepts(w) == b.accepts(w), w


@pytest.mark.parametrize("text, what", [
    ('HOA: v2 States: 1 Start: 0 AP: 0 Acceptance: 0 t --BODY-- State: 0 [t] 0 --END--',
     "version"),
    ('HOA: v1 States: 2 Start: 0 Start: 1 AP: 0 Acceptance: 0 t --BODY-- '
     'State: 0 [t] 0 State: 1 [t] 1 --END--', "several initial states"),
    ('HOA: v1 States: 2 Start: 0&1 AP: 0 Acceptance: 0 t --BODY-- --END--', "alternating"),
    ('HOA: v1 States: 2 Start: 0 AP: 1 "a" Acceptance: 0 t --BODY-- '
     'State: 0 [0] 0&1 --END--', "alternating"),
    ('HOA: v1 States: 1 Start: 0 AP: 1 "a" Acceptance: 0 t --BODY-- State: 0 [3] 0 --END--',
     "AP 3 is not declared"),
    ('HOA: v1 States: 1 Start: 0 AP: 1 "a" Acceptance: 0 t --BODY-- State: 0 [@x] 0 --END--',
     "alias @x"),
    ('HOA: v1 States: 1 Start: 0 AP: 1 "a" --BODY-- State: 0 [t] 0 --END--', "Acceptance"),
    ('HOA: v1 States: 1 Start: 0 AP: 0 Acceptance: 1 Inf(!1) --BODY-- --END--',
     "acceptance set 1 is not declared"),
    ('HOA: v1 States: 1 Start: 0 AP: 0 Acceptance: 1 Inf(0) --BODY-- State: 0 [t] 0 {5} --END--',
     "acceptance set 5"),
    ('HOA: v1 /* never closed', "unterminated comment"),
    ('HOA: v1 States: 1 Start: 0 AP: 1 "a" Acceptance: 0 t --BODY-- State: 0 [0 ~ 0] 0 --END--',
     "unexpected character"),
    ('HOA: v1 States: 1 Start: 0 AP: 2 "a" Acceptance: 0 t --BODY-- --END--',
     "declares 2 propositions but names 1"),
    ('HOA: v1 States: 1 Start: 0 AP: 1 "a" Acceptance: 0 t --BODY-- State: 0 [0] 4 --END--',
     "out of range"),
    ('HOA: v1 States: 1 AP: 0 Acceptance: 0 t --BODY-- State: 0 [t] 0 --END--', "no initial"),
    ('HOA: v1 States: 1 Start: 0 AP: 0 Acceptance: 0 t --BODY-- State: 0 [t] 0', "--END--"),
])
def test_bad_input_is_an_hoa_error_with_a_position(text, what):
    with pytest.raises(HOAError, match=what) as e:
        Automaton.from_hoa(text)
    assert isinstance(e.value, LtlplanError) and isinstance(e.value, ValueError)
    assert e.value.line is not None


def test_wrong_types():
    with pytest.raises(TypeError):
        Automaton.from_hoa(b"HOA: v1")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="prefixes"):
        Automaton.from_hoa(_read("tgba_gfa_gfb.hoa"), prefixes="ugly")


@pytest.mark.parametrize("formula", ["F p", "a U b", "F p2 & (!p2 U p1)", "F(a & X b) | c"])
def test_our_own_hoa_reads_back(formula):
    a = translate(formula)
    assert Automaton.from_hoa(a.to_hoa()) == a
    s = translate(f"G !({formula})" if "U" not in formula else "G(a -> X b)", prefixes="bad")
    assert Automaton.from_hoa(s.to_hoa(), prefixes="bad") == s


# ------------------------------------------------------------------------------------------
# negated acceptance sets against the semantics, on small random deterministic automata
# ------------------------------------------------------------------------------------------
def _holds(acc, inf_marks: list[frozenset[int]]) -> bool:
    """The HOA semantics of a condition on the transitions a run takes infinitely often
    (their marks): Inf(k) some of them is in k, Inf(!k) some is not, Fin(k) none is in k,
    Fin(!k) all are in k."""
    kind = acc[0]
    if kind in ("t", "f"):
        return kind == "t"
    if kind in ("&", "|"):
        parts = [_holds(p, inf_marks) for p in acc[1]]
        return all(parts) if kind == "&" else any(parts)
    k, negated = acc[1], acc[2]
    hits = [(k in m) != negated for m in inf_marks]
    return any(hits) if kind == "Inf" else not any(hits)


def _acc_text(acc) -> str:
    if acc[0] in ("t", "f"):
        return acc[0]
    if acc[0] in ("&", "|"):
        return "(" + f" {acc[0]} ".join(_acc_text(p) for p in acc[1]) + ")"
    return f"{acc[0]}({'!' if acc[2] else ''}{acc[1]})"


def _random_case(rng):
    """Two states over one AP; each (state, letter) an edge with marks over sets {0, 1}, or
    missing; an acceptance condition of two or three negated or plain atoms."""
    delta = {}
    for q in range(2):
        for letter in (0, 1):
            if rng.random() < 0.15:
                continue  # a missing edge: the run is blocked (rejected)
            delta[q, letter] = (rng.randrange(2), frozenset(k for k in (0, 1) if rng.random() < 0.5))
    atoms = [(rng.choice(["Inf", "Fin"]), rng.randrange(2), rng.random() < 0.6)
             for _ in range(rng.choice([2, 3]))]
    acc = (rng.choice(["&", "|"]), atoms[:2])
    if len(atoms) == 3:
        acc = (rng.choice(["&", "|"]), [acc, atoms[2]])
    body = []
    for q in range(2):
        body.append(f"State: {q}")
        for letter in (0, 1):
            if (q, letter) in delta:
                t, m = delta[q, letter]
                marks = (" {" + " ".join(map(str, sorted(m))) + "}") if m else ""
                body.append(f"[{'' if letter else '!'}0] {t}{marks}")
    text = (f'HOA: v1\nStates: 2\nStart: 0\nAP: 1 "a"\nAcceptance: 2 {_acc_text(acc)}\n'
            "--BODY--\n" + "\n".join(body) + "\n--END--\n")
    return delta, acc, text


def _lasso_verdicts(delta, acc, q0: int) -> set[bool]:
    """Whether each continuation u v^w from state q0 is accepted (|u| <= 1, |v| <= 8: enough
    for a cycle through every transition of a two-state, two-letter automaton)."""
    out: set[bool] = set()
    for nu in range(2):
        for u in product((0, 1), repeat=nu):
            q = q0
            for letter in u:
                if (q, letter) not in delta:
                    break
                q = delta[q, letter][0]
            else:
                for nv in range(1, 9):
                    for v in product((0, 1), repeat=nv):
                        # run v^w from q until a (state, position in v) repeats: the loop
                        seen: dict[tuple[int, int], int] = {}
                        trail: list[frozenset[int]] = []
                        p, i, ok = q, 0, True
                        while (p, i) not in seen:
                            seen[p, i] = len(trail)
                            if (p, v[i]) not in delta:
                                ok = False
                                break
                            p2, m = delta[p, v[i]]
                            trail.append(m)
                            p, i = p2, (i + 1) % nv
                        out.add(ok and _holds(acc, trail[seen[p, i]:]))
                        if len(out) == 2:
                            return out
            if len(out) == 2:
                return out
    return out


@pytest.mark.slow
def test_negated_sets_by_brute_force_over_lassos():
    """The good (bad) prefixes read from HOA are the words after which every (no)
    continuation is accepted, the continuations checked as lassos with the semantics of
    Inf(!k) and Fin(!k) evaluated directly (not through the reader's complement sets)."""
    import random

    rng = random.Random(14)
    checked = 0
    for _ in range(40):
        delta, acc, text = _random_case(rng)
        good, bad = Automaton.from_hoa(text), Automaton.from_hoa(text, prefixes="bad")
        for n in range(4):
            for w in product((0, 1), repeat=n):
                q, blocked = 0, False
                for letter in w:
                    if (q, letter) not in delta:
                        blocked = True
                        break
                    q = delta[q, letter][0]
                verdicts = {False} if blocked else _lasso_verdicts(delta, acc, q)
                word = [frozenset({"a"}) if letter else frozenset() for letter in w]
                assert good.accepts(word) == (verdicts == {True}), (text, w)
                assert bad.accepts(word) == (verdicts == {False}), (text, w)
                checked += 1
    assert checked == 40 * 15


def test_states_the_initial_state_does_not_reach_are_dropped():
    # state 1 is unreachable (the minimisation numbered only reachable blocks but kept the
    # diagram of the others: KeyError before)
    text = """HOA: v1 States: 2 Start: 0 AP: 1 "a" Acceptance: 1 Inf(0)
    --BODY-- State: 0 [!0] 0 {0} State: 1 [0] 1 --END--"""
    bad = Automaton.from_hoa(text, prefixes="bad")
    assert bad == translate("G !a", prefixes="bad")
    assert Automaton.from_hoa(text).num_states == 1  # no good prefix: the sink alone
