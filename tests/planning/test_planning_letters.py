"""Producible letters: exclusivity and constraints against brute force; no 2^|AP| blow-up."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ltlplan
from ltlplan.errors import MissionError
from ltlplan.planning.letters import holds, letter_bound, producible_letters
from ltlplan.planning.predicates import TrackPredicate
from ltlplan.systems import Reference

from planning_fixtures import make_mission
from tiers import examples

NAMES = ["a", "b", "c", "d", "e", "f"]


@settings(max_examples=examples(60), deadline=None, derandomize=True)
@given(groups=st.lists(st.sets(st.sampled_from(NAMES), max_size=4), max_size=3),
       n=st.integers(1, 6))
def test_letters_match_brute_force(groups, n):
    names = NAMES[:n]
    got = producible_letters(names, groups)
    expected = set()
    for bits in itertools.product([False, True], repeat=n):
        x = frozenset(nm for nm, b in zip(names, bits) if b)
        if all(len(x & g) <= 1 for g in groups):
            expected.add(x)
    assert set(got) == expected and len(got) == len(expected)
    assert len(got) <= letter_bound(names, groups)


def test_holds_connectives():
    f = ltlplan.parse("(a <-> b) xor (c -> !a)")
    for bits in itertools.product([False, True], repeat=3):
        x = frozenset(nm for nm, b in zip("abc", bits) if b)
        a, b, c = bits
        assert holds(f, x) == ((a == b) != ((not c) or (not a)))
    with pytest.raises(ValueError, match="not propositional"):
        holds(ltlplan.parse("F a"), frozenset())


def test_constraint_that_nothing_satisfies():
    with pytest.raises(MissionError, match="no letter satisfies"):
        producible_letters(["a"], constraints=[ltlplan.parse("a & !a")])


def test_thirty_exclusive_targets_give_31_letters():
    # 2^30 letters over the free alphabet; the default exclusivity leaves 31
    n = 30
    preds = {f"p{i}": TrackPredicate(f"p{i}", f"z{i}", 0.1, (0, 1)) for i in range(n)}
    traj = {f"z{i}": Reference.constant([float(i), 5.0]) for i in range(n)}
    m = make_mission(" | ".join(f"F p{i}" for i in range(n)), predicates=preds,
                     trajectories=traj, x0=(17.0, 0.0))
    p = ltlplan.plan(m)
    assert len(p.allowed_letters) == n + 1
    assert [s.goal for s in p.stages] == ["p17"]  # the nearest target
