"""The event rules of ltlplan.control.triggers as parts: known answers on small LQ cases, the
registry; no ODE is integrated (the plant is a namespace of the maps a rule reads)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from ltlplan.control.actor_critic import BarrierActorCritic
from ltlplan.control.state import Held
from ltlplan.control.triggers import (TRIGGERS, LipschitzTrigger, ModelTrigger, Trigger, TriggerContext,
                                      get_trigger, resolve_trigger, trigger_names)
from ltlplan.control.trigger import ball_radius
from ltlplan.errors import ControllerError


def _plant(k=2, Q=None, v_of=None, ff=False, ud=None):
    Q = np.eye(k) if Q is None else Q
    return SimpleNamespace(k=k, i_z=slice(k, 2 * k), ff=ff, eQe_of=lambda e: float(e @ Q @ e),
                           v_tilde=lambda X, th, Pk: v_of(X), ud_of=lambda z: ud,
                           lam_of=lambda u: np.maximum(3.0 - np.abs(u), 3e-3))


def _live(v, R=0.0, lv=None):
    return lambda X, z: (np.asarray(v, float), None, R, None, None, None, lv)


def _R(u, lam, gamma1):
    """R(u) = 2 gamma1 int_0^u lambda atanh(w / lambda) dw, by quadrature (an independent reference)."""
    return sum(2 * gamma1 * scipy.integrate.quad(lambda w: lam * math.atanh(w / lam), 0.0, uj,
                                                 epsabs=1e-14, epsrel=1e-13)[0] for uj in u)


def test_registry_names_and_typos():
    assert trigger_names() == ("auto", "lipschitz", "model")
    assert get_trigger("lipschitz") is LipschitzTrigger and get_trigger("model") is ModelTrigger
    with pytest.raises(ControllerError, match=r"unknown trigger 'lipshitz'; valid: 'auto', 'lipschitz', 'model'"):
        get_trigger("lipshitz")
    assert resolve_trigger("auto", True) == "model" and resolve_trigger("auto", False) == "lipschitz"
    assert resolve_trigger("lipschitz", True) == "lipschitz"


def test_a_new_rule_is_one_class_and_one_registration(monkeypatch):
    class Periodic(Trigger):   # fires every 0.1 s after the sample
        name = "every-tenth"

        def arm(self, t, y, X, Xv, th_a):
            self.t_k = t

        def condition(self, t, y, X, e, dd):
            return t - self.t_k - 0.1

    with pytest.raises(ControllerError, match="trigger must be one of"):
        BarrierActorCritic(trigger="every-tenth").check_params()
    monkeypatch.setitem(TRIGGERS, Periodic.name, Periodic)
    BarrierActorCritic(trigger="every-tenth").check_params()
    assert "every-tenth" in trigger_names()
    rule = get_trigger("every-tenth")(None)
    rule.arm(2.0, None, None, None, None)
    assert rule.condition(2.05, None, None, None, 0.0) < 0 < rule.condition(2.15, None, None, None, 0.0)


def test_lipschitz_rule_threshold_by_hand():
    held = Held.initial(np.zeros(3), 1, 2, lam=3.0, t0=0.0)
    held.R, held.qf = 0.4, 0.5
    ctx = TriggerContext(_plant(Q=np.diag([2.0, 1.0])), held, _live([0.0], R=0.4), [0.0], gamma1=2.0,
                         beta=0.3, floor=1e-7, hold_ref=False, lipschitz=1.5)
    rule = LipschitzTrigger(ctx)
    X = np.array([0.1, -0.2, 1.0, 0.0])
    rule.arm(0.0, np.concatenate([X, [0.0]]), X, X, None)
    assert (held.L, held.rho2, held.tH) == (1.5, math.inf, math.inf)
    held.X, held.e = X, X[:2]
    e = np.array([0.3, 0.1])                        # e^T Q e = 0.19 < q_f = 0.5
    thr = ((1 - 0.09) * 0.5 + 0.4) / (2.0 * 1.5 ** 2)
    for dd in (0.5 * thr, 2 * thr):
        assert rule.condition(1.0, None, X, e, dd) == pytest.approx(dd - thr, rel=1e-14)
    # the slack: max(budget, gamma1 L^2 floor) - gamma1 L^2 ||X_hat - X||^2
    Xn = X + np.array([0.01, 0.0, 0.0, 0.02])
    L2 = 2.0 * 2.25
    assert rule.slack(1.0, None, Xn, e, 0.4) == pytest.approx((0.91 * 0.5 + 0.4) - L2 * 5e-4, rel=1e-12)


def test_lipschitz_rule_measures_the_lqr_gain():
    """A linear actor v = -K X (K of the double integrator's Riccati equation, scipy): the
    measured bound is safety * ||K||_2 and the ball is the threshold's radius at that L."""
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    P = scipy.linalg.solve_continuous_are(A, B, 10 * np.eye(2), np.eye(1))
    K = np.hstack([B.T @ P, np.zeros((1, 2))])       # on X = [e; z_s]: no z_s terms
    held = Held.initial(np.zeros(3), 1, 2, lam=3.0, t0=0.0)
    held.R = 0.3
    ctx = TriggerContext(_plant(Q=10 * np.eye(2)), held, _live([0.0]), [0.0], gamma1=1.0, beta=0.3,
                         floor=1e-7, hold_ref=False, lipschitz="auto", lipschitz_safety=1.5)
    rule = LipschitzTrigger(ctx)
    rule.v_batch_for = lambda th: (lambda Pts: -Pts @ K.T)
    X = np.array([0.2, -0.1, 0.5, 0.0])
    rule.arm(0.0, np.concatenate([X, [0.0]]), X, X, None)
    L = 1.5 * np.linalg.norm(B.T @ P, 2)
    assert held.L == pytest.approx(L, rel=1e-6)
    eQe = 10 * (0.04 + 0.01)
    rho = ball_radius(((1 - 0.09) * eQe + 0.3) / L ** 2, 1e-7)
    assert held.rho2 == pytest.approx(rho ** 2, rel=1e-5) and held.tH == math.inf
    held.X = X
    # leaving the ball is an event even where the threshold allows the gap
    assert rule.condition(0.0, None, X, X[:2], 1.01 * held.rho2) > 0 > rule.condition(0.0, None, X, X[:2], 0.0)


@pytest.mark.parametrize("v_hat, v, lam", [(1.2, 0.7, 2.0), (-0.4, 1.9, 1.0), (2.5, -2.5, 3.0)])
def test_model_rule_slack_is_the_bregman_divergence_by_quadrature(v_hat, v, lam):
    k, gamma1, sigma = 1, 0.7, 0.8
    held = Held.initial(np.zeros(1), 1, k, lam=lam, t0=0.0)
    held.follow = True
    ctx = TriggerContext(_plant(k=1, Q=np.array([[3.0]]), v_of=lambda X: np.array([v])), held,
                         _live([v_hat], lv=lam), [0.0], gamma1=gamma1, beta=0.3, floor=1e-7,
                         hold_ref=True, model_decrease=sigma)
    rule = ModelTrigger(ctx)
    X = np.array([0.2, 1.0])
    uh, u = lam * math.tanh(v_hat / lam), lam * math.tanh(v / lam)
    D = _R([uh], lam, gamma1) - _R([u], lam, gamma1) - 2 * gamma1 * v * (uh - u)  # R'(u) = 2 gamma1 v
    expect = (1 - sigma) * (3.0 * 0.04 + _R([uh], lam, gamma1)) - D
    y = np.array([1.2, 1.0, 0.0])
    assert rule.slack(0.0, y, X, None, math.nan) == pytest.approx(expect, rel=1e-9, abs=1e-12)
    rule.arm(0.0, y, X, X, None)
    assert held.L is None and held.r0 == pytest.approx(3.0 * 0.04 + held.R)
    g = rule.condition(0.0, y, X, None, 1e9)          # a large gap: the floor does not bind
    assert g == pytest.approx(-expect / held.r0, rel=1e-9, abs=1e-12)
    # a gap under the floor keeps the input
    assert rule.condition(0.0, y, X, None, 0.0) == pytest.approx(min(-expect / held.r0, -1e-7), rel=1e-9)


def test_model_rule_dynamic_filter_and_the_live_feedforward():
    held = Held.initial(np.zeros(1), 1, 1, lam=3.0, t0=0.0)
    held.follow, held.r0 = True, 2.0
    ctx = TriggerContext(_plant(k=1, v_of=lambda X: np.array([0.0])), held, _live([0.0], lv=3.0), [0.0],
                         gamma1=1.0, beta=0.3, floor=0.0, hold_ref=True, model_decrease=0.5,
                         dyn_on=True, dyn_theta=2.0, i_eta=2)
    rule = ModelTrigger(ctx)
    X = np.array([1.0, 0.0])
    S = rule.slack(0.0, np.array([1.0, 0.0, 0.0]), X, None, 0.0)
    assert S == pytest.approx(0.5 * 1.0)            # the held input is the policy's: D = 0, R = 0
    y = np.array([1.0, 0.0, -3.0])                  # eta = -3: -(eta + theta S) / r0 = (3 - 1) / 2
    assert rule.condition(0.0, y, X, None, 10.0) == pytest.approx(1.0)
    # a zero-order hold of u_d(z_k) + mu_k against the live feedforward: mu outside the live bound
    held.follow, held.ud, held.u = False, np.array([0.0]), np.array([2.9])
    ctx.plant = _plant(k=1, v_of=lambda X: np.array([0.0]), ff=True, ud=np.array([-0.5]))
    assert rule.slack(0.0, np.array([1.0, 0.0, 0.0]), X, None, 0.0) == -math.inf
