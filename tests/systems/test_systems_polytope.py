"""Polytope: construction, validation, queries."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from ltlplan.errors import ControllerError
from ltlplan.systems import Polytope
from tiers import examples


def test_box_basics():
    P = Polytope.box([-30, -30], [30, 30])
    assert (P.k, P.n) == (2, 2) and P.is_full_rank
    np.testing.assert_array_equal(P.interior_point(), [0, 0])
    assert P.contains([29.9, -29.9]) and not P.contains([30, 0]) and P.contains([30, 0], strict=False)
    assert P.margin([29.0, 0.0]) == pytest.approx(1.0)
    assert P.margin([31.0, 0.0]) == pytest.approx(-1.0)
    X = np.array([[0, 0], [29, 0], [40, 0]])
    np.testing.assert_allclose(P.margin(X), [30, 1, -10])
    np.testing.assert_array_equal(P.contains(X), [True, True, False])


def test_margin_is_euclidean_distance_for_slanted_rows():
    P = Polytope([[1, 1], [1, -1]], [-2, -2], [2, 2])
    # distance of the origin to the face x + y = 2 is sqrt(2)
    assert P.margin([0, 0]) == pytest.approx(np.sqrt(2))
    assert P.chebyshev_radius() == pytest.approx(np.sqrt(2))


def test_interior_point_chebyshev_for_non_symmetric():
    # triangle-like: x >= 0, y >= 0, x + y <= 1 (with wide other sides)
    P = Polytope([[1, 0], [0, 1], [1, 1]], [0, 0, -10], [10, 10, 1])
    c = P.interior_point()
    assert P.contains(c)
    rho = 1 / (2 + np.sqrt(2))
    np.testing.assert_allclose(c, [rho, rho], atol=1e-8)


@pytest.mark.parametrize("kwargs, msg", [
    (dict(A=[[1, 0], [0, 1]], lower=[-1, 1], upper=[1, 1]), "row 1: lower = 1.0 is not below upper"),
    (dict(A=[[1, 0], [0, 1]], lower=[-1, -np.inf], upper=[1, 1]), "row 1: bounds must be finite"),
    (dict(A=[[1, np.nan], [0, 1]], lower=[-1, -1], upper=[1, 1]), "row 0: A has a non-finite"),
    (dict(A=[[0, 0], [0, 1]], lower=[-1, -1], upper=[1, 1]), "row 0: the row of A is zero"),
    (dict(A=[[1, 0], [1, 0]], lower=[-1, 2], upper=[1, 3]), "empty interior"),
    (dict(A=[[1, 0]], lower=[-1, -1], upper=[1, 1]), "1 rows but lower has 2"),
])
def test_validation(kwargs, msg):
    with pytest.raises(ControllerError, match=msg):
        Polytope(**kwargs)


def test_empty_interior_names_rows():
    with pytest.raises(ControllerError, match="lo-x.*hi-x|hi-x.*lo-x"):
        Polytope([[1, 0], [1, 0], [0, 1]], [-1, 2, -1], [1, 3, 1], names=["lo-x", "hi-x", "y"])


def test_rank_deficient_and_free_bounds():
    P = Polytope([[1.0, 0.0]], [-1], [1])
    assert not P.is_full_rank
    Q = P.with_bounds_for_free_states(100.0, ["x", "y"])
    assert Q.is_full_rank and Q.k == 2 and Q.names[-1] == "free bound on y"
    np.testing.assert_array_equal(Q.A[-1], [0, 1])
    assert Q.upper[-1] == 100
    assert Q.with_bounds_for_free_states() is Q


def test_intersect():
    P = Polytope.box([-1, -1], [1, 1]).intersect(Polytope([[1, 1]], [-0.5], [0.5]))
    assert P.k == 3 and P.contains([0.2, 0.2]) and not P.contains([0.5, 0.5])
    with pytest.raises(ControllerError, match="dimension"):
        P.intersect(Polytope.box([-1], [1]))


@settings(max_examples=examples(40), deadline=None, derandomize=True)
@given(st.lists(st.floats(-5, 5), min_size=2, max_size=2), st.floats(0.1, 3), st.floats(0.1, 3))
def test_margin_matches_bruteforce(x, wx, wy):
    P = Polytope.box([-wx, -wy], [wx, wy])
    x = np.array(x)
    expected = min(x[0] + wx, wx - x[0], x[1] + wy, wy - x[1])
    assert P.margin(x) == pytest.approx(expected, abs=1e-12)
    assert bool(P.contains(x)) == (expected > 0)
