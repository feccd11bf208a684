"""automata/graphs.py: Tarjan's components against networkx, and their order."""

from __future__ import annotations

import random

import networkx as nx

from ltlplan.automata.graphs import scc_numbers, sccs


def test_components_and_order_agree_with_networkx():
    rnd = random.Random(7)
    for _ in range(300):
        n = rnd.randint(1, 30)
        succ = [sorted({rnd.randrange(n) for _ in range(rnd.randint(0, 3))}) for _ in range(n)]
        g = nx.DiGraph()
        g.add_nodes_from(range(n))
        g.add_edges_from((v, w) for v in range(n) for w in succ[v])
        comps = sccs(n, succ)
        assert sorted(map(sorted, comps)) == sorted(map(sorted, nx.strongly_connected_components(g)))
        num = scc_numbers(n, succ)
        # reverse topological: every edge goes to the same or an earlier component
        assert all(num[w] <= num[v] for v in range(n) for w in succ[v])
    deep = 20_000  # a long chain: no recursion limit
    assert len(sccs(deep, [[i + 1] for i in range(deep - 1)] + [[]])) == deep
