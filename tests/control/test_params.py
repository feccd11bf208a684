"""The declarative parameter table (ltlplan.control.params) and BarrierActorCritic's use of it."""

import inspect
import math

import numpy as np
import pytest

from ltlplan.control.actor_critic import BarrierActorCritic
from ltlplan.control.params import AnyOf, Check, Flag, Integer, Interval, Options, validate
from ltlplan.errors import ControllerError


def test_interval_ends_open_and_closed():
    c = Interval(0, 2, hi_open=True)
    assert [c.ok(v, {}) for v in (-1e-300, 0, 1.9999, 2, math.nan, True)] == [False, True, True, False, False, False]
    o = Interval(0, 1, lo_open=True, hi_open=True)
    assert [o.ok(v, {}) for v in (0, 1e-300, 1 - 1e-16, 1)] == [False, True, True, False]
    assert not Interval(0, None).ok(math.inf, {}) and Interval(0, None, finite=False).ok(math.inf, {})
    assert Interval(0, None, none=True).ok(None, {}) and not Interval(0, None).ok(None, {})


def test_interval_bound_from_another_parameter():
    c = Interval(2, "s_max", hi_open=True, none=True, what="None or in [2, s_max) = [2, {s_max!r})")
    assert c.ok(9.9, {"s_max": 10}) and not c.ok(10, {"s_max": 10})
    with pytest.raises(ControllerError, match=r"^g must be None or in \[2, s_max\) = \[2, 10\), got 10$"):
        c.check("g", 10, {"s_max": 10})


def test_default_messages():
    with pytest.raises(ControllerError, match=r"^a must be a finite number > 0, got 0$"):
        Interval(0, None, lo_open=True).check("a", 0, {})
    with pytest.raises(ControllerError, match=r"^b must be in \[0, 1\), got 1$"):
        Interval(0, 1, hi_open=True).check("b", 1, {})
    with pytest.raises(ControllerError, match=r"^c must be one of \['x', 'y'\], got 'z'$"):
        Options(("x", "y")).check("c", "z", {})
    with pytest.raises(ControllerError, match=r"^d \(delta\) must be true or false, got 1$"):
        f = Flag()
        f.label = "d (delta)"
        f.check("d", 1, {})
    with pytest.raises(ControllerError, match=r"^e must be an integer, got True$"):
        Integer().check("e", True, {})


def test_options_with_an_instance_type_and_any_of():
    c = Options(("a",), instance_of=float)
    assert c.ok("a", {}) and c.ok(2.0, {}) and not c.ok("b", {}) and not c.ok(2, {})
    a = AnyOf(Options(("auto",)), Interval(0, None, lo_open=True), what="x")
    assert [a.ok(v, {}) for v in ("auto", 1.0, 0.0, "big", math.inf)] == [True, True, False, False, False]


def test_validate_checks_in_table_order_and_calls_checks():
    seen = []
    table = {"p": [Check(lambda v: seen.append(("p", v)))],
             "q": [Check(lambda v, p: seen.append(("q", v, p["p"])), with_params=True),
                   Interval(0, None, lo_open=True)],
             "r": [Interval(0, None, lo_open=True)]}
    with pytest.raises(ControllerError, match="^q must"):
        validate(table, {"p": 1, "q": -1, "r": -1})   # q is reported, not r
    assert seen == [("p", 1), ("q", -1, 1)]


def test_every_hyperparameter_has_a_constraint_in_signature_order_of_the_check():
    names = [p for p in inspect.signature(BarrierActorCritic).parameters]
    table = BarrierActorCritic._parameter_constraints
    assert sorted(table) == sorted(names)
    assert all(table[n] for n in names)


@pytest.mark.parametrize("name, value", [
    ("beta", 0.3), ("actor_rate", 0.0), ("actor_pull", math.inf), ("safety_guard", None),
    ("dynamic_theta", 0.5), ("input_bound", None), ("lipschitz", 2.0), ("hold_predict", np.bool_(False)),
    ("seed", np.int64(3)), ("s_max", 36), ("certify_horizon", 0.0)])
def test_good_values_pass(name, value):
    BarrierActorCritic(**{name: value}).check_params()


def test_cross_parameter_constraints():
    with pytest.raises(ControllerError, match=r"safety_guard must be None or in \[2, s_max\) = \[2, 10\), got 10"):
        BarrierActorCritic(s_max=10, safety_guard=10).check_params()
    BarrierActorCritic(s_max=10, safety_guard=9.5).check_params()
    with pytest.raises(ControllerError, match=r"lipschitz = 1e-160: the trigger's denominator") as info:
        BarrierActorCritic(lipschitz=1e-160).check_params()
    assert info.value.param == "lipschitz"
    with pytest.raises(ControllerError, match=r"^rtol must be < 1, got 1.5$"):
        BarrierActorCritic(rtol=1.5).check_params()
