"""Stages on a workspace: the searched path of cells cut into stages, each a convex safe set.

Two constructions (see :mod:`ltlplan.planning.geometric` for the search and the reasons):

* :func:`corridor_stages` (the default): between the *anchors* (the steps where the automata
  change state) the shortest path that keeps a margin off the boundary of the space the
  automata allow, cut into hops of at most :data:`MAX_HOP`, each hop a stage whose safe set is
  the rectangle aligned with it (:func:`ltlplan.workspace.geometry.corridor`);
* :func:`chain_stages` (when a corridor does not apply): the chain of cells and portals
  ``c0, P(c0, c1), c1, ...``, simplified, each set a stage with a waypoint.

Both read a :class:`StageContext` (what the search found) and return ``(stages, path, letter)``:
the stages, the product states along them, and the letter the run is in at the end.

Examples
--------
>>> MAX_HOP, ARRIVAL_FRACTION, CORNER_MARGIN
(2.0, 0.6, 0.75)
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from shapely.geometry import Point, box
from shapely.ops import nearest_points, unary_union

from ..systems import Reference
from ..workspace.geometry import (NoCorridor, cells_in, clear_path, clip_portal, corridor, funnel,
                                  inscribed_disc, polygon_polytope, portal)
from ..workspace.model import PolygonRegion
from .model import Stage
from .product import Product, guard, inside_of
from .references import rest_point

__all__ = ["StageContext", "corridor_stages", "chain_stages", "other_rows", "speed_states",
           "ARRIVAL_FRACTION", "MAX_HOP", "CORNER_MARGIN", "NoCorridor"]

#: a stage is complete within this fraction of the inradius of the waypoint's set
ARRIVAL_FRACTION = 0.6
#: longest straight move of one stage inside one letter (longer ones get intermediate waypoints)
MAX_HOP = 2.0
#: portals are shrunk by this much at each end (at most 0.45 of their length), so that the
#: shortest path keeps off the obstacles' corners
CORNER_MARGIN = 0.75


@dataclass
class StageContext:
    """What the stage constructions read: the mission, its workspace, the product, the cells'
    letters (``cell_letter``, whether each may be entered ``ok_cell``, the constant tracking
    points ``track_point``: name -> position), the start (``p0`` its position, ``x_start``
    the state), the rows the stages keep over other states (:func:`other_rows`) and the speed
    states (:func:`speed_states`)."""

    mission: Any
    ws: Any
    P: Product
    cell_letter: list
    ok_cell: list
    track_point: dict
    p0: np.ndarray
    x_start: np.ndarray
    other_rows: tuple
    speed: tuple

    @property
    def pos(self) -> list[int]:
        return list(self.ws.states)

    @property
    def n(self) -> int:
        return int(self.mission.initial_state.size)

    def safe_set(self, poly):
        """The stage's Polytope of a convex polygon, with ``simulation.free_state_bound``."""
        return polygon_polytope(poly, self.pos, self.n, self.other_rows,
                                free_state_bound=self.mission.simulation.free_state_bound,
                                state_names=self.mission.state_names)

    def step2(self, qs, a):
        """Both automata stepped on ``a`` (no live/bad filter)."""
        return (self.P.stepC(qs[0], a), self.P.step_safe(qs[1], a))


# ---------------------------------------------------------------------------- corridors

class _Spaces:
    """The space the automata allow between two product states, cached: the union of the
    cells whose letter keeps them (or takes the first to the second)."""

    def __init__(self, ctx: StageContext) -> None:
        self.ctx = ctx
        self.by_letter: dict = {}
        for c in ctx.ws.cells:
            if ctx.ok_cell[c.index]:
                self.by_letter.setdefault(ctx.cell_letter[c.index], []).append(c.polygon)
        self._letter_space: dict = {}
        inflated = list(ctx.ws.inflated.values())
        self.blocked = unary_union(inflated) if inflated else None
        self._loops: dict = {}
        self._whole: dict = {}
        self._eroded: dict = {}

    def allowed(self, src, dst) -> Any:
        """The cells whose letter keeps ``src`` and ``dst`` (or takes ``src`` to ``dst`` and
        keeps it), their gaps closed."""
        key = (src, dst)
        if key not in self._loops:
            step2 = self.ctx.step2
            B = self.ctx.ws.box
            keep = []
            for a, polys in self.by_letter.items():
                at_src = step2(src, a) == src
                at_dst = step2(dst, a) == dst
                if (at_src and at_dst) or (src != dst and step2(src, a) == dst and at_dst):
                    if a not in self._letter_space:
                        self._letter_space[a] = unary_union(polys)
                    keep.append(self._letter_space[a])
            U = unary_union(keep) if keep else B.difference(B)
            eps = 1e-7 * max(1.0, float(np.hypot(B.bounds[2] - B.bounds[0], B.bounds[3] - B.bounds[1])))
            # the closing merges cells across rounding seams; it also fills any gap narrower
            # than 2 eps, and an obstacle that thin (a wall 2e-6 wide on a 20 m map) was filled
            # over and driven through: the inflated obstacles are cut out again
            closed = U.buffer(eps, join_style="mitre").buffer(-eps, join_style="mitre")
            self._loops[key] = closed.difference(self.blocked) if self.blocked is not None else closed
        return self._loops[key]

    def whole(self, src, dst):
        """Where the robot may be on the way from ``src`` to ``dst``: the cells whose letter
        keeps ``src``, or takes it to ``dst``, or keeps both."""
        key = (src, dst)
        if key not in self._whole:
            self._whole[key] = unary_union([self.allowed(src, src), self.allowed(src, dst)])
        return self._whole[key]

    def eroded(self, src, dst):
        """The space of a chain of cells from ``src`` to ``dst``, eroded by CORNER_MARGIN,
        half of it, a quarter (for the portals' clipping)."""
        key = (src, dst)
        if key not in self._eroded:
            U = self.whole(src, dst)
            self._eroded[key] = [U.buffer(-CORNER_MARGIN * f, join_style="mitre")
                                 for f in (1.0, 0.5, 0.25)]
        return self._eroded[key]


def _anchors(steps, q0, s0) -> list[int]:
    """The steps after which the automata change state, and the last step."""
    anchors = []
    prev = (q0, s0)
    for i in range(1, len(steps)):
        node = steps[i][3]
        if (node[0], node[1]) != prev:
            anchors.append(i)
            prev = (node[0], node[1])
    if not anchors or anchors[-1] != len(steps) - 1:
        anchors.append(len(steps) - 1)
    return anchors


def _pieces(ctx: StageContext, spaces: _Spaces, steps, q0, s0) -> list[tuple]:
    """The hops ``(a, b, src (q, s), dst (q, s), anchor step or None)`` of the way from anchor
    to anchor: a clearance-keeping shortest path (else the funnel through the cells' portals)
    to a point deep inside the anchor's cell (or its tracking point), cut at :data:`MAX_HOP`."""
    G, cells = ctx.ws.graph, ctx.ws.cells
    pieces = []
    here = np.asarray(ctx.p0, float)
    qs = (q0, s0)
    i0 = 0
    for i1 in _anchors(steps, q0, s0):
        chain = [steps[i][1] for i in range(i0, i1 + 1)]
        chain = [c for j, c in enumerate(chain) if j == 0 or c != chain[j - 1]]  # a track step
        is_track = steps[i1][0] == "track"                                       # stays in its cell
        portals = []
        node = steps[i1][3]
        dst = (node[0], node[1])
        for ca, cb in zip(chain, chain[1:]):
            e0, e1 = clip_portal(G.edges[ca, cb]["segment"], spaces.eroded(qs, dst))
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
            goal_pt = np.asarray(ctx.track_point[steps[i1][2]], float)
        space = spaces.whole(qs, dst)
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
    return pieces


def corridor_stages(ctx: StageContext, steps, q0, s0):
    """Stages along the shortest path through the searched cells, each with a convex corridor
    (see the module docstring): returns ``(stages, path, hold letter)``.

    A tracking event (a constant reference, ``ctx.track_point``: name -> position) is an anchor
    like a region goal: the corridor ends at the tracking point, inside the space that keeps
    the automata in their states on the way, and its stage tracks the mission's reference (the
    cell around the point is a square of side ``1.2 eps``: as a safe set it held the point
    ``0.6 eps`` from four faces, and the portal into it was a strip as thin).

    Raises
    ------
    NoCorridor
        When the start, a tracking point or a waypoint lies on a corridor's boundary.
    """
    spaces = _Spaces(ctx)
    pieces = _pieces(ctx, spaces, steps, q0, s0)
    # the way to a tracking point: the space that keeps the source states (the tracking
    # letter is read only at the point itself)
    corr = [corridor(a, b, spaces.allowed(src, src if ai is not None and steps[ai][0] == "track"
                                          else dst), MAX_HOP) for a, b, src, dst, ai in pieces]
    if not corr[0].buffer(-1e-9).contains(Point(*ctx.p0)):
        raise NoCorridor("the start is on the boundary of the first corridor")
    stages: list = []
    path = [(q0, s0)]
    letter_before = ctx.cell_letter[steps[0][1]]
    x_prev = np.asarray(ctx.p0, float)
    for k, (a, b, src, dst, ai) in enumerate(pieces):
        if ai is not None and steps[ai][0] == "track":
            st, x_prev = _track_stage(ctx, corr[k], steps[ai], src, dst, x_prev, len(stages) + 1)
        else:
            st, x_prev = _hop_stage(ctx, corr, k, b, steps[ai] if ai is not None else None, src,
                                    dst, x_prev, letter_before, len(stages) + 1, len(pieces))
        stages.append(st)
        if ai is not None:
            letter_before = st.letter
            if dst != path[-1]:
                path.append(dst)
    return stages, path, letter_before


def _track_stage(ctx: StageContext, S_k, step, src, dst, x_prev, index: int):
    """The stage of a corridor that ends at a tracking point: it tracks the mission's
    reference; returns ``(stage, its end point)``."""
    mission = ctx.mission
    nm = step[2]
    p = mission.predicates[nm]
    let = ctx.cell_letter[step[1]] | {nm}
    if not S_k.buffer(-1e-9).contains(Point(*ctx.track_point[nm])):
        raise NoCorridor("the tracking point is on the boundary of its corridor")
    st = Stage(
        index=index, source=src[0], target=dst[0], safe_source=src[1],
        safe_target=dst[1], letter=let, goal=nm, trajectory=p.trajectory,
        reference=mission.trajectories[p.trajectory], safe_set=ctx.safe_set(S_k),
        inside=inside_of(mission, let),
        avoid=tuple(sorted(ctx.ws.implicit)), stay_guard=guard(ctx.P.C, src[0], src[0]),
        guard=guard(ctx.P.C, src[0], dst[0]),
        weight=float(np.hypot(*(np.asarray(ctx.track_point[nm]) - x_prev))),
        steps=(let,), cells=tuple(sorted(cells_in(S_k, ctx.ws))),
        position_states=tuple(ctx.pos))
    return st, np.asarray(ctx.track_point[nm], float)


def _hop_stage(ctx: StageContext, corr, k: int, b, step, src, dst, x_prev, letter_before,
               index: int, count: int):
    """The stage of hop ``k`` (corridor ``corr[k]``, ending near ``b``; ``step`` the anchor's
    step or None): a waypoint at rest inside the overlap with the next corridor (the end
    ``b`` for the last hop); returns ``(stage, its waypoint)``."""
    mission, ws, pos = ctx.mission, ctx.ws, ctx.pos
    S_k = corr[k]
    if k == count - 1:
        wp, arrival = np.asarray(b, float), None
    else:
        I = S_k.intersection(corr[k + 1])
        if step is not None:
            I = I.intersection(ws.cells[step[1]].polygon)
        # (unused; kept from the original construction, which evaluated it)
        float(I.exterior.distance(Point(*b))) if I.covers(Point(*b)) else 0.0
        h = 0.5 * MAX_HOP
        J = I.intersection(box(b[0] - h, b[1] - h, b[0] + h, b[1] + h))
        wp, rho = inscribed_disc(J)
        if rho <= 1e-9:
            raise NoCorridor("consecutive corridors do not overlap")
        arrival = ARRIVAL_FRACTION * rho
    safe = ctx.safe_set(S_k)
    z = rest_point(safe, {pos[0]: float(wp[0]), pos[1]: float(wp[1])})
    if step is not None:
        let = ctx.cell_letter[step[1]]
        newly = sorted(let - letter_before)
    else:
        cid = ws.locate(wp)
        let = ctx.cell_letter[cid] if cid is not None else letter_before
        newly = []
    goal_name = newly[0] if (newly and dst[0] != src[0]) else None
    label = " & ".join(newly) if newly else f"corridor {k + 1}"
    st = Stage(
        index=index, source=src[0], target=dst[0], safe_source=src[1],
        safe_target=dst[1], letter=let, goal=goal_name, trajectory=None,
        reference=Reference.constant(z, name=f"waypoint in {label}"), safe_set=safe,
        inside=inside_of(mission, let),
        avoid=tuple(sorted(ws.implicit)), stay_guard=guard(ctx.P.C, src[0], src[0]),
        guard=guard(ctx.P.C, src[0], dst[0]), weight=float(np.hypot(*(wp - x_prev))),
        steps=(let,), waypoint=np.asarray(wp, float), arrival_radius=arrival,
        cells=tuple(sorted(cells_in(S_k, ws))), position_states=tuple(pos),
        speed_states=ctx.speed)
    return st, np.asarray(wp, float)


# ---------------------------------------------------------------------------- the chain of cells

def _chain_sets(ctx: StageContext, steps, c0) -> list[dict]:
    """The chain of convex sets ``c0, P(c0, c1), c1, ...`` along the steps (``{"poly", "steps":
    step indices, "events": tracking steps}``), simplified; starting with a portal when the
    start lies on the boundary of its cell."""
    G, cells, cell_letter, p0 = ctx.ws.graph, ctx.ws.cells, ctx.cell_letter, ctx.p0
    sets: list[dict] = []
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
    return sets


class _Reader:
    """The automata read along the steps: ``q, s``, the current letter ``cur`` and the tracking
    predicate ``at`` the run is at (None)."""

    def __init__(self, ctx: StageContext, steps, q0, s0, first) -> None:
        self.ctx, self.steps = ctx, steps
        self.q, self.s, self.cur, self.at = q0, s0, first, None

    def read(self, a) -> None:
        self.q, self.s = self.ctx.step2((self.q, self.s), a)

    def walk(self, upto: int, from_step: int) -> None:
        """Read the letters of the move steps (from_step, upto]."""
        cell_letter, steps = self.ctx.cell_letter, self.steps
        if self.at is not None:  # leaving the tracking point
            a = cell_letter[steps[from_step][1]]
            if a != self.cur:
                self.read(a)
                self.cur = a
            self.at = None
        for i in range(from_step + 1, upto + 1):
            kind, c, nm, node = steps[i]
            if kind == "track":
                continue
            a = cell_letter[c]
            if a != self.cur:
                self.read(a)
                self.cur = a

    def peek(self, upto: int, from_step: int):
        """The states walk(upto, from_step) would reach, without moving."""
        saved = (self.q, self.s, self.cur, self.at)
        self.walk(max(upto, from_step), from_step)
        out = (self.q, self.s)
        self.q, self.s, self.cur, self.at = saved
        return out


def chain_stages(ctx: StageContext, steps, c0, q0, s0, first):
    """Stages along the chain of convex sets (see the module docstring): returns ``(stages,
    path, hold letter)``."""
    mission, ws, pos, cells, p0 = ctx.mission, ctx.ws, ctx.pos, ctx.ws.cells, ctx.p0
    C = ctx.P.C
    sets = _chain_sets(ctx, steps, c0)
    stages: list = []
    R = _Reader(ctx, steps, q0, s0, first)
    path = [(q0, s0)]
    x_prev = None
    done_step = 0
    for k, st in enumerate(sets):
        S_k = st["poly"]
        for ev in st["events"]:
            R.walk(ev - 1 if ev - 1 >= done_step else done_step, done_step)
            done_step = max(done_step, ev - 1)
            kind, c, nm, node = steps[ev]
            src = (R.q, R.s)
            a = ctx.cell_letter[c] | {nm}
            R.read(a)
            R.cur, R.at = a, nm
            done_step = ev
            p = mission.predicates[nm]
            safe = ctx.safe_set(S_k)
            stages.append(Stage(
                index=len(stages) + 1, source=src[0], target=R.q, safe_source=src[1],
                safe_target=R.s, letter=a, goal=nm, trajectory=p.trajectory,
                reference=mission.trajectories[p.trajectory], safe_set=safe,
                inside=tuple(sorted(a - {nm})), avoid=tuple(sorted(ws.implicit)),
                stay_guard=guard(C, src[0], src[0]), guard=guard(C, src[0], R.q),
                weight=float(np.hypot(*(_point_of(ctx, node) - (x_prev if x_prev is not None else p0)))),
                steps=(a,), cells=tuple(sorted(cells_in(S_k, ws))),
                position_states=tuple(pos)))
            x_prev = np.asarray(ctx.track_point[nm])
            path.append((R.q, R.s))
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
        at_rest = x_prev is not None or not ctx.speed or \
            float(np.linalg.norm(ctx.x_start[list(ctx.speed)])) <= ARRIVAL_FRACTION * rho
        if (not last and not st["events"] and at_rest
                and np.hypot(*(here - wp)) <= ARRIVAL_FRACTION * rho
                and (R.q, R.s) == R.peek(wstep, done_step)):
            continue  # the previous waypoint (or the start) already completes this move
        src = (R.q, R.s)
        src_letter = R.cur
        R.walk(max(wstep, done_step), done_step)
        done_step = max(wstep, done_step)
        stages.append(_waypoint_stage(ctx, S_k, wp, rho, src, src_letter, R, cell_target, last,
                                      x_prev, len(stages) + 1))
        x_prev = np.asarray(wp, float)
        if (R.q, R.s) != path[-1]:
            path.append((R.q, R.s))
    stages = _subdivide(stages, ctx.x_start, pos, ctx.cell_letter)
    return stages, path, R.cur


def _waypoint_stage(ctx: StageContext, S_k, wp, rho, src, src_letter, R: _Reader, cell_target,
                    last: bool, x_prev, index: int):
    """The stage of a set of the chain: a waypoint at rest at ``wp``."""
    mission, pos = ctx.mission, ctx.pos
    safe = ctx.safe_set(S_k)
    z = rest_point(safe, {pos[0]: float(wp[0]), pos[1]: float(wp[1])})
    newly = sorted(R.cur - src_letter)
    goal_name = newly[0] if (newly and R.q != src[0]) else None
    label = " & ".join(newly) if newly else f"cell {cell_target}"
    ref = Reference.constant(z, name=f"waypoint in {label}")
    return Stage(
        index=index, source=src[0], target=R.q, safe_source=src[1], safe_target=R.s,
        letter=R.cur, goal=goal_name, trajectory=None, reference=ref, safe_set=safe,
        inside=inside_of(mission, R.cur),
        avoid=tuple(sorted(ctx.ws.implicit)), stay_guard=guard(ctx.P.C, src[0], src[0]),
        guard=guard(ctx.P.C, src[0], R.q),
        weight=float(np.hypot(*(wp - (x_prev if x_prev is not None else ctx.p0)))),
        steps=(R.cur,), waypoint=np.asarray(wp, float),
        arrival_radius=None if last else ARRIVAL_FRACTION * rho,
        cells=tuple(sorted(cells_in(S_k, ctx.ws))), position_states=tuple(pos),
        speed_states=ctx.speed)


def _point_of(ctx: StageContext, node) -> np.ndarray:
    """The point of a search node: the start, a tracking point, or its cell's centre."""
    q, s, c, at, cur = node
    if c == -1:
        return ctx.p0
    return np.asarray(ctx.track_point[at]) if at is not None else ctx.ws.cells[c].centre


# ---------------------------------------------------------------------------- helpers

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


def speed_states(mission, pos, x) -> tuple[int, ...]:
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


def other_rows(mission, ws, kept: set[str]) -> tuple:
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
