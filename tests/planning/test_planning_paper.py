"""The paper's example (Section II-B): two stages, z1 avoiding p2 inside the box, then z2."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import ltlplan
from ltlplan.planning.letters import holds
from ltlplan.planning.weights import STAGE_COST

from planning_fixtures import paper_mission


def test_two_stages(paper):
    p = ltlplan.plan(paper)
    assert len(p.stages) == 2
    s1, s2 = p.stages
    assert (s1.goal, s1.trajectory, s1.avoid, s1.inside) == ("p1", "z1", ("p2",), ("p3",))
    assert (s2.goal, s2.trajectory, s2.avoid, s2.inside) == ("p2", "z2", (), ("p3",))
    assert s1.letter == frozenset({"p1", "p3"}) and s2.letter == frozenset({"p2", "p3"})
    assert s1.reference is paper.trajectories["z1"] and s2.reference is paper.trajectories["z2"]
    C = p.cosafe
    assert C.num_states == 4
    assert (s1.source, s1.target, s2.source) == (C.initial, C.step(C.initial, {"p1"}), s1.target)
    assert s2.target in C.accepting
    assert s1.safe_source == s1.safe_target == p.safe.initial
    # the safety set is the box (full rank, no free-state bounds added)
    for st in p.stages:
        np.testing.assert_array_equal(st.safe_set.A, np.eye(2))
        np.testing.assert_array_equal(st.safe_set.lower, [-30, -30])
        np.testing.assert_array_equal(st.safe_set.upper, [30, 30])
    assert p.hold_letter == frozenset({"p2", "p3"})
    assert p.warnings == ()


def test_guards_match_the_automaton(paper):
    p = ltlplan.plan(paper)
    C = p.cosafe
    for st in p.stages:
        for a in p.allowed_letters:
            assert holds(st.stay_guard, a) == (C.step(st.source, a) == st.source)
            assert holds(st.guard, a) == (C.step(st.source, a) == st.target)


def test_weights_match_geometry(paper):
    # stage 1: from x0 = (1, -1) to the circle of radius 0.5: sqrt(2) - 0.5 - eps
    # stage 2: from the circle z1 to the point (2, 2): 2 sqrt(2) - 0.5 - eps (grid: 201 points)
    p = ltlplan.plan(paper)
    w1 = STAGE_COST + math.sqrt(2) - 0.5 - 0.6
    w2 = STAGE_COST + 2 * math.sqrt(2) - 0.5 - 0.6
    assert p.stages[0].weight == pytest.approx(w1, abs=2e-3)
    assert p.stages[1].weight == pytest.approx(w2, abs=2e-3)
    assert p.cost == pytest.approx(p.stages[0].weight + p.stages[1].weight)


def test_json_round_trip(paper):
    p = ltlplan.plan(paper)
    d = json.loads(p.to_json())
    assert [s["goal"] for s in d["stages"]] == ["p1", "p2"]
    assert d["stages"][0]["avoid"] == ["p2"]
    assert d["hold_letter"] == ["p2", "p3"]
    assert d["automata"] == {"cosafe_states": 4, "safe_states": 2}
    assert d["stages"][0]["safe_set"]["upper"] == [30.0, 30.0]


def test_initial_state_already_tracking():
    # ||z1|| = 0.5 < eps: the origin already satisfies p1, stage 1 is complete at once
    p = ltlplan.plan(paper_mission(x0=(0.0, 0.0)))
    assert [s.goal for s in p.stages] == ["p1", "p2"]
    assert any("stage 1 is complete at once" in w for w in p.warnings)


def test_section_v_variant_with_an_obstacle():
    # Section V: F p2 & (!p2 U p1) & G !p3 with p3 an obstacle: stage 1 stays outside p2 and p3,
    # stage 2 outside p3; no region must hold, so no safety polytope (the run monitors them)
    m = paper_mission(safe="G !p3", box=0.2)  # p3: the box |x_i| <= 0.2 around the origin
    p = ltlplan.plan(m)
    s1, s2 = p.stages
    assert (s1.goal, s1.avoid, s1.inside, s1.safe_set) == ("p1", ("p2", "p3"), (), None)
    assert (s2.goal, s2.avoid, s2.inside, s2.safe_set) == ("p2", ("p3",), (), None)
    assert s1.letter == frozenset({"p1"}) and s2.letter == frozenset({"p2"})
