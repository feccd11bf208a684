"""The cheapest accepting lasso in the product of a Büchi automaton with a weighted letter graph.

A *letter graph* is a ``networkx.DiGraph`` whose nodes carry a letter (the set of atoms true
there; node attribute ``letter`` by default) and whose edges carry a non-negative cost
(edge attribute ``weight``, 1 when absent).  A walk ``v0 v1 v2 ...`` of the graph produces the
word ``L(v0) L(v1) ...``.

The product
    Its states are pairs ``(v, q)``: the walk is at node ``v`` and the automaton in state
    ``q`` *before* reading ``L(v)``.  ``(v, q) -> (v', q')`` when ``v -> v'`` is a graph edge
    and ``q -> q'`` an automaton edge whose guard holds on ``L(v)``; its cost is the graph
    edge's.  The start is ``(start, 0)``.  The product edge is accepting when the automaton
    edge carries the acceptance set (for a state-based automaton: when ``q`` is accepting);
    a generalized automaton (several sets) is degeneralized first.

The plan (P_MAS_TG's formulation)
    A *lasso* is a prefix, a path from the start to a product state ``s``, and a cycle, a
    path of at least one edge from ``s`` back to ``s`` whose first edge is accepting.  The
    walk is the prefix followed by the cycle repeated forever, so its word is accepted.  The
    cost is ``prefix cost + alpha * cycle cost``: ``alpha`` weighs one round of the cycle
    against the one-off prefix (``alpha = 1``: equal; larger: a short patrol matters more
    than the way to it; ``0``: only the prefix counts, among lassos that exist).
    :func:`cheapest_lasso` runs Dijkstra from the start, then, for each product state with
    an accepting edge in increasing prefix cost, Dijkstra from the targets of its accepting
    edges back to it; a candidate whose prefix alone already costs as much as the best
    lasso found is not searched.  The product is built lazily (only states Dijkstra
    reaches).

The cycle must take at least one edge: a walk never "stays" unless the graph has a
self-loop at that node (add one, with its cost, to allow staying).

Examples
--------
>>> import networkx as nx
>>> from ltlplan.automata import translate_buchi
>>> g = nx.DiGraph()
>>> g.add_nodes_from([("home", {"letter": set()}), ("west", {"letter": {"west"}}),
...                   ("east", {"letter": {"east"}})])
>>> g.add_weighted_edges_from([("home", "west", 1), ("west", "east", 4), ("east", "west", 4),
...                            ("home", "east", 2)])
>>> lasso = cheapest_lasso(translate_buchi("G F west & G F east"), g, "home")
>>> lasso.prefix, lasso.cycle, lasso.cost
(('home', 'west', 'east', 'west'), ('west', 'east', 'west'), 17.0)

The anchor is an accepting product state: for a recurrence the automaton is accepting
once every target has been seen, so the prefix above already visits both stations (cost
9) before the cycle (cost 8) starts.  ``rotate=True`` enters the same cycle where the start
reaches it most cheaply:

>>> r = cheapest_lasso(translate_buchi("G F west & G F east"), g, "home", rotate=True)
>>> r.prefix, r.cycle, r.cost
(('home', 'west', 'east'), ('east', 'west', 'east'), 13.0)
"""

from __future__ import annotations

import heapq
import itertools
import math
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Iterable

from ..errors import InvalidArgumentError, NoAcceptingPathError

__all__ = ["Lasso", "cheapest_lasso"]


@dataclass(frozen=True)
class Lasso:
    """A prefix-cycle plan: walk :attr:`prefix`, then repeat :attr:`cycle` forever.

    Attributes
    ----------
    prefix : tuple
        Graph nodes from the start to the anchor ``prefix[-1]`` (just the start when the
        cycle begins there).  The anchor's product state is accepting (its first cycle
        edge is), unless the lasso was rotated.
    cycle : tuple
        Graph nodes from the anchor back to it (``cycle[0] == cycle[-1] == prefix[-1]``, at
        least two entries).
    prefix_states, cycle_states : tuple of int
        The automaton state at each node of :attr:`prefix` / :attr:`cycle` (before reading
        the node's letter); ``cycle_states[0] == cycle_states[-1] == prefix_states[-1]``.
    prefix_cost, cycle_cost : float
        Sums of the edge costs.
    alpha : float
        The weight of the cycle in :attr:`cost`.
    """

    prefix: tuple
    cycle: tuple
    prefix_states: tuple[int, ...]
    cycle_states: tuple[int, ...]
    prefix_cost: float
    cycle_cost: float
    alpha: float

    @property
    def cost(self) -> float:
        """``prefix_cost + alpha * cycle_cost``."""
        return self.prefix_cost + self.alpha * self.cycle_cost

    def word(self, graph, letter: str | Callable[[Any], Iterable[str]] = "letter"):
        """``(u, v)``: the letters of the walk as a lasso word ``u v^omega`` (for
        :func:`ltlplan.logic.holds_lasso`): the prefix without the anchor, then the cycle
        without its last node."""
        of = _letter_function(graph, letter)
        return [of(x) for x in self.prefix[:-1]], [of(x) for x in self.cycle[:-1]]


def _letter_function(graph, letter) -> Callable[[Any], frozenset]:
    if callable(letter):
        def of(v):
            return frozenset(letter(v))
        return of
    if not isinstance(letter, str):
        raise InvalidArgumentError(f"letter must be a node attribute name or a function, "
                                   f"got {type(letter).__name__}")
    nodes = graph.nodes

    def of_attr(v):
        data = nodes[v]
        if letter not in data:
            raise InvalidArgumentError(f"node {v!r} of the letter graph has no {letter!r} "
                                       f"attribute (the set of atoms true there)")
        value = data[letter]
        if isinstance(value, str):
            raise InvalidArgumentError(f"node {v!r}: {letter!r} is a str; give a set of atom "
                                       f"names, e.g. {{{value!r}}}")
        return frozenset(value)
    return of_attr


def cheapest_lasso(automaton, graph, start: Hashable, *, alpha: float = 1.0,
                   weight: str = "weight",
                   letter: str | Callable[[Any], Iterable[str]] = "letter",
                   rotate: bool = False) -> Lasso:
    """The cheapest accepting lasso of ``automaton`` on ``graph`` from ``start``.

    Parameters
    ----------
    automaton : BuchiAutomaton
        From :func:`ltlplan.automata.translate_buchi` (generalized ones are degeneralized).
    graph : networkx.DiGraph
        The letter graph (see the module docstring).
    start : node
        Where the walk begins.
    alpha : float
        Weight of one round of the cycle in the cost (finite, >= 0).
    weight : str
        Edge attribute of the costs (finite, >= 0; 1 when absent).
    letter : str or callable
        Node attribute holding the node's letter, or a function ``node -> atoms``.
    rotate : bool
        After the search, enter the cycle found at the product state of it that the start
        reaches most cheaply (the same cycle, so still accepting, started elsewhere; the
        prefix never costs more).  The anchor is then no longer an accepting state, so the
        cost is no longer P_MAS_TG's objective: for a patrol, the prefix does not have to
        visit every station once before the cycle begins.

    Returns
    -------
    Lasso

    Raises
    ------
    NoAcceptingPathError
        No accepting lasso exists from ``start``.
    InvalidArgumentError
        ``start`` not in the graph, a negative or non-finite cost or ``alpha``, a node
        without a letter.

    Examples
    --------
    >>> import networkx as nx
    >>> from ltlplan.automata import translate_buchi
    >>> g = nx.DiGraph()
    >>> g.add_nodes_from([(0, {"letter": set()}), (1, {"letter": {"p"}})])
    >>> g.add_weighted_edges_from([(0, 1, 3.0), (1, 0, 1.0), (0, 0, 1.0)])
    >>> plan = cheapest_lasso(translate_buchi("G F p"), g, 0, alpha=2.0)
    >>> plan.prefix, plan.cycle, plan.prefix_cost, plan.cycle_cost, plan.cost
    ((0,), (0, 1, 0), 0.0, 4.0, 8.0)
    >>> cheapest_lasso(translate_buchi("F G p"), g, 0)
    Traceback (most recent call last):
    ...
    ltlplan.errors.NoAcceptingPathError: no accepting lasso from 0: ...
    """
    if isinstance(alpha, bool) or not isinstance(alpha, (int, float)) or not math.isfinite(alpha) \
            or alpha < 0:
        raise InvalidArgumentError(f"alpha must be a finite number >= 0, got {alpha!r}")
    alpha = float(alpha)
    if start not in graph:
        raise InvalidArgumentError(f"the start {start!r} is not a node of the letter graph")
    if automaton.num_sets > 1:
        automaton = automaton.degeneralize()
    prod = _Product(automaton, graph, _letter_function(graph, letter), weight)
    successors, dijkstra, counter = prod.successors, prod.dijkstra, prod.counter

    s0 = (start, 0)
    if automaton.is_empty():
        raise NoAcceptingPathError(f"no accepting lasso from {start!r}: the automaton accepts "
                                   f"no infinite word")
    dist0, pred0 = dijkstra([(s0, 0.0, None)])
    candidates = sorted(((d, next(counter), s) for s, d in dist0.items()), key=lambda x: x[:2])
    best = math.inf
    found = None
    for d, _, s in candidates:
        if d >= best:
            break
        firsts = [(t, w) for t, w, acc in successors(s) if acc]
        if not firsts:
            continue
        # cycle: an accepting edge s -> t, then back to s; the sources carry the edge as pred
        bound = (best - d) / alpha if alpha > 0 else math.inf
        sources = [(t, w, ("first", s)) for t, w in firsts]
        dist, pred = dijkstra(sources, target=s, bound=bound)  # s may be a source (self-loop)
        if s not in dist:
            continue
        total = d + alpha * dist[s]
        if total < best:
            best = total
            found = (s, d, dist[s], pred)
    if found is None:
        raise NoAcceptingPathError(f"no accepting lasso from {start!r}: no reachable product "
                                   f"state lies on a cycle through an accepting edge")
    s, d, c, pred = found
    cycle = [s] + _path(pred, s, stop=("first", s))
    if rotate:  # enter the cycle where the start reaches it most cheaply (first such place)
        i = min(range(len(cycle) - 1), key=lambda k: (dist0[cycle[k]], k))
        if dist0[cycle[i]] < d:
            cycle = cycle[i:] + cycle[1:i + 1]
            s, d = cycle[0], dist0[cycle[0]]
    prefix = _path(pred0, s)
    return Lasso(prefix=tuple(v for v, _ in prefix), cycle=tuple(v for v, _ in cycle),
                 prefix_states=tuple(q for _, q in prefix), cycle_states=tuple(q for _, q in cycle),
                 prefix_cost=d, cycle_cost=c, alpha=alpha)


class _Product:
    """The lazy product of a (state-based or one-set) Büchi automaton with the letter graph:
    states ``(node, q)``, edges ``((v, q), (u, t))`` for each graph edge ``v -> u`` and each
    automaton move ``q -> t`` on ``v``'s letter, flagged accepting when the move is."""

    def __init__(self, automaton, graph, letter_of: Callable[[Any], frozenset], weight: str) -> None:
        self.automaton = automaton
        self.adj = graph.adj
        self.letter_of = letter_of
        self.weight = weight
        self.every = automaton.num_sets == 0
        self.cache: dict[tuple[int, Any], list[tuple[int, bool]]] = {}
        #: tie-breaker of the heaps (shared by every search, so that ties break the same way)
        self.counter = itertools.count()

    def moves(self, q: int, v) -> list[tuple[int, bool]]:
        key = (q, v)
        hit = self.cache.get(key)
        if hit is None:
            hit = self.cache[key] = [(t, self.every or 0 in m)
                                     for t, m in self.automaton.successors(q, self.letter_of(v))]
        return hit

    def cost_of(self, v, u) -> float:
        w = self.adj[v][u].get(self.weight, 1)
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w < 0:
            raise InvalidArgumentError(f"edge {v!r} -> {u!r}: {self.weight!r} must be a finite "
                                       f"number >= 0, got {w!r}")
        return float(w)

    def successors(self, s):
        v, q = s
        out = self.moves(q, v)
        if not out:
            return
        for u in self.adj[v]:
            w = self.cost_of(v, u)
            for t, acc in out:
                yield (u, t), w, acc

    def dijkstra(self, sources, target=None, bound=math.inf):
        """Distances and predecessors from ``sources`` [(state, dist, pred)]; stops when
        ``target`` is settled or the distance reaches ``bound``."""
        dist: dict = {}
        pred: dict = {}
        counter = self.counter
        heap = [(d, next(counter), s, p) for s, d, p in sources]
        heapq.heapify(heap)
        while heap:
            d, _, s, p = heapq.heappop(heap)
            if s in dist:
                continue
            if d >= bound:
                break
            dist[s] = d
            pred[s] = p
            if s == target:
                break
            for t, w, _ in self.successors(s):
                if t not in dist:
                    heapq.heappush(heap, (d + w, next(counter), t, s))
        return dist, pred


def _path(pred: dict, s, stop=None) -> list:
    """The states from the source (exclusive of ``stop``) to ``s`` following ``pred``."""
    out = []
    x = s
    while x is not None and x != stop:
        out.append(x)
        x = pred[x]
    out.reverse()
    return out
