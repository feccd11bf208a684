"""The planar workspace of a mission: bounds, obstacles, region polygons, convex cells.

A :class:`Workspace` lives in the plane of two *position states* of the plant (``px, py``).
It is built by :func:`build_workspace` from a mission's ``workspace:`` section, or without one
from the *implicit obstacles*: inside predicates that the safe formula keeps false forever
(``G !obs``, also inside a conjunction: ``G (in_box & !obs)``) whose region lies in two states.

The region polygons used for the labels are the planar parts of the mission's regions:

* a ``type: polygon`` region is its polygon;
* a box or polytope region whose rows all lie in the two position states is the polygon those
  rows cut from the bounds; rows over other states only (velocity bounds of an arena) are the
  region's *other rows*, not geometry (they hold at rest, where every reference ends);
* a region with a row that mixes position and other states is not geometric: its predicate is
  combined freely with the cell labels, as tracking predicates are.

Examples
--------
>>> from shapely.geometry import box
>>> ws = Workspace.from_geometry((0, 1), ("px", "py"), (-5, 5, -5, 5),
...                              obstacles={"wall": box(-1, -5, 1, 3)}, regions={})
>>> ws.locate([-3, 0]) is not None, ws.locate([0, 0]) is None
(True, True)
>>> import networkx as nx
>>> nx.has_path(ws.graph, ws.locate([-3, 0]), ws.locate([3, 0]))
True
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np
import shapely
from shapely.geometry import Point, Polygon, box
from shapely.ops import unary_union
from shapely.validation import explain_validity

from ..logic.syntax import Always, And, Atom, Not, iter_subformulas
from .cells import Cell, cell_graph, decompose

__all__ = ["Workspace", "PolygonRegion", "WorkspaceError", "build_workspace", "planar_polygon",
           "implicit_obstacles", "clip_rows", "kept_true", "kept_false", "region_columns",
           "moving_tracks"]


class WorkspaceError(Exception):
    """A bad workspace; ``key`` is the key path in the mission file it concerns."""

    def __init__(self, message: str, key: str | None = None, hint: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.key = key
        self.hint = hint


@dataclass(frozen=True, eq=False)
class PolygonRegion:
    """A (possibly non-convex) polygon in the plane of two states: ``x[states] in polygon``.

    Convex polygons are loaded as :class:`~ltlplan.systems.Polytope`; this class holds the
    others.  Only :meth:`contains` and :meth:`margin` are offered (the barrier needs convex
    sets: the planner cuts the polygon into convex cells).

    Attributes
    ----------
    states : (int, int)
    polygon : shapely Polygon
    n : int
        State dimension.
    """

    states: tuple[int, int]
    polygon: Any
    n: int
    names: tuple[str, ...] = ()

    def margin(self, x) -> np.ndarray | float:
        """Signed distance of the position of ``x`` to the boundary (positive inside)."""
        x = np.asarray(x, dtype=float)
        pts = x[..., list(self.states)].reshape(-1, 2)
        P = shapely.points(pts)
        d = shapely.distance(P, self.polygon.boundary)
        inside = shapely.contains_xy(self.polygon, pts[:, 0], pts[:, 1])
        out = np.where(inside, d, -d)
        return float(out[0]) if x.ndim == 1 else out

    def contains(self, x, *, strict: bool = True):
        """Whether the position of ``x`` is inside (``strict``: in the open interior)."""
        m = np.asarray(self.margin(x))
        res = m > 0 if strict else m >= -1e-12
        return bool(res) if res.ndim == 0 else res

    def __repr__(self) -> str:
        return f"PolygonRegion(states={self.states}, vertices={len(self.polygon.exterior.coords) - 1})"


@dataclass(frozen=True, eq=False)
class Workspace:
    """Bounds, inflated obstacles, region polygons and the convex cells of the free space.

    Attributes
    ----------
    states : (int, int)
        Indices of the two position states.
    state_names : (str, str)
    bounds : (xmin, xmax, ymin, ymax)
    clearance : float
        Obstacles are inflated by this much (mitred, so the inflated polygon contains every
        point within ``clearance`` of the obstacle).
    obstacles : mapping str -> Polygon
        As written (implicit obstacles are named after their predicate).
    inflated : mapping str -> Polygon
    regions : mapping str -> Polygon
        Planar region polygons (clipped to the bounds) that label the cells.
    cells : tuple of Cell
    graph : networkx.Graph
        The cell graph (:func:`ltlplan.workspace.cells.cell_graph`).
    implicit : tuple of str
        The predicates that became obstacles (``G !p``).
    refinements : mapping str -> Polygon
        Extra polygons that refined the cells without labelling them (the squares inside the
        tolerance discs of constant tracking references, so that each lies in one cell).
    """

    states: tuple[int, int]
    state_names: tuple[str, str]
    bounds: tuple[float, float, float, float]
    clearance: float
    obstacles: Mapping[str, Any]
    inflated: Mapping[str, Any]
    regions: Mapping[str, Any]
    cells: tuple[Cell, ...]
    graph: Any = field(repr=False)
    implicit: tuple[str, ...] = ()
    refinements: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))

    @classmethod
    def from_geometry(cls, states, state_names, bounds, *, obstacles: Mapping[str, Any],
                      regions: Mapping[str, Any], clearance: float = 0.0, implicit=(),
                      refinements: Mapping[str, Any] | None = None) -> "Workspace":
        """Inflate the obstacles, decompose the free space, build the cell graph."""
        xmin, xmax, ymin, ymax = (float(v) for v in bounds)
        B = box(xmin, ymin, xmax, ymax)
        inflated = {k: (p.buffer(clearance, join_style="mitre", mitre_limit=4.0) if clearance > 0
                        else p) for k, p in obstacles.items()}
        clipped = {k: r.intersection(B) for k, r in regions.items()}
        refine = dict(clipped)
        for k, r in (refinements or {}).items():
            refine["\x00" + k] = r.intersection(B)
        raw = decompose(B, list(inflated.values()), refine)
        cells = tuple(Cell(index=c.index, polygon=c.polygon,
                           label=frozenset(n for n in c.label if not n.startswith("\x00")),
                           normals=c.normals, offsets=c.offsets, centre=c.centre, radius=c.radius)
                      for c in raw)
        graph = cell_graph(list(cells))
        return cls(states=tuple(states), state_names=tuple(state_names),
                   bounds=(xmin, xmax, ymin, ymax), clearance=float(clearance),
                   obstacles=MappingProxyType(dict(obstacles)),
                   inflated=MappingProxyType(inflated), regions=MappingProxyType(clipped),
                   cells=cells, graph=graph, implicit=tuple(implicit),
                   refinements=MappingProxyType(dict(refinements or {})))

    @property
    def box(self):
        """The bounds as a shapely box."""
        xmin, xmax, ymin, ymax = self.bounds
        return box(xmin, ymin, xmax, ymax)

    def position(self, x) -> np.ndarray:
        """The two position states of ``x`` (n,) or (T, n)."""
        return np.asarray(x, dtype=float)[..., list(self.states)]

    def locate(self, p, margin: float = 0.0) -> int | None:
        """Index of a cell containing the point ``p`` (2,) with ``margin``, preferring the cell
        where it is deepest; None if it is in no cell (in an obstacle or out of bounds)."""
        p = np.asarray(p, dtype=float)[:2]
        best, depth = None, -np.inf
        for c in self.cells:
            m = c.margin(p)
            if m >= margin and m > depth:
                best, depth = c.index, m
        return best

    def obstacle_distance(self, points) -> np.ndarray:
        """Distance from each point (T, 2) to the nearest obstacle as written (0 inside)."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        if not self.obstacles:
            return np.full(len(pts), np.inf)
        U = unary_union(list(self.obstacles.values()))
        return shapely.distance(shapely.points(pts), U)

    def to_dict(self) -> dict:
        """JSON-ready description: bounds, obstacles, cells (vertices, label) and the graph."""
        def coords(p):
            return [list(map(float, xy)) for xy in list(p.exterior.coords)[:-1]]

        return {
            "states": list(self.state_names), "bounds": list(self.bounds),
            "clearance": self.clearance,
            "obstacles": {k: coords(p) for k, p in self.obstacles.items()},
            "implicit_obstacles": list(self.implicit),
            "cells": [{"index": c.index, "vertices": coords(c.polygon), "label": sorted(c.label),
                       "centre": c.centre.tolist()} for c in self.cells],
            "graph": {"nodes": len(self.cells),
                      "edges": [[int(u), int(v), round(float(d["weight"]), 12)]
                                for u, v, d in sorted(self.graph.edges(data=True))]},
        }

    def __repr__(self) -> str:
        return (f"Workspace(states={self.state_names}, obstacles={len(self.obstacles)}, "
                f"cells={len(self.cells)}, adjacencies={self.graph.number_of_edges()})")


# ------------------------------------------------------------------------------ geometry helpers

def clip_rows(bounds, A2: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """The polygon ``{p in bounds : lower <= A2 p <= upper}`` (shapely; may be empty)."""
    xmin, xmax, ymin, ymax = bounds
    pts = [np.array(v, float) for v in ((xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax))]
    for a, lo, hi in zip(A2, lower, upper):
        for aa, bb in ((np.asarray(a, float), float(hi)), (-np.asarray(a, float), -float(lo))):
            out = []
            for k in range(len(pts)):
                P, Q = pts[k], pts[(k + 1) % len(pts)]
                fp, fq = aa @ P - bb, aa @ Q - bb
                if fp <= 0:
                    out.append(P)
                if (fp < 0 < fq) or (fq < 0 < fp):
                    out.append(P + (Q - P) * (fp / (fp - fq)))
            pts = out
            if len(pts) < 3:
                return Polygon()
    return Polygon([tuple(p) for p in pts]).buffer(0)


def planar_polygon(region, states: tuple[int, ...], bounds) -> tuple[Any, bool]:
    """(planar polygon or None, whether the region also has rows over other states).

    None when the region is not geometric in the plane of ``states`` (no planar row, or a row
    mixing position and other states)."""
    if isinstance(region, PolygonRegion):
        if tuple(region.states) != tuple(states):
            return None, False
        return region.polygon, False
    A = np.asarray(region.A, dtype=float)
    cols = np.zeros(A.shape[1], dtype=bool)
    cols[list(states)] = True
    planar = np.all(A[:, ~cols] == 0, axis=1)
    other = np.all(A[:, cols] == 0, axis=1)
    if not np.all(planar | other) or not planar.any():
        return None, False
    poly = clip_rows(bounds, A[planar][:, list(states)], region.lower[planar], region.upper[planar])
    return poly, bool(other.any())


def kept_false(safe) -> set[str]:
    """Atoms p with a top-level ``G (... & !p & ...)`` conjunct in the safe formula."""
    out: set[str] = set()

    def conj(f):
        return list(f.operands) if isinstance(f, And) else [f]

    if safe is None:
        return out
    for g in conj(safe):
        if isinstance(g, Always):
            stack = conj(g.operand)
            while stack:
                h = stack.pop()
                if isinstance(h, Always):
                    stack.extend(conj(h.operand))
                elif isinstance(h, Not) and isinstance(h.operand, Atom):
                    out.add(h.operand.name)
    return out


def kept_true(safe) -> set[str]:
    """Atoms p with a top-level ``G (... & p & ...)`` conjunct in the safe formula."""
    out: set[str] = set()
    if safe is None:
        return out
    for g in (list(safe.operands) if isinstance(safe, And) else [safe]):
        if isinstance(g, Always):
            stack = list(g.operand.operands) if isinstance(g.operand, And) else [g.operand]
            while stack:
                h = stack.pop()
                if isinstance(h, Always):
                    stack.append(h.operand)
                elif isinstance(h, And):
                    stack.extend(h.operands)
                elif isinstance(h, Atom):
                    out.add(h.name)
    return out


def region_columns(region) -> tuple[int, ...]:
    """The states a region constrains (its rows' non-zero columns, a polygon's plane)."""
    if isinstance(region, PolygonRegion):
        return tuple(region.states)
    return tuple(int(i) for i in np.flatnonzero(np.any(np.asarray(region.A) != 0, axis=0)))


def implicit_obstacles(safe, predicates: Mapping, regions: Mapping) -> dict[str, tuple[int, ...]]:
    """Predicates kept false by ``G !p`` whose region lies in exactly two states -> the states.

    Examples
    --------
    >>> import ltlplan
    >>> from ltlplan.planning.predicates import InsidePredicate
    >>> from ltlplan.systems import Polytope
    >>> regions = {"rock": Polytope([[1, 0, 0], [0, 1, 0]], [0, 0], [1, 1])}
    >>> preds = {"obs": InsidePredicate("obs", "rock")}
    >>> implicit_obstacles(ltlplan.parse("G (a & !obs)"), preds, regions)
    {'obs': (0, 1)}
    """
    out: dict[str, tuple[int, ...]] = {}
    for name in sorted(kept_false(safe)):
        p = predicates.get(name)
        if p is None or p.kind != "inside":
            continue
        cols = region_columns(regions[p.region])
        if len(cols) == 2:
            out[name] = cols
    return out


# ------------------------------------------------------------------------------ building

def _polygon_obstacle(region, states, bounds):
    poly, _ = planar_polygon(region, states, bounds)
    return poly


def build_workspace(section: Mapping | None, *, state_names, regions: Mapping, predicates: Mapping,
                    safe=None, cosafe=None, x0=None, trajectories: Mapping | None = None,
                    horizon: float = 100.0) -> Workspace | None:
    """The mission's workspace, or None when it has neither a section nor implicit obstacles
    (nor a non-convex polygon region).

    Parameters
    ----------
    section : mapping or None
        The checked ``workspace:`` section: ``states`` (two names), ``bounds`` (name ->
        [lo, hi]), ``clearance``, ``obstacles`` (name -> ``{polygon: [[x, y], ...]}`` or
        ``{box: {name: [lo, hi], ...}}``).
    state_names : sequence of str
    regions, predicates : the mission's tables
    safe, cosafe : Formula or None
        For the implicit obstacles and the goal checks.
    x0 : array (n,), optional
        Checked to lie in the free space.
    trajectories : mapping, optional
        Constant tracking references refine the cells (a square inside their tolerance disc).

    Raises
    ------
    WorkspaceError
        With the key path: a self-intersecting polygon, a polygon outside the bounds, the start
        inside an obstacle, a goal region covered by obstacles, implicit obstacles in
        different planes...
    """
    names = tuple(state_names)
    implicit = implicit_obstacles(safe, predicates, regions)
    nonconvex = {k: r for k, r in regions.items() if isinstance(r, PolygonRegion)}
    if section is None and not implicit and not nonconvex:
        return None
    if section is None and moving_tracks(predicates, trajectories, safe, cosafe):
        return None  # the cells cannot hold a moving reference: the old planner monitors them
    states = _plane_states(section, names, implicit, nonconvex)
    plane = (names[states[0]], names[states[1]])
    if section is not None:
        bd = section["bounds"]
        bounds = (*bd[plane[0]], *bd[plane[1]])
    else:
        bounds = _implicit_bounds(states, regions, predicates, safe, x0)
    B = box(bounds[0], bounds[2], bounds[1], bounds[3])
    obstacles = _section_obstacles(section, plane, bounds, B)
    for k in implicit:
        region = regions[predicates[k].region]
        poly = _polygon_obstacle(region, states, bounds)
        if poly is not None and not poly.is_empty:
            obstacles[k] = poly
    clearance = float(section["clearance"]) if section is not None else 0.0
    label_regions = _label_regions(regions, predicates, implicit, states, names, plane, bounds, B)
    refinements = _track_refinements(predicates, trajectories, states)
    ws = Workspace.from_geometry(states, plane, bounds, obstacles=obstacles, regions=label_regions,
                                 clearance=clearance, implicit=tuple(implicit),
                                 refinements=refinements)
    if x0 is not None and ws.cells and ws.locate(np.asarray(x0, float)[list(states)],
                                                  margin=1e-6) is None:
        # the start lies on a cut line: a small square around it refines the cells, so that
        # it lies strictly inside one cell
        p0 = np.asarray(x0, float)[list(states)]
        blocked = unary_union([B.exterior] + [o.buffer(clearance, join_style="mitre", mitre_limit=4.0)
                                              if clearance > 0 else o for o in obstacles.values()])
        h = 0.3 * float(blocked.distance(_point(p0)))
        h = min(h, 0.02 * max(bounds[1] - bounds[0], bounds[3] - bounds[2]))
        if h > 0:
            refinements["start"] = box(p0[0] - h, p0[1] - h, p0[0] + h, p0[1] + h)
            ws = Workspace.from_geometry(states, plane, bounds, obstacles=obstacles,
                                         regions=label_regions, clearance=clearance,
                                         implicit=tuple(implicit), refinements=refinements)
    if not ws.cells:
        raise WorkspaceError("the obstacles cover the whole workspace: no free space is left",
                             key="workspace" if section is not None else "specification.safe")
    if x0 is not None:
        _check_start(ws, np.asarray(x0, float)[list(states)], implicit, plane, bounds, B, clearance)
    _check_goals(ws, cosafe, predicates, label_regions, B)
    return ws


def _plane_states(section, names, implicit, nonconvex) -> tuple[int, ...]:
    """The indices of the two position states: the section's, the implicit obstacles' plane, or
    the first non-convex polygon region's."""
    if section is not None:
        return tuple(names.index(s) for s in section["states"])
    if implicit:
        planes = sorted(set(implicit.values()))
        if len(planes) > 1:
            which = ", ".join(f"{k} ({names[a]}, {names[b]})" for k, (a, b) in implicit.items())
            raise WorkspaceError(f"the implicit obstacles (G !p) lie in different planes: {which}",
                                 key="specification.safe",
                                 hint="add a workspace: section naming the two position states")
        return planes[0]
    return next(iter(nonconvex.values())).states


def _section_obstacles(section, plane, bounds, B) -> dict[str, Any]:
    """The obstacles of the ``workspace:`` section as polygons, checked."""
    obstacles: dict[str, Any] = {}
    if section is None:
        return obstacles
    for k, spec in section["obstacles"].items():
        key = f"workspace.obstacles.{k}"
        if "polygon" in spec:
            poly = Polygon([tuple(v) for v in spec["polygon"]])
            if not poly.is_valid or poly.area <= 0:
                raise WorkspaceError(f"obstacle `{k}` is not a simple polygon: "
                                     f"{explain_validity(poly)}", key=f"{key}.polygon",
                                     hint="list the vertices in order around the boundary, "
                                          "without crossing edges")
        else:
            b = spec["box"]
            poly = box(b[plane[0]][0], b[plane[1]][0], b[plane[0]][1], b[plane[1]][1])
        if not B.buffer(1e-9).covers(poly):
            raise WorkspaceError(f"obstacle `{k}` is not inside the workspace bounds "
                                 f"{list(bounds)}", key=key,
                                 hint="clip the obstacle to the bounds or widen the bounds")
        obstacles[k] = poly
    return obstacles


def _label_regions(regions, predicates, implicit, states, names, plane, bounds, B) -> dict[str, Any]:
    """The planar polygons of the regions that label the cells (every planar region except the
    implicit obstacles'), checked to lie in the plane and the bounds."""
    label_regions: dict[str, Any] = {}
    for rname, region in regions.items():
        if rname in {predicates[k].region for k in implicit}:
            continue
        if isinstance(region, PolygonRegion) and tuple(region.states) != tuple(states):
            raise WorkspaceError(f"region `{rname}` is in the plane of "
                                 f"({names[region.states[0]]}, {names[region.states[1]]}), the "
                                 f"workspace in ({plane[0]}, {plane[1]})", key=f"regions.{rname}")
        poly, _ = planar_polygon(region, states, bounds)
        if poly is None:
            continue
        if isinstance(region, PolygonRegion) or _is_polygon_region(region):
            whole, _ = planar_polygon(region, states, (-1e9, 1e9, -1e9, 1e9))
            if not B.buffer(1e-9).covers(whole):
                raise WorkspaceError(f"region `{rname}` is not inside the workspace bounds "
                                     f"{list(bounds)}", key=f"regions.{rname}")
        if not poly.is_empty:
            label_regions[rname] = poly
    return label_regions


def _track_refinements(predicates, trajectories, states) -> dict[str, Any]:
    """A square of side ``1.2 eps`` around each constant tracking reference in the plane."""
    refinements = {}
    for pname, p in predicates.items():
        if p.kind != "track" or trajectories is None:
            continue
        ref = trajectories[p.trajectory]
        H = getattr(ref, "H", None)
        if H is None or np.any(H) or not set(states) <= set(p.states):
            continue
        c = np.asarray(ref.z0, float)[list(states)]
        h = 0.6 * float(p.epsilon)
        refinements[pname] = box(c[0] - h, c[1] - h, c[0] + h, c[1] + h)
    return refinements


def _check_start(ws, p0, implicit, plane, bounds, B, clearance) -> None:
    """The start position must be outside every obstacle (with its clearance), in the bounds."""
    for k, poly in ws.inflated.items():
        if poly.buffer(0).covers(_point(p0)):
            key = f"workspace.obstacles.{k}" if k in ws.obstacles and k not in implicit \
                else f"predicates.{k}"
            what = "inside" if ws.obstacles[k].covers(_point(p0)) else \
                f"within the clearance ({clearance:g}) of"
            raise WorkspaceError(f"the initial position ({plane[0]}, {plane[1]}) = "
                                 f"{p0.tolist()} is {what} obstacle `{k}`", key="initial_state",
                                 hint=f"move the start out of `{k}` (see {key})")
    if not B.covers(_point(p0)):
        raise WorkspaceError(f"the initial position {p0.tolist()} is outside the workspace "
                             f"bounds {list(bounds)}", key="initial_state")


def _check_goals(ws, cosafe, predicates, label_regions, B) -> None:
    """Every goal region of the co-safe formula must keep some free area."""
    goals = _goal_atoms(cosafe)
    free_area = {r: sum(c.polygon.area for c in ws.cells if r in c.label) for r in label_regions}
    for pname in sorted(goals):
        p = predicates.get(pname)
        if p is None or p.kind != "inside" or p.region not in label_regions:
            continue
        if free_area[p.region] <= 1e-12 * B.area:
            raise WorkspaceError(f"the region `{p.region}` of goal `{pname}` is covered by "
                                 "obstacles (with their clearance): no free point is in it",
                                 key=f"regions.{p.region}",
                                 hint="move the region or the obstacles, or lower the clearance")


def moving_tracks(predicates: Mapping, trajectories: Mapping | None, *formulas) -> list[str]:
    """The tracking predicates of the formulas whose reference is not a constant point."""
    atoms: set[str] = set()
    for f in formulas:
        atoms |= _goal_atoms(f)
    out = []
    for nm in sorted(atoms):
        p = predicates.get(nm)
        if p is None or p.kind != "track":
            continue
        ref = (trajectories or {}).get(p.trajectory)
        H = getattr(ref, "H", None)
        if ref is None or H is None or np.any(H):
            out.append(nm)
    return out


def _point(p):
    return Point(float(p[0]), float(p[1]))


def _is_polygon_region(region) -> bool:
    return bool(getattr(region, "names", None)) and all(
        str(n).startswith("polygon ") or " polygon edge " in str(n) for n in region.names)


def _goal_atoms(cosafe) -> set[str]:
    if cosafe is None:
        return set()
    return {g.name for g in iter_subformulas(cosafe) if isinstance(g, Atom)}


def _implicit_bounds(states, regions, predicates, safe, x0) -> tuple[float, float, float, float]:
    """Without a section: the planar box of the regions kept true by the safe formula, else
    the bounding box of every planar region and the start, widened by 20 %."""
    big = (-1e6, 1e6, -1e6, 1e6)
    kept = [predicates[k].region for k in kept_true(safe)
            if k in predicates and predicates[k].kind == "inside"]
    boxes = []
    for r in kept:
        poly, _ = planar_polygon(regions[r], states, big)
        if poly is not None and not poly.is_empty:
            boxes.append(poly.bounds)
    if boxes:
        xs0, ys0, xs1, ys1 = zip(*boxes)
        b = (max(xs0), min(xs1), max(ys0), min(ys1))
        if b[0] < b[1] and b[2] < b[3] and max(abs(v) for v in b) < 1e6:
            return b
    pts = []
    for region in regions.values():
        poly, _ = planar_polygon(region, states, big)
        if poly is not None and not poly.is_empty and max(map(abs, poly.bounds)) < 1e6:
            x0_, y0_, x1_, y1_ = poly.bounds
            pts += [(x0_, y0_), (x1_, y1_)]
    if x0 is not None:
        pts.append(tuple(np.asarray(x0, float)[list(states)]))
    P = np.array(pts, float)
    lo, hi = P.min(axis=0), P.max(axis=0)
    pad = 0.2 * np.maximum(hi - lo, 1.0)
    return (float(lo[0] - pad[0]), float(hi[0] + pad[0]), float(lo[1] - pad[1]),
            float(hi[1] + pad[1]))
