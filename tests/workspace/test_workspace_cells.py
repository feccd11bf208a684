"""The convex cell decomposition: convex cells, no overlap, free space covered, exact labels,
adjacency graph; implicit obstacles; polygon regions."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from shapely.geometry import Point, Polygon, box
from shapely.ops import unary_union

from ltlplan.mission.loader import load_mission_text
from ltlplan.workspace import PolygonRegion, Workspace
from workspace_fixtures import maze, mission_text


def _random_map(seed: int):
    rng = np.random.default_rng(seed)
    obstacles, regions = {}, {}
    for i in range(6):
        x, y = rng.uniform(-8, 6, size=2)
        w, h = rng.uniform(0.3, 3, size=2)
        obstacles[f"o{i}"] = box(x, y, x + w, y + h)
    # a rotated triangle and an L-shaped (non-convex) obstacle, not only boxes
    obstacles["tri"] = Polygon([(2, -9), (5, -7.5), (2.5, -5)])
    obstacles["ell"] = Polygon([(-9, 7), (-5, 7), (-5, 8), (-8, 8), (-8, 9.5), (-9, 9.5)])
    for i in range(4):
        x, y = rng.uniform(-9, 7, size=2)
        regions[f"r{i}"] = box(x, y, x + rng.uniform(1, 3), y + rng.uniform(1, 3))
    regions["poly"] = Polygon([(4, 4), (9, 5), (6, 9)])
    return obstacles, regions


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_cells_partition_the_free_space_with_exact_labels(seed):
    obstacles, regions = _random_map(seed)
    ws = Workspace.from_geometry((0, 1), ("px", "py"), (-10, 10, -10, 10), obstacles=obstacles,
                                 regions=regions, clearance=0.2)
    free = box(-10, -10, 10, 10).difference(unary_union(list(ws.inflated.values())))
    cells = [c.polygon for c in ws.cells]
    # convex, no two overlap, together the free space
    assert all(abs(p.convex_hull.area - p.area) <= 1e-9 * p.area for p in cells)
    for i in range(len(cells)):
        for j in range(i + 1, len(cells)):
            assert cells[i].intersection(cells[j]).area <= 1e-9
    assert unary_union(cells).symmetric_difference(free).area <= 1e-7
    # the label of every cell is exactly the set of regions containing its points
    rng = np.random.default_rng(seed + 10)
    for c in ws.cells:
        x0, y0, x1, y1 = c.polygon.bounds
        for _ in range(5):
            p = Point(rng.uniform(x0, x1), rng.uniform(y0, y1))
            if c.polygon.buffer(-1e-6).contains(p):
                truth = {k for k, R in regions.items() if R.contains(p)}
                assert set(c.label) == truth
        # the H-representation describes the polygon
        assert c.contains(c.centre, margin=0.99 * c.radius)
    # the graph: an edge for each pair sharing a boundary segment, connected like free space
    G = ws.graph
    from shapely.geometry import LineString

    for u, v, d in G.edges(data=True):
        seg = LineString(d["segment"])
        assert seg.length == pytest.approx(d["length"]) and seg.length > 1e-9
        for c in (u, v):
            assert ws.cells[c].polygon.boundary.buffer(1e-7).covers(seg)
    for i in range(len(cells)):  # and no edge is missing
        for j in range(i + 1, len(cells)):
            if not G.has_edge(i, j):
                assert cells[i].buffer(1e-7).intersection(cells[j].boundary).length < 1e-6
    pieces = [g for g in getattr(free, "geoms", [free])]
    assert nx.number_connected_components(G) == len(pieces)


def test_obstacles_are_inflated_by_the_clearance():
    ws = Workspace.from_geometry((0, 1), ("px", "py"), (-5, 5, -5, 5),
                                 obstacles={"o": Polygon([(0, 0), (2, 0), (1, 2)])}, regions={},
                                 clearance=0.5)
    tri = ws.obstacles["o"]
    # every cell keeps the clearance from the obstacle as written
    for c in ws.cells:
        assert c.polygon.distance(tri) >= 0.5 - 1e-9


def test_maze_has_twenty_obstacles_and_connected_free_space():
    obstacles, regions = maze()
    assert len(obstacles) >= 20
    m = load_mission_text(mission_text(obstacles=obstacles, regions=regions, cosafe="F a",
                                       x0=(1, 1), bounds=(0, 20, 0, 12)))
    ws = m.workspace
    assert len(ws.obstacles) == len(obstacles)
    assert nx.is_connected(ws.graph)
    assert {frozenset(c.label) - {"floor"} for c in ws.cells} >= {frozenset({r}) for r in regions}


def test_implicit_obstacle_from_the_safe_formula():
    # no workspace section: G (on_floor & !blocked) with `blocked` over px, py is an obstacle
    text = mission_text(obstacles={}, regions={"goal": (5, 7, -1, 1), "rock": (-1, 1, -8, 6)},
                        cosafe="F goal", section=False, safe="G (on_floor & !rock)")
    m = load_mission_text(text)
    ws = m.workspace
    assert ws is not None and ws.implicit == ("rock",) and set(ws.obstacles) == {"rock"}
    assert all(c.polygon.intersection(ws.obstacles["rock"]).area == 0 for c in ws.cells)


def test_polygon_regions_convex_and_not():
    text = mission_text(obstacles={"o": (-1, 1, -1, 1)}, regions={}, cosafe="F room")
    text = text.replace("regions:\n", "regions:\n"
                        "  room: {type: polygon, vertices: [[4, 4], [7, 4], [7, 7], [4, 7]]}\n"
                        "  ell: {type: polygon, vertices: [[-8, -8], [-4, -8], [-4, -7], [-7, -7], "
                        "[-7, -4], [-8, -4]]}\n")
    text = text.replace("predicates:\n", "predicates:\n  room: {inside: room}\n  in_ell: {inside: ell}\n")
    m = load_mission_text(text)
    from ltlplan.systems import Polytope

    assert isinstance(m.regions["room"], Polytope) and m.regions["room"].k == 4
    ell = m.regions["ell"]
    assert isinstance(ell, PolygonRegion)
    assert ell.contains(np.array([-7.5, -5.0, 0, 0])) and not ell.contains(np.array([-5, -5.0, 0, 0]))
    assert m.letter(0.0, np.array([5.0, 5.0, 0, 0])) == {"room", "on_floor"}
    labels = {frozenset(c.label) for c in m.workspace.cells}
    assert frozenset({"floor", "ell"}) in labels and frozenset({"floor", "room"}) in labels
