"""Workspaces not made of boxes, end to end: slanted obstacles, random polygons (fixed seed), a
narrow slanted corridor.  Each run is satisfied and its trace is checked independently with
shapely against every obstacle as written (distance >= the clearance)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon
from shapely.ops import unary_union

import ltlplan
from ltlplan.mission.loader import load_mission_text

from workspace_fixtures import polygon_mission_text, random_convex_obstacles, rotated_rect

CLEARANCE = 0.25


def slanted():
    obstacles = {"tri": [(-2, -5), (1.5, -1), (-2.5, 2)],
                 "bar": rotated_rect(2.5, 2.5, 0.6, 4.5, -0.7)}
    regions = {"a": rotated_rect(-4.5, 4, 1.5, 1.5, 0.4), "b": rotated_rect(4.5, -3.5, 1.6, 1.6, 0.8)}
    return dict(obstacles=obstacles, regions=regions, cosafe="F (a & F b)", x0=(-4.5, -4.5),
                bounds=(-6, 6, -6, 6))


def random_polygons():
    free = [((-5, -5), 1.2), ((4.5, 4.5), 1.5)]
    obstacles = random_convex_obstacles(7, 5, (-6, 6, -6, 6), free)
    assert len(obstacles) == 5
    return dict(obstacles=obstacles, regions={"g": rotated_rect(4.5, 4.5, 1.4, 1.4, 0.5)},
                cosafe="F g", x0=(-5, -5), bounds=(-6, 6, -6, 6))


def narrow_corridor():
    # two walls with parallel slanted faces 1.1 apart (0.6 left after the clearance)
    obstacles = {"low": [(-6, 0.0), (1, -2.5), (1, -6), (-6, -6)],
                 "high": [(-6, 1.17), (2.1, -1.72), (6, -1.72), (6, 6), (-6, 6)]}
    return dict(obstacles=obstacles, regions={"g": [(3.5, -5), (5, -5), (5, -3.5), (3.5, -3.5)]},
                cosafe="F g", x0=(-5, 0.23), bounds=(-6, 6, -6, 6))


@pytest.mark.slow
@pytest.mark.parametrize("make", [slanted, random_polygons, narrow_corridor],
                         ids=["slanted", "random-polygons", "narrow-corridor"])
def test_non_box_workspace_end_to_end(make):
    spec = make()
    m = load_mission_text(polygon_mission_text(clearance=CLEARANCE, **spec), name=make.__name__)
    p = ltlplan.plan(m)
    ws = p.workspace
    inflated = unary_union(list(ws.inflated.values()))
    for st in p.stages:
        # each safe set is a rectangle (two two-sided position rows at right angles) off the
        # inflated obstacles
        A = st.safe_set.A[:, list(ws.states)]
        rows = A[np.any(A != 0, axis=1)]
        assert len(rows) == 2 and abs(float(rows[0] @ rows[1])) < 1e-9, st
        corners = _corners(st, ws)
        assert Polygon(corners).intersection(inflated).area < 1e-9
    res = ltlplan.run(m)
    assert res.satisfied, res.verdict
    xy = np.vstack([s.x[:, list(ws.states)] for s in res.segments if len(s.x)])
    written = unary_union([Polygon(v) for v in spec["obstacles"].values()])
    d = shapely.distance(shapely.points(xy), written)
    assert d.min() >= CLEARANCE - 1e-6
    x0, x1, y0, y1 = spec["bounds"]
    assert xy[:, 0].min() > x0 and xy[:, 0].max() < x1 and xy[:, 1].min() > y0 and xy[:, 1].max() < y1


def _corners(st, ws):
    """The rectangle of a stage from its two position rows (independent of the planner's
    polygons)."""
    S = st.safe_set
    cols = list(ws.states)
    idx = [i for i in range(S.k) if np.any(S.A[i, cols] != 0)]
    N = S.A[idx][:, cols]
    lo, hi = S.lower[idx], S.upper[idx]
    out = []
    for a, b in ((lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])):
        out.append(tuple(np.linalg.solve(N, [a, b])))
    return out
