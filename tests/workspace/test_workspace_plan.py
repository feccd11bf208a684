"""Planning on a workspace: around obstacles, letters from geometry, stages whose safe sets are
convex and obstacle-free and overlap at the switch points; runs end to end."""

from __future__ import annotations

import json

import networkx as nx
import numpy as np
import pytest
import shapely
from shapely.geometry import Point, box
from shapely.ops import unary_union

import ltlplan
from ltlplan.cli import main
from ltlplan.mission.loader import load_mission_text
from ltlplan.workspace.model import clip_rows
from workspace_fixtures import maze, mission_text

WALL = {"wall": (-1, 1, -8, 6)}  # start at (-6, 0), goal beyond it: around its ends


def _stage_polygon(stage, ws):
    """The position part of a stage's safe set, rebuilt from its rows (independently)."""
    P = stage.safe_set
    pos = list(ws.states)
    rows = [i for i in range(P.k) if np.any(P.A[i, pos] != 0) and not np.any(np.delete(P.A[i], pos))]
    big = (-1e3, 1e3, -1e3, 1e3)
    return clip_rows(big, P.A[rows][:, pos], P.lower[rows], P.upper[rows])


def _trace_xy(result):
    return np.vstack([s.x[:, :2] for s in result.segments if len(s.x)])


def _obstacle_polygons(obstacles: dict):
    return [box(x0, y0, x1, y1) for (x0, x1, y0, y1) in obstacles.values()]


@pytest.mark.slow
def test_double_integrator_goes_around_a_wall_and_keeps_off_it(tmp_path):
    m = load_mission_text(mission_text(obstacles=WALL, regions={"goal": (5, 8, -2, 1)},
                                       cosafe="F goal"), name="wall")
    p = ltlplan.plan(m)
    ws = p.workspace
    # the planned path passes one of the wall's ends (|py| beyond the wall's extent there)
    pts = np.array([ws.cells[c].centre for c in p.cell_path])
    near = pts[np.abs(pts[:, 0]) <= 1.3]
    assert len(near) and np.all((near[:, 1] < -8) | (near[:, 1] > 6))
    # every stage's safe set is convex and free of the inflated wall
    wall = ws.inflated["wall"]
    for st in p.stages:
        poly = _stage_polygon(st, ws)
        assert poly.area > 0 and poly.intersection(wall).area <= 1e-9
    # consecutive safe sets overlap around the switch point with a positive margin
    for a, b in zip(p.stages, p.stages[1:]):
        if a.arrival_radius is None:
            continue
        ball = Point(*a.waypoint).buffer(a.arrival_radius)
        for st in (a, b):
            assert _stage_polygon(st, ws).buffer(-1e-9).contains(ball)
    result = ltlplan.run(m, out_dir=tmp_path / "out")
    assert result.satisfied, result.verdict
    assert (tmp_path / "out" / "map.png").stat().st_size > 10_000
    # independent check: every trace sample keeps a positive distance to the wall (shapely)
    xy = _trace_xy(result)
    d = shapely.distance(shapely.points(xy), unary_union(_obstacle_polygons(WALL)))
    assert d.min() > 0
    assert d.min() >= 0.3 - 1e-6  # the clearance, since the cells exclude the inflated wall


@pytest.mark.slow
def test_ten_disjoint_regions_letters_from_geometry(tmp_path, capsys):
    regions = {f"r{i}": (-9 + 3.6 * (i % 5), -7.6 + 3.6 * (i % 5), -8 + 12 * (i // 5),
                         -6.5 + 12 * (i // 5)) for i in range(10)}
    obstacles = {"o1": (-6, -4, -3, 3), "o2": (0, 2, -4, 2), "o3": (5, 7, -2, 4)}
    cosafe = " & ".join(f"F r{i}" for i in range(10))
    text = mission_text(obstacles=obstacles, regions=regions, cosafe=cosafe, x0=(-9, 0))
    path = tmp_path / "ten.yaml"
    path.write_text(text)
    m = ltlplan.load_mission(path)
    p = ltlplan.plan(m)
    assert p.cosafe.num_states == 1024
    goals = {st.goal for st in p.stages if st.goal}
    assert goals == set(regions)
    seen = list(p.allowed_letters) + [st.letter for st in p.stages] + [a for st in p.stages for a in st.steps]
    for a in seen:
        assert len(a & set(regions)) <= 1, a  # disjoint regions never share a letter
    assert p.search["explored"] < 1024 * len(p.workspace.cells)  # not the whole product
    # the CLI prints the plan and the cell path; no printed letter holds two regions
    assert main(["plan", str(path), "--json", str(tmp_path / "plan.json")]) == 0
    out = capsys.readouterr().out
    assert "cell path:" in out
    import re

    for letter in re.findall(r"\{[^{}]*\}", out):
        assert len(re.findall(r"\br\d\b", letter)) <= 1, letter
    doc = json.loads((tmp_path / "plan.json").read_text())
    assert doc["cell_path"] == list(p.cell_path)
    assert len(doc["workspace"]["cells"]) == len(p.workspace.cells)
    G = nx.Graph()
    G.add_weighted_edges_from(doc["workspace"]["graph"]["edges"])
    assert nx.is_path(G, doc["cell_path"]) or len(doc["cell_path"]) == 1


@pytest.mark.slow
def test_maze_visit_three_in_order_end_to_end():
    obstacles, regions = maze()
    assert len(obstacles) >= 20
    m = load_mission_text(mission_text(obstacles=obstacles, regions=regions,
                                       cosafe="F (a & F (b & F c))", x0=(1, 1),
                                       bounds=(0, 20, 0, 12)), name="maze")
    result = ltlplan.run(m)
    assert result.satisfied, result.verdict
    first = {}
    for step in result.steps:
        for nm in step.letter:
            first.setdefault(nm, step.t)
    assert first["a"] < first["b"] < first["c"]
    xy = _trace_xy(result)
    d = shapely.distance(shapely.points(xy), unary_union(_obstacle_polygons(obstacles)))
    assert d.min() > 0


def test_exclusive_still_overrides_geometry():
    # the two regions overlap; declaring them exclusive forbids the overlap's cells
    regions = {"a": (2, 6, -2, 2), "b": (4, 8, -2, 2)}
    text = mission_text(obstacles={}, regions=regions, cosafe="F (a & b)")
    m = load_mission_text(text)
    assert any(st.letter >= {"a", "b"} for st in ltlplan.plan(m).stages)
    m2 = load_mission_text(text.replace("  safe:", "  exclusive: [[a, b]]\n  safe:"))
    with pytest.raises(ltlplan.NoAcceptingPathError if hasattr(ltlplan, "NoAcceptingPathError")
                       else Exception):
        ltlplan.plan(m2)


def test_region_goal_reference_at_rest_with_velocity_bounds():
    # no workspace: the old planner's region goal, an arena that also bounds the velocities
    text = mission_text(obstacles={}, regions={"room": (4, 7, 4, 9)}, cosafe="F room", section=False)
    m = load_mission_text(text)
    assert m.workspace is None
    st = ltlplan.plan(m).stages[0]
    assert st.reference.z0.tolist() == [5.5, 6.5, 0.0, 0.0]  # centre of A, at rest
    # on a workspace: every waypoint is at rest too
    m2 = load_mission_text(mission_text(obstacles=WALL, regions={"room": (4, 7, 4, 9)}, cosafe="F room"))
    for st in ltlplan.plan(m2).stages:
        assert st.reference.z0[2:].tolist() == [0.0, 0.0]


UNICYCLE = """\
system:
  states: [px, py, th]
  inputs: [v, w]
  f: ["0", "0", "0"]
  g: [["cos(th)", "0"], ["sin(th)", "0"], ["0", "1"]]
initial_state: [-6, -6, 1.5]
regions:
  arena: {type: box, bounds: {px: [-10, 10], py: [-10, 10]%s}}
  A: {type: box, bounds: {px: [4, 7], py: [3, 8]}}
predicates:
  inside_arena: {inside: arena}
  in_a: {inside: A}
specification: {cosafe: F in_a, safe: G inside_arena}
"""


@pytest.mark.parametrize("th_bounds, expected", [("", 0.0), (", th: [1, 3]", None)])
def test_region_goal_reference_unicycle_heading(th_bounds, expected):
    m = load_mission_text(UNICYCLE % th_bounds)
    z = ltlplan.plan(m).stages[0].reference.z0
    assert z[:2].tolist() == [5.5, 5.5]
    if expected is not None:
        assert z[2] == expected  # the heading is free: its rest value, not an LP vertex
    else:  # bounded away from 0: the closest value strictly inside, well off the face
        assert 1.0 < z[2] < 3.0 and z[2] == pytest.approx(1.0 + 0.5 * 1.0)


def test_plan_json_and_networkx_graph_on_the_plan(tmp_path):
    m = load_mission_text(mission_text(obstacles=WALL, regions={"goal": (5, 8, -2, 1)},
                                       cosafe="F goal"))
    p = ltlplan.plan(m)
    assert isinstance(p.workspace.graph, nx.Graph)
    assert nx.is_path(p.workspace.graph, list(p.cell_path))
    d = json.loads(p.to_json())
    assert d["cell_path"] == list(p.cell_path) and d["workspace"]["obstacles"]["wall"]
    assert all("waypoint" in s for s in d["stages"])
