"""Cell geometry for the planners: portals, corridors, shortest paths in the free space, and the
polytope of a convex polygon.

The planner on a workspace (:mod:`ltlplan.planning.geometric`) searches the cell graph and turns
the path into stages with these: :func:`corridor` (the rectangle aligned with a hop inside the
space the automata allow), :func:`clear_path` (the shortest path that keeps a margin off the
boundary), :func:`funnel` (the shortest path through a chain of portals), :func:`clip_portal`,
:func:`portal` (the convex set around the common edge of two cells), :func:`inscribed_disc`,
:func:`cells_in` and :func:`polygon_polytope` (a stage's safe set from a convex polygon).

Examples
--------
>>> from shapely.geometry import box
>>> free = box(0, 0, 10, 10).difference(box(4, 0, 6, 6))
>>> [round(v, 6) for v in corridor((1, 8), (9, 8), free, 3.0).bounds]
[0.0, 6.0, 10.0, 10.0]
"""

from __future__ import annotations

import heapq

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.polygon import orient
from shapely.ops import nearest_points, unary_union

from ..systems import Polytope
from .cells import chebyshev_disc, halfplanes, is_convex, polygons_of
from .model import clip_rows

__all__ = ["portal", "inscribed_disc", "NoCorridor", "funnel", "clear_path", "clip_portal",
           "corridor", "cells_in", "polygon_polytope", "WIDE"]

#: the second bound of a one-sided edge row lies this many set sizes beyond the far side
WIDE = 2.0


def portal(ca, cb, segment):
    """Convex set inside ``ca | cb`` around their shared ``segment`` (the union when convex).

    Otherwise the rows of both cells except those whose line carries the shared segment: a
    point of it on ``ca``'s side satisfies all of ``ca``'s rows, on the other side all of
    ``cb``'s, so the set lies in ``ca | cb``; it contains a neighbourhood of the segment's
    interior."""
    u = unary_union([ca.polygon, cb.polygon])
    if u.geom_type == "Polygon" and is_convex(u, 1e-9):
        return u.convex_hull
    e = np.asarray(segment, float)
    rows, offs = [], []
    for c in (ca, cb):
        for nrm, d in zip(c.normals, c.offsets):
            tol = 1e-7 * max(1.0, abs(d))
            if np.all(np.abs(e @ nrm - d) <= tol):
                continue
            rows.append(nrm)
            offs.append(d)
    b1, b2 = ca.polygon.bounds, cb.polygon.bounds
    bounds = (min(b1[0], b2[0]) - 1, max(b1[2], b2[2]) + 1, min(b1[1], b2[1]) - 1,
              max(b1[3], b2[3]) + 1)
    d = np.array(offs)
    return clip_rows(bounds, np.array(rows), d - 1e12, d)


def inscribed_disc(poly) -> tuple[np.ndarray, float]:
    """Centre and radius of the largest disc in a convex polygon (a rectangle: its centre)."""
    if poly.is_empty or poly.area <= 0:
        return np.zeros(2), 0.0
    x0, y0, x1, y1 = poly.bounds
    if poly.area >= (x1 - x0) * (y1 - y0) * (1 - 1e-9):  # an axis-aligned rectangle
        return np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)]), 0.5 * min(x1 - x0, y1 - y0)
    N, d = halfplanes(poly)
    return chebyshev_disc(N, d)


# ---------------------------------------------------------------------------- the planner
class NoCorridor(Exception):
    """The corridor construction does not apply (the start or an anchor on the boundary of the
    space the automata allow); the planner uses the chain of cells instead."""


def funnel(start, goal, portals: list) -> list[tuple[np.ndarray, int]]:
    """Shortest path from ``start`` to ``goal`` through a chain of portals (the "simple stupid
    funnel algorithm", Mononen 2010; Lee & Preparata 1984): ``portals`` are ``(left, right)``
    segments crossed in order (left/right seen in the direction of travel).  Returns the
    path's points with the index of the portal each lies on (-1: the start, len: the goal).

    Examples
    --------
    >>> pts = funnel((0, 0), (0, 6), [((2, 2), (2, 0)), ((2, 4), (4, 4))])  # around a corner
    >>> [(p.tolist(), i) for p, i in pts]
    [([0.0, 0.0], -1), ([2.0, 2.0], 0), ([2.0, 4.0], 1), ([0.0, 6.0], 2)]
    """
    def area(a, b, c) -> float:
        return (c[0] - a[0]) * (b[1] - a[1]) - (b[0] - a[0]) * (c[1] - a[1])

    def same(a, b) -> bool:
        return abs(a[0] - b[0]) <= 1e-12 and abs(a[1] - b[1]) <= 1e-12

    st = np.asarray(start, float)
    gl = np.asarray(goal, float)
    P = [(st, st)] + [(np.asarray(a, float), np.asarray(b, float)) for a, b in portals] + [(gl, gl)]
    out = [(st, -1)]
    apex = left = right = st
    ai = li = ri = 0
    i = 1
    while i < len(P):
        pl, pr = P[i]
        if area(apex, right, pr) <= 0.0:
            if same(apex, right) or area(apex, left, pr) > 0.0:
                right, ri = pr, i
            else:
                out.append((left, li - 1))
                apex, ai = left, li
                right, ri = left, li
                i = ai + 1
                continue
        if area(apex, left, pl) >= 0.0:
            if same(apex, left) or area(apex, right, pl) < 0.0:
                left, li = pl, i
            else:
                out.append((right, ri - 1))
                apex, ai = right, ri
                left, li = right, ri
                i = ai + 1
                continue
        i += 1
    out.append((gl, len(portals)))
    clean = [out[0]]
    for pt, k in out[1:]:
        if np.hypot(*(pt - clean[-1][0])) > 1e-12:
            clean.append((pt, k))
    return clean


def clear_path(start, goal, space, margins, max_vertices: int = 400):
    """The shortest path from ``start`` to ``goal`` inside ``space`` that keeps ``m`` off its
    boundary, for the first margin ``m`` that connects them: a visibility graph over the
    vertices of ``space`` eroded by ``m`` (mitred), searched by Dijkstra; a start or goal closer
    than ``m`` to the boundary is joined straight to the nearest eroded point.  None when no
    margin connects them.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> free = box(0, 0, 10, 10).difference(box(4, 0, 6, 6))
    >>> [[round(float(v), 6) for v in p] for p in clear_path((1, 1), (9, 1), free, (1.0,))]
    [[1.0, 1.0], [3.0, 7.0], [7.0, 7.0], [9.0, 1.0]]
    """
    st = np.asarray(start, float)
    gl = np.asarray(goal, float)
    for m in margins:
        E = space.buffer(-m, join_style="mitre")
        if E.is_empty:
            continue
        ends = []
        for p in (st, gl):
            P = Point(*p)
            q = p if E.covers(P) else np.asarray(nearest_points(E, P)[0].coords[0])
            if not space.buffer(1e-9).covers(LineString([tuple(p), tuple(q)]) if
                                             np.hypot(*(q - p)) > 1e-12 else P):
                break
            ends.append(q)
        if len(ends) < 2:
            continue
        comp = next((c for c in polygons_of(E) if c.distance(Point(*ends[0])) <= 1e-9), None)
        if comp is None or comp.distance(Point(*ends[1])) > 1e-9:
            continue
        # shortest paths bend only at reflex vertices of the free region: those where its
        # boundary turns right (oriented: the outer ring counter-clockwise, holes clockwise)
        comp = orient(comp, sign=1.0)
        verts = []
        for r in [comp.exterior, *comp.interiors]:
            R = np.asarray(r.coords)[:-1]
            if len(R) < 3:
                continue
            e1 = R - np.roll(R, 1, axis=0)
            e2 = np.roll(R, -1, axis=0) - R
            cross = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
            verts.append(R[cross < 0])
        V = np.vstack([ends[0][None], ends[1][None], *verts])
        if len(V) > max_vertices:
            return None
        k = len(V)
        I, J = np.triu_indices(k, 1)
        lines = shapely.linestrings(np.stack([V[I], V[J]], axis=1))
        region = comp.buffer(1e-9 * max(1.0, float(np.max(np.abs(V)))))
        shapely.prepare(region)
        ok = shapely.covers(region, lines)
        w = np.hypot(*(V[I] - V[J]).T)
        adj: list[list] = [[] for _ in range(k)]
        for i, j, wij in zip(I[ok], J[ok], w[ok]):
            adj[i].append((j, wij))
            adj[j].append((i, wij))
        dist = {0: 0.0}
        prev: dict = {}
        heap = [(0.0, 0)]
        done = set()
        while heap:
            d, i = heapq.heappop(heap)
            if i in done:
                continue
            done.add(i)
            if i == 1:
                break
            for j, wij in adj[i]:
                if d + wij < dist.get(j, np.inf):
                    dist[j] = d + wij
                    prev[j] = i
                    heapq.heappush(heap, (d + wij, j))
        if 1 not in done:
            continue
        chain = [1]
        while chain[-1] != 0:
            chain.append(prev[chain[-1]])
        pts = [st] + [V[i] for i in reversed(chain)] + [gl]
        out = [pts[0]]
        for p in pts[1:]:
            if np.hypot(*(p - out[-1])) > 1e-9:
                out.append(p)
        return out
    return None


def clip_portal(segment, eroded: list) -> tuple[np.ndarray, np.ndarray]:
    """The part of a portal that keeps CORNER_MARGIN (else half, a quarter of it) off the space
    outside the chain: the longest piece of the segment inside the first non-empty eroded
    space; the midpoint when none is (a passage narrower than half the margin)."""
    e0, e1 = (np.asarray(v, float) for v in segment)
    seg = LineString([tuple(e0), tuple(e1)])
    for E in eroded:
        if E.is_empty:
            continue
        part = seg.intersection(E)
        lines = [g for g in getattr(part, "geoms", [part]) if g.geom_type == "LineString"
                 and g.length > 1e-9]
        if lines:
            best = max(lines, key=lambda g: g.length)
            c = np.asarray(best.coords)
            return c[0], c[-1]
    mid = 0.5 * (e0 + e1)
    return mid, mid.copy()


def corridor(a, b, allowed, reach: float):
    """The rectangle aligned with the segment ``[a, b]`` inside ``allowed`` that contains it:
    ``[-a1, L + a2] x [-w1, w2]`` in the segment's frame (``L`` its length), each side pushed
    out up to ``reach`` until it meets the outside of ``allowed``: first the two sides beside the
    segment, then, at that width, the two ends.

    A rectangle is two two-sided rows at right angles: the barrier's best conditioned set (a
    box in rotated coordinates; nearly parallel or one-sided rows, which general convex cells
    of a slanted map give, are where the learned controller failed).

    Raises
    ------
    NoCorridor
        When the segment touches the outside of ``allowed``.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> free = box(0, 0, 10, 10).difference(box(4, 0, 6, 6))
    >>> R = corridor((1, 8), (9, 8), free, 3.0)
    >>> [round(v, 6) for v in R.bounds], bool(R.intersection(box(4, 0, 6, 6)).area < 1e-9)
    ([0.0, 6.0, 10.0, 10.0], True)
    """
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    L = float(np.hypot(*(b - a)))
    u = (b - a) / L if L > 1e-12 else np.array([1.0, 0.0])
    v = np.array([-u[1], u[0]])

    def rect(s0, s1, t0, t1):
        return Polygon([tuple(a + s * u + t * v) for s, t in ((s0, t0), (s1, t0), (s1, t1), (s0, t1))])

    R0 = rect(-reach, L + reach, -reach, reach)
    B = R0.difference(allowed)
    tol = 1e-9 * R0.area

    def low(region, coord):
        """The smallest value of ``coord`` (a function of (s, t)) over B & region."""
        best = np.inf
        for q in polygons_of(B.intersection(region)):
            if q.area <= tol:
                continue
            P = np.asarray(q.exterior.coords) - a
            best = min(best, float(np.min(coord(P @ u, P @ v))))
        return best

    w2 = min(reach, low(rect(0, L, 0, reach), lambda s, t: t))
    w1 = min(reach, low(rect(0, L, -reach, 0), lambda s, t: -t))
    if min(w1, w2) <= 1e-9 * max(1.0, reach):
        raise NoCorridor("the segment touches the outside of the allowed space")
    # a narrower rectangle may reach further past the ends (a wall converging behind the
    # start): keep the one whose ends are deepest inside
    best: tuple[float, float, float, float, float] | None = None
    for f in (1.0, 0.8, 0.6, 0.4):
        t1, t2 = f * w1, f * w2
        a1 = min(reach, low(rect(-reach, 0, -t1, t2), lambda s, t: -s))
        a2 = min(reach, low(rect(L, L + reach, -t1, t2), lambda s, t: s - L))
        depth = min(a1, a2, t1, t2)
        if best is None or depth > best[0] * (1 + 1e-9):
            best = (depth, a1, a2, t1, t2)
    assert best is not None
    depth, a1, a2, t1, t2 = best
    if depth <= 1e-9 * max(1.0, reach):
        raise NoCorridor("an end of the segment touches the outside of the allowed space")
    return rect(-a1, L + a2, -t1, t2)


def cells_in(poly, ws) -> list[int]:
    return [c.index for c in ws.cells if poly.intersection(c.polygon).area > 1e-9 * c.polygon.area]


def polygon_polytope(poly, pos, n: int, other_rows=((), (), (), ()), *,
                     free_state_bound: float | None = None, state_names=None) -> Polytope:
    """The Polytope of a stage's convex set: the polygon's edges in the position states ``pos``
    (of ``n`` states), the ``other_rows`` ``(rows, lower, upper, names)``, and, when the rows
    leave states free and ``free_state_bound`` is given, ``|x_i| <= free_state_bound`` for them.

    Parallel opposite edges make one two-sided row; the other edges get a second bound
    :data:`WIDE` set sizes beyond the polygon's far side.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> P = polygon_polytope(box(0, 0, 2, 1), [0, 1], 4)
    >>> P.contains([1.0, 0.5, 7.0, -3.0]), P.contains([2.5, 0.5, 0.0, 0.0])
    (True, False)
    """
    N, d = halfplanes(poly)
    span = float(max(poly.bounds[2] - poly.bounds[0], poly.bounds[3] - poly.bounds[1]))
    verts = np.asarray(poly.exterior.coords)[:-1]
    # parallel opposite edges make one two-sided row (a rectangle is a box: two rows); the
    # other edges get a second bound WIDE set sizes beyond its far side
    rows2, lo2, hi2 = [], [], []
    used = [False] * len(d)
    for i in range(len(d)):
        if used[i]:
            continue
        used[i] = True
        partner = next((j for j in range(i + 1, len(d)) if not used[j]
                        and np.allclose(N[j], -N[i], atol=1e-9)), None)
        if partner is not None:
            used[partner] = True
            rows2.append(N[i])
            lo2.append(-d[partner])
            hi2.append(d[i])
        else:
            rows2.append(N[i])
            lo2.append(float(np.min(verts @ N[i])) - WIDE * span - 1e-6)
            hi2.append(d[i])
    A = np.zeros((len(rows2), n))
    A[:, pos] = np.array(rows2)
    lo, d = np.array(lo2), np.array(hi2)
    names = [f"cell edge {i}" for i in range(len(d))]
    rows, l2, h2, n2 = other_rows
    if rows:
        A = np.vstack([A, np.array(rows)])
        lo = np.r_[lo, l2]
        d = np.r_[d, h2]
        names += list(n2)
    P = Polytope(A, lo, d, names=names)
    if not P.is_full_rank and free_state_bound is not None:  # else: identity rows (barrier)
        P = P.with_bounds_for_free_states(free_state_bound, state_names=state_names)
    return P
