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
