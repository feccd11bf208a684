"""Reference points of the stages (ltlplan.planning.references) against independent checks."""

from __future__ import annotations

import numpy as np
import pytest

from ltlplan.errors import ControllerError
from ltlplan.planning.predicates import InsidePredicate
from ltlplan.planning.references import centre, goal_centre, region_intersection, rest_point
from ltlplan.systems import Polytope

from planning_fixtures import make_mission


def test_rest_point_keeps_rest_when_it_is_inside():
    P = Polytope.box([-1, -1, -2, -2], [1, 1, 2, 2])
    assert rest_point(P, {0: 0.5}).tolist() == [0.5, 0.0, 0.0, 0.0]


def test_rest_point_is_the_l1_closest_point_with_half_the_margin():
    # x2 + x3 must lie in (1, 3) and x3 in (-1, 4): rest (0, 0) is outside
    A = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1], [0, 0, 0, 1]]
    P = Polytope(A, [-5, -5, 1, -1], [5, 5, 3, 4])
    x = rest_point(P, {0: 1.0, 1: 2.0})
    assert x[:2].tolist() == [1.0, 2.0] and P.contains(x)
    nrm = np.linalg.norm(np.asarray(A, float), axis=1)
    margin = np.min(np.minimum(P.upper - P.A @ x, P.A @ x - P.lower) / nrm)
    # the largest margin with x0, x1 fixed: x2 + x3 = 2 gives 1/sqrt(2) on that row, and half of it
    assert margin == pytest.approx(0.5 / np.sqrt(2), rel=1e-6)
    # no sampled point with that margin is L1-closer to rest in the free states
    rng = np.random.default_rng(2)
    Y = np.column_stack([np.full(20000, 1.0), np.full(20000, 2.0), rng.uniform(-3, 5, (20000, 2))])
    m = np.min(np.minimum(P.upper - Y @ P.A.T, Y @ P.A.T - P.lower) / nrm, axis=1)
    ok = m >= margin - 1e-12
    assert ok.any()
    assert np.abs(x[2:]).sum() <= np.abs(Y[ok][:, 2:]).sum(axis=1).min() + 1e-9


def test_centre_sets_unconstrained_states_to_zero():
    P = Polytope([[1.0, 0, 0], [0, 1.0, 0]], [2, -4], [4, 0])
    assert centre(P).tolist() == [3.0, -2.0, 0.0]


def _mission(regions):
    preds = {k: InsidePredicate(k, k) for k in regions}
    return make_mission("F a", predicates=preds, regions=regions, x0=(0.0, 0.0))


def test_goal_centre_is_the_goal_midpoint_inside_the_kept_region():
    regions = {"a": Polytope.box([4, -1], [6, 1]), "arena": Polytope.box([-10, -10], [10, 10])}
    m = _mission(regions)
    assert goal_centre(m, {"a"}, ["a", "arena"]).tolist() == [5.0, 0.0]
    I = region_intersection(m, ["a", "arena"])
    assert I.contains([5.0, 0.5]) and not I.contains([3.0, 0.0])


def test_region_intersection_of_disjoint_regions_raises():
    m = _mission({"a": Polytope.box([0, 0], [1, 1]), "b": Polytope.box([2, 2], [3, 3])})
    with pytest.raises(ControllerError):
        region_intersection(m, ["a", "b"])
    assert region_intersection(m, []) is None
