"""Robustness: a mangled mission file gives a MissionError (or loads), never another exception."""

from __future__ import annotations

import pytest

from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan.errors import MissionError
from ltlplan.mission.loader import load_mission_text
from tiers import examples

BASE = """\
system:
  states: [x1, x2]
  inputs: [u]
  parameters: {k: 0.5}
  f: ["-x1 + x2", "-k*x1 - 0.5*x2*(1 - (cos(2*x1) + 2)**2)"]
  g: [["0"], ["cos(2*x1) + 2"]]
initial_state: {x1: 1.0, x2: -1.0}
trajectories:
  z1: {type: linear, H: [[0, 0.5], [-0.5, 0]], z0: [0, 0.5]}
  z2: {type: circle, center: [1, 1], radius: 0.5, omega: 1, phase: "pi/2"}
  z3: {type: expression, h: ["x2", "-x1"], z0: [1, 0]}
regions:
  box: {type: box, bounds: {x1: [-30, 30], x2: [-30, 30]}}
  poly: {type: polytope, A: [[1, 1], [1, -1]], lower: [-5, -5], upper: [5, 5]}
predicates:
  p1: {track: z1, epsilon: 0.6, states: [x1]}
  p2: {track: z2, epsilon: 0.6}
  p3: {inside: box}
  p4: {inside: poly}
specification:
  cosafe: "F p2 & (!p2 U p1)"
  safe: "G (p3 & p4)"
  exclusive: [[p1, p2]]
  constraints: ["!(p1 & p2)"]
controller: {name: barrier-actor-critic, params: {Q: 800}}
simulation: {stage_time: 10, seed: 3}
"""

PIECES = list("[]{}:,-'\"!&|()*#&*\n ") + ["0", "1e9", "-1", "x", "x1", "z1", "p1", "null", "true",
                                          "!!python/none", "&a", "*a", ".nan", "  ", "type: box", "G", "U"]


def _ok(text: str) -> None:
    try:
        load_mission_text(text, name="fuzz")
    except MissionError as exc:
        assert str(exc)  # a message
        assert exc.line is None or exc.line >= 1


def test_base_loads():
    m = load_mission_text(BASE, name="fuzz")
    assert set(m.predicates) == {"p1", "p2", "p3", "p4"}


@pytest.mark.slow
@settings(max_examples=examples(120), deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.integers(0, len(BASE) - 1), st.integers(0, 3), st.sampled_from(PIECES)),
                min_size=1, max_size=3))
def test_mutations_never_crash(edits):
    text = BASE
    for pos, cut, piece in edits:
        pos = min(pos, len(text))
        text = text[:pos] + piece + text[pos + cut:]
    _ok(text)


@pytest.mark.slow
@settings(max_examples=examples(40), deadline=None, derandomize=True)
@given(st.integers(0, BASE.count("\n") - 1), st.integers(0, 2))
def test_deleted_lines_never_crash(line, extra):
    lines = BASE.splitlines(keepends=True)
    _ok("".join(lines[:line] + lines[line + 1 + extra:]))
