"""Every mission in missions/ loads; the paper example has the paper's numbers."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import ltlplan
from ltlplan.cli import main

MISSIONS = sorted((pathlib.Path(__file__).resolve().parents[2] / "missions").glob("*.yaml"))


def _load(path):
    return ltlplan.load_mission(path)


def test_missions_found():
    assert {p.name for p in MISSIONS} >= {"paper_example.yaml"}


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.name)
def test_mission_loads_and_checks(path, capsys):
    m = _load(path)
    assert m.name == path.stem
    assert m.initial_state.shape == (m.system.n,)
    assert main(["check", str(path)]) == 0
    assert f"mission {m.name}: valid" in capsys.readouterr().out


def test_paper_example_numbers():
    m = _load(MISSIONS[[p.name for p in MISSIONS].index("paper_example.yaml")])
    assert m.state_names == ("x1", "x2")
    x = np.array([0.3, -0.7])
    x1, x2 = x
    np.testing.assert_allclose(m.system.f(x), [-x1 + x2, -0.5 * x1 - 0.5 * x2 * (1 - (np.cos(2 * x1) + 2) ** 2)])
    np.testing.assert_allclose(m.system.g(x), [[0.0], [np.cos(2 * x1) + 2]])
    t = np.array([0.0, 1.0, 7.3])
    z = m.trajectories["z1"].sample(t)
    np.testing.assert_allclose(z, 0.5 * np.stack([np.sin(0.5 * t), np.cos(0.5 * t)], axis=1), atol=1e-9)
    box = m.regions["box30"]
    np.testing.assert_array_equal(box.A, np.eye(2))
    np.testing.assert_array_equal(box.lower, [-30, -30])
    np.testing.assert_array_equal(box.upper, [30, 30])
    assert m.predicates["p1"].epsilon == 0.6 and m.predicates["p1"].states == (0, 1)
    assert m.predicates["p3"].region == "box30"
    assert m.specification.cosafe_text == "F p2 & (!p2 U p1)"
    assert m.specification.safe_text == "G p3"
    assert m.specification.exclusive == (frozenset({"p1", "p2"}),)
    assert m.controller.params["Q"] == 800
    # locations point into the file
    line, col = m.where("predicates.p1.epsilon")
    text = MISSIONS[0].parent.joinpath("paper_example.yaml").read_text().splitlines()
    assert text[line - 1][col - 1:].startswith("0.6")


def test_check_summary_of_a_one_state_plant_reads_well():
    """`1 state`, `1 row`, and no `-0` (probe, session 4: `1 states`, `1 rows`, `z0 = [3.5, 1,
    -0, 0.45]` for a circle's velocity at phase 0)."""
    from ltlplan.cli.mission import summary
    from ltlplan.mission.loader import load_mission_text

    m = load_mission_text("""
system: {states: [x], inputs: [u], f: ["-x"], g: ["1"]}
initial_state: [0.0]
trajectories:
  set: {type: constant, point: [-0.0]}
regions:
  range: {type: box, bounds: {x: [-1, 1]}}
predicates:
  near: {track: set, epsilon: 0.1}
  inrange: {inside: range}
specification: {cosafe: "F near", safe: "G inrange"}
""")
    text = summary(m)
    assert "1 state (x), 1 input (u)" in text and "range (1 row," in text
    assert "z0 = [0]" in text and "-0" not in text
