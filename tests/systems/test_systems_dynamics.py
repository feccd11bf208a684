"""ControlAffine, Reference and the built-in models."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ltlplan.errors import ControllerError
from ltlplan.systems import ControlAffine, Reference, available_models, get_model
from ltlplan.systems.dynamics import finite_difference_jacobian


def _pendulum():
    f = lambda x: np.stack([x[..., 1], -np.sin(x[..., 0]) - 0.1 * x[..., 1]], axis=-1)  # noqa: E731
    g = lambda x: np.stack([np.zeros_like(x[..., 0]), 1.0 + 0.5 * np.cos(x[..., 0])], axis=-1)[..., None]  # noqa: E731
    return ControlAffine(f, g, ["th", "om"], ["tau"], name="pendulum")


def test_shapes_single_and_batch():
    s = _pendulum()
    assert (s.n, s.m) == (2, 1)
    x = np.array([0.3, -0.2])
    assert s.f(x).shape == (2,) and s.g(x).shape == (2, 1)
    X = np.random.default_rng(0).normal(size=(5, 2))
    assert s.f(X).shape == (5, 2) and s.g(X).shape == (5, 2, 1)
    U = np.ones((5, 1))
    np.testing.assert_allclose(s.xdot(X, U)[2], s.xdot(X[2], U[2]))
    np.testing.assert_allclose(s.xdot(x, [2.0]), [-0.2, -np.sin(0.3) + 0.02 + 2 * (1 + 0.5 * np.cos(0.3))])


def test_jacobians_fd_match_analytic():
    s = _pendulum()
    x = np.array([0.7, -0.4])
    jf, jg = s.jacobians(x)
    np.testing.assert_allclose(jf, [[0, 1], [-np.cos(0.7), -0.1]], atol=1e-8)
    np.testing.assert_allclose(jg[:, :, 0], [[0, 0], [-0.5 * np.sin(0.7), 0]], atol=1e-8)
    A, B = s.linearize(x, [2.0])
    np.testing.assert_allclose(A, jf + jg[:, :, 0] * 2.0, atol=1e-12)
    np.testing.assert_allclose(B, s.g(x))


def test_paper_model_analytic_jacobians_match_fd():
    p = get_model("paper")
    for x in ([0.0, 0.0], [0.4, -1.3], [-2.0, 0.7]):
        x = np.array(x)
        jf, jg = p.jacobians(x)
        np.testing.assert_allclose(jf, finite_difference_jacobian(p.raw[0], x, (2,)), atol=1e-7)
        np.testing.assert_allclose(jg, finite_difference_jacobian(p.raw[1], x, (2, 1)), atol=1e-7)


def test_models_registry():
    assert available_models() == ["double_integrator_2d", "paper"]
    d = get_model("double_integrator_2d", damping=0.5)
    assert d.state_names == ("px", "py", "vx", "vy") and d.input_names == ("ax", "ay")
    np.testing.assert_allclose(d.xdot(np.array([0, 0, 1.0, 2.0]), np.array([1.0, 0.0])), [1, 2, 0.5, -1])
    with pytest.raises(ControllerError, match="unknown model 'nope'.*paper"):
        get_model("nope")
    with pytest.raises(ControllerError, match="damping"):
        get_model("double_integrator_2d", damping=-1)
    with pytest.raises(ControllerError, match="bad parameters"):
        get_model("double_integrator_2d", mass=2)


def test_bad_shapes_and_non_vectorised():
    g = lambda x: np.ones(x.shape[:-1] + (2, 1))  # noqa: E731
    with pytest.raises(ControllerError, match=r"f returned shape \(3,\)"):
        ControlAffine(lambda x: np.ones(3), g, ["a", "b"], ["u"])
    # indexing x[0] instead of x[..., 0]: wrong on a batch
    with pytest.raises(ControllerError, match="vectorised|shape"):
        ControlAffine(lambda x: np.array([x[1], -x[0]]), g, ["a", "b"], ["u"])
    with pytest.raises(ControllerError, match="failed on the probe point"):
        ControlAffine(lambda x: 1 / 0, g, ["a", "b"], ["u"])
    with pytest.raises(ControllerError, match="duplicates"):
        ControlAffine(lambda x: x, g, ["a", "a"], ["u"])


def test_reference_linear_exact_and_global_time():
    H = [[0.0, 0.5], [-0.5, 0.0]]
    r = Reference.linear(H, [0.0, 0.5])
    ts = np.linspace(0, 20, 7)
    np.testing.assert_allclose(r.sample(ts), 0.5 * np.c_[np.sin(0.5 * ts), np.cos(0.5 * ts)], atol=1e-13)
    assert r.is_linear and r.dim == 2
    np.testing.assert_array_equal(r.H, H)
    # shifted start time: z(t0) = z0
    r2 = Reference.linear(H, [0.0, 0.5], t0=3.0)
    np.testing.assert_allclose(r2.sample(3.0), [0.0, 0.5])
    np.testing.assert_allclose(r2.sample(3.0 + np.pi), [0.5, 0.0], atol=1e-13)
    c = Reference.constant([1.0, -2.0])
    assert c.sample(np.array([0.0, 1e6])).shape == (2, 2)
    np.testing.assert_array_equal(c.h(np.zeros((4, 2))), np.zeros((4, 2)))


@pytest.mark.slow
def test_reference_general_matches_independent_solution():
    h = lambda z: np.stack([z[..., 1], -np.sin(z[..., 0])], axis=-1)  # noqa: E731
    r = Reference(h, [1.0, 0.0], t0=2.0)
    assert not r.is_linear and r.H is None
    ts = np.array([-3.0, 0.0, 2.0, 5.5, 12.0])
    ref = np.empty((ts.size, 2))
    for i, t in enumerate(ts):
        if t == 2.0:
            ref[i] = [1.0, 0.0]
            continue
        s = solve_ivp(lambda t, z: h(z), (2.0, t), [1.0, 0.0], method="Radau", rtol=1e-12, atol=1e-13)
        ref[i] = s.y[:, -1]
    np.testing.assert_allclose(r.sample(ts), ref, atol=1e-8)
    np.testing.assert_allclose(r.sample(5.5), ref[3], atol=1e-8)
    # later times extend the cache
    assert np.all(np.isfinite(r.sample(40.0)))


def test_reference_bad_input():
    with pytest.raises(ControllerError, match="expected \\(2, 2\\)"):
        Reference.linear([[1.0]], [0.0, 1.0])
    with pytest.raises(ControllerError, match="finite"):
        Reference(lambda z: z, [np.nan])
