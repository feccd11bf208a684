"""Convex cell decomposition of a planar free space, refined by region boundaries.

Scheme (all 2-D geometry by shapely/GEOS):

1. **Free space** ``F = bounds - union(inflated obstacles)`` (a polygon with holes, or several).
2. **Refinement.**  ``F`` is cut by every region polygon in turn: each piece is split into
   ``piece & region`` and ``piece - region``.  The pieces are the faces of the arrangement of
   the region boundaries inside ``F``, so every point of a piece has the same *label* (the set
   of regions containing it).
3. **Cutting.**  Each non-convex piece is cut by vertical and horizontal lines through all of
   its vertices.  No vertex lies inside a grid rectangle, so each component of rectangle &
   piece is convex (a rectangle cut by chords); maps made of boxes give rectangles, whose rows
   the barrier handles best.  (``method="triangles"`` uses a constrained Delaunay
   triangulation instead, ``shapely.constrained_delaunay_triangles``.)
4. **Merging** (Hertel-Mehlhorn style): neighbouring parts of the same piece are joined
   greedily, longest shared segment first, whenever their union stays convex.  Every cell is a
   convex polygon with one exact label; cells never cross a piece boundary.

The **cell graph** has one node per cell and an edge between two cells whose common boundary
is a segment of positive length (they share (part of) an edge); its weight is the length of
the path centre -> midpoint of the shared segment -> centre.

Examples
--------
>>> from shapely.geometry import box
>>> cells = decompose(box(0, 0, 4, 2), [box(1.5, 0, 2.5, 1.5)], {"a": box(3, 0, 4, 1)})
>>> sum(c.polygon.area for c in cells)  # 8 - 1.5
6.5
>>> sorted({tuple(sorted(c.label)) for c in cells})
[(), ('a',)]
>>> all(abs(c.polygon.convex_hull.area - c.polygon.area) < 1e-9 for c in cells)
True
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any

import networkx as nx
import numpy as np
import shapely
from scipy.optimize import linprog
from shapely.geometry import box
from shapely.geometry.polygon import orient
from shapely.ops import linemerge, unary_union
from shapely.strtree import STRtree

__all__ = ["Cell", "decompose", "cell_graph", "halfplanes", "is_convex", "polygons_of",
           "chebyshev_disc", "make_cell"]


@dataclass(frozen=True, eq=False)
class Cell:
    """A convex cell of the free space.

    Attributes
    ----------
    index : int
    polygon : shapely Polygon
        Convex, counter-clockwise, no collinear vertices.
    label : frozenset of str
        Names of the regions that contain the cell.
    normals : ndarray (k, 2)
        Unit outward normals of the edges: the cell is ``normals @ p <= offsets``.
    offsets : ndarray (k,)
    centre : ndarray (2,)
        Chebyshev centre (the centre of the largest inscribed disc).
    radius : float
        Radius of that disc.
    """

    index: int
    polygon: Any
    label: frozenset
    normals: np.ndarray = field(repr=False)
    offsets: np.ndarray = field(repr=False)
    centre: np.ndarray = field(repr=False)
    radius: float = 0.0

    def contains(self, p, margin: float = 0.0) -> bool:
        """Whether the point ``p`` (2,) is inside with at least ``margin`` to every edge."""
        return bool(np.all(self.normals @ np.asarray(p, float)[:2] <= self.offsets - margin))

    def margin(self, p) -> float:
        """Smallest distance from ``p`` to the edges' lines (negative outside)."""
        return float(np.min(self.offsets - self.normals @ np.asarray(p, float)[:2]))


def polygons_of(geom) -> list:
    """The polygons of a shapely geometry (Polygon, MultiPolygon or collection)."""
    if geom is None or geom.is_empty:
        return []
    if geom.geom_type == "Polygon":
        return [geom]
    if hasattr(geom, "geoms"):
        out = []
        for g in geom.geoms:
            out.extend(polygons_of(g))
        return out
    return []


def is_convex(poly, tol: float = 1e-9) -> bool:
    """Whether a polygon equals its convex hull (relative area tolerance ``tol``)."""
    if poly.geom_type != "Polygon" or len(poly.interiors):
        return False
    return poly.convex_hull.area - poly.area <= tol * max(poly.area, 1e-300)


def halfplanes(poly) -> tuple[np.ndarray, np.ndarray]:
    """``(N, d)`` with unit outward normals ``N`` such that the convex ``poly`` is ``N p <= d``.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> N, d = halfplanes(box(0, 0, 2, 1))
    >>> sorted(zip((N.round(12) + 0.0).tolist(), d.round(12).tolist()))[:2]
    [([-1.0, 0.0], 0.0), ([0.0, -1.0], 0.0)]
    """
    hull = orient(poly.convex_hull, sign=1.0)
    pts = np.asarray(hull.exterior.coords)[:-1]
    normals: list[np.ndarray] = []
    offsets: list[float] = []
    for a, b in zip(pts, np.roll(pts, -1, axis=0)):
        e = b - a
        length = float(np.hypot(*e))
        if length <= 1e-12:
            continue
        n = np.array([e[1], -e[0]]) / length  # CCW: the outward normal is on the right
        if normals and np.allclose(n, normals[-1], atol=1e-12):
            offsets[-1] = max(offsets[-1], float(n @ a))
            continue
        normals.append(n)
        offsets.append(float(n @ a))
    return np.array(normals), np.array(offsets)


def chebyshev_disc(N: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre and radius of the largest disc in ``{p : N p <= d}`` (unit rows ``N``, bounded).

    The linear programme ``max r : N p + r <= d`` in three variables has its optimum at a
    vertex where three rows are active; with at most :data:`_ENUMERATE` rows every triple is
    solved at once (numpy) and the feasible ones compared, which is exact and about 50 times
    faster than calling an LP solver; the centre is the mean of the optimal vertices (the middle
    of a rectangle, not one end).  More rows: scipy's HiGHS.

    Examples
    --------
    >>> N = np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]])
    >>> c, r = chebyshev_disc(N, np.array([4.0, 0, 1, 0]))  # the rectangle [0, 4] x [0, 1]
    >>> c.tolist(), r
    ([2.0, 0.5], 0.5)
    """
    N = np.asarray(N, float)
    d = np.asarray(d, float)
    k = len(d)
    if 3 <= k <= _ENUMERATE:
        A = np.hstack([N, np.ones((k, 1))])
        I, J, K = (np.array(v) for v in zip(*_triples(k)))
        M = np.stack([A[I], A[J], A[K]], axis=1)  # (t, 3, 3)
        rhs = np.stack([d[I], d[J], d[K]], axis=1)
        det = np.linalg.det(M)
        ok = np.abs(det) > 1e-12
        if ok.any():
            X = np.linalg.solve(M[ok], rhs[ok][..., None])[..., 0]  # (t', 3): x, y, r
            scale = max(1.0, float(np.max(np.abs(d))))
            feas = np.all(X @ A.T <= d + 1e-9 * scale, axis=1) & (X[:, 2] >= -1e-12)
            if feas.any():
                X = X[feas]
                r = float(np.max(X[:, 2]))
                best = X[X[:, 2] >= r - 1e-9 * scale]
                return best[:, :2].mean(axis=0), r
    A = np.hstack([N, np.ones((k, 1))])
    res = linprog([0.0, 0.0, -1.0], A_ub=A, b_ub=d, bounds=[(None, None)] * 2 + [(0, None)],
                  method="highs")
    if res.status != 0:  # pragma: no cover - a valid convex cell always has a centre
        raise ValueError(f"Chebyshev centre LP failed: {res.message}")
    return res.x[:2], float(res.x[2])


#: polygons with at most this many edges get their Chebyshev centre by enumeration
_ENUMERATE = 24
_TRIPLES: dict[int, list[tuple[int, int, int]]] = {}


def _triples(k: int) -> list[tuple[int, int, int]]:
    if k not in _TRIPLES:
        _TRIPLES[k] = list(itertools.combinations(range(k), 3))
    return _TRIPLES[k]


def make_cell(index: int, poly, label: frozenset) -> Cell:
    """A :class:`Cell` from a convex polygon (normals, offsets, Chebyshev centre)."""
    poly = orient(poly.convex_hull, sign=1.0)
    N, d = halfplanes(poly)
    c, r = chebyshev_disc(N, d)
    return Cell(index=index, polygon=poly, label=frozenset(label), normals=N, offsets=d,
                centre=c, radius=r)


def _merge_convex(pieces: list, tol: float) -> list:
    """Greedy Hertel-Mehlhorn merge of convex pieces into larger convex polygons.

    Neighbours (pieces sharing a boundary segment) are joined whenever their union is convex,
    thinnest pieces first (so that slivers of the grid join a neighbour before the neighbour
    grows past them), then longest shared segment first."""
    n = len(pieces)
    parent = list(range(n))
    shape = {i: pieces[i] for i in range(n)}

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    tree = STRtree(pieces)
    thin = []
    for t in pieces:
        x0, y0, x1, y1 = t.bounds
        thin.append(t.area / max(x1 - x0, y1 - y0, 1e-300))
    pairs = []
    for i, t in enumerate(pieces):
        for j in tree.query(t, predicate="touches"):
            j = int(j)
            if j <= i:
                continue
            shared = t.intersection(pieces[j])
            if shared.length > 1e-9:
                # thin pieces first (the thinner of the two, by area / longest side), then
                # the longest shared segment: slivers join a neighbour before it grows
                pairs.append((min(thin[i], thin[j]), -shared.length, i, j))
    pairs.sort()
    for _, _, i, j in pairs:
        ri, rj = find(i), find(j)
        if ri == rj:
            continue
        u = unary_union([shape[ri], shape[rj]])
        if u.geom_type == "Polygon" and is_convex(u, tol):
            parent[rj] = ri
            shape[ri] = u
            del shape[rj]
    return [shape[r] for r in sorted(shape)]


def _grid(P, tol_area: float) -> list:
    """Convex parts of a polygon cut by vertical and horizontal lines through all of its
    vertices (no vertex lies inside a grid rectangle, so each component of rectangle & P is
    convex: a rectangle cut by chords)."""
    xset: set[float] = set()
    yset: set[float] = set()
    for ring in [P.exterior, *P.interiors]:
        for x, y in ring.coords:
            xset.add(round(float(x), 12))
            yset.add(round(float(y), 12))
    xs, ys = sorted(xset), sorted(yset)
    rects = [box(a, c, b, d) for a, b in zip(xs, xs[1:]) if b - a > 1e-12
             for c, d in zip(ys, ys[1:]) if d - c > 1e-12]
    out = []
    prepared = shapely.prepare(P) or P
    del prepared
    for R in rects:
        if P.contains(R):
            out.append(R)
            continue
        if not P.intersects(R):
            continue
        for q in polygons_of(P.intersection(R)):
            if q.area > tol_area:
                out.append(q.convex_hull)
    return out


def decompose(bounds, obstacles, regions, *, min_area: float | None = None,
              method: str = "grid") -> list[Cell]:
    """Convex cells of ``bounds - union(obstacles)``, each with one exact region label.

    Parameters
    ----------
    bounds : shapely Polygon
        The workspace (usually a box).
    obstacles : list of shapely Polygon
        Already inflated by the clearance.
    regions : mapping str -> shapely Polygon
        Region polygons whose boundaries refine the cells (labels are their names).
    min_area : float, optional
        Pieces and triangles smaller than this are dropped (default ``1e-12 * area(bounds)``).
    method : {"grid", "triangles"}
        How a non-convex piece is first cut: by vertical and horizontal lines through its
        vertices (the default: maps of boxes give rectangles, which suit the barrier) or by a
        constrained Delaunay triangulation.  Either is then merged into convex cells.

    Returns
    -------
    list of Cell
        Indexed 0.. in a deterministic order (pieces in region order, then by position).
    """
    tol_area = min_area if min_area is not None else 1e-12 * bounds.area
    free = bounds.difference(unary_union(list(obstacles))) if obstacles else bounds
    pieces: list[tuple[Any, frozenset[str]]] = [(p, frozenset()) for p in polygons_of(free)
                                                if p.area > tol_area]
    for name in sorted(regions):
        R = regions[name]
        new = []
        for P, lab in pieces:
            if not P.intersects(R):
                new.append((P, lab))
                continue
            for g, lab2 in ((P.intersection(R), lab | {name}), (P.difference(R), lab)):
                new.extend((q, lab2) for q in polygons_of(g) if q.area > tol_area)
        pieces = new
    out: list[tuple[Any, frozenset[str]]] = []
    for P, lab in pieces:
        P = P.buffer(0)
        polys = []
        for Q in polygons_of(P):
            if is_convex(Q, 1e-12):
                polys.append(Q)
                continue
            if method == "grid":
                parts = _grid(Q, tol_area)
            else:
                parts = [t for t in polygons_of(shapely.constrained_delaunay_triangles(Q))
                         if t.area > tol_area]
            polys.extend(_merge_convex(parts, 1e-9))
        for Q in polys:
            out.append((Q, lab))
    out.sort(key=lambda ql: (sorted(ql[1]), round(ql[0].centroid.x, 9), round(ql[0].centroid.y, 9)))
    return [make_cell(i, Q, lab) for i, (Q, lab) in enumerate(out)]


def cell_graph(cells: list[Cell], *, min_length: float = 1e-9) -> nx.Graph:
    """Adjacency graph: cells sharing a boundary segment longer than ``min_length``.

    Node attributes: ``label`` (sorted list), ``centre`` (list), ``area``.  Edge attributes:
    ``segment`` ((x, y), (x, y)), ``midpoint``, ``length``, ``weight`` (centre -> midpoint ->
    centre).
    """
    G = nx.Graph()
    for c in cells:
        G.add_node(c.index, label=sorted(c.label), centre=c.centre.tolist(),
                   area=float(c.polygon.area))
    polys = [c.polygon for c in cells]
    tree = STRtree(polys)
    for c in cells:
        for j in tree.query(c.polygon.buffer(1e-9)):
            j = int(j)
            if j <= c.index:
                continue
            shared = c.polygon.buffer(1e-9 * max(1.0, c.radius)).intersection(polys[j].boundary)
            if shared.is_empty or shared.length <= min_length:
                continue
            lines = [g for g in getattr(shared, "geoms", [shared]) if g.geom_type == "LineString"]
            if not lines:
                continue
            merged = linemerge(lines) if len(lines) > 1 else lines[0]
            best = max(getattr(merged, "geoms", [merged]), key=lambda g: g.length)
            pts = np.asarray(best.coords)
            # the shared part is one straight segment (two convex cells): its end points
            a, b = pts[0], pts[-1]
            length = float(np.hypot(*(b - a)))
            if length <= min_length:
                continue
            mid = 0.5 * (a + b)
            w = float(np.hypot(*(c.centre - mid)) + np.hypot(*(cells[j].centre - mid)))
            G.add_edge(c.index, j, segment=(a.tolist(), b.tolist()), midpoint=mid.tolist(),
                       length=length, weight=w)
    return G
