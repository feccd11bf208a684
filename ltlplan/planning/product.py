"""The product-search core of both planners: the automata, stepped together, and the searches.

Both planners (:func:`ltlplan.planning.planner.plan` without a workspace,
:func:`ltlplan.planning.geometric.plan_on_workspace` on one) plan on the product of

* the co-safe formula's good-prefix DFA ``C`` (accepting: the mission is done),
* the safe formula's bad-prefix DFA ``S`` (accepting: the mission has failed; absent without a
  safe formula),
* and what the planner adds: a position (without a workspace) or a cell (on one).

:class:`Product` sets the automata up (:meth:`Product.of`) and steps them over the letters the
planner reads: :meth:`Product.step` drops a letter that enters a bad state of ``S`` or a state
of ``C`` from which no accepting state can be reached over those letters (:func:`live_states`),
and :meth:`Product.holds` tells whether a letter keeps the product where it accepts forever.
Steps are cached per automaton state (:class:`Stepper`), never ``2^|AP|``.

The cheapest accepting path: :func:`astar` searches a product given by its successors lazily
(the workspace planner), :func:`explore` builds the reachable product graph and
:func:`cheapest_walk` takes its cheapest path to a sink with deterministic tie-breaking (the
planner without a workspace).  :func:`guard` and :func:`inside_of` turn an edge into a stage's
guards and kept regions.

Examples
--------
A product over two letters: ``F a`` (co-safe) and ``G !b`` (safe).

>>> import ltlplan
>>> from ltlplan.mission.model import Specification
>>> spec = Specification(ltlplan.parse("F a"), ltlplan.parse("G !b"), "F a", "G !b")
>>> a, b, none = frozenset({"a"}), frozenset({"b"}), frozenset()
>>> P = Product.of(spec, (none, a, b))
>>> q, s = P.C.initial, P.S.initial
>>> P.step(q, s, b) is None  # b violates G !b
True
>>> q2, s2 = P.step(q, s, a)
>>> q2 in P.accepting, P.holds(q2, s2, a), P.holds(q, s, none)
(True, True, False)
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Iterable

import networkx as nx

from ..automata.translate import translate
from ..logic.syntax import FALSE

__all__ = ["Stepper", "live_states", "common_true", "Product", "astar", "explore", "cheapest_walk",
           "guard", "inside_of", "where", "SINK"]

#: the virtual node every accepting node that can be held is joined to (:func:`cheapest_walk`)
SINK = ("__sink__",)


class Stepper:
    """Cached ``step`` of an automaton on letters restricted to its atoms.

    Examples
    --------
    >>> import ltlplan
    >>> C = translate(ltlplan.parse("F a"), prefixes="good")
    >>> step = Stepper(C)
    >>> step(C.initial, frozenset({"a", "other"})) in C.accepting
    True
    """

    def __init__(self, aut) -> None:
        self.aut = aut
        self.atoms = frozenset(aut.atoms)
        self._cache: dict = {}

    def __call__(self, q, letter: frozenset):
        key = (q, letter)
        try:
            return self._cache[key]
        except KeyError:
            r = self.aut.step(q, letter & self.atoms)
            self._cache[key] = r
            return r


def live_states(aut, step: Stepper, letters) -> set:
    """States of ``aut`` from which an accepting state is reachable over ``letters``."""
    pred: dict = {q: set() for q in aut.states}
    for q in aut.states:
        for a in letters:
            pred.setdefault(step(q, a), set()).add(q)
    live = set(aut.accepting)
    stack = list(live)
    while stack:
        q = stack.pop()
        for p in pred.get(q, ()):
            if p not in live:
                live.add(p)
                stack.append(p)
    return live


def common_true(letters) -> frozenset:
    """The predicates true in every one of ``letters`` (empty for no letter)."""
    letters = list(letters)
    if not letters:
        return frozenset()
    out = set(letters[0])
    for a in letters[1:]:
        out &= a
    return frozenset(out)


@dataclass
class Product:
    """The co-safe DFA ``C`` and the safe DFA ``S`` (None without a safe formula), stepped
    together over the planner's ``letters``.

    Attributes
    ----------
    C, S : Automaton
    stepC, stepS : Stepper (``stepS`` None without ``S``)
    bad : frozenset
        The accepting (bad-prefix) states of ``S``.
    accepting : frozenset
        The accepting states of ``C``.
    live : set
        The states of ``C`` from which an accepting state is reachable over ``letters``.
    letters : tuple of frozenset
    """

    C: Any
    S: Any
    stepC: Stepper
    stepS: Stepper | None
    bad: frozenset
    accepting: frozenset
    live: set
    letters: tuple

    @classmethod
    def of(cls, spec, letters: Iterable[frozenset]) -> "Product":
        """The automata of a :class:`~ltlplan.mission.model.Specification` (its ready co-safe
        automaton if it has one) over ``letters``."""
        C = (spec.cosafe_automaton if getattr(spec, "cosafe_automaton", None) is not None
             else translate(spec.cosafe, prefixes="good"))
        S = translate(spec.safe, prefixes="bad") if spec.safe is not None else None
        stepC = Stepper(C)
        letters = tuple(letters)
        return cls(C=C, S=S, stepC=stepC, stepS=Stepper(S) if S is not None else None,
                   bad=frozenset(S.accepting) if S is not None else frozenset(),
                   accepting=frozenset(C.accepting), live=live_states(C, stepC, letters),
                   letters=letters)

    @property
    def initial(self) -> tuple[Any, Any]:
        """The initial product state ``(q0, s0)`` (``s0`` None without ``S``)."""
        return self.C.initial, (self.S.initial if self.S is not None else None)

    def step_safe(self, s, a):
        """The safe state after reading ``a`` (None without ``S``)."""
        return self.stepS(s, a) if self.stepS is not None else None

    def step(self, q, s, a) -> tuple[Any, Any] | None:
        """``(q2, s2)`` after reading ``a``; None when ``q2`` is not live or ``s2`` is bad."""
        q2 = self.stepC(q, a)
        if q2 not in self.live:
            return None
        s2 = self.step_safe(s, a)
        if s2 in self.bad:
            return None
        return q2, s2

    def holds(self, q, s, a) -> bool:
        """Whether ``(q, s)`` accepts and reading ``a`` forever keeps ``q`` accepting and ``s``
        unchanged (a *hold letter*: the run can go on forever)."""
        return q in self.accepting and self.stepC(q, a) in self.accepting and (
            self.stepS is None or self.stepS(s, a) == s)


def astar(start: Hashable, h_start: float, successors: Callable, heuristic: Callable,
          is_goal: Callable) -> tuple[Any, dict, dict, int]:
    """A* over a graph given by its successors: ``(goal or None, dist, prev, nodes settled)``.

    ``successors(u)`` lists ``(v, weight, how)``; ``heuristic(v)`` is a consistent lower bound
    on the cost from ``v`` to a goal (``h_start`` the start's); the search stops at the first
    node settled for which ``is_goal(u)``.  ``prev[v] = (u, how)`` gives the path back.  Ties on
    ``f`` go to the smaller cost so far, then the fewer edges, then the earlier push.

    Examples
    --------
    >>> edges = {"s": [("a", 1.0, "s-a"), ("b", 4.0, "s-b")], "a": [("b", 1.0, "a-b")], "b": []}
    >>> goal, dist, prev, _ = astar("s", 0.0, lambda u: edges[u], lambda v: 0.0,
    ...                             lambda u: u == "b")
    >>> goal, dist["b"], prev["b"]
    ('b', 2.0, ('a', 'a-b'))
    """
    dist = {start: 0.0}
    prev: dict = {}
    heap = [(h_start, 0.0, 0, 0, start)]
    counter = 1
    done: set = set()
    goal = None
    while heap:
        _f, d, hops, _, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        if is_goal(u):
            goal = u
            break
        for v, w, how in successors(u):
            if v in done:
                continue
            nd = d + w
            if nd < dist.get(v, math.inf) - 1e-12:
                dist[v] = nd
                prev[v] = (u, how)
                heapq.heappush(heap, (nd + heuristic(v), nd, hops + 1, counter, v))
                counter += 1
    return goal, dist, prev, len(done)


def explore(start: Hashable, expand: Callable) -> nx.DiGraph:
    """The graph reachable from ``start``: ``expand(u)`` lists ``(v, edge attributes)`` in the
    order the edges are added (depth first: the last new node is expanded next)."""
    G = nx.DiGraph()
    G.add_node(start)
    frontier = [start]
    seen = {start}
    while frontier:
        u = frontier.pop()
        for v, attrs in expand(u):
            G.add_edge(u, v, **attrs)
            if v not in seen:
                seen.add(v)
                frontier.append(v)
    return G


def cheapest_walk(G: nx.DiGraph, start: Hashable, rank: Callable, *,
                  sink: Hashable = SINK) -> list[tuple[Any, Any, dict]] | None:
    """The cheapest path ``start -> sink`` of ``G`` (edge attribute ``weight``) as a list of
    ``(u, v, attributes)``; None when ``sink`` cannot be reached.

    Ties (within a relative ``1e-11``, far below any stage's weight) are broken
    deterministically: fewer edges of ``kind == "stage"``, then edge by edge the smaller
    ``rank(attributes, v)`` (for ``v`` not the sink).  Dijkstra runs backwards from the sink
    (networkx), then the walk takes, at each node, the tight edge of the best rank.

    Examples
    --------
    Two paths of cost 2 from ``s``: the one with one stage wins.

    >>> G = nx.DiGraph()
    >>> G.add_edge("s", "a", weight=1.0, kind="stage")
    >>> G.add_edge("a", "b", weight=1.0, kind="stage")
    >>> G.add_edge("s", "b", weight=2.0, kind="stage")
    >>> G.add_edge("b", SINK, weight=0.0, kind="sink")
    >>> [(u, v) for u, v, _ in cheapest_walk(G, "s", lambda e, v: (v,))]
    [('s', 'b'), ('b', ('__sink__',))]
    """
    dist = nx.single_source_dijkstra_path_length(G.reverse(copy=False), sink, weight="weight") \
        if sink in G else {}
    if start not in dist:
        return None

    def tol(d: float) -> float:  # far below STAY_COST relative to any path length
        return 1e-11 * max(1.0, abs(d))

    hops: dict = {sink: 0}
    for u in sorted(dist, key=lambda v: dist[v]):
        if u == sink:
            continue
        options = [(1 if G.edges[u, v]["kind"] == "stage" else 0) + hops[v]
                   for v in G.successors(u)
                   if v in hops and abs(G.edges[u, v]["weight"] + dist[v] - dist[u]) <= tol(dist[u])]
        if options:
            hops[u] = min(options)

    walk: list[tuple] = []
    u = start
    while u != sink:
        cands = []
        for v in G.successors(u):
            e = G.edges[u, v]
            if v in hops and abs(e["weight"] + dist[v] - dist[u]) <= tol(dist[u]):
                stg = 1 if e["kind"] == "stage" else 0
                r: tuple = (stg + hops[v], ()) if v == sink else (stg + hops[v], *rank(e, v))
                cands.append((r, v))
        if cands:
            cands.sort(key=lambda c: c[0])
            v = cands[0][1]
        else:  # pragma: no cover - rounding left no tight edge: take the best one
            v = min((x for x in G.successors(u) if x in dist),
                    key=lambda x: G.edges[u, x]["weight"] + dist[x])
        walk.append((u, v, G.edges[u, v]))
        u = v
    return walk


def guard(C, a, b):
    """The guard of the edge ``a -> b`` of ``C``; ``FALSE`` when it has no such edge."""
    try:
        return C.guard(a, b)
    except Exception:  # noqa: BLE001 - an automaton without that edge
        return FALSE


def inside_of(mission, letter) -> tuple[str, ...]:
    """The inside predicates of ``letter``, sorted (the regions a stage keeps)."""
    return tuple(sorted(nm for nm in letter if mission.predicates[nm].kind == "inside"))


def where(mission, key: str) -> dict:
    """The keyword arguments of a :class:`~ltlplan.errors.MissionError` at ``key`` of the
    mission file (path, key, line, column)."""
    line, col = mission.where(key)
    return {"path": mission.path, "key": key, "line": line, "column": col}
