"""Bad input gives a clear ControllerError / ControllerDivergedError, never NaNs."""

import inspect

import numpy as np
import pytest

from ltlplan import control
from ltlplan.control import TrackingProblem
from ltlplan.control.actor_critic import BarrierActorCritic
from ltlplan.control.basis import QuadraticBasis
from ltlplan.errors import ControllerDivergedError, ControllerError, LtlplanError
from ltlplan.systems import ControlAffine, Polytope, Reference, get_model

CIRCLE = [[0.0, 0.5], [-0.5, 0.0]]


def paper(box=30.0):
    return TrackingProblem(get_model("paper"), Reference.linear(CIRCLE, [0.0, 0.5]),
                           Polytope.box([-box, -box], [box, box]))


def test_errors_are_value_and_runtime_errors():
    assert issubclass(ControllerError, ValueError) and issubclass(ControllerError, LtlplanError)
    assert issubclass(ControllerDivergedError, RuntimeError)


@pytest.mark.parametrize("kwargs, msg", [
    (dict(input_bound=0.0), r"input_bound \(lambda\) must be a finite number > 0 or None.*got 0.0"),
    (dict(input_bound=-2), r"input_bound.*got -2"),
    (dict(input_bound=float("inf")), r"input_bound.*got inf"),
    (dict(beta=0.0), r"beta must be in \(0, 1\), got 0.0"),
    (dict(beta=1.0), r"beta.*got 1.0"),
    (dict(lipschitz_safety=0.9), r"lipschitz_safety must be a finite number >= 1, got 0.9"),
    (dict(trigger="fast"), r"trigger must be one of \['auto', 'lipschitz', 'model'\], got 'fast'"),
    (dict(model_decrease=1.0), r"model_decrease must be in \(0, 1\), got 1.0"),
    (dict(practical_fraction=-0.1), r"practical_fraction must be in \[0, 1\), got -0.1"),
    (dict(dynamic_theta=0.0), r"dynamic_theta must be None \(static trigger\) or a finite number > 0, got 0.0"),
    (dict(dynamic_rate=0.0), r"dynamic_rate must be a finite number > 0, got 0.0"),
    (dict(safety_guard=40.0), r"safety_guard must be None or in \[2, s_max\)"),
    (dict(discount=-0.1), r"discount must be a finite number >= 0, got -0.1"),
    (dict(gamma1=0), r"gamma1 must be a finite number > 0, got 0"),
    (dict(lipschitz="big"), r"lipschitz must be a finite number > 0 or 'auto', got 'big'"),
    (dict(actor_rate=2.5), r"actor_rate must be in \[0, 2\).*got 2.5"),
    (dict(critic_rate=-1.0), r"critic_rate.*got -1.0"),
    (dict(basis="cubic"), r"basis must be 'auto', 'quadratic', 'quadratic-error' or a Basis, got 'cubic'"),
    (dict(init="zeros"), r"init must be one of \['lqr', 'random', 'zero'\], got 'zeros'"),
    (dict(exploration={"amp": 1}), r"exploration: unknown keys \['amp'\]"),
    (dict(exploration={"amplitude": -1}), r"exploration.amplitude must be finite and >= 0, got -1"),
    (dict(sampling="sometimes"), r"sampling must be one of \['event', 'continuous', 'periodic'\]"),
    (dict(min_dwell=0.0), r"min_dwell must be a finite number > 0, got 0.0"),
    (dict(Q=[[1, 2], [0, 1]]), r"Q must be symmetric"),
    (dict(Q=-1.0), r"Q must be positive semidefinite"),
    (dict(Q="a lot"), r"Q must be a number, a vector or a square matrix"),
    (dict(s_max=100), r"s_max must be in \[1, 36\]"),
    (dict(seed=1.5), r"seed must be an integer, got 1.5"),
])
def test_check_params_names_parameter_and_value(kwargs, msg):
    ctrl = BarrierActorCritic(**kwargs)
    with pytest.raises(ControllerError, match=msg):
        ctrl.check_params()
    # learn validates too, before any work
    with pytest.raises(ControllerError, match=msg):
        ctrl.learn(paper(), np.array([1.0, -1.0]), 1.0)


def test_signature_lists_hyperparameters_and_stores_them_unchanged():
    sig = inspect.signature(BarrierActorCritic)
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in sig.parameters.values())
    for name in ("Q", "input_bound", "discount", "gamma1", "beta", "lipschitz", "critic_rate",
                 "actor_rate", "basis", "init", "exploration", "trigger_floor", "min_dwell",
                 "rtol", "atol", "max_step", "seed"):
        assert name in sig.parameters
    ex = {"amplitude": 2.0}
    c = BarrierActorCritic(exploration=ex, Q=[1.0, 2.0])
    assert c.exploration is ex and c.Q == [1.0, 2.0]
    with pytest.raises(TypeError):
        BarrierActorCritic(800.0)  # positional: not allowed
    BarrierActorCritic().check_params()
    control.get("barrier-lqr")().check_params()


def test_initial_state_on_or_outside_the_box():
    ctrl = BarrierActorCritic(Q=800.0)
    with pytest.raises(ControllerError, match=r"x0 = \[30.0, 0.0\] is not strictly inside.*row 0 \(x1\)"):
        ctrl.learn(paper(), np.array([30.0, 0.0]), 1.0)
    with pytest.raises(ControllerError, match=r"row 1 \(x2\) violated by 5"):
        ctrl.learn(paper(), np.array([0.0, -35.0]), 1.0)


def test_reference_outside_the_box():
    with pytest.raises(ControllerError, match=r"reference 'linear' leaves the safe set at t = 0 .*row 1 \(x2\) violated by 0.05"):
        BarrierActorCritic(Q=800.0).learn(paper(box=0.45), np.array([0.0, 0.0]), 10.0)


def test_singular_AtA_gets_an_identity_row():
    # x1 + x2 is bounded, the other direction is free: it stays in its own coordinate
    P = Polytope([[1.0, 1.0], [-1.0, -1.0]], [-5, -5], [5, 5])
    prob = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]), P)
    res = BarrierActorCritic().learn(prob, np.array([0.5, 0.0]), 1.0)
    assert res.stop_reason == "duration" and np.all(P.contains(res.x))


def test_basis_not_matching_the_state_dimension():
    with pytest.raises(ControllerError, match=r"critic basis has dimension 2 but the augmented state "
                                              r"X = \[e_s; z_s\] has dimension 4"):
        BarrierActorCritic(basis=QuadraticBasis(2)).learn(paper(), np.array([1.0, -1.0]), 1.0)
    with pytest.raises(ControllerError, match=r"Q has size 3 but e_s has k = 2"):
        BarrierActorCritic(Q=[1, 1, 1]).learn(paper(), np.array([1.0, -1.0]), 1.0)


def test_non_finite_state_during_integration():
    def f(x):  # drifts up at speed 1 and is undefined above x = 0.3
        return np.where(x > 0.3, np.nan, np.ones_like(x))

    plant = ControlAffine(f, lambda x: np.ones(x.shape + (1,)), ["x"], ["u"])
    prob = TrackingProblem(plant, Reference.constant([0.0]))
    # the holding input -1 exceeds the bound: the drift cannot be stopped (tracking="paper": no
    # feedforward check)
    ctrl = BarrierActorCritic(input_bound=0.1, exploration=None, tracking="paper")
    with pytest.raises(ControllerDivergedError, match=r"diverged at t = .*last finite state x = \[0\.(29|3)") as ei:
        ctrl.learn(prob, np.array([0.0]), 5.0)
    e = ei.value
    assert e.time is not None and 0 < e.time < 5 and np.isfinite(e.state).all()
    assert set(e.weights) == {"critic", "actor"}


def test_diverging_run_stops_with_a_message_instead_of_nans():
    # finite-time blow-up, inputs too weak to stop it, no safe set
    plant = ControlAffine(lambda x: x ** 3, lambda x: np.ones(x.shape + (1,)), ["x"], ["u"])
    prob = TrackingProblem(plant, Reference.constant([0.0]))
    ctrl = BarrierActorCritic(input_bound=0.1, exploration=None)
    with pytest.raises(ControllerDivergedError, match=r"diverged at t = 0\.\d+.*critic weights = \[") as ei:
        ctrl.learn(prob, np.array([2.0]), 5.0)
    assert ei.value.time < 0.2  # blow-up time 1/(2 x0^2) = 0.125


def test_unknown_controller_lists_valid_ones():
    with pytest.raises(ControllerError, match="unknown controller 'actor-critic'; available: .*barrier-actor-critic.*barrier-lqr"):
        control.get("actor-critic")


def test_value_policy_run_before_learn():
    c = BarrierActorCritic()
    with pytest.raises(ControllerError, match="call learn"):
        c.policy(0.0, np.zeros(2))
    with pytest.raises(ControllerError, match="call learn"):
        c.run(paper(), np.zeros(2), 1.0)
