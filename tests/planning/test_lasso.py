"""The cheapest accepting lasso against a brute force on the explicit product, and its word
against the lasso semantics."""

from __future__ import annotations

import math

import networkx as nx
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ltlplan.automata import translate_buchi
from ltlplan.errors import InvalidArgumentError, NoAcceptingPathError
from ltlplan.logic import holds_lasso, parse
from ltlplan.planning.lasso import Lasso, cheapest_lasso
from tiers import examples

PATTERNS = ["G F p", "G F p & G F q", "F G p", "G (p -> F q)", "G F p -> G F q", "p U q",
            "G (p -> X (!p U q))", "F p & G !q", "G F p & G !q", "G (p | q)", "X X p",
            "F G p | G F q", "(G F p) & F G !q", "p W q", "q M p", "true", "G F (p & q)"]


def _brute_force(automaton, graph, start, alpha):
    """min over accepting product edges s -> t of d(start, s) + alpha (w + d(t, s)), on the
    explicit product built in full (Floyd-Warshall)."""
    if automaton.num_sets > 1:
        automaton = automaton.degeneralize()
    every = automaton.num_sets == 0
    prod = nx.MultiDiGraph()
    accepting_edges = []
    for v in graph.nodes:
        for q in automaton.states:
            prod.add_node((v, q))
            for t, m in automaton.successors(q, graph.nodes[v]["letter"]):
                for u in graph.successors(v):
                    w = graph.edges[v, u].get("weight", 1)
                    prod.add_edge((v, q), (u, t), weight=w)
                    if every or 0 in m:
                        accepting_edges.append(((v, q), (u, t), w))
    d = dict(nx.floyd_warshall(prod, weight="weight"))
    s0 = (start, 0)
    best = math.inf
    for s, t, w in accepting_edges:
        total = d[s0][s] + alpha * (w + d[t][s])
        best = min(best, total)
    return best


def _check_lasso(lasso: Lasso, automaton, graph, start, formula):
    # a walk of the graph, with the costs it claims
    assert lasso.prefix[0] == start and lasso.prefix[-1] == lasso.cycle[0] == lasso.cycle[-1]
    assert len(lasso.cycle) >= 2
    for path, cost in ((lasso.prefix, lasso.prefix_cost), (lasso.cycle, lasso.cycle_cost)):
        assert all(graph.has_edge(a, b) for a, b in zip(path, path[1:]))
        total = sum(graph.edges[a, b].get("weight", 1) for a, b in zip(path, path[1:]))
        assert total == pytest.approx(cost)
    assert lasso.cost == pytest.approx(lasso.prefix_cost + lasso.alpha * lasso.cycle_cost)
    # a run of the automaton
    ba = automaton if automaton.num_sets <= 1 else automaton.degeneralize()
    states = lasso.prefix_states[:-1] + lasso.cycle_states
    nodes = lasso.prefix[:-1] + lasso.cycle
    assert states[0] == 0 and lasso.cycle_states[0] == lasso.cycle_states[-1]
    for i in range(len(nodes) - 1):
        assert states[i + 1] in [t for t, _ in ba.successors(states[i], graph.nodes[nodes[i]]["letter"])]
    first = [m for t, m in ba.successors(lasso.cycle_states[0], graph.nodes[lasso.cycle[0]]["letter"])
             if t == lasso.cycle_states[1]]
    assert ba.num_sets == 0 or any(0 in m for m in first)
    # the word of the walk satisfies the formula (semantics independent of the automaton)
    u, v = lasso.word(graph)
    assert holds_lasso(formula, u, v)


#: (n, letters, a ring's weights (None: that ring edge left out), extra edges): most nodes
#: have a way on, so that most cases have a lasso
graphs = st.integers(1, 5).flatmap(lambda n: st.tuples(
    st.just(n),
    st.lists(st.frozensets(st.sampled_from(["p", "q"])), min_size=n, max_size=n),
    st.lists(st.one_of(st.integers(0, 4), st.integers(1, 3), st.none()), min_size=n, max_size=n),
    st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1), st.integers(0, 4)),
             max_size=2 * n)))


def _graph(spec) -> nx.DiGraph:
    n, letters, ring, edges = spec
    g = nx.DiGraph()
    for i in range(n):
        g.add_node(i, letter=letters[i])
    for i, w in enumerate(ring):
        if w is not None:
            g.add_edge(i, (i + 1) % n, weight=w)
    for a, b, w in edges:
        g.add_edge(a, b, weight=w)
    return g


def _compare_with_brute_force(text, spec, alpha, state_based):
    f = parse(text)
    automaton = translate_buchi(f, state_based=state_based)
    g = _graph(spec)
    want = _brute_force(automaton, g, 0, alpha)
    if math.isinf(want):
        with pytest.raises(NoAcceptingPathError):
            cheapest_lasso(automaton, g, 0, alpha=alpha)
        return
    lasso = cheapest_lasso(automaton, g, 0, alpha=alpha)
    assert lasso.cost == pytest.approx(want)
    _check_lasso(lasso, automaton, g, 0, f)


@pytest.mark.slow
@settings(max_examples=examples(300), deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(st.sampled_from(PATTERNS), graphs, st.sampled_from([0.0, 0.5, 1.0, 3.0]), st.booleans())
def test_against_brute_force(text, spec, alpha, state_based):
    _compare_with_brute_force(text, spec, alpha, state_based)


@settings(max_examples=examples(25), deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(st.sampled_from(PATTERNS), graphs, st.sampled_from([0.0, 0.5, 1.0, 3.0]), st.booleans())
def test_against_brute_force_fast_tier(text, spec, alpha, state_based):
    """The fast tier's share (25 cases)."""
    _compare_with_brute_force(text, spec, alpha, state_based)


@pytest.mark.slow
@settings(max_examples=examples(150), deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(st.sampled_from(PATTERNS), graphs, st.sampled_from([0.5, 1.0, 3.0]))
def test_rotate_never_costs_more(text, spec, alpha):
    f = parse(text)
    automaton = translate_buchi(f)
    g = _graph(spec)
    try:
        plain = cheapest_lasso(automaton, g, 0, alpha=alpha)
    except NoAcceptingPathError:
        return
    rotated = cheapest_lasso(automaton, g, 0, alpha=alpha, rotate=True)
    assert rotated.cycle_cost == pytest.approx(plain.cycle_cost)
    assert rotated.prefix_cost <= plain.prefix_cost
    assert sorted(map(repr, rotated.cycle[:-1])) == sorted(map(repr, plain.cycle[:-1]))
    # a walk of the graph and a run of the automaton whose cycle takes the accepting edge
    assert rotated.prefix[0] == 0 and rotated.prefix[-1] == rotated.cycle[0] == rotated.cycle[-1]
    nodes = rotated.prefix[:-1] + rotated.cycle
    states = rotated.prefix_states[:-1] + rotated.cycle_states
    assert all(g.has_edge(a, b) for a, b in zip(nodes, nodes[1:]))
    assert sum(g.edges[a, b]["weight"] for a, b in zip(rotated.prefix, rotated.prefix[1:])) \
        == pytest.approx(rotated.prefix_cost)
    accepting = False
    for i in range(len(nodes) - 1):
        moves = automaton.successors(states[i], g.nodes[nodes[i]]["letter"])
        assert states[i + 1] in [t for t, _ in moves]
        if i >= len(rotated.prefix) - 1:
            accepting |= any(0 in m for t, m in moves if t == states[i + 1])
    assert accepting
    u, v = rotated.word(g)
    assert holds_lasso(f, u, v)


def _stations() -> nx.DiGraph:
    """A corridor west - mid - east with a charger off mid; the robot starts at the charger."""
    g = nx.DiGraph()
    for v, letter in [("charger", {"charge"}), ("west", {"west"}), ("mid", set()),
                      ("east", {"east"})]:
        g.add_node(v, letter=letter)
    for a, b, w in [("charger", "mid", 1), ("west", "mid", 2), ("mid", "east", 3)]:
        g.add_edge(a, b, weight=w)
        g.add_edge(b, a, weight=w)
    return g


def test_patrol_between_two_stations():
    g = _stations()
    f = parse("G F west & G F east")
    lasso = cheapest_lasso(translate_buchi(f), g, "charger")
    _check_lasso(lasso, translate_buchi(f), g, "charger", f)
    assert set(lasso.cycle) == {"west", "mid", "east"}
    assert lasso.cycle_cost == 10
    # with the generalized automaton, the same cost
    assert cheapest_lasso(translate_buchi(f, state_based=False), g, "charger").cost == lasso.cost


def test_alpha_trades_the_prefix_for_the_cycle():
    # from s: a cheap way to a long loop over p, or a dear way to a short one
    g = nx.DiGraph()
    g.add_node("s", letter=set())
    for v in ("a1", "a2", "b1"):
        g.add_node(v, letter={"p"})
    g.add_weighted_edges_from([("s", "a1", 1), ("a1", "a2", 5), ("a2", "a1", 5),
                               ("s", "b1", 20), ("b1", "b1", 1)])
    f = translate_buchi("G F p")
    # the anchor is accepting: the prefix ends after the first p has been read
    near = cheapest_lasso(f, g, "s", alpha=1.0)
    assert (near.prefix, near.prefix_cost, near.cycle_cost) == (("s", "a1", "a2"), 6, 10)
    far = cheapest_lasso(f, g, "s", alpha=10.0)
    assert (far.prefix, far.cycle) == (("s", "b1", "b1"), ("b1", "b1"))
    assert far.cost == 21 + 10 * 1
    assert cheapest_lasso(f, g, "s", alpha=0.0).prefix_cost == 6


def test_safety_and_errors():
    g = _stations()
    with pytest.raises(NoAcceptingPathError):
        cheapest_lasso(translate_buchi("G F west & G !charge"), g, "charger")  # read at once
    with pytest.raises(NoAcceptingPathError):
        cheapest_lasso(translate_buchi("G F west & F G charge"), g, "charger")  # no self-loop
    with pytest.raises(NoAcceptingPathError):
        cheapest_lasso(translate_buchi("false"), g, "charger")
    # G !east: staying on the west side forever is fine
    lasso = cheapest_lasso(translate_buchi("G F west & G !east"), g, "charger")
    assert "east" not in lasso.prefix + lasso.cycle
    with pytest.raises(InvalidArgumentError, match="start"):
        cheapest_lasso(translate_buchi("G F west"), g, "nowhere")
    with pytest.raises(InvalidArgumentError, match="alpha"):
        cheapest_lasso(translate_buchi("G F west"), g, "charger", alpha=-1)
    with pytest.raises(InvalidArgumentError, match="alpha"):
        cheapest_lasso(translate_buchi("G F west"), g, "charger", alpha=math.nan)
    bad = _stations()
    bad.edges["charger", "mid"]["weight"] = -1
    with pytest.raises(InvalidArgumentError, match="weight"):
        cheapest_lasso(translate_buchi("G F west"), bad, "charger")
    bad = _stations()
    del bad.nodes["west"]["letter"]
    with pytest.raises(InvalidArgumentError, match="letter"):
        cheapest_lasso(translate_buchi("G F west"), bad, "charger")
    # a letter function instead of an attribute
    lasso = cheapest_lasso(translate_buchi("G F w"), g, "charger",
                           letter=lambda v: {"w"} if v == "west" else set())
    assert "west" in lasso.cycle


def test_larger_grid_is_fast():
    import time

    g = nx.grid_2d_graph(15, 15).to_directed()
    for v in g.nodes:
        g.nodes[v]["letter"] = {f"r{i}" for i, c in enumerate([(0, 0), (14, 0), (14, 14), (0, 14),
                                                                (7, 7)]) if v == c}
    f = " & ".join(f"G F r{i}" for i in range(5))
    t = time.process_time()
    lasso = cheapest_lasso(translate_buchi(f), g, (3, 3))
    assert time.process_time() - t < 10
    assert {(0, 0), (14, 0), (14, 14), (0, 14), (7, 7)} <= set(lasso.cycle)
    assert lasso.cycle_cost >= 56  # the perimeter, at least
    # the anchor is accepting: the prefix goes round once; rotated, it only joins the cycle
    rotated = cheapest_lasso(translate_buchi(f), g, (3, 3), rotate=True)
    assert rotated.cycle_cost == lasso.cycle_cost and lasso.prefix_cost >= 56
    assert rotated.prefix_cost <= 8  # (3, 3) is 8 steps from the cycle's corner (0, 0) at most
