"""PlantModel (ltlplan.control.plant): the simulation's fast maps against the library's own
(BarrierTransform, TransformedDynamics, saturation_cost, Setup.input_at) and hand-computed
values; no ODE is integrated."""

import math

import numpy as np
import pytest

from ltlplan.control import TrackingProblem
from ltlplan.control.actor_critic import BarrierActorCritic, saturation_cost
from ltlplan.control.plant import PlantModel
from ltlplan.systems import ControlAffine, Polytope, Reference, get_model

CIRCLE = [[0.0, 0.5], [-0.5, 0.0]]


def _pendulum():
    return ControlAffine(lambda x: np.stack([x[..., 1], -np.sin(x[..., 0]) - 0.2 * x[..., 1]], -1),
                         lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)).copy(),
                         ["th", "om"], ["u"])


def _model(safe, ref=None, **kw):
    prob = TrackingProblem(get_model("paper"), ref or Reference.linear(CIRCLE, [0.0, 0.5]), safe)
    return PlantModel(BarrierActorCritic(**kw)._setup(prob))


SETS = {
    "box": Polytope.box([-3, -3], [3, 3]),
    "skew": Polytope([[1.0, 0.5], [0.0, 1.0], [1.0, -1.0]], [-3, -2, -4], [3, 2, 4]),   # k > n
    "strip": Polytope([[1.0, 1.0]], [-5], [5]),                                        # a free state
    "none": None,
}


@pytest.mark.parametrize("name", SETS)
def test_coordinates_match_the_barrier_transform(name):
    P = _model(SETS[name], tracking="paper")
    x = np.array([0.7, -0.4])
    z = np.array([0.1, 0.45])
    s = P.T.to_s(x)
    if not P.ident:   # without a safe set s = x: the simulation never asks for D(s)
        xs, Ds = P.xD_of_s(s)
        assert np.allclose(xs, x, atol=1e-12)
        assert np.allclose(Ds, P.T.D(s), rtol=1e-12)
    F, G, zsd, e, X, hz = P.plant_terms(s, z)
    assert np.allclose(F, P.dyn.F(s), rtol=1e-10) and np.allclose(G, P.dyn.G(s), rtol=1e-10)
    zs = P.T.to_s(z)
    assert np.allclose(e, s - zs) and np.allclose(X, np.concatenate([s - zs, zs]))
    assert np.allclose(hz, [0.5 * 0.45, -0.5 * 0.1])         # h(z) = M z of the circle
    assert np.allclose(zsd, P.dyn.f_d(zs), rtol=1e-10)
    y = np.concatenate([s, z, [9.0, 9.0]])                    # weights etc. after [s; z]
    X2, e2 = P.X_at(y)
    assert np.array_equal(X2, X) and np.array_equal(e2, e)
    assert P.sbar_max(y) == float(np.max(np.abs(s[:P.kb])))


def test_input_cost_against_saturation_cost_and_small_inputs():
    P = _model(SETS["box"], tracking="paper", input_bound=3.0, gamma1=2.0)
    for v in (np.array([0.7]), np.array([-40.0])):
        assert P.Rcost(v, 3.0) == pytest.approx(saturation_cost(v, 3.0, 2.0), rel=1e-12)
    # R = gamma1 v^2 (1 - a^2 / 6 + ...), a = v / lambda, for a small input (the closed form
    # cancels there: about 1e-8 relative); unbounded: gamma1 v^T v exactly
    a = 1e-4 / 3.0
    assert P.Rcost(np.array([1e-4]), 3.0) == pytest.approx(2.0 * 1e-8 * (1 - a * a / 6), rel=1e-6)
    assert P.Rcost(np.array([2.0]), None) == 8.0
    u = P.applied(np.array([30.0]), P.zero_m, 3.0)
    assert u[0] == pytest.approx(3.0 * math.tanh(10.0), rel=1e-15) and P.sat(np.array([1.5]), None)[0] == 1.5


def test_feedforward_input_and_its_bound():
    prob = TrackingProblem(_pendulum(), Reference.constant([2.0, 0.0]), Polytope.box([-4, -4], [4, 4]))
    S = BarrierActorCritic(tracking="feedforward", input_bound=3.0)._setup(prob)
    S.check_feedforward(0.0, 1.0)
    P = PlantModel(S)
    z = np.array([2.0, 0.0])
    ud = P.ud_of(z)
    assert np.allclose(ud, [math.sin(2.0)])                   # holds the pendulum at theta = 2
    assert P.ud_of(z.copy()) is ud                             # cached for the same z
    lv = P.lam_of(ud)
    assert np.allclose(lv, 3.0 - math.sin(2.0))
    v = np.array([0.8])
    assert np.allclose(P.applied(v, ud, lv), S.input_at(0.0, v), rtol=1e-14)


def test_omega_is_the_value_derivative_for_a_quadratic_value():
    P = _model(SETS["box"], tracking="paper", discount=0.3)
    rng = np.random.default_rng(1)
    X, Xd = rng.normal(size=4), rng.normal(size=4)
    M = rng.normal(size=(4, 4))
    M = M + M.T
    w = P.basis.weights_from_matrix(M)
    # V = X^T M X: Vdot - gamma V = 2 X^T M Xd - gamma X^T M X
    assert float(w @ P.omega_of(X, Xd)) == pytest.approx(2 * X @ M @ Xd - 0.3 * X @ M @ X, rel=1e-12)


@pytest.mark.parametrize("name", ["box", "skew", "none"])
def test_v_tilde_quadratic_shortcut_equals_the_features(name):
    P = _model(SETS[name], tracking="paper")
    rng = np.random.default_rng(2)
    th = rng.normal(size=P.basis.size)
    Pk = P.basis.matrix(th)[:P.k]
    Xt = np.concatenate([0.1 * rng.normal(size=P.k), P.T.to_s(np.array([0.2, 0.3]))])
    assert np.allclose(P.v_tilde(Xt, th, Pk), P.v_tilde(Xt, th, None), rtol=1e-10)
    assert np.allclose(P.v_tilde(Xt, th, None), P.S.actor_v(Xt, th), rtol=1e-14)


def test_eQe_diagonal_and_full():
    assert _model(SETS["box"], Q=[2.0, 3.0]).eQe_of(np.array([1.0, 2.0])) == 14.0
    Pf = _model(SETS["box"], Q=[[2.0, 1.0], [1.0, 3.0]])
    assert Pf.Q_diag is None and Pf.eQe_of(np.array([1.0, 2.0])) == 2 + 4 + 12.0
