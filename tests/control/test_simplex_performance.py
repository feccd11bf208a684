"""The Simplex switch's performance check (``certify_horizon``): learning must not make the
deployed policy costlier than the LQR warm start it replaces.

Costs are re-integrated independently of the controller: ``solve_ivp`` (RK45, rtol 1e-8) of the
plant in plant coordinates, ``J = int_0^T e^{-gamma t} (e_s^T Q e_s + R(mu)) dt`` with the
barrier coordinates of :class:`~ltlplan.control.barrier.BarrierTransform` and the saturated cost
``R`` of :func:`~ltlplan.control.actor_critic.saturation_cost` (``mu = u - u_d(z)`` with
feedforward).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ltlplan.control import TrackingProblem
from ltlplan.control.actor_critic import BarrierActorCritic, saturation_cost
from ltlplan.control.barrier import BarrierTransform
from ltlplan.control.feedforward import steady_input
from ltlplan.errors import ControllerError
from ltlplan.systems import ControlAffine, Polytope, Reference


def two_input() -> ControlAffine:
    """A nonlinear 2-input plant that is in none of the missions (vi's new plant)."""
    def f(x):
        x1, x2 = x[..., 0], x[..., 1]
        return np.stack([x1 + x2 - x1 ** 3, -x1 + 0.5 * x2 * np.sin(x1)], axis=-1)

    def g(x):
        G = np.zeros(x.shape[:-1] + (2, 2))
        G[..., 0, 0] = 1.0
        G[..., 0, 1] = 0.3
        G[..., 1, 1] = 1.0 + 0.5 * np.cos(x[..., 0])
        return G
    return ControlAffine(f, g, ["x1", "x2"], ["u1", "u2"], name="2-input")


def pendulum(damping: float = 0.1) -> ControlAffine:
    return ControlAffine(lambda x: np.stack([x[..., 1], -np.sin(x[..., 0]) - damping * x[..., 1]], axis=-1),
                         lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)).copy(),
                         ["th", "om"], ["u"], name="damped pendulum")


def cost(prob, ctrl, x0, weights, T=10.0):
    """Independent discounted cost of the actor with ``weights`` (the controller's own input map)."""
    S = ctrl._S
    tr = BarrierTransform(prob.safe_set, prob.system.n)
    f, g, lam = prob.system.f, prob.system.g, S.lam

    def pol(t, x):
        return S.input_at(t, S.actor_v(S.X_of(t, x), weights))

    def running(t, x, u):
        z = prob.reference.sample(t)
        e = tr.to_s(x, check=False) - tr.to_s(z, check=False)
        ud = steady_input(prob.system, prob.reference.raw, z)[0] if S.feedforward else np.zeros(u.size)
        mu = u - ud
        lv = np.maximum(lam - np.abs(ud), 1e-3 * lam) if S.feedforward else np.full(mu.size, lam)
        a = np.clip(mu / lv, -1 + 1e-15, 1 - 1e-15)
        R = sum(saturation_cost(np.array([lv[j] * np.arctanh(a[j])]), float(lv[j]), S.gamma1)
                for j in range(mu.size))
        return math.exp(-S.gamma * t) * (float(e @ S.Qm @ e) + R)

    def rhs(t, y):
        x = y[:-1]
        u = pol(t, x)
        return np.r_[f(x) + g(x) @ u, running(t, x, u)]

    sol = solve_ivp(rhs, (0.0, T), np.r_[x0, 0.0], rtol=1e-8, atol=1e-10)
    assert sol.success
    return float(sol.y[-1, -1])


CIRCLE = (TrackingProblem(two_input(), Reference.linear([[0, 1.0], [-1.0, 0]], [0.0, 0.8]),
                          Polytope.box([-3, -3], [3, 3])), np.array([0.3, 0.3]))


@pytest.mark.slow
def test_a_certified_but_costlier_learned_actor_is_not_deployed():
    """The 2-input circle (default settings, init lqr, 40 s): the learned actor passes the Bellman
    certificate but costs more than the warm start (measured +5.8 %); without the performance
    check it is deployed, with it (the default) the warm start is, and the deployed policy is not
    costlier than the warm start (independent re-integration)."""
    prob, x0 = CIRCLE
    warm = BarrierActorCritic(Q=10.0, init="lqr", critic_rate=0.0, actor_rate=0.0, exploration=None,
                              sampling="continuous")
    warm.learn(prob, x0, 1.0)
    Jw = cost(prob, warm, x0, warm.actor_weights_)
    old = BarrierActorCritic(Q=10.0, certify_horizon=0.0)
    r_old = old.learn(prob, x0, 40.0)
    assert any(m == "learned" for _, m, _ in r_old.simplex_switches)   # the certificate passes
    assert r_old.deployed == "learned" and old.deployed_ == "learned"
    J_old = cost(prob, old, x0, old.deployed_weights_)
    assert J_old > 1.02 * Jw                                            # and it is costlier
    new = BarrierActorCritic(Q=10.0)
    r_new = new.learn(prob, x0, 40.0)
    assert r_new.deployed == "backup" and new.deployed_ == "backup"
    assert any("performance checks" in n for n in r_new.notes)
    # policy() is the deployed policy: the warm start's input, not the learned actor's
    x = np.array([0.5, -0.2])
    assert np.allclose(new.policy(3.0, x), warm.policy(3.0, x), atol=1e-9)
    assert cost(prob, new, x0, new.deployed_weights_) <= 1.005 * Jw
    # the learned actor's weights are still there (a next stage starts from them)
    assert not np.allclose(new.actor_weights_, new.deployed_weights_)


@pytest.mark.slow
def test_a_cheaper_learned_actor_is_still_deployed():
    """Where learning helps it still does: the pendulum (damping 0.2) held at theta = 2 with the LQR
    linearised at the box centre (issue 9's case in bench/controller_costs.py: far from the
    linearisation point).  Measured: deployed learned, -7.7 % against the warm start (seeds 2 and
    3: -4.5 % and -7.3 %; seed 1: the performance check keeps the backup)."""
    prob = TrackingProblem(pendulum(0.2), Reference.constant([2.0, 0.0]), Polytope.box([-4, -4], [4, 4]))
    x0 = np.array([0.5, 0.0])
    kw = dict(Q=10.0, warm_start_at="centre")
    warm = BarrierActorCritic(**kw, init="lqr", critic_rate=0.0, actor_rate=0.0, exploration=None,
                              sampling="continuous")
    warm.learn(prob, x0, 1.0)
    ctrl = BarrierActorCritic(**kw)
    res = ctrl.learn(prob, x0, 40.0)
    assert res.deployed == "learned"
    assert cost(prob, ctrl, x0, ctrl.deployed_weights_) < 0.95 * cost(prob, warm, x0, warm.actor_weights_)


@pytest.mark.slow
def test_rollout_cost_matches_solve_ivp_on_the_model():
    """The engine's batched RK4 cost of a policy against solve_ivp of the same closed loop in the
    same (barrier) coordinates."""
    prob, x0 = CIRCLE
    ctrl = BarrierActorCritic(Q=10.0, critic_rate=0.0, actor_rate=0.0, exploration=None)
    ctrl.learn(prob, x0, 0.5)
    from ltlplan.control.critic import CriticEngine
    S = ctrl._S
    X0 = S.X_of(0.0, x0)
    eng = CriticEngine(S, X0, learning=False)
    th = ctrl.actor_weights_
    Xs = np.stack([X0, X0 + 0.1])
    J = eng.rollout_cost(Xs, [th, 0.5 * th], 3.0, steps=60)
    assert J.shape == (2, 2) and np.all(np.isfinite(J))
    for i, w in enumerate([th, 0.5 * th]):
        for j in range(2):
            def rhs(t, y, w=w):
                Xd, r = eng._closed_loop(y[None, :-1], w[None, :])
                return np.r_[Xd[0], math.exp(-S.gamma * t) * r[0]]
            sol = solve_ivp(rhs, (0.0, 3.0), np.r_[Xs[j], 0.0], rtol=1e-9, atol=1e-11)
            assert J[i, j] == pytest.approx(sol.y[-1, -1], rel=1e-4)


def test_certify_horizon_is_checked():
    with pytest.raises(ControllerError, match="certify_horizon"):
        BarrierActorCritic(certify_horizon=-1.0).check_params()
    with pytest.raises(ControllerError, match="certify_horizon"):
        BarrierActorCritic(certify_horizon=math.inf).check_params()
