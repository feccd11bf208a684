"""The loop's own pieces (ltlplan.control.simulation): the root finder that locates an event and
the composition of the armed conditions; a Simulation is built but never integrated."""

import math

import numpy as np
import pytest

from ltlplan.control import TrackingProblem
from ltlplan.control.actor_critic import BarrierActorCritic
from ltlplan.control.simulation import Simulation, _root
from ltlplan.systems import Polytope, Reference, get_model


@pytest.mark.parametrize("f, a, b, root", [
    (lambda t: t - 0.3, 0.0, 1.0, 0.3),
    (lambda t: math.exp(t) - 2.0, 0.0, 1.0, math.log(2.0)),
    (lambda t: (t - 0.9) ** 3, 0.0, 1.0, 0.9),          # flat at the root: Illinois halves the far end
])
def test_root_brackets_from_the_right(f, a, b, root):
    r = _root(f, a, b, f(a), f(b), 1e-12)
    assert f(r) >= 0.0 and abs(r - root) < 1e-6


def _sim(**kw):
    prob = TrackingProblem(get_model("paper"), Reference.linear([[0, .5], [-.5, 0]], [0, .5]),
                           Polytope.box([-30, -30], [30, 30]), tolerance=0.2)
    ctrl = BarrierActorCritic(Q=800.0, exploration=None, **kw)
    S = ctrl._setup(prob)
    S.check_feedforward(0.0, 5.0)
    x0 = np.array([1.0, -1.0])
    th_c, th_u = S.initial_weights(None, x0, 0.0)
    sim = Simulation(S, x0, 0.0, 5.0, th_c, th_u, learning=False, explore=None, explore_off=None, monitor=None)
    y = np.concatenate((sim.s0, sim.z0, th_c, sim.eng.initial_gain(), [0.0, 0.0]))
    return sim, y


class _Cond:
    def __init__(self, value):
        self.value, self.name, self.sliding, self.slack_in_zone = value, "fake", False, False

    def condition(self, t, y, X, e, dd):
        return self.value


def test_the_event_is_the_first_armed_condition_crossing_zero():
    sim, y = _sim()
    sim.event(0.0, y)                       # a sample: the model rule armed
    held = sim.held
    assert held.trigger is sim.trigger_rule and sim.ev_rule == ["model"]
    held.trigger = _Cond(-1.0)
    assert sim.trig(0.1, y) == max(-1.0, sim.guard.condition(y))
    held.trigger = _Cond(0.25)              # the rule fires
    assert sim.trig(0.1, y) == 0.25
    held.slide, held.slide_q = np.array([True]), 1e-300   # the sliding hold's condition is armed too
    held.trigger = _Cond(-1.0)
    assert sim.trig(0.1, y) == sim.slider.condition(sim.PM.X_at(y)[1]) > 0
    held.slide = None
    held.ball, held.qf = True, 1e300        # the zone replaces the rule
    held.trigger = _Cond(5.0)
    assert sim.trig(0.1, y) < 0
    held.ball = False
    held.guard = True                       # the guard's push-back replaces everything
    assert sim.trig(0.1, y) == sim.guard.active_condition(y, 0.0)


def test_a_sample_records_its_rule_and_holds_the_policy():
    sim, y = _sim(trigger="lipschitz", hold="state")
    sim.event(0.0, y)
    held = sim.held
    assert sim.ev_rule == ["lipschitz"] and held.L is not None and math.isfinite(held.rho2)
    X = sim.PM.X_at(y)[0]
    assert np.allclose(held.v, sim.S.actor_v(X, held.th_app)) and not held.follow
    assert sim.trig(0.0, y) < 0 < sim.trig(0.0, y + np.r_[np.full(2, 0.5), np.zeros(y.size - 2)])
