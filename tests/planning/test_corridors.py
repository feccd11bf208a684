"""Stages on a workspace (ltlplan.planning.corridors): the rows the stages keep, the speed
states, and the two stage constructions on a map around a wall, checked geometrically."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import LineString, box

import ltlplan
import ltlplan.planning.geometric as geometric
from ltlplan.mission.loader import load_mission_text
from ltlplan.planning.corridors import ARRIVAL_FRACTION, MAX_HOP, other_rows, speed_states

WALL = """
system: {model: double_integrator_2d}
initial_state: {px: -5, py: 0, vx: 0, vy: 0}
workspace:
  states: [px, py]
  bounds: {px: [-8, 8], py: [-8, 8]}
  obstacles: {wall: {box: {px: [-1, 1], py: [-8, 5]}}}
regions:
  arena: {type: box, bounds: {px: [-8, 8], py: [-8, 8], vx: [-3, 3], vy: [-2, 2]}}
  goal: {type: box, bounds: {px: [4, 6], py: [-1, 1]}}
predicates:
  in_arena: {inside: arena}
  at_goal: {inside: goal}
specification: {cosafe: F at_goal, safe: G in_arena}
"""


#: points of the wall (positions; velocities at rest)
WALL_POINTS = np.array([[x, y, 0.0, 0.0] for x in np.linspace(-0.9, 0.9, 7)
                        for y in np.linspace(-7.9, 4.9, 27)])


@pytest.fixture(scope="module")
def wall():
    return load_mission_text(WALL)


def test_speed_states_of_a_double_integrator(wall):
    assert speed_states(wall, [0, 1], wall.initial_state) == (2, 3)


def test_other_rows_are_the_kept_regions_rows_off_the_plane(wall):
    rows, lo, hi, names = other_rows(wall, wall.workspace, {"in_arena"})
    A = np.array(rows)
    assert A.shape == (2, 4) and not A[:, :2].any()  # velocity rows only
    assert sorted(zip(lo, hi)) == [(-3.0, 3.0), (-2.0, 2.0)]
    assert other_rows(wall, wall.workspace, set())[0] == []


@pytest.mark.parametrize("corridors", [True, False])
def test_stages_go_around_the_wall_in_sets_that_chain(wall, corridors, monkeypatch):
    monkeypatch.setattr(geometric, "_CORRIDORS", corridors)
    p = ltlplan.plan(wall)
    obstacle = box(-1, -8, 1, 5)
    assert 0 < ARRIVAL_FRACTION < 1
    x = wall.initial_state
    assert p.stages[0].safe_set.contains(x)
    for k, st in enumerate(p.stages):
        P = st.safe_set
        z = np.asarray(st.reference.z0, float)
        assert P.contains(z)  # the waypoint at rest is strictly inside its set
        assert not np.any(P.contains(WALL_POINTS))  # no set meets the wall
        assert P.contains([z[0], z[1], 2.9, 1.9]) and not P.contains([z[0], z[1], 3.1, 0.0])
        if k + 1 < len(p.stages):  # the next stage starts inside its own set
            assert p.stages[k + 1].safe_set.contains(z)
            assert st.arrival_radius is not None and st.arrival_radius > 0
        if corridors and k + 1 < len(p.stages):
            # hops of at most MAX_HOP, each waypoint within MAX_HOP / 2 (a square) of its hop's end
            assert float(np.hypot(*(st.waypoint - x[:2]))) <= MAX_HOP * (1 + np.sqrt(2)) + 1e-9
        assert not LineString([tuple(x[:2]), tuple(z[:2])]).intersects(obstacle.buffer(-1e-9))
        x = z
    assert p.stages[-1].target in p.cosafe.accepting
    assert p.stages[-1].goal == "at_goal" or any(st.goal == "at_goal" for st in p.stages)
