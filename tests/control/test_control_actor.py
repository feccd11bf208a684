"""The actor's law (docs/theory/learning.md "Critic laws"): the paper's jump at events plus the
pull towards the critic's weights (``actor_pull``), so that the deployed actor is the policy the
critic learned."""

import math

import numpy as np
import pytest

from ltlplan.control import TrackingProblem
from ltlplan.control.actor_critic import BarrierActorCritic
from ltlplan.errors import ControllerError
from ltlplan.systems import ControlAffine, Polytope, Reference


def pendulum() -> ControlAffine:
    return ControlAffine(lambda x: np.stack([x[..., 1], -np.sin(x[..., 0]) - 0.2 * x[..., 1]], axis=-1),
                         lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)).copy(),
                         ["th", "om"], ["u"], name="pendulum")


PROB = TrackingProblem(pendulum(), Reference.constant([2.0, 0.0]), Polytope.box([-4, -4], [4, 4]))
X0 = np.array([0.5, 0.0])
GRID = np.array([[a, b] for a in np.linspace(1.0, 3.0, 9) for b in np.linspace(-1.0, 1.0, 9)])


def learned(sampling: str, **kw) -> BarrierActorCritic:
    """The pendulum of bench/controller_costs.py, 40 s of the paper's gradient law from the LQR
    warm start linearised at the centre, 0, far from the target th = 2 (``warm_start_at:
    centre``; the default's, at the reference, is near the answer): the critic moves."""
    ctrl = BarrierActorCritic(Q=10.0, init="lqr", critic_law="gradient", sampling=sampling,
                              warm_start_at="centre",
                              exploration=dict(amplitude=0.5, until=20.0), **kw)
    res = ctrl.learn(PROB, X0, 40.0)
    assert res.stop_reason == "duration"
    return ctrl


def policy_gap(ctrl: BarrierActorCritic) -> float:
    """max |actor - critic's greedy| on the grid, relative to max |greedy - u_d|."""
    ua, ug = ctrl.policy(0.0, GRID)[:, 0], ctrl.critic_policy(0.0, GRID)[:, 0]
    ud = ctrl.policy(0.0, np.array([2.0, 0.0]))[0]  # on the reference: the holding input
    return float(np.abs(ua - ug).max() / np.abs(ug - ud).max())


@pytest.mark.slow
@pytest.mark.parametrize("sampling", ["continuous", "event"])
def test_the_actor_follows_the_critic_and_lags_without_the_pull(sampling):
    moved = learned(sampling)
    th_c0 = np.asarray(BarrierActorCritic(Q=10.0, init="lqr", critic_rate=0.0, actor_rate=0.0,
                                          warm_start_at="centre",
                                          exploration=None, sampling="continuous")
                       .learn(PROB, X0, 0.1).critic_weights)
    # the critic learned something (else the check below says nothing)
    assert np.abs(moved.critic_weights_ - th_c0).max() > 0.1 * np.abs(th_c0).max()
    assert policy_gap(moved) < 1e-3
    np.testing.assert_allclose(moved.actor_weights_, moved.critic_weights_, rtol=1e-3)
    # the paper's jump alone (step ~ |Psi|^2, one direction per sample) leaves the actor behind
    lag = learned(sampling, actor_pull=0.0)
    assert policy_gap(lag) > 0.05


@pytest.mark.slow
@pytest.mark.parametrize("sampling", ["continuous", "event"])
def test_a_linear_actor_is_pulled_towards_the_least_squares_fit_of_the_critics_policy(sampling):
    # a linear feedback cannot equal the greedy policy (the barrier map is not linear), so the
    # gap stays finite; without the pull it is four times larger (measured 0.22-0.26 vs 0.05)
    pulled = policy_gap(learned(sampling, actor_basis="linear"))
    lag = policy_gap(learned(sampling, actor_basis="linear", actor_pull=0.0))
    assert pulled < 0.1 and pulled < lag / 3


def test_the_pull_is_integrated_exactly_over_the_time_between_updates():
    """With a frozen critic and a negligible jump, th_u(T) = th_c + e^{-k T} (th_u(0) - th_c)
    whatever the number or spacing of the events."""
    th_c = np.array([13.0, 6.0, 7.0])
    th_u0 = np.array([10.0, 2.0, 9.0])
    for sampling, k in (("continuous", 0.7), ("event", 0.7), ("event", 3.0)):
        # the static rule: it samples often enough here for several updates (the model rule
        # holds the input for most of the 2 s, 2 events)
        ctrl = BarrierActorCritic(Q=10.0, critic_rate=0.0, actor_rate=1e-14, actor_pull=k, exploration=None,
                                  sampling=sampling, backup="none", trigger="lipschitz")
        res = ctrl.learn(PROB, X0, 2.0, initial_weights=(th_c, th_u0))
        t_last = float(res.event_times[-1]) if sampling == "event" else float(res.t[-1])
        np.testing.assert_allclose(res.actor_weights, th_c + math.exp(-k * t_last) * (th_u0 - th_c),
                                   rtol=1e-9)
        assert res.n_events >= 3  # updates at t0 and at least two later samples
    # actor_rate = 0 freezes the actor, pull included
    ctrl = BarrierActorCritic(Q=10.0, critic_rate=0.0, actor_rate=0.0, exploration=None, backup="none")
    res = ctrl.learn(PROB, X0, 2.0, initial_weights=(th_c, th_u0))
    np.testing.assert_array_equal(res.actor_weights, th_u0)


@pytest.mark.parametrize("bad", [-1.0, float("nan"), "fast", None])
def test_actor_pull_is_validated(bad):
    with pytest.raises(ControllerError, match=r"actor_pull must be a number >= 0.*got"):
        BarrierActorCritic(actor_pull=bad).check_params()
    BarrierActorCritic(actor_pull=math.inf).check_params()
