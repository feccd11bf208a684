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
from typing import Any

import numpy as np
import shapely
from scipy.optimize import linprog
from shapely.geometry import Point, box
from shapely.ops import nearest_points, unary_union

from ..automata.translate import translate
from ..errors import MissionError, NoAcceptingPathError
from ..logic.syntax import FALSE
from ..systems import Reference
from ..workspace.geometry import (NoCorridor, cells_in, clear_path, clip_portal, corridor, funnel,
                                  inscribed_disc, polygon_polytope, portal)
from ..workspace.model import PolygonRegion, kept_true
from .letters import format_letter, holds, letter_key

__all__ = ["plan_on_workspace", "rest_point", "ARRIVAL_FRACTION"]

#: a stage is complete within this fraction of the inradius of the waypoint's set
ARRIVAL_FRACTION = 0.6
#: cells with an inradius below THIN_SCALE x (diagonal of the bounds) cost extra to enter:
#: THIN_COST x r0 x (r0 / radius - 1), r0 = THIN_SCALE x diagonal
THIN_SCALE = 0.02
THIN_COST = 4.0
#: longest straight move of one stage inside one letter (longer ones get intermediate waypoints)
MAX_HOP = 2.0
#: portals are shrunk by this much at each end (at most 0.45 of their length), so that the
#: shortest path keeps off the obstacles' corners
CORNER_MARGIN = 0.75
#: stages in corridors (False: the chain of cells; for bench/workspaces.py's comparison)
_CORRIDORS = True


# ---------------------------------------------------------------------------- rest reference

def rest_point(P, fixed: dict[int, float], rest: np.ndarray | None = None) -> np.ndarray:
    """A point of the polytope ``P`` with the states in ``fixed`` at the given values and the
    others as close as possible to their rest values (default 0), strictly inside.

    The states ``fixed`` does not name take their rest value when that is strictly inside ``P``;
    otherwise the L1-closest point with at least half the largest achievable margin (a linear
    programme).  This replaces the degenerate Chebyshev centre, which puts unbounded states at
    an arbitrary vertex of the LP (a velocity of 4 m/s, a heading of -2.7 rad).

    Examples
    --------
    >>> from ltlplan.systems import Polytope
    >>> P = Polytope.box([-10, -10, -5, -5], [10, 10, 5, 5])
    >>> rest_point(P, {0: 3.0, 1: -2.0}).tolist()
    [3.0, -2.0, 0.0, 0.0]
    >>> Q = Polytope.box([-10, -10, 1, -5], [10, 10, 5, 5])  # vx must be in (1, 5)
    >>> [round(v, 6) + 0.0 for v in rest_point(Q, {0: 3.0, 1: -2.0}).tolist()]
    [3.0, -2.0, 2.0, 0.0]
    """
    n = P.n
    r = np.zeros(n) if rest is None else np.asarray(rest, float).copy()
    x = r.copy()
    for i, v in fixed.items():
        x[i] = v
    if P.contains(x):
        return x
    free = [i for i in range(n) if i not in fixed]
    if not free:
        return x
    nrm = P.row_norms
    base = P.A[:, list(fixed)] @ np.array([fixed[i] for i in fixed]) if fixed else np.zeros(P.k)
    Af = P.A[:, free]
    # 1) the largest margin m* with the fixed states fixed
    A1 = np.block([[Af, nrm[:, None]], [-Af, nrm[:, None]]])
    b1 = np.r_[P.upper - base, -(P.lower - base)]
    res = linprog(np.r_[np.zeros(len(free)), -1.0], A_ub=A1, b_ub=b1,
                  bounds=[(None, None)] * len(free) + [(None, None)], method="highs")
    if res.status != 0 or res.x[-1] <= 0:
        return x  # the fixed part leaves no interior: the caller's checks report it
    m = 0.5 * float(res.x[-1])
    # 2) L1-closest to rest with margin m: variables (x_free, t), t >= |x_free - r_free|
    k = len(free)
    I = np.eye(k)
    A2 = np.block([[Af, np.zeros((P.k, k))], [-Af, np.zeros((P.k, k))], [I, -I], [-I, -I]])
    b2 = np.r_[P.upper - base - m * nrm, -(P.lower - base) - m * nrm, r[free], -r[free]]
    res2 = linprog(np.r_[np.zeros(k), np.ones(k)], A_ub=A2, b_ub=b2,
                   bounds=[(None, None)] * (2 * k), method="highs")
    if res2.status == 0:
        x[free] = res2.x[:k]
    else:  # pragma: no cover - step 1 found a feasible point
        x[free] = res.x[:k]
    return x


# ---------------------------------------------------------------------------- the planner

def plan_on_workspace(mission, ws, *, start=None, x0=None, t0: float = 0.0,
                      letter: frozenset | None = None, stage_cost: float = 1e-2,
                      names: frozenset = frozenset()):
    """The plan of a mission on its workspace (see the module docstring); a :class:`Plan`."""
    from .planner import Plan, Stage, _Stepper, _live_states

    spec = mission.specification
    sim = mission.simulation
    n = mission.initial_state.size
    warnings: list[str] = []
    pos = list(ws.states)
    names = frozenset(names)

    C = (spec.cosafe_automaton if getattr(spec, "cosafe_automaton", None) is not None
         else translate(spec.cosafe, prefixes="good"))
    S = translate(spec.safe, prefixes="bad") if spec.safe is not None else None
    stepC = _Stepper(C)
    stepS = _Stepper(S) if S is not None else None
    bad = frozenset(S.accepting) if S is not None else frozenset()
    accepting = frozenset(C.accepting)

    # -- letters from geometry -----------------------------------------------------------
    rest = np.zeros(n)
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
    groups = [frozenset(g) for g in (spec.exclusive or ())]

    def allowed(a: frozenset) -> bool:
        return all(len(a & g) <= 1 for g in groups) and all(holds(f, a) for f in spec.constraints)

    ok_cell = [allowed(a) for a in cell_letter]
    all_letters = set(a for a, ok in zip(cell_letter, ok_cell) if ok)
    for cid, lst in track_at.items():
        for nm, _ in lst:
            all_letters.add(cell_letter[cid] | {nm})
    all_letters = {a for a in all_letters if allowed(a)}
    letters = tuple(sorted(all_letters, key=letter_key))
    live = _live_states(C, stepC, letters)

    # -- start ----------------------------------------------------------------------------
    x_start = np.array(mission.initial_state if x0 is None else x0, dtype=float).reshape(-1)
    p0 = x_start[pos]
    c0 = ws.locate(p0, margin=1e-9)
    if c0 is None:
        c0 = ws.locate(p0, margin=-1e-9)  # on a cell boundary (a replan): the deepest cell
    if c0 is None:
        raise MissionError(f"the position {p0.tolist()} is in no free cell of the workspace "
                           "(inside an obstacle or its clearance, or out of bounds)",
                           path=mission.path)
    if start is None:
        q0, s0 = C.initial, (S.initial if S is not None else None)
        first = mission.letter(t0, x_start) & names
        q0 = stepC(q0, first)
        if stepS is not None:
            s0 = stepS(s0, first)
    else:
        q0, s0 = start
        if S is None:
            s0 = None
        first = (frozenset(letter) if letter is not None else mission.letter(t0, x_start)) & names
    if s0 in bad:
        raise MissionError(f"the state {x_start.tolist()} already violates the safe formula "
                           f"{spec.safe_text} (letter {format_letter(first)})",
                           **_where(mission, "initial_state"))
    if q0 not in live:
        raise NoAcceptingPathError(
            f"no accepting path: the co-safe formula {spec.cosafe_text} cannot be satisfied from "
            f"state {q0!r} with the letters the workspace's cells produce: "
            + ", ".join(format_letter(a) for a in letters[:32]), allowed_letters=letters)

    def step(q, s, a):
        q2 = stepC(q, a)
        if q2 not in live:
            return None
        s2 = stepS(s, a) if stepS is not None else None
        if s2 in bad:
            return None
        return q2, s2

    G = ws.graph
    centres = [c.centre for c in ws.cells]
    # thin cells are hard for the barrier (little room to brake): entering one costs extra
    xmin, xmax, ymin, ymax = ws.bounds
    r0 = THIN_SCALE * float(np.hypot(xmax - xmin, ymax - ymin))
    thin = [THIN_COST * r0 * max(0.0, r0 / max(c.radius, 1e-12) - 1.0) for c in ws.cells]
    track_point = {nm: (float(pt[pos][0]), float(pt[pos][1])) for lst in track_at.values()
                   for nm, pt in lst}

    def point_of(node) -> np.ndarray:
        q, s, c, at, cur = node
        if c == -1:
            return p0
        return np.asarray(track_point[at]) if at is not None else centres[c]

    # node: (q, s, cell, at, current letter); the inner loop works on precomputed floats
    nbrs: list[list] = []
    for c in range(len(ws.cells)):
        row = []
        for c2 in sorted(G.adj[c]):
            if not ok_cell[c2]:
                continue
            mx, my = G.edges[c, c2]["midpoint"]
            wc = (math.hypot(centres[c][0] - mx, centres[c][1] - my)
                  + math.hypot(mx - centres[c2][0], my - centres[c2][1]) + thin[c2])
            row.append((c2, mx, my, wc, cell_letter[c2], float(centres[c2][0]),
                        float(centres[c2][1]), thin[c2]))
        nbrs.append(row)
    step_cache: dict = {}

    def step_c(q, s, a):
        key = (q, s, a)
        try:
            return step_cache[key]
        except KeyError:
            r = step_cache[key] = step(q, s, a)
            return r

    t_search = time.perf_counter()
    start_node = (q0, s0, c0, None, first)
    dist = {start_node: 0.0}
    prev: dict = {}
    # A*: h = min over the letters b that change the co-safe state q of (distance from the
    # node's point to the cells of b) + g*(step(q, b), b), where g* is the exact cost to
    # acceptance of the relaxed problem on (state, letter) pairs in which moving from letter a
    # to letter b costs the distance between their cells (:func:`_letter_costs`); consistent,
    # since every move costs at least the straight distance and a move that changes the state
    # ends in a cell of such a letter
    by_letter: dict = {}
    for cid, a in enumerate(cell_letter):
        if ok_cell[cid]:
            by_letter.setdefault(a, []).append(ws.cells[cid].polygon)
    target_geom = {a: unary_union(polys) for a, polys in by_letter.items()}
    for cid, lst in track_at.items():
        for nm, _pt in lst:
            a = cell_letter[cid] | {nm}
            if allowed(a):
                target_geom[a] = shapely.points(np.asarray(track_point[nm]))
    geom_letters = list(target_geom)
    centre_pts = shapely.points(np.asarray(centres))
    dist_to = {a: shapely.distance(centre_pts, g) for a, g in target_geom.items()}
    progress_cache: dict = {}
    h_point_cache: dict = {}
    g_star = _letter_costs(geom_letters, target_geom, live, accepting, stepC)

    def h_of(q, c, point_key) -> float:
        H = progress_cache.get(q)
        if H is None:
            prog = [(a, g_star.get((stepC(q, a), a), math.inf)) for a in geom_letters
                    if stepC(q, a) != q and stepC(q, a) in live]
            if q in accepting or not prog:
                H = progress_cache[q] = ([0.0] * len(centres), prog)
            else:
                H = progress_cache[q] = (np.min(np.vstack([dist_to[a] + g for a, g in prog]),
                                                axis=0).tolist(), prog)
        if point_key is None:
            return float(H[0][c])
        prog = H[1]
        if q in accepting or not prog:
            return 0.0
        key = (q, point_key)
        if key not in h_point_cache:
            P = shapely.points(np.asarray(point_key))
            h_point_cache[key] = float(min(shapely.distance(P, target_geom[a]) + g
                                           for a, g in prog))
        return h_point_cache[key]

    heap = [(h_of(q0, c0, (float(p0[0]), float(p0[1]))), 0.0, 0, 0, start_node)]
    counter = 1
    done = set()
    goal = None
    hold_cache: dict = {}
    while heap:
        _f, d, hops, _, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        q, s, c, at, cur = u
        hk = (q, s, cur)
        if hk not in hold_cache:
            hold_cache[hk] = q in accepting and stepC(q, cur) in accepting and (
                stepS is None or stepS(s, cur) == s)
        if hold_cache[hk]:
            goal = u
            break
        exact = u is start_node or at is not None
        if exact:
            hx, hy = (float(p0[0]), float(p0[1])) if at is None else track_point[at]
        succ: list[tuple[tuple, float, tuple]] = []
        # leaving a tracking point first reads the cell's letter
        base = (q, s)
        here_letter = cur
        if at is not None:
            here_letter = cell_letter[c]
            if cur != here_letter:
                base = step_c(q, s, here_letter)
        if base is not None:
            bq, bs = base
            for c2, mx, my, wc, a, cx, cy, th in nbrs[c]:
                r = base if a == here_letter else step_c(bq, bs, a)
                if r is None:
                    continue
                w = (math.hypot(hx - mx, hy - my) + math.hypot(mx - cx, my - cy) + th) if exact else wc
                succ.append(((r[0], r[1], c2, None, a), w, ("move", c2)))
            for nm, _pt in track_at.get(c, ()):
                if nm == at:
                    continue
                a = cell_letter[c] | {nm}
                if not allowed(a):
                    continue
                r = step_c(bq, bs, a)
                if r is None or (r == (q, s) and at is None):
                    continue
                tx, ty = track_point[nm]
                ox, oy = (hx, hy) if exact else (float(centres[c][0]), float(centres[c][1]))
                w = math.hypot(ox - tx, oy - ty) + stage_cost
                succ.append(((r[0], r[1], c, nm, a), w, ("track", nm)))
        for v, w, how in succ:
            if v in done:
                continue
            nd = d + w
            if nd < dist.get(v, math.inf) - 1e-12:
                dist[v] = nd
                prev[v] = (u, how)
                hv = h_of(v[0], v[2], track_point[v[3]] if v[3] is not None else None)
                heapq.heappush(heap, (nd + hv, nd, hops + 1, counter, v))
                counter += 1
    if goal is None:
        raise NoAcceptingPathError(
            f"no accepting path: the co-safe formula {spec.cosafe_text} cannot be satisfied on "
            f"the workspace from state {q0!r} (cell {c0}): the cells that would be needed are "
            "blocked by obstacles or by the safe formula; letters of the cells: "
            + ", ".join(format_letter(a) for a in letters[:32]), allowed_letters=letters)
    explored = len(done)
    t_search = time.perf_counter() - t_search

    # -- the path of steps --------------------------------------------------------------------
    chain_nodes = [goal]
    hows = []
    while chain_nodes[-1] in prev:
        u, how = prev[chain_nodes[-1]]
        hows.append(how)
        chain_nodes.append(u)
    chain_nodes.reverse()
    hows.reverse()
    # steps: (kind, cell, track name or None, node after)
    steps = [("enter", c0, None, start_node)]
    for node, how in zip(chain_nodes[1:], hows):
        steps.append((how[0], node[2], how[1] if how[0] == "track" else None, node))
    cell_path = [st[1] for st in steps if st[0] != "track"]

    # -- stages: convex corridors along the shortest path through the cells -----------------
    kept = {k for k in kept_true(spec.safe) if k in mission.predicates
            and mission.predicates[k].kind == "inside"}
    other_rows = _other_rows(mission, ws, kept)
    speed = _speed_states(mission, pos, x_start)
    by_corridor = None
    if _CORRIDORS and len(steps) > 1:
        try:
            by_corridor = _corridor_stages(mission, ws, steps, cell_letter, ok_cell, stepC, stepS,
                                        p0, x_start, q0, s0, first, other_rows, speed, C,
                                        track_point)
        except NoCorridor:
            by_corridor = None  # the chain of cells below always exists
    stages: list = []
    if by_corridor is not None:
        stages, path, cur = by_corridor
    else:
        # -- the chain of convex sets ------------------------------------------------------------
        cells = ws.cells
        sets: list[dict] = []  # {"poly", "steps": set of step indices, "events": [step idx]}
        for i, (kind, c, nm, node) in enumerate(steps):
            if kind == "track":
                sets[-1]["events"].append(i)
                sets[-1]["steps"].add(i)
                continue
            if kind == "move":
                j = max(sets[-1]["steps"])
                prev_cell = steps[j][1]
                seg = G.edges[prev_cell, c]["segment"]
                sets.append({"poly": portal(cells[prev_cell], cells[c], seg), "steps": {j, i},
                             "events": []})
            sets.append({"poly": cells[c].polygon, "steps": {i}, "events": []})
        sets = _simplify(sets, steps, cells, cell_letter, p0)
        if not sets[0]["poly"].buffer(-1e-9).contains(Point(*p0)):
            # the start lies on a cell boundary (a replan from where the run is): begin with the
            # portal to the neighbour that holds it strictly
            for c1 in sorted(G.adj[c0]):
                por = portal(cells[c0], cells[c1], G.edges[c0, c1]["segment"])
                if cell_letter[c1] == cell_letter[c0] and por.buffer(-1e-9).contains(Point(*p0)):
                    sets.insert(0, {"poly": por, "steps": {0}, "events": []})
                    break

        # -- stages --------------------------------------------------------------------------------
        stages = []
        q, s = q0, s0
        cur = first
        at = None
        path = [(q0, s0)]
        x_prev = None

        def walk(upto: int, from_step: int):
            """Read the letters of the move steps (from_step, upto]; return the states."""
            nonlocal q, s, cur, at
            if at is not None:  # leaving the tracking point
                a = cell_letter[steps[from_step][1]]
                if a != cur:
                    q, s = stepC(q, a), (stepS(s, a) if stepS is not None else None)
                    cur = a
                at = None
            for i in range(from_step + 1, upto + 1):
                kind, c, nm, node = steps[i]
                if kind == "track":
                    continue
                a = cell_letter[c]
                if a != cur:
                    q, s = stepC(q, a), (stepS(s, a) if stepS is not None else None)
                    cur = a

        def _peek(upto: int, from_step: int):
            """The states walk(upto, from_step) would reach, without moving."""
            nonlocal q, s, cur, at
            saved = (q, s, cur, at)
            walk(max(upto, from_step), from_step)
            out = (q, s)
            q, s, cur, at = saved
            return out

        done_step = 0
        for k, st in enumerate(sets):
            S_k = st["poly"]
            for ev in st["events"]:
                walk(ev - 1 if ev - 1 >= done_step else done_step, done_step)
                done_step = max(done_step, ev - 1)
                kind, c, nm, node = steps[ev]
                src = (q, s)
                a = cell_letter[c] | {nm}
                q, s = stepC(q, a), (stepS(s, a) if stepS is not None else None)
                cur, at = a, nm
                done_step = ev
                p = mission.predicates[nm]
                safe = _safe_set(S_k, pos, n, other_rows, mission)
                stages.append(Stage(
                    index=len(stages) + 1, source=src[0], target=q, safe_source=src[1], safe_target=s,
                    letter=a, goal=nm, trajectory=p.trajectory,
                    reference=mission.trajectories[p.trajectory], safe_set=safe,
                    inside=tuple(sorted(a - {nm})), avoid=tuple(sorted(ws.implicit)),
                    stay_guard=_guard(C, src[0], src[0]), guard=_guard(C, src[0], q),
                    weight=float(np.hypot(*(point_of(node) - (x_prev if x_prev is not None else p0)))),
                    steps=(a,), cells=tuple(sorted(cells_in(S_k, ws))),
                    position_states=tuple(pos)))
                x_prev = np.asarray(track_point[nm])
                path.append((q, s))
            last = k == len(sets) - 1
            if last:
                if st["events"] and not _needs_final(steps, st):
                    break
                target_poly = S_k
                cell_target = steps[max(i for i in st["steps"] if steps[i][0] != "track")][1]
                wstep = max(i for i in st["steps"] if steps[i][0] != "track")
            else:
                nxt = sets[k + 1]
                common = [i for i in st["steps"] & nxt["steps"] if steps[i][0] != "track"]
                wstep = max(common) if common else max(i for i in st["steps"] if steps[i][0] != "track")
                cell_target = steps[wstep][1]
                target_poly = S_k.intersection(nxt["poly"])
            region = target_poly.intersection(cells[cell_target].polygon)
            wp, rho = inscribed_disc(region)
            if rho <= 0:
                wp, rho = cells[cell_target].centre, cells[cell_target].radius
            here = x_prev if x_prev is not None else p0
            at_rest = x_prev is not None or not speed or \
                float(np.linalg.norm(x_start[list(speed)])) <= ARRIVAL_FRACTION * rho
            if (not last and not st["events"] and at_rest
                    and np.hypot(*(here - wp)) <= ARRIVAL_FRACTION * rho
                    and (q, s) == _peek(wstep, done_step)):
                continue  # the previous waypoint (or the start) already completes this move
            src = (q, s)
            src_letter = cur
            walk(max(wstep, done_step), done_step)
            done_step = max(wstep, done_step)
            safe = _safe_set(S_k, pos, n, other_rows, mission)
            z = rest_point(safe, {pos[0]: float(wp[0]), pos[1]: float(wp[1])})
            newly = sorted(cur - src_letter)
            goal_name = newly[0] if (newly and q != src[0]) else None
            label = " & ".join(newly) if newly else f"cell {cell_target}"
            ref = Reference.constant(z, name=f"waypoint in {label}")
            stages.append(Stage(
                index=len(stages) + 1, source=src[0], target=q, safe_source=src[1], safe_target=s,
                letter=cur, goal=goal_name, trajectory=None, reference=ref, safe_set=safe,
                inside=tuple(sorted(nm for nm in cur if mission.predicates[nm].kind == "inside")),
                avoid=tuple(sorted(ws.implicit)), stay_guard=_guard(C, src[0], src[0]),
                guard=_guard(C, src[0], q),
                weight=float(np.hypot(*(wp - (x_prev if x_prev is not None else p0)))),
                steps=(cur,), waypoint=np.asarray(wp, float),
                arrival_radius=None if last else ARRIVAL_FRACTION * rho,
                cells=tuple(sorted(cells_in(S_k, ws))), position_states=tuple(pos),
                speed_states=speed))
            x_prev = np.asarray(wp, float)
            if (q, s) != path[-1]:
                path.append((q, s))

        stages = _subdivide(stages, x_start, pos, cell_letter)
    # the run is over once the co-safe automaton accepts: later stages would never run
    for i, st in enumerate(stages):
        if st.target in accepting:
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
                           **_where(mission, "initial_state"))
    qf, sf = path[-1]
    hold = cur
    plan = Plan(mission=mission, cosafe=C, safe=S, stages=tuple(stages), path=tuple(path),
                cost=float(dist[goal]), allowed_letters=letters, hold_letter=hold,
                warnings=tuple(warnings), start=(q0, s0), x0=x_start, t0=float(t0),
                workspace=ws, cell_path=tuple(cell_path),
                search={"explored": explored, "seconds": round(t_search, 6), "cells": len(ws.cells),
                        "adjacencies": ws.graph.number_of_edges()})
    return plan


def _corridor_stages(mission, ws, steps, cell_letter, ok_cell, stepC, stepS, p0, x_start,
                     q0, s0, first, other_rows, speed, C, track_point=None):
    """Stages along the shortest path through the searched cells, each with a convex corridor
    (see the module docstring): returns ``(stages, path, hold letter)``.

    A tracking event (a constant reference, ``track_point``: name -> position) is an anchor
    like a region goal: the corridor ends at the tracking point, inside the space that keeps
    the automata in their states on the way, and its stage tracks the mission's reference (the
    cell around the point is a square of side ``1.2 eps``: as a safe set it held the point
    ``0.6 eps`` from four faces, and the portal into it was a strip as thin)."""
    track_point = track_point or {}

    from .planner import Stage

    G = ws.graph
    cells = ws.cells
    pos = list(ws.states)
    n = mission.initial_state.size
    sim = mission.simulation
    B = ws.box

    def step2(qs, a):
        return (stepC(qs[0], a), stepS(qs[1], a) if stepS is not None else None)

    loops: dict = {}

    by_letter: dict = {}
    for c in cells:
        if ok_cell[c.index]:
            by_letter.setdefault(cell_letter[c.index], []).append(c.polygon)
    letter_space: dict = {}

    def allowed(src, dst) -> Any:
        key = (src, dst)
        if key not in loops:
            keep = []
            for a, polys in by_letter.items():
                at_src = step2(src, a) == src
                at_dst = step2(dst, a) == dst
                if (at_src and at_dst) or (src != dst and step2(src, a) == dst and at_dst):
                    if a not in letter_space:
                        letter_space[a] = unary_union(polys)
                    keep.append(letter_space[a])
            U = unary_union(keep) if keep else B.difference(B)
            eps = 1e-7 * max(1.0, float(np.hypot(B.bounds[2] - B.bounds[0], B.bounds[3] - B.bounds[1])))
            loops[key] = U.buffer(eps, join_style="mitre").buffer(-eps, join_style="mitre")
        return loops[key]

    eroded: dict = {}
    whole: dict = {}

    def whole_space(src, dst):
        """Where the robot may be on the way from ``src`` to ``dst``: the cells whose letter
        keeps ``src``, or takes it to ``dst``, or keeps both."""
        key = (src, dst)
        if key not in whole:
            whole[key] = unary_union([allowed(src, src), allowed(src, dst)])
        return whole[key]

    def chain_space(src, dst):
        """The space of a chain of cells from ``src`` to ``dst``, eroded by CORNER_MARGIN,
        half of it, a quarter (for the portals' clipping)."""
        key = (src, dst)
        if key not in eroded:
            U = whole_space(src, dst)
            eroded[key] = [U.buffer(-CORNER_MARGIN * f, join_style="mitre") for f in (1.0, 0.5, 0.25)]
        return eroded[key]

    # anchors: the steps after which the automata change state, and the last step
    anchors = []
    prev = (q0, s0)
    for i in range(1, len(steps)):
        node = steps[i][3]
        if (node[0], node[1]) != prev:
            anchors.append(i)
            prev = (node[0], node[1])
    if not anchors or anchors[-1] != len(steps) - 1:
        anchors.append(len(steps) - 1)

    pieces = []  # (a, b, src (q, s), dst (q, s), anchor step or None)
    here = np.asarray(p0, float)
    qs = (q0, s0)
    i0 = 0
    for i1 in anchors:
        chain = [steps[i][1] for i in range(i0, i1 + 1)]
        chain = [c for j, c in enumerate(chain) if j == 0 or c != chain[j - 1]]  # a track step
        is_track = steps[i1][0] == "track"                                       # stays in its cell
        portals = []
        node = steps[i1][3]
        dst = (node[0], node[1])
        for ca, cb in zip(chain, chain[1:]):
            e0, e1 = clip_portal(G.edges[ca, cb]["segment"], chain_space(qs, dst))
            mid = 0.5 * (e0 + e1)
            d = mid - cells[ca].centre
            left_first = d[0] * (e0[1] - mid[1]) - d[1] * (e0[0] - mid[0]) > 0
            portals.append((e0, e1) if left_first else (e1, e0))
        last = cells[chain[-1]]
        depth = min(0.7 * last.radius, 0.5 * MAX_HOP)
        inner = last.polygon.buffer(-depth)
        entry = 0.5 * (portals[-1][0] + portals[-1][1]) if portals else here
        goal_pt = last.centre if inner.is_empty else np.array(
            nearest_points(inner, Point(*entry))[0].coords[0])
        if is_track:
            goal_pt = np.asarray(track_point[steps[i1][2]], float)
        space = whole_space(qs, dst)
        pts = clear_path(here, goal_pt, space, [CORNER_MARGIN * f for f in (1, 0.5, 0.25, 0.125)])
        if pts is None:  # a passage narrower than the margin: the shortest path in the cells
            pts = [p for p, _ in funnel(here, goal_pt, portals)]
        hops = []
        for u_, v_ in zip(pts, pts[1:]):
            k = max(1, int(np.ceil(float(np.hypot(*(v_ - u_))) / MAX_HOP - 1e-9)))
            hops += [u_ + (v_ - u_) * (j / k) for j in range(1, k + 1)]
        hops = [h for h in hops[:-1] if not last.polygon.buffer(1e-9).covers(Point(*h))] + hops[-1:]
        a = here
        for j, h in enumerate(hops):
            final = j == len(hops) - 1
            pieces.append((a, h, qs, dst if final else qs, i1 if final else None))
            a = h
        here, qs, i0 = np.asarray(goal_pt, float), dst, i1

    reach = MAX_HOP
    # the way to a tracking point: the space that keeps the source states (the tracking
    # letter is read only at the point itself)
    corr = [corridor(a, b, allowed(src, src if ai is not None and steps[ai][0] == "track"
                                   else dst), reach) for a, b, src, dst, ai in pieces]
    if not corr[0].buffer(-1e-9).contains(Point(*p0)):
        raise NoCorridor("the start is on the boundary of the first corridor")
    stages: list = []
    path = [(q0, s0)]
    letter_before = cell_letter[steps[0][1]]
    x_prev = np.asarray(p0, float)
    for k, (a, b, src, dst, ai) in enumerate(pieces):
        S_k = corr[k]
        last = k == len(pieces) - 1
        if ai is not None and steps[ai][0] == "track":
            nm = steps[ai][2]
            p = mission.predicates[nm]
            let = cell_letter[steps[ai][1]] | {nm}
            if not S_k.buffer(-1e-9).contains(Point(*track_point[nm])):
                raise NoCorridor("the tracking point is on the boundary of its corridor")
            safe = _safe_set(S_k, pos, n, other_rows, mission)
            stages.append(Stage(
                index=len(stages) + 1, source=src[0], target=dst[0], safe_source=src[1],
                safe_target=dst[1], letter=let, goal=nm, trajectory=p.trajectory,
                reference=mission.trajectories[p.trajectory], safe_set=safe,
                inside=tuple(sorted(nm2 for nm2 in let if mission.predicates[nm2].kind == "inside")),
                avoid=tuple(sorted(ws.implicit)), stay_guard=_guard(C, src[0], src[0]),
                guard=_guard(C, src[0], dst[0]),
                weight=float(np.hypot(*(np.asarray(track_point[nm]) - x_prev))),
                steps=(let,), cells=tuple(sorted(cells_in(S_k, ws))),
                position_states=tuple(pos)))
            letter_before = let
            if dst != path[-1]:
                path.append(dst)
            x_prev = np.asarray(track_point[nm], float)
            continue
        if last:
            wp, arrival = np.asarray(b, float), None
        else:
            I = S_k.intersection(corr[k + 1])
            if ai is not None:
                I = I.intersection(cells[steps[ai][1]].polygon)
            d0 = float(I.exterior.distance(Point(*b))) if I.covers(Point(*b)) else 0.0
            h = 0.5 * MAX_HOP
            J = I.intersection(box(b[0] - h, b[1] - h, b[0] + h, b[1] + h))
            wp, rho = inscribed_disc(J)
            if rho <= 1e-9:
                raise NoCorridor("consecutive corridors do not overlap")
            arrival = ARRIVAL_FRACTION * rho
        safe = _safe_set(S_k, pos, n, other_rows, mission)
        z = rest_point(safe, {pos[0]: float(wp[0]), pos[1]: float(wp[1])})
        if ai is not None:
            let = cell_letter[steps[ai][1]]
            newly = sorted(let - letter_before)
        else:
            cid = ws.locate(wp)
            let = cell_letter[cid] if cid is not None else letter_before
            newly = []
        goal_name = newly[0] if (newly and dst[0] != src[0]) else None
        label = " & ".join(newly) if newly else f"corridor {k + 1}"
        stages.append(Stage(
            index=len(stages) + 1, source=src[0], target=dst[0], safe_source=src[1],
            safe_target=dst[1], letter=let, goal=goal_name, trajectory=None,
            reference=Reference.constant(z, name=f"waypoint in {label}"), safe_set=safe,
            inside=tuple(sorted(nm for nm in let if mission.predicates[nm].kind == "inside")),
            avoid=tuple(sorted(ws.implicit)), stay_guard=_guard(C, src[0], src[0]),
            guard=_guard(C, src[0], dst[0]), weight=float(np.hypot(*(wp - x_prev))),
            steps=(let,), waypoint=np.asarray(wp, float), arrival_radius=arrival,
            cells=tuple(sorted(cells_in(S_k, ws))), position_states=tuple(pos),
            speed_states=speed))
        if ai is not None:
            letter_before = let
            if dst != path[-1]:
                path.append(dst)
        x_prev = np.asarray(wp, float)
    return stages, path, letter_before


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


def _subdivide(stages: list, x_start, pos, cell_letter) -> list:
    """Long moves inside one letter become hops of at most :data:`MAX_HOP`: intermediate
    waypoints on the straight segment (inside the convex safe set), so that the controller
    approaches each waypoint slowly instead of overshooting a far one into a face."""
    out = []
    here = np.asarray(x_start, float)[pos]
    for st in stages:
        wp = st.waypoint
        if wp is None:
            out.append(st)
            continue
        length = float(np.hypot(*(wp - here)))
        one_letter = st.source == st.target and st.safe_source == st.safe_target and \
            len({cell_letter[c] for c in st.cells}) == 1
        k = int(np.ceil(length / MAX_HOP)) if one_letter else 1
        if k > 1 and st.arrival_radius is not None:
            z = np.asarray(st.reference.z0, float)
            for j in range(1, k):
                p = here + (wp - here) * (j / k)
                zj = z.copy()
                zj[pos] = p
                if not st.safe_set.contains(zj):
                    continue
                out.append(dataclasses.replace(
                    st, reference=Reference.constant(zj, name=f"hop {j}/{k} to {st.reference.name}"),
                    waypoint=p, weight=length / k))
            out.append(dataclasses.replace(st, weight=length / k))
        else:
            out.append(st)
        here = np.asarray(wp, float)
    return out


def _speed_states(mission, pos, x) -> tuple[int, ...]:
    """States (not positions) that the drift of a position state depends on (velocities)."""
    try:
        A, _ = mission.system.linearize(np.asarray(x, float))
    except Exception:  # noqa: BLE001 - a plant without Jacobians: no speed condition
        return ()
    A = np.asarray(A)
    return tuple(j for j in range(A.shape[1]) if j not in pos and np.any(A[pos, j] != 0))


def _needs_final(steps, st) -> bool:
    """A final set that ends on a tracking event needs no extra waypoint stage, unless moves
    follow the event."""
    return max(st["steps"]) > max(st["events"])


def _guard(C, a, b):
    try:
        return C.guard(a, b)
    except Exception:  # noqa: BLE001 - an automaton without that edge
        return FALSE


def _where(mission, key: str) -> dict:
    line, col = mission.where(key)
    return {"path": mission.path, "key": key, "line": line, "column": col}


def _simplify(sets: list[dict], steps, cells, cell_letter, p0) -> list[dict]:
    """Drop sets contained in a neighbour (keeping events) and merge runs of one letter."""

    def contains(a, b) -> bool:
        return a.buffer(1e-9 * max(1.0, a.length)).covers(b)

    changed = True
    while changed and len(sets) > 1:
        changed = False
        for k in range(len(sets)):
            st = sets[k]
            if st["events"]:
                continue
            for j in (k - 1, k + 1):
                one_letter = len({cell_letter[steps[i][1]]
                                  for i in st["steps"] | sets[j]["steps"]}) == 1 if 0 <= j < len(sets) else False
                if one_letter and contains(sets[j]["poly"], st["poly"]):
                    if k == 0 and not sets[j]["poly"].buffer(-1e-9).contains(Point(p0)):
                        continue
                    sets[j]["steps"] |= st["steps"]
                    del sets[k]
                    changed = True
                    break
            if changed:
                break
    # merge consecutive sets into their hull when it stays in the path's cells of one letter
    path_cells: dict[frozenset, set[int]] = {}
    for kind, c, nm, node in steps:
        if kind != "track":
            path_cells.setdefault(cell_letter[c], set()).add(c)
    out = [sets[0]]
    for st in sets[1:]:
        a = out[-1]
        if a["events"] or st["events"]:
            out.append(st)
            continue
        letters_ = {cell_letter[steps[i][1]] for i in a["steps"] | st["steps"]}
        if len(letters_) == 1:
            hull = unary_union([a["poly"], st["poly"]]).convex_hull
            lab = next(iter(letters_))
            U = unary_union([cells[c].polygon for c in path_cells[lab]])
            if hull.difference(U).area <= 1e-9 * hull.area:
                out[-1] = {"poly": hull, "steps": a["steps"] | st["steps"], "events": []}
                continue
        out.append(st)
    return out


def _other_rows(mission, ws, kept: set[str]):
    """(A, lower, upper, names) of the rows over non-position states that the stages keep: the
    rows of the regions of the inside predicates under ``G`` that do not touch the position
    states (e.g. an arena's velocity bounds)."""
    rows, lo, hi, labels = [], [], [], []
    pos = list(ws.states)
    for nm in sorted(kept):
        region = mission.regions[mission.predicates[nm].region]
        if isinstance(region, PolygonRegion):
            continue
        A = np.asarray(region.A)
        for i in range(A.shape[0]):
            if np.any(A[i, pos] != 0):
                continue
            rows.append(A[i])
            lo.append(region.lower[i])
            hi.append(region.upper[i])
            labels.append(region.names[i])
    return rows, lo, hi, labels


def _safe_set(poly, pos, n, other_rows, mission):
    """The stage's Polytope of a convex polygon (:func:`ltlplan.workspace.geometry.polygon_polytope`)
    with the mission's ``simulation.free_state_bound``."""
    return polygon_polytope(poly, pos, n, other_rows,
                            free_state_bound=mission.simulation.free_state_bound,
                            state_names=mission.state_names)
