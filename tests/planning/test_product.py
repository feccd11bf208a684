"""The product-search core (ltlplan.planning.product) on hand-built automata and graphs, checked
against independent computations (brute force over letter sequences, networkx shortest paths)."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest

import ltlplan
from ltlplan.logic.syntax import FALSE
from ltlplan.mission.model import Specification
from ltlplan.planning.product import (SINK, Product, Stepper, astar, cheapest_walk, common_true,
                                      explore, guard, live_states)


class TableDFA:
    """A DFA given by a table ``{(q, letter): q2}`` (missing entries: stay), over ``atoms``."""

    def __init__(self, table, states, initial, accepting, atoms):
        self.table = dict(table)
        self.states = list(states)
        self.initial = initial
        self.accepting = set(accepting)
        self.atoms = frozenset(atoms)
        self.calls = 0

    def step(self, q, letter):
        self.calls += 1
        assert letter <= self.atoms  # the stepper restricts letters to the atoms
        return self.table.get((q, frozenset(letter)), q)

    def guard(self, a, b):
        if a == b or (a, b) in {(q, q2) for (q, _), q2 in self.table.items()}:
            return ltlplan.parse("true")
        raise KeyError((a, b))


A, B, AB, NONE = frozenset("a"), frozenset("b"), frozenset("ab"), frozenset()
LETTERS = (NONE, A, B, AB)


def visit_a_then_b():
    """0 -a-> 1 -b-> 2 (accepting); from 0, b first leads to the sink 3."""
    table = {(0, A): 1, (0, AB): 2, (0, B): 3, (1, B): 2, (1, AB): 2}
    return TableDFA(table, [0, 1, 2, 3], 0, {2}, "ab")


def test_stepper_caches_and_restricts_to_the_atoms():
    C = visit_a_then_b()
    step = Stepper(C)
    assert step(0, frozenset({"a", "c"})) == 1  # c is not an atom of C
    n = C.calls
    assert step(0, frozenset({"a", "c"})) == 1
    assert C.calls == n


def test_live_states_against_reachability():
    C = visit_a_then_b()
    live = live_states(C, Stepper(C), LETTERS)
    # independently: the states from which networkx finds a path to an accepting state
    G = nx.DiGraph((q, C.step(q, a)) for q in C.states for a in LETTERS)
    expect = {q for q in C.states if any(nx.has_path(G, q, f) for f in C.accepting)}
    assert live == expect == {0, 1, 2}
    # without the letters that read b, nothing but the accepting state is live
    assert live_states(C, Stepper(C), (NONE, A)) == {2}


def test_common_true():
    assert common_true([AB, A]) == A
    assert common_true([]) == frozenset()
    assert common_true([B, A]) == frozenset()


def test_product_step_drops_dead_and_bad_letters():
    C = visit_a_then_b()
    S = TableDFA({(0, AB): 1}, [0, 1], 0, {1}, "ab")  # G !(a & b): 1 is bad
    P = Product(C=C, S=S, stepC=Stepper(C), stepS=Stepper(S), bad=frozenset({1}),
                accepting=frozenset({2}), live=live_states(C, Stepper(C), LETTERS), letters=LETTERS)
    assert P.step(0, 0, A) == (1, 0)
    assert P.step(0, 0, B) is None  # the co-safe sink
    assert P.step(0, 0, AB) is None  # the safe formula's bad state
    assert P.step(1, 0, B) == (2, 0)
    assert P.holds(2, 0, NONE) and not P.holds(1, 0, NONE)
    assert not P.holds(2, 0, AB)  # accepting, but it makes s bad


def cheapest_by_brute_force(P: Product, cost, length: int) -> float:
    """The cheapest letter sequence (at most ``length`` letters) from the initial state to an
    accepting state that can be held, by enumeration."""
    best = math.inf
    q0, s0 = P.initial
    for k in range(length + 1):
        for word in itertools.product(P.letters, repeat=k):
            q, s, total = q0, s0, 0.0
            for a in word:
                r = P.step(q, s, a)
                if r is None:
                    break
                q, s = r
                total += cost[a]
            else:
                if any(P.holds(q, s, a) for a in P.letters):
                    best = min(best, total)
    return best


@pytest.mark.parametrize("cosafe,safe", [("F a & F b", None), ("F (a & F b)", "G !(a & b)"),
                                         ("!b U a", "G !(a & b)"), ("F b & (!b U a)", None)])
def test_cheapest_walk_cost_equals_brute_force(cosafe, safe):
    spec = Specification(ltlplan.parse(cosafe), ltlplan.parse(safe) if safe else None,
                         cosafe, safe)
    P = Product.of(spec, LETTERS)
    cost = {NONE: 0.5, A: 1.0, B: 2.0, AB: 2.5}

    def expand(u):
        if u == SINK:
            return []
        q, s = u
        out = []
        if any(P.holds(q, s, a) for a in P.letters):
            out.append((SINK, {"weight": 0.0, "kind": "sink"}))
        for a in P.letters:
            r = P.step(q, s, a)
            if r is not None and r != (q, s):
                out.append((r, {"weight": cost[a], "kind": "stage", "letter": a}))
        return out

    start = P.initial
    G = explore(start, expand)
    walk = cheapest_walk(G, start, lambda e, v: (sorted(e["letter"]),))
    assert walk is not None and walk[-1][1] == SINK
    total = sum(e["weight"] for _, _, e in walk)
    assert total == pytest.approx(cheapest_by_brute_force(P, cost, 4))
    # the walk is a path of the graph from the start
    assert walk[0][0] == start and all(walk[i][1] == walk[i + 1][0] for i in range(len(walk) - 1))


def test_cheapest_walk_breaks_ties_by_stages_then_rank():
    G = nx.DiGraph()
    G.add_edge("s", "x", weight=1.0, kind="stay")   # s-x-t: one stage
    G.add_edge("x", "t", weight=1.0, kind="stage")
    G.add_edge("s", "y", weight=1.0, kind="stage")  # s-y-t: two stages, same cost
    G.add_edge("y", "t", weight=1.0, kind="stage")
    G.add_edge("t", SINK, weight=0.0, kind="sink")
    assert [v for _, v, _ in cheapest_walk(G, "s", lambda e, v: (v,))] == ["x", "t", SINK]
    G.edges["s", "y"]["kind"] = "stay"  # now both have one stage: the rank decides
    assert [v for _, v, _ in cheapest_walk(G, "s", lambda e, v: (v,))][0] == "x"
    assert [v for _, v, _ in cheapest_walk(G, "s", lambda e, v: (-ord(v),))][0] == "y"
    G.remove_edge("t", SINK)
    assert cheapest_walk(G, "s", lambda e, v: (v,)) is None


def test_explore_finds_exactly_the_reachable_graph():
    rng = np.random.default_rng(3)
    H = nx.gnp_random_graph(40, 0.08, seed=4, directed=True)
    G = explore(0, lambda u: [(v, {"w": float(rng.random())}) for v in sorted(H.successors(u))])
    assert set(G.nodes) == {0} | nx.descendants(H, 0)
    assert set(G.edges) == {(u, v) for u, v in H.edges if u in G.nodes}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_astar_equals_dijkstra_on_a_grid_with_euclidean_heuristic(seed):
    rng = np.random.default_rng(seed)
    n = 9
    pts = {(i, j): np.array([i, j], float) + 0.3 * rng.random(2) for i in range(n) for j in range(n)}
    H = nx.Graph()
    for (i, j), p in pts.items():
        for di, dj in ((1, 0), (0, 1), (1, 1)):
            v = (i + di, j + dj)
            if v in pts and rng.random() > 0.25:
                H.add_edge((i, j), v, weight=float(np.linalg.norm(p - pts[v])) * (1 + rng.random()))
    goal = (n - 1, n - 1)
    if not nx.has_path(H, (0, 0), goal):  # pragma: no cover - the seeds keep it connected
        pytest.skip("disconnected")
    found, dist, prev, settled = astar(
        (0, 0), float(np.linalg.norm(pts[(0, 0)] - pts[goal])),
        lambda u: [(v, H.edges[u, v]["weight"], (u, v)) for v in H.adj[u]],
        lambda v: float(np.linalg.norm(pts[v] - pts[goal])), lambda u: u == goal)
    assert found == goal
    assert dist[goal] == pytest.approx(nx.dijkstra_path_length(H, (0, 0), goal))
    # the path back through prev has that cost
    u, total = goal, 0.0
    while u in prev:
        p, _how = prev[u]
        total += H.edges[p, u]["weight"]
        u = p
    assert u == (0, 0) and total == pytest.approx(dist[goal])
    assert settled <= H.number_of_nodes()


def test_astar_without_goal_returns_none():
    goal, dist, prev, settled = astar(0, 0.0, lambda u: [(u + 1, 1.0, None)] if u < 3 else [],
                                      lambda v: 0.0, lambda u: False)
    assert goal is None and settled == 4 and dist[3] == 3.0


def test_guard_of_a_missing_edge_is_false():
    C = visit_a_then_b()
    assert guard(C, 0, 3) == ltlplan.parse("true")
    assert guard(C, 2, 0) == FALSE
