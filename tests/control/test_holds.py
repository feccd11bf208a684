"""The holds of ltlplan.control.holds as parts: the face guard, the practical zone, the sliding
hold's equivalent control and the model-based hold's margin, tube and certification logic;
known answers by hand, no ODE integrated (the predictions are given)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from ltlplan.control import TrackingProblem
from ltlplan.control.actor_critic import BarrierActorCritic
from ltlplan.control.holds import FaceGuard, PracticalZone, PredictedHold, Prediction, SlidingHold
from ltlplan.control.plant import PlantModel
from ltlplan.control.state import Held
from ltlplan.errors import ControllerError
from ltlplan.systems import ControlAffine, Polytope, Reference, get_model


def _held(m=1, k=2):
    return Held.initial(np.zeros(3), m, k, lam=2.0, t0=0.0)


def _di_plant():
    """A double integrator's maps in s (position row without direct input)."""
    dyn = SimpleNamespace(G=lambda s: np.array([[0.0], [1.0]]), F=lambda s: np.array([s[1], 0.0]))
    return SimpleNamespace(dyn=dyn, kb=2, i_s=slice(0, 2), sbar_max=lambda y: float(np.abs(y[:2]).max()))


# ------------------------------------------------------------------ the face guard
def test_guard_pushes_back_through_the_velocity_and_releases_with_hysteresis():
    held = _held()
    g = FaceGuard(_di_plant(), held, s_guard=5.0, lam=2.0)
    v, sig = g.sample(np.array([5.0, 0.3]))        # at the guard: d/dt (s1 s1') = s1 u -> u < 0
    assert held.guard and sig == 0.0 and v[0] == pytest.approx(-2.0 * g.PUSH) and g.n_samples == 1
    assert math.tanh(v[0] / 2.0) * 2.0 == pytest.approx(-0.99 * 2.0)
    v, sig = g.sample(np.array([-4.5, 0.0]))       # in the band (> s_guard - 1): still pushing, up now
    assert held.guard and v[0] > 0
    v, sig = g.sample(np.array([3.5, 0.0]))        # left the band: released, exploration at half scale
    assert not held.guard and v is None and sig == pytest.approx(0.5)
    assert g.sample(np.array([2.9, 0.0]))[1] == 1.0 and g.sample(np.array([4.2, 0.0]))[1] == 0.0


def test_guard_conditions():
    g = FaceGuard(_di_plant(), _held(), s_guard=5.0, lam=2.0)
    assert g.condition(np.array([4.9, 0.0])) == pytest.approx(-0.1)
    assert g.active_condition(np.array([4.5, 0.0]), dd=0.0) == pytest.approx(-0.05 ** 2)  # in the band
    assert g.active_condition(np.array([3.9, 0.0]), dd=0.0) == pytest.approx(0.1)      # left it
    assert g.active_condition(np.array([4.5, 0.0]), dd=0.06 ** 2) > 0                  # moved 0.06


def test_guard_on_a_row_with_direct_input():
    dyn = SimpleNamespace(G=lambda s: np.array([[1.0], [0.5]]), F=lambda s: np.zeros(2))
    plant = SimpleNamespace(dyn=dyn, kb=2, i_s=slice(0, 2), sbar_max=lambda y: float(np.abs(y[:2]).max()))
    held = _held()
    v, _ = FaceGuard(plant, held, s_guard=3.0, lam=1.0).sample(np.array([-3.2, 1.0]))
    assert v[0] > 0                                  # w = s1 G_1 = -3.2 (row 2 is not near its face)


# ------------------------------------------------------------------ the practical zone
def _box_plant(tol=0.2):
    prob = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]), Polytope.box([-3, -3], [3, 3]),
                           tolerance=tol)
    return PlantModel(BarrierActorCritic(Q=[2.0, 5.0], tracking="paper")._setup(prob))


def test_zone_floor_by_hand():
    P = _box_plant()
    held = _held()
    zone = PracticalZone(P, held, on=True, tolerance=0.2, fraction=0.25, qmin=2.0, t_end=10.0,
                         min_dwell=1e-3, hold_ref=True)
    # at z = 0 in the box (-3, 3): db/dq = (C - c) / ((q - c)(C - q)) = 6 / 9, rho = 0.25 * 0.2 * 2/3
    y = np.zeros(6)
    assert zone.floor(y) == pytest.approx(2.0 * (0.05 * 2 / 3) ** 2, rel=1e-12)
    off = PracticalZone(P, held, on=False, tolerance=0.2, fraction=0.25, qmin=2.0, t_end=10.0,
                        min_dwell=1e-3, hold_ref=True)
    assert off.floor(y) == 0.0


def test_zone_sample_condition_and_slack(monkeypatch):
    P = _box_plant()
    held = _held()
    zone = PracticalZone(P, held, on=True, tolerance=0.2, fraction=0.25, qmin=2.0, t_end=10.0,
                         min_dwell=1e-3, hold_ref=True)
    asked = []
    monkeypatch.setattr(zone, "certified", lambda t, y, qf: asked.append(qf) or True)
    qf = zone.floor(np.zeros(6))
    X_in, X_out = np.array([0.01, 0.0, 0.0, 0.0]), np.array([0.1, 0.0, 0.0, 0.0])
    zone.sample(0.0, np.zeros(6), X_in)              # 2 * 1e-4 < q_f: certified and entered
    assert held.ball and held.qf == qf and asked == [qf]
    zone.sample(0.0, np.zeros(6), X_out)             # outside: not asked, not entered
    assert not held.ball and len(asked) == 1
    e = np.array([0.02, 0.01])
    assert zone.condition(e) == pytest.approx(2 * 4e-4 + 5 * 1e-4 - qf)
    assert zone.slack(e, 0.8) == pytest.approx(-0.8 * zone.condition(e))
    monkeypatch.setattr(zone, "certified", lambda t, y, qf: False)
    zone.sample(0.0, np.zeros(6), X_in)              # the model leaves the ellipsoid: not entered
    assert not held.ball


# ------------------------------------------------------------------ the sliding hold
def _integrator(th0):
    """x' = u, no safe set, z = 0; the linear actor v = th0 e + 0 z, |u| <= 3."""
    plant = ControlAffine(lambda x: np.zeros_like(x), lambda x: np.ones(x.shape + (1,)), ["x"], ["u"])
    prob = TrackingProblem(plant, Reference.constant([0.0]))
    P = PlantModel(BarrierActorCritic(actor_basis="linear", tracking="paper", input_bound=3.0)._setup(prob))
    held = Held.initial(np.array([th0, 0.0]), 1, 1, lam=3.0, t0=0.0)
    return P, held


def test_equivalent_control_of_an_integrator_is_zero():
    # sigma = v = th0 e, sigma' = th0 u: the equivalent control keeps sigma constant, u_eq = 0
    P, held = _integrator(-4.0)
    sl = SlidingHold(P, held, model_decrease=0.8, s_fade0=math.inf)
    X = np.array([0.5, 0.0])
    a, B = sl.sigma_rate(X[:1], np.zeros(1), X, np.array([1.0]))
    assert a[0] == pytest.approx(-4.0, rel=1e-8) and B[0, 0] == pytest.approx(-4.0, rel=1e-8)
    v = np.array([-2.0])
    v_eq = sl.equivalent_v(X[:1], np.zeros(1), X, v, np.zeros(1), 3.0, np.array([True]))
    assert abs(v_eq[0]) < 1e-7
    # a surface that repels (th0 > 0): no sliding motion
    P, held = _integrator(4.0)
    sl = SlidingHold(P, held, model_decrease=0.8, s_fade0=math.inf)
    assert sl.equivalent_v(X[:1], np.zeros(1), X, v, np.zeros(1), 3.0, np.array([True])) is None


def test_sliding_sample_starts_only_after_a_saturated_flip():
    P, held = _integrator(-40.0)
    sl = SlidingHold(P, held, model_decrease=0.8, s_fade0=math.inf)
    y = np.array([0.2, 0.0])
    X = np.array([0.2, 0.0])
    v = np.array([-8.0])                      # saturated (|tanh(8/3)| > 0.99), no flip before
    assert sl.sample(y, X, v, np.zeros(1), 3.0) is v and held.slide is None
    held.v_pol = np.array([9.0])              # the previous sample saturated the other way
    v_h = sl.sample(y, X, v, np.zeros(1), 3.0)
    assert held.slide is not None and held.slide[0] and abs(v_h[0]) < abs(v[0])
    assert held.slide_q == pytest.approx(P.eQe_of(X[:1]))
    assert sl.condition(X[:1] * 1.1) == pytest.approx(0.21) and sl.condition(X[:1]) == 0.0


# ------------------------------------------------------------------ the model-based hold
def test_predicted_hold_spec_checks():
    PredictedHold(tolerance=0.2, states=(0, 1)).check(2)
    with pytest.raises(ControllerError, match=r"PredictedHold.tolerance must be None or a finite number > 0"):
        PredictedHold(tolerance=0.0).check(2)
    with pytest.raises(ControllerError, match=r"PredictedHold.states must be state indices in \[0, 2\)"):
        PredictedHold(states=(2,)).check(2)
    with pytest.raises(ControllerError, match=r"PredictedHold.horizon must be a number > 0"):
        PredictedHold(horizon=0).check(2)


def _prediction(spec):
    P = _box_plant(tol=None)
    held = Held.initial(0.01 * np.arange(P.basis.size), 1, 2, lam=3.0, t0=0.0)
    return Prediction(spec, P, held, t_end=10.0, min_dwell=1e-3, s_release=None), P, held


def test_margin_by_hand():
    pr, P, _ = _prediction(PredictedHold(tolerance=0.5, states=(0,), region=Polytope.box([-1, -1], [1, 1])))
    xs = np.array([[0.3, 0.9], [2.9, 0.0]])
    zs = np.zeros((2, 2))
    # min(0.5 - |x1 - z1|, box-30... the safe box margin, the region margin)
    m = pr.margin(xs, zs)
    safe = np.asarray(P.S.problem.safe_set.margin(xs)).reshape(-1)
    reg = np.asarray(Polytope.box([-1, -1], [1, 1]).margin(xs)).reshape(-1)
    assert np.allclose(m, np.minimum(np.minimum([0.2, -2.4], safe), reg))
    assert np.allclose(pr.margin(xs, zs, goal=False), safe)


class _Sol:
    """A given prediction: x~(t) = (1 - t) x0 in plant coordinates (its dense solution)."""

    def __init__(self, P, x0):
        self.P, self.x0 = P, np.asarray(x0, float)

    def sol(self, t):
        return np.concatenate([self.P.T.to_s((1 - t) * self.x0), np.zeros(2)])


def test_tube_condition_and_live_input():
    pr, P, held = _prediction(PredictedHold(tolerance=0.5))
    held.pred, held.tP, held.pgoal = _Sol(P, [0.2, 0.0]), 0.5, True
    x = np.array([0.15, 0.05])                   # measured; x~(0.25) = (0.15, 0)
    y = np.concatenate([P.T.to_s(x), np.zeros(2)])
    half_margin = 0.5 * (0.5 - 0.15)              # min(tolerance - ||x~ - z||, the box's margin 2.85)
    assert pr.gap(0.25, y) == pytest.approx(0.05 - half_margin, rel=1e-9)
    assert pr.condition(0.25, y) == pytest.approx(0.05 - half_margin, rel=1e-9)
    assert pr.condition(0.75, y) == pytest.approx(0.25)      # past the prediction's end
    v, u, R, u_c, R_c, ud, lv = pr.live(0.25)
    Xt, _ = P.X_at(held.pred.sol(0.25))
    assert np.allclose(v, P.v_tilde(Xt, held.th_app, None)) and u_c is u


def test_certified_on_the_safe_set_alone_is_counted(monkeypatch):
    pr, P, held = _prediction(PredictedHold(tolerance=0.5))
    held.trigger = "armed"
    answers = {True: None, False: ("sol", 3.0, 0.4)}
    monkeypatch.setattr(pr, "predict_from", lambda t, y, goal=True: answers[goal])
    assert pr.sample(1.5, np.zeros(6)) == 0.4
    assert (held.pred, held.tP, held.pgoal, held.trigger) == ("sol", 3.0, False, None)
    pr.sample(2.5, np.zeros(6))
    assert pr.n_relaxed == 2 and pr.t_relaxed == 1.5 and "from t = 1.5" in pr.note()
    answers[True] = ("sol2", 4.0, 0.1)
    assert pr.sample(3.0, np.zeros(6)) == 0.1 and held.pgoal and pr.n_relaxed == 2
    answers[True] = answers[False] = None
    held.pred = None
    assert pr.sample(3.5, np.zeros(6)) is None and held.pred is None
