"""Obstacles are never dropped and always watched: a thin wall is planned around, and a position
inside a workspace obstacle (inflated by the clearance) is a reported violation, never a
satisfied verdict, whatever the plan did."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, box

import ltlplan
import ltlplan.execute.runner as runner_module
from ltlplan.execute.monitor import DenseOutput, Margins, find_crossings
from ltlplan.mission.loader import load_mission_text

from workspace_fixtures import mission_text

GOAL = {"goal": (5, 8, -2, 1)}


def _chords(result) -> list[LineString]:
    xy = np.vstack([s.x[:, :2] for s in result.segments if len(s.x)])
    return [LineString([a, b]) for a, b in zip(xy[:-1], xy[1:]) if not np.array_equal(a, b)]


@pytest.mark.slow
@pytest.mark.parametrize("width", [2e-6, 1e-3])
def test_a_thin_wall_is_kept_by_the_planner_and_never_crossed(width):
    # main: a wall 2e-6 wide on a 20 x 20 map was filled over by the corridor stages' closing
    # (gaps under 2 eps = 5.7e-6 closed) and driven through, verdict SATISFIED
    m = load_mission_text(mission_text(obstacles={"wall": (0, width, -5, 5)}, regions=GOAL,
                                       cosafe="F goal", clearance=0.0), name="thin")
    plan = ltlplan.plan(m)
    wall = box(0, -5, width, 5)
    ys = np.linspace(-4.9, 4.9, 50)
    for st in plan.stages:  # no stage's safe set holds a point of the wall
        for y in ys:
            x = np.array([width / 2, y, 0.0, 0.0])
            assert not st.safe_set.contains(x), (st.index, y)
    result = ltlplan.run(m)
    assert result.satisfied, result.verdict
    assert not any(c.intersects(wall) for c in _chords(result))


def test_the_monitor_finds_where_a_step_enters_an_obstacle():
    ws = SimpleNamespace(inflated={"wall": box(0.0, -1.0, 0.1, 1.0)}, states=(0, 1), implicit=())
    mission = SimpleNamespace(predicates={}, trajectories={}, regions={}, workspace=ws)
    margins = Margins(mission)
    assert margins.names == ["obstacle wall"] and margins.obstacles == {"wall": 0}
    # signed distance: 0.5 outside on the left, -0.05 in the middle, 1-Lipschitz
    M = margins(np.zeros(3), np.array([[-0.5, 0.0], [0.05, 0.0], [0.05, 1.5]]))[:, 0]
    assert M == pytest.approx([0.5, -0.05, 0.5])
    # a chord from x = -1 to x = 1 in 1 s enters at t = 0.5 and leaves at t = 0.55
    d = DenseOutput.linear(0.0, np.array([-1.0, 0.0]), 1.0, np.array([1.0, 0.0]))
    times, unc = find_crossings(margins, d)
    assert unc == 0 and [round(t, 6) for t in times] == [0.5, 0.55]


@pytest.mark.slow
def test_a_plan_that_misses_an_obstacle_ends_in_a_reported_violation(monkeypatch, tmp_path):
    # the planner's safety net: the run is planned on the map without the wall (as if the plan
    # had dropped it), the mission's map has it; the monitor reports the entry
    free = load_mission_text(mission_text(obstacles={}, regions=GOAL, cosafe="F goal", clearance=0.0),
                             name="free")
    walled = load_mission_text(mission_text(obstacles={"wall": (-2, -1.5, -3, 3)}, regions=GOAL,
                                            cosafe="F goal", clearance=0.2), name="walled")
    real = runner_module._plan
    monkeypatch.setattr(runner_module, "_plan", lambda mission, **kw: real(free, **kw))
    result = ltlplan.run(walled, out_dir=tmp_path / "out")
    assert not result.satisfied and result.exit_code == 1
    v = result.violation
    assert v is not None and v.automaton == "workspace"
    assert "entered the workspace obstacle `wall` (inflated by the clearance 0.2)" in v.message
    # where the run stopped is inside the inflated wall, and the trace ends there
    inflated = walled.workspace.inflated["wall"]
    assert shapely.contains_xy(inflated.buffer(1e-6), v.x[0], v.x[1])
    last = result.segments[-1]
    assert last.t[-1] == pytest.approx(v.t)
