"""TrackingProblem validation, the registry, LearningResult."""

import inspect

import numpy as np
import pytest

from ltlplan import control
from ltlplan.control.base import _REGISTRY, ParamsMixin
from ltlplan.errors import ControllerError
from ltlplan.systems import Polytope, Reference, get_model


def _problem(ref=None, box=1.0):
    return control.TrackingProblem(get_model("paper"), ref or Reference.linear([[0, 0.5], [-0.5, 0]], [0, 0.5]),
                                   Polytope.box([-box, -box], [box, box]))


def test_problem_dimension_mismatch():
    with pytest.raises(ControllerError, match="reference dimension 3 does not match"):
        control.TrackingProblem(get_model("paper"), Reference.constant([0, 0, 0]))
    with pytest.raises(ControllerError, match="safe set has dimension 1"):
        control.TrackingProblem(get_model("paper"), Reference.constant([0, 0]), Polytope.box([-1], [1]))


def test_problem_x0_checks():
    p = _problem()
    p.validate(np.array([0.1, 0.1]), 0.0, 5.0)
    with pytest.raises(ControllerError, match=r"x0 = \[1.0, 0.0\] is not strictly inside.*row 0 \(x1\)"):
        p.validate(np.array([1.0, 0.0]), 0.0, 5.0)
    with pytest.raises(ControllerError, match="shape"):
        p.validate(np.array([0.1]), 0.0, 5.0)
    with pytest.raises(ControllerError, match="not finite"):
        p.validate(np.array([np.nan, 0.0]), 0.0, 5.0)
    with pytest.raises(ControllerError, match="duration"):
        p.validate(np.array([0.0, 0.0]), 0.0, -1.0)


def test_reference_leaving_the_set_names_time_and_row():
    # z = 0.5 [sin 0.5 t, cos 0.5 t] but the box is |x1| < 0.4: leaves x1 first at sin(0.5 t) = 0.8
    p = control.TrackingProblem(get_model("paper"), Reference.linear([[0, 0.5], [-0.5, 0]], [0, 0.5]),
                                Polytope.box([-0.4, -1], [0.4, 1]))
    t_exit = 2 * np.arcsin(0.8)
    with pytest.raises(ControllerError, match=r"leaves the safe set at t = 1\.85.*row 0 \(x1\)") as ei:
        p.validate(np.zeros(2), 0.0, 10.0)
    t_reported = float(str(ei.value).split("t = ")[1].split()[0])
    assert abs(t_reported - t_exit) < 0.01
    # a shorter horizon is fine
    p.validate(np.zeros(2), 0.0, 1.8)


def test_registry_unknown_lists_valid():
    with pytest.raises(ControllerError, match="unknown controller 'nope'; available: .*"):
        control.get("nope")


def test_register_and_signature_style():
    @control.register("test-dummy")
    class Dummy(ParamsMixin):
        def __init__(self, *, alpha=1.0, beta=None):
            self.alpha, self.beta = alpha, beta

    try:
        assert control.get("test-dummy") is Dummy
        assert "test-dummy" in control.available()
        assert Dummy.param_names() == ["alpha", "beta"]
        assert list(inspect.signature(Dummy).parameters) == ["alpha", "beta"]
        d = Dummy(alpha=2.0)
        assert d.get_params() == {"alpha": 2.0, "beta": None}
        assert repr(d) == "Dummy(alpha=2.0)"
        with pytest.raises(ControllerError, match="already registered"):
            @control.register("test-dummy")
            class Other:  # noqa: F811
                pass
    finally:
        _REGISTRY.pop("test-dummy", None)


def test_third_party_controller_via_entry_point(monkeypatch):
    from importlib import metadata

    from ltlplan.control import base

    ep = metadata.EntryPoint(name="third-party-pid", value="collections:OrderedDict",
                             group=base.ENTRY_POINT_GROUP)
    broken = metadata.EntryPoint(name="broken-one", value="no_such_module_xyz:Thing",
                                 group=base.ENTRY_POINT_GROUP)

    def fake(group=None):
        assert group == base.ENTRY_POINT_GROUP
        return [ep, broken]

    monkeypatch.setattr(base.metadata, "entry_points", fake)
    try:
        assert "third-party-pid" in control.available()
        import collections
        assert control.get("third-party-pid") is collections.OrderedDict
        with pytest.raises(ControllerError, match="'broken-one' .* failed to load"):
            control.get("broken-one")
    finally:
        _REGISTRY.pop("third-party-pid", None)


def test_builtin_controllers_follow_the_protocol():
    for name in ("barrier-actor-critic", "barrier-lqr"):
        cls = control.get(name)
        obj = cls()
        assert isinstance(obj, control.Controller)
        assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in inspect.signature(cls).parameters.values())


@pytest.mark.slow
def test_learning_result_shapes():
    prob = _problem(box=30.0)
    ctrl = control.get("barrier-actor-critic")(Q=800.0)
    res = ctrl.learn(prob, np.array([1.0, -1.0]), 2.0)
    T = res.t.size
    assert res.x.shape == (T, 2) and res.z.shape == (T, 2) and res.u.shape == (T, 1)
    assert res.u_hat.shape == (T, 1) and res.tracking_error.shape == (T,)
    assert res.critic_history.shape == (T, len(res.basis_labels)) and res.critic_error.shape == (T,)
    assert res.actor_history.shape == (T, res.actor_weights.size)
    assert res.event_times[0] == 0.0 and res.n_events == res.event_times.size
    assert np.all(np.diff(res.t) > 0) and res.t_final == res.t[-1] == 2.0
    np.testing.assert_array_equal(res.x_final, res.x[-1])
    np.testing.assert_allclose(res.tracking_error, np.linalg.norm(res.x - res.z, axis=1))
    np.testing.assert_allclose(res.z, prob.reference.sample(res.t), atol=1e-6)
    assert res.controller == "barrier-actor-critic" and res.stop_reason == "duration"
    assert res.weights[0] is res.critic_weights
    import dataclasses
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.cost = 0.0


def test_every_parameter_of_the_barrier_controller_is_documented():
    # a merge once dropped six parameters' entries from the class docstring (numpydoc
    # "Parameters"); every keyword of __init__ must have its "name :" entry
    import inspect
    import re

    from ltlplan.control.actor_critic import BarrierActorCritic

    doc = BarrierActorCritic.__doc__ or ""
    names = {n for line in re.findall(r"^    (\w+(?:, \w+)*) :", doc, flags=re.M)
             for n in line.split(", ")}
    params = [p for p in inspect.signature(BarrierActorCritic.__init__).parameters if p != "self"]
    missing = [p for p in params if p not in names]
    assert not missing, f"undocumented parameters: {missing}"
