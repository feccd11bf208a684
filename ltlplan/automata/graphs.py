"""Graph algorithms on automata given as successor lists (states ``0..n-1``): used by the HOA
reader (:mod:`ltlplan.automata._hoa`) and the Büchi construction (:mod:`ltlplan.automata.buchi`);
imports nothing of the package."""

from __future__ import annotations

__all__ = ["sccs", "scc_numbers"]


def sccs(n: int, succ: list[list[int]]) -> list[list[int]]:
    """The strongly connected components of the graph ``0..n-1`` with successor lists ``succ``
    (iterative Tarjan, no recursion), in the order Tarjan completes them: reverse topological
    (the successors of a component are in components listed before it).

    Examples
    --------
    >>> sccs(4, [[1], [0, 2], [3], [2]])
    [[3, 2], [1, 0]]
    """
    index = [-1] * n
    low = [0] * n
    on = [False] * n
    stack: list[int] = []
    out: list[list[int]] = []
    counter = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        work = [(root, 0)]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on[root] = True
        while work:
            v, i = work[-1]
            if i < len(succ[v]):
                work[-1] = (v, i + 1)
                w = succ[v][i]
                if index[w] < 0:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on[w] = True
                    work.append((w, 0))
                elif on[w]:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on[w] = False
                        comp.append(w)
                        if w == v:
                            break
                    out.append(comp)
    return out


def scc_numbers(n: int, succ: list[list[int]]) -> list[int]:
    """The component number of each state, components numbered in :func:`sccs`'s order (a
    component's successors have smaller numbers).

    Examples
    --------
    >>> scc_numbers(4, [[1], [0, 2], [3], [2]])
    [1, 1, 0, 0]
    """
    comp = [-1] * n
    for k, members in enumerate(sccs(n, succ)):
        for v in members:
            comp[v] = k
    return comp
