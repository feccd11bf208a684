"""Constant tracking goals on a workspace (probe, session 4).

The cell of a tracking point is a square of side ``1.2 eps`` (it refines the cells so that the
tracking letter has a cell); as a stage's safe set it held the point ``0.6 eps`` from four faces,
and the portal into it was a strip as thin (``|y| <= 0.06`` across the whole map), so the hold
sampled at every solver step, a Duffing oscillator on its phase plane hit the strip's face
after 50 s, and a double integrator visiting two tracking points failed at a corridor face after
a replan.  The tracking point is now an anchor of the corridor construction: each stage's safe
set is a corridor of the free space that keeps the automata in their states."""

from __future__ import annotations

import pytest

import json

import numpy as np
import shapely
from shapely.geometry import box

import ltlplan
from ltlplan.cli import main
from ltlplan.mission.loader import load_mission_text

SINGLE = """
name: track_ws
system:
  states: [px, py]
  inputs: [ux, uy]
  f: ["0", "0"]
  g: [["1", "0"], ["0", "1"]]
initial_state: [-1, 0]
trajectories:
  spot: {type: constant, point: [1, 0]}
regions:
  box: {type: box, bounds: {px: [-2, 2], py: [-2, 2]}}
  fast: {type: box, bounds: {px: [-0.3, 0.3], py: [1.5, 2]}}
predicates:
  there: {track: spot, epsilon: 0.1}
  in_box: {inside: box}
  obs: {inside: fast}
specification:
  cosafe: "F there"
  safe: "G (in_box & !obs)"
"""

TWO_POINTS = """
name: track_ws2
system: {model: double_integrator_2d, params: {damping: 0.5}}
initial_state: {px: -4, py: -4, vx: 0, vy: 0}
workspace:
  states: [px, py]
  bounds: {px: [-5, 5], py: [-5, 5]}
  clearance: 0.2
  obstacles:
    wall: {box: {px: [-0.5, 0.5], py: [-5, 2]}}
trajectories:
  spot1: {type: constant, point: {px: 3, py: -3, vx: 0, vy: 0}}
  spot2: {type: constant, point: {px: -3, py: 3, vx: 0, vy: 0}}
regions:
  arena: {type: box, bounds: {px: [-5, 5], py: [-5, 5], vx: [-2, 2], vy: [-2, 2]}}
  room: {type: box, bounds: {px: [3, 4.5], py: [3, 4.5]}}
predicates:
  s1: {track: spot1, epsilon: 0.2, states: [px, py]}
  s2: {track: spot2, epsilon: 0.2, states: [px, py]}
  r: {inside: room}
  ok: {inside: arena}
specification:
  cosafe: "F (s1 & F (r & F s2))"
  safe: "G ok"
simulation: {stage_time: 60, total_time: 300, hold_time: 5}
"""


def _inradius(stage, pos=(0, 1)):
    """Half the smallest width of the position part of a stage's safe set (its rows)."""
    P = stage.safe_set
    rows = [i for i in range(P.k) if np.any(P.A[i, list(pos)] != 0)
            and not np.any(np.delete(P.A[i], list(pos)))]
    return min(0.5 * (P.upper[i] - P.lower[i]) / np.linalg.norm(P.A[i, list(pos)]) for i in rows)


def test_tracking_goal_stage_is_a_wide_corridor_not_the_point_cell():
    plan = ltlplan.plan(load_mission_text(SINGLE))
    track = [s for s in plan.stages if s.goal == "there"]
    assert len(track) == 1 and track[0].trajectory == "spot"
    assert all(_inradius(s) > 1.0 for s in plan.stages)   # was 0.06 (the point's square)
    # the obstacle stays outside every stage's safe set
    obs = box(-0.3, 1.5, 0.3, 2.0)
    for s in plan.stages:
        P = s.safe_set
        corners = [(x, y) for x in np.linspace(-0.3, 0.3, 7) for y in np.linspace(1.5, 2.0, 6)]
        assert not any(P.contains(np.array(c)) for c in corners if obs.buffer(-1e-6).contains(
            shapely.Point(c)))


@pytest.mark.slow
def test_tracking_goal_run_holds_with_few_events(tmp_path):
    path = tmp_path / "track_ws.yaml"
    path.write_text(SINGLE)
    out = tmp_path / "out"
    assert main([str(path), "--out", str(out), "--no-plots", "--quiet"]) == 0
    rep = json.loads((out / "report.json").read_text())
    hold = rep["stages"][-1]
    assert hold["phase"] == "hold" and hold["final_goal_distance"] <= hold["epsilon"]
    assert hold["events_per_step"] < 0.5          # was 504 events in 506 steps


@pytest.mark.slow
def test_two_tracking_points_and_a_region_around_a_wall(tmp_path):
    path = tmp_path / "track_ws2.yaml"
    path.write_text(TWO_POINTS)
    out = tmp_path / "out"
    code = main([str(path), "--out", str(out), "--no-plots", "--quiet"])
    rep = json.loads((out / "report.json").read_text())
    assert code == 0 and rep["satisfied"], rep["verdict"]   # was a stop at a corridor face
    goals = [s["goal"] for s in rep["stages"] if s["phase"] == "stage" and s["goal"]]
    assert goals == ["s1", "r", "s2"]
    # the trace never touches the wall (as written, plus nothing: the clearance is 0.2)
    import csv
    rows = list(csv.DictReader(open(out / "trace.csv")))
    wall = box(-0.5, -5, 0.5, 2)
    xy = shapely.points([[float(r["x_px"]), float(r["x_py"])] for r in rows])
    assert float(np.min(shapely.distance(wall, xy))) > 0.1


DUFFING = """
name: duffing
system:
  states: [x, y]
  inputs: [u]
  parameters: {d: 0.3}
  f: ["y", "-d*y + x - x**3"]
  g: ["0", "1"]
initial_state: [-1.0, 0.0]
trajectories:
  right: {type: constant, point: [1.0, 0.0]}
regions:
  box: {type: box, bounds: {x: [-2, 2], y: [-2, 2]}}
  fast: {type: box, bounds: {x: [-0.3, 0.3], y: [1.5, 2]}}
predicates:
  at_right: {track: right, epsilon: 0.1}
  in_box: {inside: box}
  too_fast: {inside: fast}
specification:
  cosafe: "F at_right"
  safe: "G (in_box & !too_fast)"
simulation: {stage_time: 60, total_time: 60, hold_time: 5}
"""


@pytest.mark.slow
def test_duffing_between_its_wells_with_an_implicit_obstacle_in_its_phase_plane(tmp_path):
    """`G !too_fast` makes a workspace of the phase plane (x, y): the way from the left well to
    the right one used to be the strip |y| <= 0.06 (a speed bound of 0.06 over the hump)."""
    path = tmp_path / "duffing.yaml"
    path.write_text(DUFFING)
    out = tmp_path / "out"
    code = main([str(path), "--out", str(out), "--no-plots", "--quiet"])
    rep = json.loads((out / "report.json").read_text())
    assert code == 0 and rep["satisfied"], rep["verdict"]   # was a stop at the strip's face at 59.7 s
    assert rep["stages"][0]["t_end"] < 20.0
