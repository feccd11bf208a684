"""Fixtures shared by several test folders."""

from __future__ import annotations

import textwrap

import pytest

#: a double integrator in an arena with two fixed targets: `pa` near a = (1, 0), `pb` near
#: b = (1, 1), `inside` the arena
TWO_TARGETS = textwrap.dedent("""\
    name: NAME
    system: {model: double_integrator_2d}
    initial_state: {px: 0.0, py: 0.0, vx: 0.0, vy: 0.0}
    trajectories:
      a: {type: constant, point: {px: 1.0, py: 0.0, vx: 0.0, vy: 0.0}}
      b: {type: constant, point: {px: 1.0, py: 1.0, vx: 0.0, vy: 0.0}}
    regions:
      arena: {type: box, bounds: {px: [-5, 5], py: [-5, 5], vx: [-5, 5], vy: [-5, 5]}}
    predicates:
      pa: {track: a, epsilon: 0.2, states: [px, py]}
      pb: {track: b, epsilon: 0.2, states: [px, py]}
      inside: {inside: arena}
    """)


@pytest.fixture
def two_targets_mission(tmp_path):
    """``write(name, specification, extra="")``: the :data:`TWO_TARGETS` mission with that
    name, ``specification:`` (YAML flow text) and extra top-level lines, written to
    ``tmp_path / "<name>.yaml"``; returns the path."""
    def write(name: str, specification: str, extra: str = ""):
        path = tmp_path / f"{name}.yaml"
        path.write_text(TWO_TARGETS.replace("NAME", name) + f"specification: {specification}\n"
                        + textwrap.dedent(extra), encoding="utf-8")
        return path

    return write
