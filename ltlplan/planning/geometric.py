"""Planning on a workspace: co-safe DFA x safe DFA x cell graph, searched lazily, cut into stages.

Used by :func:`ltlplan.plan` when the mission has a workspace (:mod:`ltlplan.workspace`).

**Letters from geometry.**  A cell's letter is the set of predicates true in it: the inside
predicates whose region contains the cell (its exact label), plus the inside predicates over
other regions evaluated at the cell's rest point (centre, other states at rest).  A constant
tracking reference whose tolerance disc lies in the free space adds, in the cell that holds its
point, the letter ``cell letter + {p}``.  These are all the letters the planner reads; the
mission's ``exclusive`` groups and ``constraints`` still apply as overrides (a cell whose letter
breaks them cannot be entered).

**Search.**  Nodes ``(q, s, cell, at)`` (``at``: the tracking predicate whose point the run is
at, or None).  Successors are computed on demand from ``Automaton.step`` and the cell graph,
never the whole product: moving to a neighbouring cell reads its letter (the automata step only
when the letter changes: the run is read stutter-free), at a tracking point reads
``letter + {p}`` and, when leaving it, the cell's letter again.  Moves into a letter that leads
the co-safe automaton out of its live states or the safe automaton into a bad state are never
generated.  A* (a binary heap; the heuristic is the straight distance to the nearest cell or
tracking point whose letter changes the co-safe state, which is consistent) with the geometric
weights: the length of the way from the
current point (start, centre of the cell, tracking point) through the midpoint of the shared
edge to the next cell's centre, plus a penalty for entering a thin cell (:data:`THIN_COST`);
a tracking move costs its distance plus the stage cost.  It
stops at the first node that is accepting and can be held (its letter keeps the co-safe state
accepting and the safe state unchanged).

**Stages: corridors along a path with clearance** (the default).  The search fixes the cells
where the automata change state (the *anchors*: a goal region's cell); between two anchors the
robot may be anywhere in the *allowed space*: the cells whose letter keeps the automata where
they are (or, on the way into the anchor, takes them to the anchor's states and keeps them
there).  The way there is the shortest path inside that space that keeps :data:`CORNER_MARGIN`
(else half, a quarter, an eighth of it) off its boundary (a visibility graph over the eroded
space; the funnel through the searched cells' edges if no margin connects), ending at a point
``min(0.7 r, MAX_HOP / 2)`` deep inside the anchor cell (``r`` its inradius).  The path is cut
into hops of at most :data:`MAX_HOP`; each hop is a stage whose safe set is the *rectangle
aligned with the hop* inside the allowed space (:func:`corridor`: two two-sided rows at right
angles, the barrier's best-conditioned set; general convex cells of slanted maps give thin,
one-sided and nearly parallel rows, on which the learned controller crashed or timed out), plus
the other rows the mission keeps (the non-position rows of the regions under ``G``, e.g.
velocity bounds).  Its reference is a waypoint *at rest*: the Chebyshev centre of the overlap of
this rectangle and the next (inside the anchor cell for an anchor hop) within ``MAX_HOP / 2`` of
the hop's end, other states at their rest values; it is complete when the position is within
:data:`ARRIVAL_FRACTION` of that overlap's inradius of the waypoint, the speeds within the same
number (and the automata in the stage's target states), so that the next stage starts strictly
inside its own rectangle.  Consecutive rectangles differ, so ``simulation.warm_start`` starts
each from the controller's own initialisation.

A constant tracking goal is an anchor as well: the corridor ends at its point and its stage
tracks the mission's reference (complete when the tracking predicate becomes true).

**Stages: the chain of cells** (when the start, an anchor or a tracking point is on the
boundary of the allowed space, e.g. a replan right at a region's edge).  The cell path
``c0, c1, ..., cm`` becomes a chain of convex sets ``c0, P(c0, c1), c1, ..., cm`` where the
*portal* ``P(c, c')`` is the union of the two cells when it is convex, else the intersection of
the rows of ``c`` and of ``c'`` without their common edge's rows.  Sets contained in a
neighbour are dropped, and consecutive sets of one letter are merged into their convex hull
while it stays inside the path's cells; each set is a stage with a waypoint at the Chebyshev
centre of its intersection with the next set, and moves longer than :data:`MAX_HOP` get
intermediate waypoints.

Examples
--------
>>> import ltlplan
>>> from ltlplan.mission.loader import load_mission_text
>>> m = load_mission_text('''
... system: {model: double_integrator_2d}
... initial_state: {px: -5, py: 0, vx: 0, vy: 0}
... workspace:
...   states: [px, py]
...   bounds: {px: [-8, 8], py: [-8, 8]}
...   obstacles: {wall: {box: {px: [-1, 1], py: [-8, 5]}}}
... regions:
...   goal: {type: box, bounds: {px: [4, 6], py: [-1, 1]}}
... predicates:
...   at_goal: {inside: goal}
... specification: {cosafe: F at_goal}
... ''')
>>> p = ltlplan.plan(m)
>>> bool(max(m.workspace.cells[c].centre[1] for c in p.cell_path) > 5)  # around the wall
True
>>> all(not st.safe_set.contains([0, 0, 0, 0]) for st in p.stages)  # no set meets the wall
True
"""

from __future__ import annotations

import dataclasses
import heapq
import math
import time
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.ops import unary_union

from ..errors import MissionError, NoAcceptingPathError
from ..workspace.model import kept_true
from .corridors import (ARRIVAL_FRACTION, CORNER_MARGIN, MAX_HOP, NoCorridor, StageContext,
                        chain_stages, corridor_stages, other_rows, speed_states)
from .letters import format_letter, holds, letter_key
from .model import Plan
from .product import Product, astar, where
from .references import rest_point

__all__ = ["plan_on_workspace", "rest_point", "ARRIVAL_FRACTION", "MAX_HOP", "CORNER_MARGIN",
           "THIN_SCALE", "THIN_COST"]

#: cells with an inradius below THIN_SCALE x (diagonal of the bounds) cost extra to enter:
#: THIN_COST x r0 x (r0 / radius - 1), r0 = THIN_SCALE x diagonal
THIN_SCALE = 0.02
THIN_COST = 4.0
#: stages in corridors (False: the chain of cells; for bench/workspaces.py's comparison)
_CORRIDORS = True


# ---------------------------------------------------------------------------- the planner

def plan_on_workspace(mission, ws, *, start=None, x0=None, t0: float = 0.0,
                      letter: frozenset | None = None, stage_cost: float = 1e-2,
                      names: frozenset = frozenset()) -> Plan:
    """The plan of a mission on its workspace (see the module docstring); a :class:`Plan`."""
    spec = mission.specification
    warnings: list[str] = []
    pos = list(ws.states)
    names = frozenset(names)
    L = _labels(mission, ws, names, warnings)
    P = Product.of(spec, L.letters)
    x_start = np.array(mission.initial_state if x0 is None else x0, dtype=float).reshape(-1)
    p0 = x_start[pos]
    c0 = _start_cell(mission, ws, p0)
    q0, s0, first = _start_states(mission, P, start, letter, t0, x_start, names)

    t_search = time.perf_counter()
    search = _CellSearch(ws, P, L, p0, (q0, s0, c0, None, first), stage_cost)
    goal, dist, prev, explored = astar(search.start, search.h_of(q0, c0, (float(p0[0]), float(p0[1]))),
                                       search.successors, search.heuristic, search.is_goal)
    if goal is None:
        raise NoAcceptingPathError(
            f"no accepting path: the co-safe formula {spec.cosafe_text} cannot be satisfied on "
            f"the workspace from state {q0!r} (cell {c0}): the cells that would be needed are "
            "blocked by obstacles or by the safe formula; letters of the cells: "
            + ", ".join(format_letter(a) for a in L.letters[:32]), allowed_letters=L.letters)
    t_search = time.perf_counter() - t_search
    steps = _steps_of(goal, prev, c0, search.start)
    cell_path = [st[1] for st in steps if st[0] != "track"]

    # -- stages: convex corridors along the shortest path through the cells, else the chain
    kept = {k for k in kept_true(spec.safe) if k in mission.predicates
            and mission.predicates[k].kind == "inside"}
    ctx = StageContext(mission=mission, ws=ws, P=P, cell_letter=L.cell_letter, ok_cell=L.ok_cell,
                       track_point=search.track_point, p0=p0, x_start=x_start,
                       other_rows=other_rows(mission, ws, kept),
                       speed=speed_states(mission, pos, x_start))
    by_corridor = None
    if _CORRIDORS and len(steps) > 1:
        try:
            by_corridor = corridor_stages(ctx, steps, q0, s0)
        except NoCorridor:
            by_corridor = None  # the chain of cells below always exists
    stages, path, cur = by_corridor if by_corridor is not None else \
        chain_stages(ctx, steps, c0, q0, s0, first)
    # the run is over once the co-safe automaton accepts: later stages would never run
    for i, st in enumerate(stages):
        if st.target in P.accepting:
            if i + 1 < len(stages):
                stages = stages[:i + 1]
                path = path[:path.index((st.target, st.safe_target)) + 1] \
                    if (st.target, st.safe_target) in path else path
                cur = st.letter
            break
    stages = [dataclasses.replace(st, index=i + 1) for i, st in enumerate(stages)]
    # the start must be strictly inside the first safe set
    if stages and not stages[0].safe_set.contains(x_start):
        row = stages[0].safe_set.violated_row(x_start)
        raise MissionError(f"the state {x_start.tolist()} is not strictly inside the safety set "
                           f"of stage 1" + (f": {row[1]} (signed distance {row[2]:.3g})" if row else ""),
                           **where(mission, "initial_state"))
    return Plan(mission=mission, cosafe=P.C, safe=P.S, stages=tuple(stages), path=tuple(path),
                cost=float(dist[goal]), allowed_letters=L.letters, hold_letter=cur,
                warnings=tuple(warnings), start=(q0, s0), x0=x_start, t0=float(t0),
                workspace=ws, cell_path=tuple(cell_path),
                search={"explored": explored, "seconds": round(t_search, 6), "cells": len(ws.cells),
                        "adjacencies": ws.graph.number_of_edges()})


@dataclass
class _Labels:
    """The letters of the cells (``cell_letter``; ``ok_cell``: the letter keeps the mission's
    exclusive groups and constraints), the constant tracking references by cell (``track_at``:
    cell -> [(name, point)]) and every letter the planner reads, sorted."""

    cell_letter: list
    ok_cell: list
    track_at: dict
    letters: tuple
    groups: list
    constraints: tuple

    def allowed(self, a: frozenset) -> bool:
        """Whether ``a`` keeps the exclusive groups and the constraints."""
        return all(len(a & g) <= 1 for g in self.groups) and all(holds(f, a) for f in self.constraints)


def _labels(mission, ws, names, warnings) -> _Labels:
    """Letters from geometry (see the module docstring)."""
    spec = mission.specification
    pos = list(ws.states)
    rest = np.zeros(mission.initial_state.size)
    cell_letter: list[frozenset] = []
    for c in ws.cells:
        x = rest.copy()
        x[pos] = c.centre
        lab = set()
        for nm in names:
            p = mission.predicates[nm]
            if p.kind != "inside":
                continue
            if p.region in ws.regions:
                if p.region in c.label:
                    lab.add(nm)
            elif p.name in ws.implicit:
                continue
            elif bool(np.all(mission.regions[p.region].contains(x, strict=False))):
                lab.add(nm)
        cell_letter.append(frozenset(lab))
    track_at: dict[int, list[tuple[str, np.ndarray]]] = {}
    for nm in sorted(names):
        p = mission.predicates[nm]
        if p.kind != "track":
            continue
        ref = mission.trajectories[p.trajectory]
        H = getattr(ref, "H", None)
        point = np.asarray(ref.z0, float)[pos] if H is not None and not np.any(H) else None
        cid = ws.locate(point, margin=1e-9) if point is not None else None
        if cid is None:
            warnings.append(f"tracking predicate {nm}: its reference is not a constant point in "
                            "the free space of the workspace, so the planner never makes it true")
            continue
        track_at.setdefault(cid, []).append((nm, np.asarray(ref.z0, float)))
    L = _Labels(cell_letter=cell_letter, ok_cell=[], track_at=track_at, letters=(),
                groups=[frozenset(g) for g in (spec.exclusive or ())],
                constraints=tuple(spec.constraints))
    L.ok_cell = [L.allowed(a) for a in cell_letter]
    all_letters = set(a for a, ok in zip(cell_letter, L.ok_cell) if ok)
    for cid, lst in track_at.items():
        for nm, _ in lst:
            all_letters.add(cell_letter[cid] | {nm})
    L.letters = tuple(sorted({a for a in all_letters if L.allowed(a)}, key=letter_key))
    return L


def _start_cell(mission, ws, p0) -> int:
    """The cell of the start position (the deepest one when it lies on a boundary)."""
    c0 = ws.locate(p0, margin=1e-9)
    if c0 is None:
        c0 = ws.locate(p0, margin=-1e-9)  # on a cell boundary (a replan): the deepest cell
    if c0 is None:
        raise MissionError(f"the position {p0.tolist()} is in no free cell of the workspace "
                           "(inside an obstacle or its clearance, or out of bounds)",
                           path=mission.path)
    return c0


def _start_states(mission, P: Product, start, letter, t0, x_start, names):
    """``(q0, s0, first letter)``: the initial states after the letter at ``(t0, x_start)``, or
    ``start`` with the last letter read; checked (not bad, live)."""
    spec = mission.specification
    if start is None:
        q0, s0 = P.initial
        first = mission.letter(t0, x_start) & names
        q0 = P.stepC(q0, first)
        if P.stepS is not None:
            s0 = P.stepS(s0, first)
    else:
        q0, s0 = start
        if P.S is None:
            s0 = None
        first = (frozenset(letter) if letter is not None else mission.letter(t0, x_start)) & names
    if s0 in P.bad:
        raise MissionError(f"the state {x_start.tolist()} already violates the safe formula "
                           f"{spec.safe_text} (letter {format_letter(first)})",
                           **where(mission, "initial_state"))
    if q0 not in P.live:
        raise NoAcceptingPathError(
            f"no accepting path: the co-safe formula {spec.cosafe_text} cannot be satisfied from "
            f"state {q0!r} with the letters the workspace's cells produce: "
            + ", ".join(format_letter(a) for a in P.letters[:32]), allowed_letters=P.letters)
    return q0, s0, first


class _CellSearch:
    """The lazy product of the automata with the cell graph, for :func:`astar`.

    A node is ``(q, s, cell, at, current letter)`` (``at``: the tracking predicate whose point
    the run is at, or None).  The heuristic: h = min over the letters b that change the
    co-safe state q of (distance from the node's point to the cells of b) + g*(step(q, b), b),
    where g* is the exact cost to acceptance of the relaxed problem on (state, letter) pairs in
    which moving from letter a to letter b costs the distance between their cells
    (:func:`_letter_costs`); consistent, since every move costs at least the straight distance
    and a move that changes the state ends in a cell of such a letter."""

    def __init__(self, ws, P: Product, L: _Labels, p0, start, stage_cost: float) -> None:
        self.P, self.L, self.p0, self.start, self.stage_cost = P, L, p0, start, stage_cost
        pos = list(ws.states)
        self.centres = centres = [c.centre for c in ws.cells]
        # thin cells are hard for the barrier (little room to brake): entering one costs extra
        xmin, xmax, ymin, ymax = ws.bounds
        r0 = THIN_SCALE * float(np.hypot(xmax - xmin, ymax - ymin))
        thin = [THIN_COST * r0 * max(0.0, r0 / max(c.radius, 1e-12) - 1.0) for c in ws.cells]
        self.track_point = {nm: (float(pt[pos][0]), float(pt[pos][1]))
                            for lst in L.track_at.values() for nm, pt in lst}
        # the inner loop works on precomputed floats
        G = ws.graph
        self.nbrs: list[list] = []
        for c in range(len(ws.cells)):
            row = []
            for c2 in sorted(G.adj[c]):
                if not L.ok_cell[c2]:
                    continue
                mx, my = G.edges[c, c2]["midpoint"]
                wc = (math.hypot(centres[c][0] - mx, centres[c][1] - my)
                      + math.hypot(mx - centres[c2][0], my - centres[c2][1]) + thin[c2])
                row.append((c2, mx, my, wc, L.cell_letter[c2], float(centres[c2][0]),
                            float(centres[c2][1]), thin[c2]))
            self.nbrs.append(row)
        self._step: dict = {}
        self._hold: dict = {}
        by_letter: dict = {}
        for cid, a in enumerate(L.cell_letter):
            if L.ok_cell[cid]:
                by_letter.setdefault(a, []).append(ws.cells[cid].polygon)
        self.target_geom = {a: unary_union(polys) for a, polys in by_letter.items()}
        for cid, lst in L.track_at.items():
            for nm, _pt in lst:
                a = L.cell_letter[cid] | {nm}
                if L.allowed(a):
                    self.target_geom[a] = shapely.points(np.asarray(self.track_point[nm]))
        self.geom_letters = list(self.target_geom)
        centre_pts = shapely.points(np.asarray(centres))
        self.dist_to = {a: shapely.distance(centre_pts, g) for a, g in self.target_geom.items()}
        self._progress: dict = {}
        self._h_point: dict = {}
        self.g_star = _letter_costs(self.geom_letters, self.target_geom, P.live, P.accepting,
                                    P.stepC)

    def step(self, q, s, a):
        """:meth:`Product.step`, cached per (q, s, a)."""
        key = (q, s, a)
        try:
            return self._step[key]
        except KeyError:
            r = self._step[key] = self.P.step(q, s, a)
            return r

    def h_of(self, q, c, point_key) -> float:
        """The heuristic at cell ``c`` (its centre) or at the point ``point_key``."""
        P = self.P
        H = self._progress.get(q)
        if H is None:
            prog = [(a, self.g_star.get((P.stepC(q, a), a), math.inf)) for a in self.geom_letters
                    if P.stepC(q, a) != q and P.stepC(q, a) in P.live]
            if q in P.accepting or not prog:
                H = self._progress[q] = ([0.0] * len(self.centres), prog)
            else:
                H = self._progress[q] = (np.min(np.vstack([self.dist_to[a] + g for a, g in prog]),
                                                axis=0).tolist(), prog)
        if point_key is None:
            return float(H[0][c])
        prog = H[1]
        if q in P.accepting or not prog:
            return 0.0
        key = (q, point_key)
        if key not in self._h_point:
            pt = shapely.points(np.asarray(point_key))
            self._h_point[key] = float(min(shapely.distance(pt, self.target_geom[a]) + g
                                           for a, g in prog))
        return self._h_point[key]

    def heuristic(self, v) -> float:
        return self.h_of(v[0], v[2], self.track_point[v[3]] if v[3] is not None else None)

    def is_goal(self, u) -> bool:
        """Accepting, and its letter can be held."""
        q, s, c, at, cur = u
        hk = (q, s, cur)
        if hk not in self._hold:
            self._hold[hk] = self.P.holds(q, s, cur)
        return self._hold[hk]

    def successors(self, u) -> list[tuple[tuple, float, tuple]]:
        """Moves to the neighbouring cells (reading their letter) and onto the tracking points
        of the cell; leaving a tracking point first reads the cell's letter."""
        L = self.L
        q, s, c, at, cur = u
        exact = u is self.start or at is not None
        if exact:
            hx, hy = (float(self.p0[0]), float(self.p0[1])) if at is None else self.track_point[at]
        succ: list[tuple[tuple, float, tuple]] = []
        base = (q, s)
        here_letter = cur
        if at is not None:
            here_letter = L.cell_letter[c]
            if cur != here_letter:
                base = self.step(q, s, here_letter)
        if base is None:
            return succ
        bq, bs = base
        for c2, mx, my, wc, a, cx, cy, th in self.nbrs[c]:
            r = base if a == here_letter else self.step(bq, bs, a)
            if r is None:
                continue
            w = (math.hypot(hx - mx, hy - my) + math.hypot(mx - cx, my - cy) + th) if exact else wc
            succ.append(((r[0], r[1], c2, None, a), w, ("move", c2)))
        for nm, _pt in L.track_at.get(c, ()):
            if nm == at:
                continue
            a = L.cell_letter[c] | {nm}
            if not L.allowed(a):
                continue
            r = self.step(bq, bs, a)
            if r is None or (r == (q, s) and at is None):
                continue
            tx, ty = self.track_point[nm]
            ox, oy = (hx, hy) if exact else (float(self.centres[c][0]), float(self.centres[c][1]))
            w = math.hypot(ox - tx, oy - ty) + self.stage_cost
            succ.append(((r[0], r[1], c, nm, a), w, ("track", nm)))
        return succ


def _steps_of(goal, prev, c0, start_node) -> list[tuple]:
    """The searched path as steps ``(kind, cell, track name or None, node after)``, ``kind``
    one of ``enter`` (the start), ``move``, ``track``."""
    chain_nodes = [goal]
    hows = []
    while chain_nodes[-1] in prev:
        u, how = prev[chain_nodes[-1]]
        hows.append(how)
        chain_nodes.append(u)
    chain_nodes.reverse()
    hows.reverse()
    steps = [("enter", c0, None, start_node)]
    for node, how in zip(chain_nodes[1:], hows):
        steps.append((how[0], node[2], how[1] if how[0] == "track" else None, node))
    return steps


def _letter_costs(letters: list, geom: dict, live, accepting, stepC) -> dict:
    """``g*(q, a)``: a lower bound on the path length from any point of the cells of letter
    ``a``, in co-safe state ``q``, to acceptance; ``{(q, a): cost}``.

    The exact answer of a relaxed problem over (state, letter) pairs: from ``(q, a)`` any letter
    ``b`` that changes ``q`` can be read next, at the cost of the distance between the cells of
    ``a`` and of ``b`` (a lower bound on any path between them); accepting states cost 0.  When
    the state-changing edges form no cycle (the usual co-safe DFA) it is one pass over the
    states in reverse topological order (a numpy minimum per state), else Dijkstra backwards
    from the accepting states.  It makes the search's heuristic count the regions still to
    visit: for ``F r0 & ... & F r9`` (1,024 states x 11 letters) the search settles 1,127
    nodes instead of 14,856 with the distance to the nearest region alone.

    Examples
    --------
    >>> from shapely.geometry import Point
    >>> geom = {"a": Point(0, 0).buffer(1), "b": Point(10, 0).buffer(1)}
    >>> step = {(0, "a"): 1, (0, "b"): 2, (1, "b"): 3, (2, "a"): 3}  # visit both
    >>> g = _letter_costs(["a", "b"], geom, {0, 1, 2, 3}, {3},
    ...                   lambda q, x: step.get((q, x), q if q == 3 else q))
    >>> round(g[(1, "a")], 6), round(g[(0, "a")], 6)  # in a, b still to visit: 8 m away
    (8.0, 8.0)
    """
    n = len(letters)
    D = np.zeros((n, n))
    for i, a in enumerate(letters):
        for j in range(i + 1, n):
            D[i, j] = D[j, i] = float(geom[a].distance(geom[letters[j]]))
    prog: dict = {}
    for q in live:
        if q in accepting:
            continue
        prog[q] = [(j, stepC(q, b)) for j, b in enumerate(letters)
                   if stepC(q, b) != q and stepC(q, b) in live]
    # reverse topological order of the state-changing edges (None: a cycle)
    order: list | None = []
    state: dict = {}
    for root in prog:
        if state.get(root) == 2 or order is None:
            continue
        stack = [(root, iter(prog[root]))]
        state[root] = 1
        while stack and order is not None:
            q, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[q] = 2
                order.append(q)
                stack.pop()
                continue
            q2 = nxt[1]
            if q2 not in prog or state.get(q2) == 2:
                continue
            if state.get(q2) == 1:
                order = None
                break
            state[q2] = 1
            stack.append((q2, iter(prog[q2])))
    gvec: dict = {q: np.zeros(n) for q in accepting if q in live}
    if order is not None:
        for q in order:
            if not prog[q]:
                gvec[q] = np.full(n, math.inf)
                continue
            js = [j for j, _ in prog[q]]
            vals = np.array([gvec[q2][j] for j, q2 in prog[q]])
            gvec[q] = np.min(D[:, js] + vals[None, :], axis=1)
        return {(q, a): float(v[i]) for q, v in gvec.items() for i, a in enumerate(letters)}
    # cycles: Dijkstra backwards over the pairs
    rev: dict = {}
    for q, lst in prog.items():
        for j, q2 in lst:
            rev.setdefault((q2, j), []).append(q)
    g: dict = {}
    heap: list = []
    for qa in gvec:
        for j in range(n):
            g[(qa, j)] = 0.0
            heap.append((0.0, qa, j))
    heapq.heapify(heap)
    done = set()
    while heap:
        d, q2, j = heapq.heappop(heap)
        if (q2, j) in done:
            continue
        done.add((q2, j))
        for q in rev.get((q2, j), ()):
            for i in range(n):
                v = float(D[i, j] + d)
                if v < g.get((q, i), math.inf):
                    g[(q, i)] = v
                    heapq.heappush(heap, (v, q, i))
    return {(q, letters[i]): v for (q, i), v in g.items()}
