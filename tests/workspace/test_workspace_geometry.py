"""The cell geometry of ltlplan.workspace.geometry against independent computations (shapely
sampling, networkx visibility graphs, brute force)."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon, box

from ltlplan.workspace.cells import make_cell
from ltlplan.workspace.geometry import (NoCorridor, clear_path, clip_portal, corridor, funnel,
                                        inscribed_disc, polygon_polytope, portal)


def path_length(pts) -> float:
    return float(sum(np.hypot(*(np.asarray(b) - np.asarray(a))) for a, b in zip(pts, pts[1:])))


@pytest.mark.parametrize("poly", [box(0, 0, 4, 1), Polygon([(0, 0), (6, 0), (0, 3)]),
                                  Polygon([(0, 0), (4, -1), (5, 2), (2, 4), (-1, 2)])])
def test_inscribed_disc_is_inside_and_as_large_as_sampled(poly):
    c, r = inscribed_disc(poly)
    assert poly.buffer(1e-9).covers(Point(*c).buffer(r * (1 - 1e-9)))
    # no sampled interior point is deeper than r
    rng = np.random.default_rng(0)
    x0, y0, x1, y1 = poly.bounds
    pts = rng.uniform([x0, y0], [x1, y1], size=(4000, 2))
    depth = max(poly.exterior.distance(Point(*p)) for p in pts if poly.contains(Point(*p)))
    assert depth <= r + 1e-9
    assert depth >= 0.9 * r  # and the sampling comes close to it


def test_inscribed_disc_of_an_empty_set():
    c, r = inscribed_disc(box(0, 0, 1, 1).intersection(box(2, 2, 3, 3)))
    assert r == 0.0 and c.tolist() == [0.0, 0.0]


def test_funnel_equals_the_shortest_path_through_an_l_shaped_corridor():
    # cells [0,2]x[0,2] -> [0,2]x[2,6] -> [2,6]x[4,6]; portals: y = 2 (x in [0, 2]), x = 2 (y in [4, 6])
    start, goal = (1.0, 0.5), (5.0, 5.0)
    pts = funnel(start, goal, [((0.0, 2.0), (2.0, 2.0)), ((2.0, 6.0), (2.0, 4.0))])
    free = box(0, 0, 2, 6).union(box(2, 4, 6, 6))
    # independent: a visibility graph over the start, the goal and the inner corner (2, 4)
    nodes = [start, goal, (2.0, 4.0)]
    G = nx.Graph()
    for i, a in enumerate(nodes):
        for b in nodes[i + 1:]:
            if free.buffer(1e-9).covers(LineString([a, b])):
                G.add_edge(a, b, weight=float(np.hypot(b[0] - a[0], b[1] - a[1])))
    expect = nx.dijkstra_path_length(G, start, goal)
    assert path_length([p for p, _ in pts]) == pytest.approx(expect)
    assert all(free.buffer(1e-9).covers(LineString([a, b]))
               for (a, _), (b, _) in zip(pts, pts[1:]))


def test_clear_path_keeps_its_margin_and_is_no_longer_than_needed():
    free = box(0, 0, 10, 10).difference(box(4, 0, 6, 6))
    m = 1.0
    pts = clear_path((1, 1), (9, 1), free, (m,))
    assert pts is not None
    inner = free.buffer(-m + 1e-6, join_style="mitre")
    for a, b in zip(pts, pts[1:]):
        assert inner.buffer(2e-6).covers(LineString([tuple(a), tuple(b)]))
    # independently: around the wall's eroded corners (3, 7) and (7, 7)
    assert path_length(pts) == pytest.approx(2 * np.hypot(2, 6) + 4)
    # no margin fits through a 2 m gap at m = 1.5 ... but half of it does
    assert clear_path((1, 1), (9, 1), free.difference(box(4, 8, 6, 10)), (1.5,)) is None
    assert clear_path((1, 1), (9, 1), free.difference(box(4, 8, 6, 10)), (1.5, 0.75)) is not None


def test_clip_portal_keeps_the_margin_off_the_ends():
    eroded = [box(0, 0, 10, 10).buffer(-1.0, join_style="mitre")]
    e0, e1 = clip_portal(((0.0, 5.0), (10.0, 5.0)), eroded)
    assert sorted([e0[0], e1[0]]) == pytest.approx([1.0, 9.0])
    mid0, mid1 = clip_portal(((0.0, 5.0), (10.0, 5.0)), [box(0, 0, 1, 1).difference(box(0, 0, 1, 1))])
    assert mid0.tolist() == mid1.tolist() == [5.0, 5.0]


@pytest.mark.parametrize("angle", [0.0, 0.4, 1.1])
def test_corridor_is_a_rectangle_around_the_segment_inside_the_allowed_space(angle):
    free = box(-10, -10, 10, 10).difference(box(-1, 1.5, 1, 10))
    u = np.array([np.cos(angle), np.sin(angle)])
    a, b = -3 * u + [0, -1], 3 * u + [0, -1]
    R = corridor(a, b, free, 2.0)
    assert R.area > 0 and free.buffer(1e-9).covers(R)
    assert R.buffer(1e-9).covers(LineString([tuple(a), tuple(b)]))
    # a rectangle: four vertices, right angles
    V = np.asarray(R.exterior.coords)[:-1]
    assert len(V) == 4
    for i in range(4):
        e1, e2 = V[i] - V[i - 1], V[(i + 1) % 4] - V[i]
        assert abs(e1 @ e2) <= 1e-9 * np.linalg.norm(e1) * np.linalg.norm(e2)


def test_corridor_refuses_a_segment_on_the_boundary():
    with pytest.raises(NoCorridor):
        corridor((0, 0), (5, 0), box(0, 0, 10, 10), 2.0)


def test_portal_of_two_boxes_is_their_union_else_a_convex_set_in_both():
    ca = make_cell(0, box(0, 0, 2, 2), frozenset())
    cb = make_cell(1, box(2, 0, 4, 2), frozenset())
    assert portal(ca, cb, ((2, 0), (2, 2))).equals(box(0, 0, 4, 2))
    cc = make_cell(2, box(2, 1, 4, 3), frozenset())  # an L: the union is not convex
    P = portal(ca, cc, ((2, 1), (2, 2)))
    union = ca.polygon.union(cc.polygon)
    assert union.buffer(1e-9).covers(P)
    assert P.buffer(-1e-6).contains(Point(2, 1.5))  # around the shared edge's interior
    assert P.convex_hull.area == pytest.approx(P.area)


def test_polygon_polytope_agrees_with_shapely():
    poly = Polygon([(0, 0), (4, 0), (4, 2), (1, 3)])
    P = polygon_polytope(poly, [1, 2], 3)
    rng = np.random.default_rng(1)
    X = rng.uniform(-1, 5, size=(3000, 3))
    inside = np.array([poly.contains(Point(x[1], x[2])) for x in X])
    near = np.array([poly.exterior.distance(Point(x[1], x[2])) < 1e-6 for x in X])
    got = np.asarray(P.contains(X), dtype=bool)
    assert np.array_equal(got[~near], inside[~near])
    # the free state 0 gets a bound only when asked for
    assert not P.is_full_rank
    Q = polygon_polytope(poly, [1, 2], 3, free_state_bound=50.0, state_names=["z", "px", "py"])
    assert Q.is_full_rank and not Q.contains([60.0, 1.0, 1.0]) and Q.contains([40.0, 1.0, 1.0])
