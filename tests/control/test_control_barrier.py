"""Barrier transformation: inverse, derivatives, chain rule, identity, bad input."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from ltlplan.control import TrackingProblem
from ltlplan.control.barrier import (BarrierTransform, Polytope, TransformedDynamics, barrier,
                                     barrier_dq, barrier_inv, barrier_inv_dy)
from ltlplan.errors import ControllerError
from ltlplan.systems import ControlAffine, Reference, get_model
from tiers import examples

bounds = st.tuples(st.floats(-50, -0.01), st.floats(0.01, 50))


@pytest.mark.slow
@settings(max_examples=examples(200), deadline=None, derandomize=True)
@given(bounds, st.floats(0, 1), st.sampled_from([0.0, 1e-9, 1e-6, 0.5]))
def test_inverse_roundtrip_including_near_bounds(cC, frac, near):
    c, C = cC
    # interior point by fraction, and points within `near` (relative) of both bounds
    for q in (c + frac * (C - c), c + near * (C - c), C - near * (C - c)):
        if not c < q < C:
            continue
        y = barrier(q, c, C)
        assert np.isfinite(y)
        q2 = barrier_inv(y, c, C)
        assert abs(q2 - q) <= 1e-9 * (C - c) + 1e-12 * abs(q)
        assert c <= q2 <= C


def test_inverse_formula_matches_paper_sinh_form():
    c, C = -3.0, 5.0
    y = np.linspace(-20, 20, 81)
    paper = c * C * (np.exp(y / 2) - np.exp(-y / 2)) / (c * np.exp(y / 2) - C * np.exp(-y / 2))
    np.testing.assert_allclose(barrier_inv(y, c, C), paper, rtol=1e-12, atol=1e-12)
    dpaper = (C * c**2 - c * C**2) / (c**2 * np.exp(y) - 2 * c * C + C**2 * np.exp(-y))
    np.testing.assert_allclose(barrier_inv_dy(y, c, C), dpaper, rtol=1e-10)


@pytest.mark.slow
@settings(max_examples=examples(100), deadline=None, derandomize=True)
@given(bounds, st.floats(0.001, 0.999))
def test_derivatives_by_finite_differences(cC, frac):
    c, C = cC
    q = c + frac * (C - c)
    h = 1e-6 * min(q - c, C - q)
    fd = (barrier(q + h, c, C) - barrier(q - h, c, C)) / (2 * h)
    assert barrier_dq(q, c, C) == pytest.approx(fd, rel=1e-5)
    y = barrier(q, c, C)
    hy = 1e-5 * max(1.0, abs(y))
    fdy = (barrier_inv(y + hy, c, C) - barrier_inv(y - hy, c, C)) / (2 * hy)
    assert barrier_inv_dy(y, c, C) == pytest.approx(fdy, rel=1e-5, abs=1e-300)
    assert barrier_dq(q, c, C) * barrier_inv_dy(y, c, C) == pytest.approx(1.0, rel=1e-8)


def test_no_overflow_for_large_arguments():
    with np.errstate(over="raise", divide="raise", invalid="raise"):
        for y in (-1e5, -800.0, -40.0, 40.0, 800.0, 1e5):
            q = barrier_inv(np.array(y), -30.0, 30.0)
            assert -30.0 <= q <= 30.0
            d = barrier_inv_dy(np.array(y), -30.0, 30.0)
            assert d >= 0


def test_barrier_outside_is_an_error():
    with pytest.raises(ControllerError, match="not strictly inside"):
        barrier(np.array([0.0, 30.0]), -30.0, 30.0)
    T = BarrierTransform(Polytope.box([-1, -1], [1, 1]))
    with pytest.raises(ControllerError, match="not strictly inside"):
        T.to_s(np.array([1.5, 0.0]))


def test_r_from_interior_point_for_offset_box():
    T = BarrierTransform(Polytope.box([1, -4], [3, 0]))
    np.testing.assert_allclose(T.r, [-2, 2])
    np.testing.assert_allclose(T.c, [-1, -2])
    np.testing.assert_allclose(T.C, [1, 2])
    np.testing.assert_allclose(T.to_s(np.array([2.0, -2.0])), [0, 0])


def test_singular_AtA_gets_identity_rows_for_free_directions():
    P = Polytope([[1.0, 1.0], [2.0, 2.0]], [-1, -1], [1, 1])
    T = BarrierTransform(P)
    assert T.free_states == (0,) and T.k == 3 and T.k_barrier == 2
    x = np.array([[0.2, 0.1], [-40.0, 40.4], [1e4, -1e4 + 0.3]])
    s = T.to_s(x)
    np.testing.assert_allclose(s[:, 2], x[:, 0])                 # identity row: s = x_0
    np.testing.assert_allclose(T.to_x(s), x, rtol=1e-12, atol=1e-9)
    np.testing.assert_array_equal(T.D(s)[:, 2], 1.0)
    np.testing.assert_allclose(T.barrier_part(s), s[:, :2])
    # the old explicit bounds still work (a real constraint, chosen by the user)
    assert BarrierTransform(P.with_bounds_for_free_states(1e3)).free_states == ()


def test_free_state_dynamics_are_the_plain_ones():
    di = ControlAffine(lambda x: np.stack([x[..., 1], -x[..., 1]], axis=-1),
                       lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape + (1,)).copy(),
                       ["p", "v"], ["a"])
    P = Polytope([[1.0, 0.0]], [-2.0], [2.0])                     # velocity free
    prob = TrackingProblem(di, Reference.constant([0.0, 0.0]), P)
    T = TransformedDynamics(prob)
    x = np.array([0.7, -3.0])
    s = T.transform.to_s(x)
    assert s[1] == -3.0
    np.testing.assert_allclose(T.F(s)[1], 3.0)                    # vdot = -v, in plain units
    np.testing.assert_allclose(T.G(s)[1], [1.0])


def _fd_chain_rule(P, system, ref, x, u, z):
    """d/dt b(A x + r) by central differences in time along xdot, vs F(s) + G(s) u."""
    prob = TrackingProblem(system, ref, P)
    T = TransformedDynamics(prob)
    s = T.transform.to_s(x)
    xd = system.xdot(x, u)
    h = 1e-6
    fd = (T.transform.to_s(x + h * xd) - T.transform.to_s(x - h * xd)) / (2 * h)
    np.testing.assert_allclose(T.F(s) + T.G(s) @ u, fd, rtol=1e-6, atol=1e-8)
    zs = T.transform.to_s(z)
    zd = ref.h(z)
    fdz = (T.transform.to_s(z + h * zd) - T.transform.to_s(z - h * zd)) / (2 * h)
    np.testing.assert_allclose(T.f_d(zs), fdz, rtol=1e-6, atol=1e-8)
    # augmented: Xdot = [sdot - zdot_s; zdot_s]
    X = np.r_[s - zs, zs]
    Xd = T.F_aug(X) + T.G_aug(X) @ u
    np.testing.assert_allclose(Xd, np.r_[fd - fdz, fdz], rtol=1e-6, atol=1e-8)
    # batch = singles
    Xb = np.stack([X, 0.5 * X])
    np.testing.assert_allclose(T.F_aug(Xb)[1], T.F_aug(0.5 * X))
    np.testing.assert_allclose(T.G_aug(Xb)[1], T.G_aug(0.5 * X))


def test_chain_rule_box_paper_plant():
    ref = Reference.linear([[0, 0.5], [-0.5, 0]], [0, 0.5])
    _fd_chain_rule(Polytope.box([-2, -3], [2.5, 3]), get_model("paper"), ref,
                   np.array([1.9, -2.7]), np.array([0.7]), np.array([0.3, 0.4]))


def test_chain_rule_redundant_slanted_rows():
    P = Polytope([[1, 0, 0, 0], [0, 1, 0, 0], [1, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
                 [-5, -5, -6, -2, -2], [5, 5, 6, 2, 2])
    ref = Reference.linear(np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-1, 0, 0, 0], [0, -1, 0, 0]]) * 0.3,
                           [1, 0, 0, 0.3])
    x = np.array([4.0, 1.5, -1.9, 0.2])
    T = BarrierTransform(P)
    np.testing.assert_allclose(T.to_x(T.to_s(x)), x, atol=1e-12)
    np.testing.assert_allclose(T.project(T.to_s(x)), T.to_s(x), atol=1e-12)
    _fd_chain_rule(P, get_model("double_integrator_2d", damping=0.2), ref, x, np.array([0.5, -1.0]),
                   np.array([1.0, 0.2, -0.1, 0.3]))


def test_identity_without_safe_set():
    p = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]))
    T = TransformedDynamics(p)
    assert T.transform.identity
    x = np.array([0.3, -0.8])
    np.testing.assert_array_equal(T.transform.to_s(x), x)
    np.testing.assert_allclose(T.F(x), p.system.f(x))
    np.testing.assert_allclose(T.G(x), p.system.g(x))
