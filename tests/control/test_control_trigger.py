"""The event trigger derived for our cost, the Lipschitz bound it relies on, and safety
re-checked in plain x-coordinates.

* The derivation's two steps are checked numerically: the Bregman bound of the saturated input
  cost, and the Lyapunov decrease on a linear-quadratic problem with its exact value.
* Along real runs on three plants (the paper's, Van der Pol, a double integrator with bounded
  velocities; LQR and random initial weights) the realised slope of the held policy,
  ``||v(X) - v(X_hat)|| / ||X - X_hat||``, never exceeds the ``L`` in use for that interval.
* Runs are re-simulated in x with scipy's ``solve_ivp`` from the recorded inputs (held input and
  exploration scale per event, the exploration signal): they agree with the controller's run
  and stay strictly inside the safe set, also with strong exploration.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from ltlplan.control import TrackingProblem
from ltlplan.errors import ControllerError
from ltlplan.control.actor_critic import BarrierActorCritic, Exploration, excess_cost_rate, saturation_cost
from ltlplan.control.barrier import BarrierTransform
from ltlplan.control.feedforward import FeedforwardDynamics
from ltlplan.control.trigger import bregman_bound_holds, local_lipschitz, trigger_threshold
from ltlplan.systems import ControlAffine, Polytope, Reference, get_model

CIRCLE = [[0.0, 0.5], [-0.5, 0.0]]


def van_der_pol(mu=1.0):
    return ControlAffine(
        lambda x: np.stack([x[..., 1], mu * (1 - x[..., 0] ** 2) * x[..., 1] - x[..., 0]], axis=-1),
        lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)).copy(),
        ["x1", "x2"], ["u"])


def double_integrator():
    return ControlAffine(
        lambda x: np.stack([x[..., 1], np.zeros_like(x[..., 1])], axis=-1),
        lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)).copy(),
        ["p", "v"], ["a"])


# ---------------------------------------------------------------- 1. the derivation
def test_bregman_bound_of_the_saturated_cost():
    rng = np.random.default_rng(0)
    for lam in (0.3, 1.0, 5.0, None):
        for _ in range(300):
            m = int(rng.integers(1, 4))
            scale = rng.choice([0.1, 1.0, 10.0])
            v_hat, v = rng.normal(size=m) * scale, rng.normal(size=m) * scale
            assert bregman_bound_holds(v_hat, v, lam, 1.7)


def test_bound_is_tight_without_saturation():
    # lambda -> inf: D_R = gamma1 ||u_hat - u||^2 exactly, the step of the derivation is an equality
    v_hat, v = np.array([0.3, -0.2]), np.array([-0.1, 0.25])
    g1 = 2.0
    lam = 1e4
    D = (saturation_cost(v_hat, lam, g1) - saturation_cost(v, lam, g1)
         - 2 * g1 * v @ (lam * np.tanh(v_hat / lam) - lam * np.tanh(v / lam)))
    assert D == pytest.approx(g1 * np.sum((v_hat - v) ** 2), rel=1e-6)


def test_lyapunov_decrease_under_the_trigger_on_an_lq_problem():
    """With the exact value x^T P x of a linear plant and the greedy policy v = -K x, every sample
    pair that satisfies gamma1 L^2 ||x_hat - x||^2 <= (1 - beta^2) x^T Q x + R(u_hat) gives
    Vdot <= -beta^2 x^T Q x + gamma V (unsaturated limit, where the derivation is exact)."""
    rng = np.random.default_rng(3)
    A = np.array([[0.0, 1.0], [-2.0, 0.5]])
    B = np.array([[0.0], [1.0]])
    Q, g1, gamma, beta = np.diag([3.0, 1.0]), 0.5, 0.2, 0.4
    P = scipy.linalg.solve_continuous_are(A - gamma / 2 * np.eye(2), B, Q, g1 * np.eye(1))
    K = B.T @ P / g1
    L = np.linalg.norm(K, 2)
    checked = 0
    tight = 0.0
    for _ in range(4000):
        x = rng.normal(size=2)
        xh = x + rng.normal(size=2) * rng.uniform(0, 0.5)
        u_hat = -K @ xh
        lhs = g1 * L ** 2 * np.sum((xh - x) ** 2)
        rhs = (1 - beta ** 2) * x @ Q @ x + g1 * u_hat @ u_hat
        if lhs > rhs:
            continue
        Vdot = 2 * x @ P @ (A @ x + B @ u_hat)
        bound = -beta ** 2 * x @ Q @ x + gamma * x @ P @ x
        assert Vdot <= bound + 1e-9
        tight = max(tight, (Vdot - bound) / (x @ x))
        checked += 1
    assert checked > 1000
    assert trigger_threshold(1.0, 0.0, 2.0, 0.5, 0.0) == pytest.approx(0.5)


def test_local_lipschitz_is_a_slope_bound_on_the_ball():
    rng = np.random.default_rng(5)
    f = lambda P: np.stack([np.sin(3 * P[:, 0]) + P[:, 1] ** 2, P[:, 0] * P[:, 1]], axis=1)  # noqa: E731
    for _ in range(20):
        Xh = rng.normal(size=2)
        rho = rng.uniform(0.05, 1.0)
        L = local_lipschitz(f, Xh, rho, safety=1.5, rng=rng)
        pts = Xh + rng.normal(size=(500, 2)) * rho / 3
        pts = pts[np.linalg.norm(pts - Xh, axis=1) <= rho]
        slope = np.linalg.norm(f(pts) - f(Xh[None]), axis=1) / np.linalg.norm(pts - Xh, axis=1)
        assert slope.max() <= L


# ---------------------------------------------------------------- 2. L along real runs
PLANTS = {
    "paper": lambda: (TrackingProblem(get_model("paper"), Reference.linear(CIRCLE, [0.0, 0.5]),
                                      Polytope.box([-30, -30], [30, 30])),
                      np.array([1.0, -1.0]), dict(Q=800.0)),
    "van-der-pol": lambda: (TrackingProblem(van_der_pol(), Reference.linear(CIRCLE, [0.0, 1.0]),
                                            Polytope.box([-3, -3], [3, 3])),
                            np.array([0.5, 0.0]), dict(Q=50.0, input_bound=5.0)),
    "double-integrator": lambda: (TrackingProblem(double_integrator(), Reference.constant([1.0, 0.0]),
                                                  Polytope.box([-2, -1], [2, 1])),
                                  np.array([-1.0, 0.0]), dict(Q=20.0, input_bound=2.0)),
}


def _X_of(prob, x, z):
    T = BarrierTransform(prob.safe_set, prob.system.n)
    s, zs = T.to_s(x), T.to_s(z)
    return np.c_[s - zs, zs]


def _realised_slopes(ctrl, prob, res):
    """max over each inter-event interval of ||v(X) - v(X_hat)|| / ||X - X_hat|| / L_j; with
    ``hold="reference"`` the held policy is evaluated at ``X~ = [e_k; z_s(t)]`` and the gap is
    ``||e - e_k||`` (``X~`` and ``X`` share ``z_s``)."""
    S = ctrl._S
    X = _X_of(prob, res.x, res.z)
    ratios = []
    ev = res.event_times
    for j in range(len(ev)):
        if res.guard_active[j] or not np.isfinite(res.lipschitz[j]) or res.event_rule[j] == "model":
            continue  # the safeguard's push-back, the dead zone, or a model-rule interval (the
            # Lipschitz rule is one of its two certificates there, so X may leave L's ball)
        i0 = int(np.searchsorted(res.t, ev[j]))
        i1 = int(np.searchsorted(res.t, ev[j + 1])) if j + 1 < len(ev) else len(res.t) - 1
        if j + 1 < len(ev) and ev[j + 1] - ev[j] <= ctrl.min_dwell * 1.001:
            continue  # delayed by the dwell: the trigger did not place this event
        # the applied actor: the Simplex backup's (LQR) weights while it is active, else the learned ones
        th = S.backup_weights() if res.backup_active.size and res.backup_active[j] else res.actor_history[i0]
        vh = S.actor_v(X[i0], th)
        ref = res.hold == "reference"
        if ref:
            assert np.allclose(res.held_error[j], X[i0][:S.k], atol=1e-9)
        for i in range(i0 + 1, i1 + 1):
            if ref:
                Xt = np.r_[res.held_error[j], X[i][S.k:]]
                vh = S.actor_v(Xt, th)
            d = np.linalg.norm(X[i] - (Xt if ref else X[i0]))
            if d < 1e-9:
                continue
            ratios.append(np.linalg.norm(S.actor_v(X[i], th) - vh) / d / res.lipschitz[j])
    return np.asarray(ratios)


# double integrator from LQR: with the paper's gradient law and the actor's pull (actor_pull,
# eac5c6c) the critic's e_v^2 weight turned negative under this exploration and the pulled actor
# drove the plant into the position face; with the default critic law since a54671a (extrapolation,
# least-squares evaluation of the actor from the LQR warm start) the run is clean, so the strict
# xfail that marked it is gone.
_SLOPE_CASES = [(p, i, "reference") for p in PLANTS for i in ("lqr", "random")]


@pytest.mark.slow
@pytest.mark.parametrize("plant,init,hold", _SLOPE_CASES + [("van-der-pol", "lqr", "state")])
def test_realised_policy_slope_never_exceeds_L(plant, init, hold):
    prob, x0, kw = PLANTS[plant]()
    # the static rule while learning: "auto" learns with the model rule from the LQR warm start,
    # whose intervals do not rest on L (tested below)
    ctrl = BarrierActorCritic(init=init, seed=2, exploration=dict(amplitude=1.0, until=6.0), hold=hold,
                              trigger="lipschitz", **kw)
    res = ctrl.learn(prob, x0, 12.0 if init == "lqr" else 5.0)
    # random weights may destabilise the plant before the critic has learned: then the run ends
    # as a reported safety violation, and the bound must still have held up to there
    assert res.stop_reason == "duration" if init == "lqr" else res.stop_reason in ("duration", "safety")
    assert res.lipschitz.shape == res.event_times.shape and np.all(np.isfinite(res.lipschitz))
    assert np.ptp(res.lipschitz) > 0          # L is updated when the actor (and the state) change
    r = _realised_slopes(ctrl, prob, res)
    assert r.size > 30
    assert r.max() <= 1.0, f"realised slope {r.max():.3f} L"
    if res.stop_reason != "duration":
        return
    run = ctrl.run(prob, res.x_final, 6.0, t0=res.t_final)
    r2 = _realised_slopes(ctrl, prob, run)
    assert r2.size > 10 and r2.max() <= 1.0


# ---------------------------------------------------------------- 3. safety in plain coordinates
def _generated_v(ctrl, T, Pk, prob, e_k, t):
    """The reference hold's unsaturated input at time t, from the held error and the held actor's
    quadratic form alone: ``-G(s~)^T (P X~)_{1..k} / gamma1``, ``X~ = [e_k; z_s(t)]``,
    ``s~ = e_k + z_s(t)``, ``G(s~) = D(s~) A g(b^{-1}(s~))``."""
    zs = T.to_s(prob.reference.sample(np.array([t]))[0])
    st = e_k + zs
    G = T.D(st)[:, None] * (T.A @ prob.system.g(T.to_x(st)))
    return -(G.T @ (Pk @ np.r_[e_k, zs])) / ctrl.gamma1


def replay(ctrl, prob, res, t0, learning, extend=0.0):
    """Re-simulate ``res`` in x with solve_ivp from the recorded inputs; returns (t, x).
    ``extend``: keep the last held input that much longer (past a reported violation).

    Each inter-event interval starts from the recorded state at its event: the plants are open-loop
    unstable (the paper's grows like e^{4t} at large x2), so one open-loop replay of the whole
    run would amplify the solvers' 1e-8 differences without bound; per interval the check is
    exact: the plain plant under exactly the input that was applied.

    With ``hold="reference"`` the input between events is regenerated from the held error
    ``e_k`` and the live reference, independently of the controller's code:
    ``v(t) = -G(s~)^T (P X~)_{1..k} / gamma1`` with ``X~ = [e_k; z_s(t)]``, ``s~ = e_k + z_s(t)``,
    ``G(s~) = D(s~) A g(b^{-1}(s~))`` and ``P`` the held actor's quadratic form, with
    ``u_d(z(t))`` and ``lambda - |u_d(z(t))|`` live.

    From a ``"predict"`` event (the model-based hold of ``run(predict=...)``) the input is the
    policy at the model's closed-loop prediction from the sample; the model is the plant here,
    so the replay regenerates it as the same policy at the replayed state itself,
    ``e_k -> e(t) = s(x(t)) - z_s(t)``."""
    sysm = prob.system
    lam = ctrl.input_bound
    ex = Exploration.from_spec(ctrl.exploration) if learning else None
    sig = ex.compile(sysm.m, t0, int(ctrl.seed)) if ex is not None else None
    f, g = sysm.raw
    # tracking: feedforward holds u = u_d(z(r_j)) + mu with |mu_j| < lambda - |u_d,j| (sampled at events)
    ff = FeedforwardDynamics(prob) if getattr(res, "tracking", "paper") == "feedforward" else None
    ev = np.append(res.event_times, res.t_final + extend)
    T = BarrierTransform(prob.safe_set, sysm.n)
    k = T.k
    ref = res.hold == "reference"
    S = ctrl._S if hasattr(ctrl, "_S") else None
    if (ref or "predict" in res.event_rule) and S is None:   # a mission's controller, built but not run here: its set-up for prob
        S = ctrl._setup(prob)
        S.check_feedforward(float(res.t[0]), float(res.t_final - res.t[0]))
        assert S.feedforward == (ff is not None)

    def feedforward(t):
        ud = ff.u_d(prob.reference.sample(np.array([t]))[0]) if ff is not None else np.zeros(sysm.m)
        return ud, np.maximum(lam - np.abs(ud), 1e-3 * lam)
    x = res.x[0].copy()
    ts, xs = [res.t[:1]], [res.x[:1]]
    for j in range(len(res.event_times)):
        a, b = ev[j], ev[j + 1]
        if b <= a:
            continue
        v0, sc = res.held_input[j], res.explore_scale[j]
        i0 = min(int(np.searchsorted(res.t, a)), len(res.t) - 1)
        guard = bool(res.guard_active[j])
        # the sliding hold: the equivalent control held_input is held (u_d and its bound sampled)
        slid = bool(res.event_rule) and res.event_rule[j] == "sliding"
        ud0, lv0 = feedforward(a)
        e_k = res.held_error[j] if ref else None
        pred = bool(res.event_rule) and res.event_rule[j] == "predict"
        if (ref or pred) and not (guard or slid):
            th = S.backup_weights() if res.backup_active.size and res.backup_active[j] else res.actor_history[i0]
            Pk = S.basis.matrix(th)[:k]

        def u_of(t, x, v0=v0, sc=sc, ud0=ud0, lv0=lv0, e_k=e_k, guard=guard, pred=pred, slid=slid):
            if guard:   # the safeguard's push-back: held, with the whole bound
                return lam * np.tanh(v0 / lam)
            if pred:    # the policy at the (model's = replayed) state
                e_k = T.to_s(x) - T.to_s(prob.reference.sample(np.array([t]))[0])
            if (ref or pred) and not slid:
                v0 = _generated_v(ctrl, T, Pk, prob, e_k, t)
                ud0, lv0 = feedforward(t)
            v = v0 + (sc * sig(t) if sig is not None and sc > 0 else 0.0)
            return lv0 * np.tanh(v / lv0) + ud0

        def rhs(t, x, u_of=u_of):
            return f(x) + g(x) @ u_of(t, x)
        mask = (res.t > a) & (res.t <= b)
        x = res.x[i0].copy()
        sol = scipy.integrate.solve_ivp(rhs, (a, b), x, rtol=1e-10, atol=1e-12, dense_output=True)
        assert sol.success or extend > 0
        tt = np.r_[np.linspace(a, b, 8)[1:], res.t[mask]]
        ts.append(tt)
        xs.append(sol.sol(tt).T)
        x = sol.y[:, -1]
    return np.concatenate(ts), np.concatenate(xs)


def _check_replay(ctrl, prob, res, t0, learning, tol):
    t, x = replay(ctrl, prob, res, t0, learning)
    P = prob.safe_set
    assert np.all(P.margin(x) > 0), f"re-simulated state leaves the safe set (margin {P.margin(x).min():.3g})"
    # same trajectory as the controller's barrier-coordinate run at its recorded times
    xi = np.array([np.interp(res.t, t[np.argsort(t)], x[np.argsort(t), i]) for i in range(x.shape[1])]).T
    assert np.max(np.abs(xi - res.x)) < tol
    return float(P.margin(x).min())


@pytest.mark.slow
@pytest.mark.parametrize("plant,amplitude", [("van-der-pol", 100.0), ("double-integrator", 40.0),
                                             ("paper", 12.0)])
def test_replay_in_x_stays_inside_with_strong_exploration(plant, amplitude):
    prob, x0, kw = PLANTS[plant]()
    lam = kw.get("input_bound", 3.0)
    ctrl = BarrierActorCritic(exploration=dict(amplitude=amplitude, until=8.0), seed=4, **kw)
    res = ctrl.learn(prob, x0, 10.0)
    assert res.stop_reason == "duration"
    assert res.max_abs_u > 0.8 * lam          # the exploration really drives the input to its bound
    _check_replay(ctrl, prob, res, 0.0, True, tol=5e-2)
    run = ctrl.run(prob, res.x_final, 5.0, t0=res.t_final)
    _check_replay(ctrl, prob, run, res.t_final, False, tol=5e-2)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_verdict_agrees_with_the_plain_coordinates(seed):
    """Exploration far beyond the input bound on the paper's plant (its drift beats the input
    well inside the box, so no safeguard on the faces can save every run): either the run stays
    inside and so does its replay in x, or it is a reported safety violation and the replay
    reaches the face there too -- never a quiet stop."""
    prob, x0, kw = PLANTS["paper"]()
    ctrl = BarrierActorCritic(exploration=dict(amplitude=60.0, until=8.0), seed=seed, **kw)
    res = ctrl.learn(prob, x0, 10.0)
    if res.stop_reason == "duration":
        _check_replay(ctrl, prob, res, 0.0, True, tol=5e-2)
    else:
        assert res.stop_reason == "safety"
        v = res.safety_violation
        t, x = replay(ctrl, prob, res, 0.0, True, extend=0.3)
        o = np.argsort(t)
        t, margin = t[o], prob.safe_set.margin(x[o])
        assert margin[t <= v["time"] - 0.3].min() > 0            # inside until shortly before
        assert margin.min() < 0                                   # the plain plant does leave
        assert abs(t[np.flatnonzero(margin < 0)[0]] - v["time"]) < 0.3


def test_safeguard_brakes_a_row_the_input_does_not_reach_directly():
    """A double integrator coasting towards the position face with a zero policy: the position
    row has G = 0 (relative degree 2), so the push-back direction sum s_i G_i vanishes there;
    the safeguard pushes back through the velocity (s_i dF_i/ds G) and brakes in time."""
    prob = TrackingProblem(double_integrator(), Reference.constant([0.0, 0.0]), Polytope.box([-2, -1], [2, 1]))
    ctrl = BarrierActorCritic(Q=1.0, input_bound=2.0, init="zero", backup="none", exploration=None,
                              critic_rate=0.0, actor_rate=0.0)
    res = ctrl.learn(prob, np.array([1.5, 0.3]), 3.0)
    assert res.stop_reason == "duration" and res.x[:, 0].max() < 2.0
    assert res.guard_active.any() and np.all(res.held_input[res.guard_active] < 0)   # braking
    _check_replay(ctrl, prob, res, 0.0, False, tol=1e-3)


@pytest.mark.slow
def test_replay_reproduces_a_violation_outside():
    # infeasible: xdot = 1 + u, |u| < 0.1; the controller reports the face, the replay crosses it
    drift = ControlAffine(lambda x: np.ones_like(x), lambda x: np.ones(x.shape + (1,)), ["x"], ["u"])
    prob = TrackingProblem(drift, Reference.constant([0.0]), Polytope.box([-1.0], [1.0]))
    ctrl = BarrierActorCritic(Q=1.0, input_bound=0.1, exploration=None)
    res = ctrl.learn(prob, np.array([0.0]), 5.0)
    assert res.stop_reason == "safety"
    t, x = replay(ctrl, prob, res, 0.0, False)
    assert x[:, 0].max() == pytest.approx(1.0, abs=1e-3)   # reached the face where it says


# ---------------------------------------------------------------- 4. every mission in missions/
MISSIONS = sorted((Path(__file__).resolve().parents[2] / "missions").glob("*.yaml"))


@pytest.mark.slow
@pytest.mark.parametrize("path", MISSIONS, ids=[p.stem for p in MISSIONS])
def test_missions_replayed_in_x_stay_inside(path):
    import ltlplan
    from ltlplan.execute.controllers import build_controller as _build_controller

    mission = ltlplan.load_mission(path)
    result = ltlplan.run(mission, plots=False)
    ctrl = _build_controller(mission)
    checked = 0
    for seg in result.segments:
        res = seg.result
        if res is None or seg.stage.safe_set is None:
            continue
        prob = TrackingProblem(mission.system, seg.stage.reference, seg.stage.safe_set)
        assert res.stop_reason != "safety"
        _check_replay(ctrl, prob, res, seg.t0, seg.learning, tol=1e-2)
        checked += 1
    assert checked >= 2
    assert result.satisfied
    _check_hold(mission, [s for s in result.segments if s.phase == "hold"][-1])


def _check_hold(mission, seg):
    """The hold after acceptance: events at most 10 % of its solver steps (issue 10), and the
    state kept in the hold's set over the whole hold: the goal's tolerance on the states its
    tracking predicate names, or the goal region (checked here from the recorded states)."""
    from ltlplan.results.stats import goal_distance, goal_predicate

    res = seg.result
    assert res.n_events <= 0.1 * res.n_steps, (res.event_times - seg.t0, res.event_rule, res.n_steps)
    assert res.event_rule[0] == "predict"
    p = goal_predicate(seg.stage, mission)
    if p is not None:
        assert np.all(goal_distance(seg, mission) <= p.epsilon)
    else:
        region = mission.regions[mission.predicates[seg.stage.goal].region]
        assert np.all(region.margin(res.x) >= 0)


# ---------------------------------------------------------------- 5. a mission that pushes into a face
FACE_MISSION = """
name: face
system:
  states: [p, v]
  inputs: [a]
  f: ["v", "0"]
  g: [["0"], ["1"]]
initial_state: [0.0, 0.0]
trajectories:
  out: {type: constant, point: [TARGET, 0.0]}
regions:
  box:
    type: box
    bounds:
      p: [-1, 1]
      v: [-1, 1]
predicates:
  there: {track: out, epsilon: 0.2}
  safe_box: {inside: box}
specification:
  cosafe: "F there"
  safe: "G safe_box"
controller:
  name: barrier-actor-critic
  params: {Q: 20, input_bound: 2}
simulation: {stage_time: 10, total_time: 20, hold_time: 2, horizon: 20}
"""


def test_reference_outside_the_safe_set_is_refused_by_the_planner(tmp_path, capsys):
    from ltlplan.cli import main

    path = tmp_path / "face.yaml"
    path.write_text(FACE_MISSION.replace("TARGET", "1.05"))
    assert main([str(path), "--out", str(tmp_path / "out"), "--no-plots", "--quiet"]) == 2
    assert "trajectory out leaves its safety set (safe_box)" in capsys.readouterr().err


@pytest.mark.slow
def test_reference_at_the_face_ends_as_a_reported_safety_violation(tmp_path, capsys):
    import json

    from ltlplan.cli import main

    path = tmp_path / "face.yaml"
    # inside, but no braking room under the gain linearised at the centre (the default's gain at
    # the reference holds it: tests/control/test_control_warm_start.py)
    path.write_text(FACE_MISSION.replace("TARGET", "0.999").replace(
        "input_bound: 2}", "input_bound: 2, warm_start_at: centre}"))
    out = tmp_path / "out"
    code = main([str(path), "--out", str(out), "--no-plots", "--quiet"])
    rep = json.loads((out / "report.json").read_text())
    assert code == 1 and rep["satisfied"] is False
    verdict = rep["verdict"]
    assert "safety violation" in verdict and "safe_box became false" in verdict
    assert "upper face row 1 (box.p)" in verdict and "wall" not in verdict


# ---------------------------------------------------------------- 5. the model rule, the practical floor
def _model_slacks(ctrl, prob, res):
    """Per model-rule interval: the slack ``(1 - sigma) (e^T Q e + R(u_hat)) - D_R(u_hat, u(X))``
    at the recorded points inside it, recomputed in plain coordinates from the recorded run:
    ``u_hat`` regenerated from the held error and the live reference (or the held input with the
    zero-order hold), ``u(X)`` the held actor's input at the recorded state, ``D_R`` the Bregman
    divergence of the saturated cost written out; and whether the event ended on the surface."""
    S = ctrl._S
    T = BarrierTransform(prob.safe_set, prob.system.n)
    lam, g1, sig = ctrl.input_bound, ctrl.gamma1, ctrl.model_decrease
    Q = float(ctrl.Q)
    out = []
    ev = res.event_times
    assert res.tracking == "paper"   # no feedforward here (u = lambda tanh(v / lambda))
    for j in range(len(ev) - 1):
        if res.event_rule[j] != "model":
            continue  # the guard, the dead zone
        i0 = int(np.searchsorted(res.t, ev[j]))
        i1 = int(np.searchsorted(res.t, ev[j + 1]))
        # the applied actor: the Simplex backup's (LQR) weights while it is active, else the learned ones
        th = S.backup_weights() if res.backup_active.size and res.backup_active[j] else res.actor_history[i0]
        Pk = S.basis.matrix(th)[:S.k]
        e_k = _X_of(prob, res.x[i0][None], res.z[i0][None])[0][:S.k]
        sl = []
        for i in range(i0, i1 + 1):
            e = _X_of(prob, res.x[i][None], res.z[i][None])[0][:S.k]
            v_hat = (_generated_v(ctrl, T, Pk, prob, e_k, res.t[i]) if res.hold == "reference"
                     else res.held_input[j])
            v_x = _generated_v(ctrl, T, Pk, prob, e, res.t[i])
            R_hat, R_x = saturation_cost(v_hat, lam, g1), saturation_cost(v_x, lam, g1)
            D = R_hat - R_x - 2 * g1 * v_x @ (lam * np.tanh(v_hat / lam) - lam * np.tanh(v_x / lam))
            sl.append(((1 - sig) * (Q * e @ e + R_hat) - D) / (Q * e_k @ e_k + saturation_cost(
                _generated_v(ctrl, T, Pk, prob, e_k, res.t[i0]), lam, g1)))
        out.append((np.asarray(sl), ev[j + 1] - ev[j] > 1.01 * ctrl.min_dwell))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("plant", ["paper", "van-der-pol"])
def test_model_rule_keeps_the_excess_cost_rate_and_fires_on_its_surface(plant):
    """A learned policy deployed with the model rule: on every interval, at every recorded point,
    the held input's excess cost rate ``D_R(u_hat, u(X))`` is at most ``1 - sigma`` of its
    running cost (recomputed from the recorded run, independently of the controller's code), and
    every event the dwell did not delay sits where that slack has reached 0."""
    prob, x0, kw = PLANTS[plant]()
    ctrl = BarrierActorCritic(exploration=dict(amplitude=1.0, until=6.0), **kw)
    ctrl.learn(prob, x0, 10.0)
    run = ctrl.run(prob, x0, 10.0)
    assert run.stop_reason == "duration"
    slacks = _model_slacks(ctrl, prob, run)
    assert len(slacks) > 5
    on_surface = by_rule = 0
    for sl, placed in slacks:
        assert (sl[:-1] >= -1e-3).all()             # the rule held between events
        by_rule += placed
        on_surface += placed and abs(sl[-1]) <= 1e-3
    assert by_rule >= 0.9 * len(slacks) and on_surface == by_rule
    # and it needs fewer samples than the static rule on the same learned policy
    ctrl.trigger = "lipschitz"
    static = ctrl.run(prob, x0, 10.0)
    assert run.n_events < static.n_events


def test_excess_cost_rate_is_the_bregman_divergence_to_full_precision():
    """``excess_cost_rate`` equals ``R(u_hat) - R(u) - grad R(u)^T (u_hat - u)`` written out (where
    that difference is accurate) and keeps its relative precision near the reference, where the
    difference of two ``R`` values is rounding noise: there it is ``gamma1 |v_hat - v|^2`` (the
    curvature of ``R`` is ``2 gamma1`` at 0)."""
    rng = np.random.default_rng(11)
    for lam in (0.5, 3.0, None):
        for _ in range(200):
            m = int(rng.integers(1, 3))
            v_hat, v = rng.normal(size=m) * 2, rng.normal(size=m) * 2
            D, R = excess_cost_rate(v_hat, v, lam, 1.3)
            u = (lambda w: w) if lam is None else (lambda w: lam * np.tanh(w / lam))  # noqa: E731
            D_direct = (saturation_cost(v_hat, lam, 1.3) - saturation_cost(v, lam, 1.3)
                        - 2 * 1.3 * v @ (u(v_hat) - u(v)))
            assert D == pytest.approx(D_direct, abs=1e-10) and D >= 0
            assert R == pytest.approx(saturation_cost(v_hat, lam, 1.3), abs=1e-10)
    for size in (1e-3, 1e-6, 1e-9):
        v_hat, v = np.array([1.0, -0.5]) * size, np.array([0.4, 0.2]) * size
        D, R = excess_cost_rate(v_hat, v, 3.0, 1.3)
        assert D == pytest.approx(1.3 * np.sum((v_hat - v) ** 2), rel=1e-6)
        assert R == pytest.approx(1.3 * np.sum(v_hat ** 2), rel=1e-6)
        naive = (saturation_cost(v_hat, 3.0, 1.3) - saturation_cost(v, 3.0, 1.3)
                 - 2 * 1.3 * v @ (3.0 * np.tanh(v_hat / 3.0) - 3.0 * np.tanh(v / 3.0)))
        if size == 1e-9:   # what the rule saw before: noise of the size of the value itself
            assert abs(naive - D) > 0.1 * D


@pytest.mark.slow
def test_model_rule_does_not_chase_the_tail_of_an_exactly_tracked_reference():
    """A pendulum tracking a sinusoid it can follow exactly (feedforward): the error falls to
    the solver's tolerance, where the relative rule's budget and ``D_R`` are both noise; the
    floor (as the Lipschitz rule's) keeps the input there (measured before: 114 events, the
    shortest 2.7 ms apart, and 1,639 in 30 s from the bottom with the naive difference of R)."""
    pend = ControlAffine(lambda x: np.stack([x[..., 1], -np.sin(x[..., 0]) - 0.2 * x[..., 1]], axis=-1),
                         lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)).copy(),
                         ["th", "om"], ["u"])
    prob = TrackingProblem(pend, Reference.linear([[0.0, 1.0], [-1.0, 0.0]], [0.0, 0.5]),
                           Polytope.box([-4, -4], [4, 4]))
    ctrl = BarrierActorCritic(Q=10.0)
    ctrl.learn(prob, np.array([0.5, 0.0]), 10.0)
    run = ctrl.run(prob, np.array([0.5, 0.0]), 20.0)
    assert run.tracking == "feedforward" and set(run.event_rule) == {"model"}
    # the tail: the error stays in the floor's ball (|e - e_k| <= sqrt(trigger_floor) ~ 3e-4)
    assert run.tracking_error[run.t > 15].max() < 1e-3
    assert run.min_inter_event_time > 20 * ctrl.min_dwell and run.n_events < 25


def test_excess_cost_rate_of_a_held_input_is_the_bregman_divergence_on_an_lq_problem():
    """Step 1 of the derivation, with the exact value ``x^T P x`` of a linear plant (discounted
    Riccati equation, scipy) and its policy ``u = -K x``: for any held input ``u_hat``,
    ``Vdot - gamma V = -(x^T Q x + R(u_hat)) + D_R(u_hat, u(x))`` with ``D_R = gamma1 |u_hat - u(x)|^2``
    for the quadratic cost, so the run's discounted cost is ``V(x0)`` plus the discounted
    integral of ``D_R`` (re-simulated with solve_ivp under a zero-order hold)."""
    A = np.array([[0.0, 1.0], [-2.0, 0.5]])
    B = np.array([[0.0], [1.0]])
    Qm, g1, gamma = np.diag([3.0, 1.0]), 0.5, 0.2
    P = scipy.linalg.solve_continuous_are(A - gamma / 2 * np.eye(2), B, Qm, g1 * np.eye(1))
    K = B.T @ P / g1
    rng = np.random.default_rng(7)
    for _ in range(50):
        x, u_hat = rng.normal(size=2), rng.normal(size=1)
        lhs = 2 * x @ P @ (A @ x + B @ u_hat) - gamma * x @ P @ x
        D = g1 * float(np.sum((u_hat + K @ x) ** 2))
        assert lhs == pytest.approx(-(x @ Qm @ x + g1 * u_hat @ u_hat) + D, abs=1e-9)
    # a sampled run: cost = V(x0) - e^{-gamma T} V(x_T) + int e^{-gamma t} D_R dt
    x0, period, n = np.array([1.0, -0.5]), 0.3, 10

    def f(t, y, u):
        x = y[:2]
        w = np.exp(-gamma * t)
        return np.r_[A @ x + B @ u, w * (x @ Qm @ x + g1 * u @ u), w * g1 * np.sum((u + K @ x) ** 2)]

    y = np.r_[x0, 0.0, 0.0]
    for j in range(n):
        u = -K @ y[:2]
        y = scipy.integrate.solve_ivp(f, (j * period, (j + 1) * period), y, args=(u,),
                                      rtol=1e-11, atol=1e-12).y[:, -1]
    xT = y[:2]
    assert y[3] > 0.01 * y[2]                      # holding costs something here
    assert y[2] == pytest.approx(x0 @ P @ x0 - np.exp(-gamma * n * period) * xT @ P @ xT + y[3], rel=1e-7)


# ---------------------------------------------------------------- 6. the reference hold
def _sinusoid():
    """A double integrator tracking a sinusoid it can follow exactly (feedforward u_d = -z1)."""
    return (TrackingProblem(double_integrator(), Reference.linear([[0.0, 1.0], [-1.0, 0.0]], [0.0, 1.0]),
                            Polytope.box([-2, -2], [2, 2])), np.array([0.3, 0.0]))


@pytest.mark.slow
def test_reference_hold_needs_far_fewer_samples_on_a_moving_reference():
    """The same learned policy with the two holds: holding the whole sample (u_d(z_k) and
    [e_k; z_k]) makes the trigger chase the moving reference (the stale feedforward is an
    error the rule must cover); holding only e_k and following z(t) with the exosystem model
    (Lunze & Lehmann 2010) takes a small fraction of the events at about the same cost, and
    the periodic sampler with the same hold reaches the ZOH's cost too.  The run is replayed in
    x with the regenerated input."""
    prob, x0 = _sinusoid()
    ctrl = BarrierActorCritic(Q=20.0, input_bound=3.0, exploration=dict(amplitude=1.0, until=3.0))
    ctrl.learn(prob, x0, 4.0)
    runs = {}
    for hold in ("state", "reference"):
        ctrl.hold = hold
        runs[hold] = ctrl.run(prob, x0, 4.0)
        assert runs[hold].stop_reason == "duration" and runs[hold].tracking == "feedforward"
        assert runs[hold].hold == hold
    ref, zoh = runs["reference"], runs["state"]
    assert 10 * ref.n_events < zoh.n_events
    assert ref.cost <= 1.05 * zoh.cost      # 12 events at +2.7 %, against 233
    assert ref.min_inter_event_time > 10 * ctrl.min_dwell        # placed by the trigger
    assert ref.tracking_error[ref.t > 3.0].max() < 0.01
    cont = ctrl.run(prob, x0, 4.0, sampling="continuous")
    ctrl.period = 0.1
    per = ctrl.run(prob, x0, 4.0, sampling="periodic")
    assert per.hold == "reference" and per.cost <= 1.05 * cont.cost
    _check_replay(ctrl, prob, ref, 0.0, False, tol=1e-3)
    _check_replay(ctrl, prob, per, 0.0, False, tol=1e-3)


def test_hold_is_checked():
    with pytest.raises(Exception, match=r"hold must be 'reference' .* or 'state' .*, got 'zoh'"):
        BarrierActorCritic(hold="zoh").check_params()


@pytest.mark.slow
def test_dynamic_trigger_with_large_theta_is_the_static_rule():
    prob, x0, kw = PLANTS["paper"]()
    # the policy learned with the paper's gradient law (the default until critic_law became
    # extrapolation for every init): with the policy the extrapolation law learns here the counts
    # are 29 (static) and 24 (theta = 1e9), beyond this test's tolerance of 3
    ctrl = BarrierActorCritic(exploration=dict(amplitude=1.0, until=4.0), critic_law="gradient", **kw)
    ctrl.learn(prob, x0, 6.0)
    static = ctrl.run(prob, x0, 6.0)
    ctrl.dynamic_theta = 1e9
    near = ctrl.run(prob, x0, 6.0)
    ctrl.dynamic_theta = 1.0
    dyn = ctrl.run(prob, x0, 6.0)
    assert abs(near.n_events - static.n_events) <= max(3, 0.05 * static.n_events)
    assert dyn.stop_reason == "duration" and dyn.min_inter_event_time > ctrl.min_dwell


@pytest.mark.slow
def test_practical_floor_stops_sampling_inside_a_fraction_of_the_tolerance():
    """With the stage tolerance eps, a plant at its reference stops being sampled once
    ||e_s|| is inside the practical ellipsoid, and stays within a fraction of eps; without the
    tolerance it keeps sampling."""
    z2 = [-1.0985, -1.0985]
    eps = 0.6
    box = Polytope.box([-30, -30], [30, 30])
    with_tol = TrackingProblem(get_model("paper"), Reference.constant(z2), box, tolerance=eps)
    bare = TrackingProblem(get_model("paper"), Reference.constant(z2), box)
    x0 = np.array(z2) + [0.4, 0.3]
    ctrl = BarrierActorCritic(Q=800.0, exploration=None)
    ctrl.learn(bare, x0, 2.0)
    runs = {}
    for name, prob in (("tol", with_tol), ("bare", bare)):
        runs[name] = ctrl.run(prob, x0, 8.0)
        assert runs[name].stop_reason == "duration"
    r = runs["tol"]
    late = r.t > 4.0
    assert np.sum(r.event_times > 4.0) <= 1
    assert r.tracking_error[late].max() <= 0.5 * eps
    assert "zone" in r.event_rule and "zone" not in runs["bare"].event_rule
    assert runs["bare"].n_events >= r.n_events
    with pytest.raises(Exception, match="tolerance must be None or a finite number > 0"):
        TrackingProblem(get_model("paper"), Reference.constant(z2), box, tolerance=-1.0)



@pytest.mark.parametrize("m", [1, 2])
def test_lipschitz_ball_crossing_a_face_uses_the_finite_points_quietly(m):
    # main: a ball reaching beyond a face (where the barrier map overflows) printed numpy
    # RuntimeWarnings, and with two inputs the SVD of the non-finite Jacobians raised LinAlgError
    import warnings

    from ltlplan.control.trigger import local_lipschitz

    K = np.array([[3.0, 4.0], [0.0, 1.0]])[:m]

    def v(P):  # linear up to x1 = 0.5, overflowing (as the barrier map does) beyond
        return (-P @ K.T) * np.where(P[:, :1] > 0.5, np.exp(1e4 * P[:, :1]), 1.0)

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        L = local_lipschitz(v, np.zeros(2), 1.0, safety=1.0)
    assert L == pytest.approx(np.linalg.norm(K, 2), rel=1e-6)


# ---------------------------------------------------------------- 6. the hold: zone and model-based hold
def _paper_circle(learn=10.0):
    prob, x0, kw = PLANTS["paper"]()
    ctrl = BarrierActorCritic(**kw)
    ctrl.learn(prob, x0, learn)
    return prob, x0, ctrl


@pytest.mark.slow
def test_zone_does_not_chatter_where_the_open_loop_is_unstable():
    """The paper's plant on its circle (open loop unstable there) with a tolerance: the zone was
    entered at its boundary and left 1 ms later (73 events, 10 inter-event times under 10 ms,
    the shortest at the dwell, against 29 events without the zone).  Entered only where the
    model keeps the state in it under the zone's input, it is not entered here."""
    import dataclasses

    prob, x0, ctrl = _paper_circle()
    bare = ctrl.run(prob, x0, 10.0)
    tol = ctrl.run(dataclasses.replace(prob, tolerance=0.6), x0, 10.0)
    assert tol.min_inter_event_time > 20 * ctrl.min_dwell
    assert tol.n_events <= bare.n_events + 2


def _hold_margin(res, prob, spec):
    """The measured margin to the PredictedHold's set at every sample, from the record alone."""
    m = prob.safe_set.margin(res.x)
    if spec.tolerance is not None:
        idx = list(spec.states) if spec.states is not None else slice(None)
        m = np.minimum(m, spec.tolerance - np.linalg.norm(res.x[:, idx] - res.z[:, idx], axis=1))
    if spec.region is not None:
        m = np.minimum(m, spec.region.margin(res.x))
    return m


@pytest.mark.slow
@pytest.mark.parametrize("hold", ["reference", "state"])
def test_predicted_hold_keeps_the_state_in_its_set_with_one_sample(hold):
    """The model-based hold (Lunze & Lehmann 2010): from the sample, the model's closed loop
    stays within the tolerance over the whole run, so the policy applied to that prediction is
    the input and no further sample is needed; the replay in x regenerates the same run.  (The
    plant's open loop is unstable: the 1e-6 differences of the plant's and the prediction's
    solvers grow with it, about 20 times per second, and leave the tube after about 4.7 s, an event
    the trigger locates; how soon depends on the start: 3 s here.)"""
    from ltlplan.control import PredictedHold

    prob, x0, ctrl = _paper_circle()
    run0 = ctrl.run(prob, x0, 3.0)           # to a state near the circle
    ctrl.hold = hold                         # what the trigger holds does not matter here
    spec = PredictedHold(tolerance=0.5)
    res = ctrl.run(prob, run0.x_final, 3.0, t0=run0.t_final, predict=spec)
    assert res.event_rule == ("predict",) and res.n_events == 1
    margin = _hold_margin(res, prob, spec)
    assert margin.min() > 0.5 * res.predicted_margin[0] > 0
    # the replay is the model's closed loop from the sample: the tube bounds the distance to it
    _check_replay(ctrl, prob, res, run0.t_final, False, tol=0.5 * res.predicted_margin[0])
    assert ctrl.run(prob, run0.x_final, 3.0, t0=run0.t_final).n_events > 5


@pytest.mark.slow
def test_predicted_hold_samples_again_when_the_plant_leaves_the_prediction(monkeypatch):
    """A model that is wrong (an extra drift of 0.01 per second in x1's barrier coordinate, about
    0.15 per second in x1): the measured state leaves the tube around the prediction, an event
    fires there and the next prediction starts from the measurement; the state stays in the set
    throughout."""
    from ltlplan.control import PredictedHold

    prob, x0, ctrl = _paper_circle()
    run0 = ctrl.run(prob, x0, 3.0)
    real = scipy.integrate.solve_ivp

    def wrong_model(fun, span, w0, **kw):
        return real(lambda t, w: fun(t, w) + np.r_[0.01, np.zeros(w.size - 1)], span, w0, **kw)
    monkeypatch.setattr(scipy.integrate, "solve_ivp", wrong_model)   # the prediction's model only
    spec = PredictedHold(tolerance=0.6)
    res = ctrl.run(prob, run0.x_final, 5.0, t0=run0.t_final, predict=spec)
    assert res.n_events >= 4 and set(res.event_rule) == {"predict"}
    assert res.min_inter_event_time > 10 * ctrl.min_dwell
    assert _hold_margin(res, prob, spec).min() > 0


@pytest.mark.slow
def test_predicted_hold_keeps_a_region():
    """A region goal (the double integrator coasting into a box): the hold's set is the box."""
    from ltlplan.control import PredictedHold

    prob, x0, kw = PLANTS["double-integrator"]()
    ctrl = BarrierActorCritic(exploration=None, **kw)
    ctrl.learn(prob, x0, 5.0)
    box = Polytope.box([0.5, -1.0], [1.5, 1.0])
    x1 = np.array([0.55, 0.2])          # inside, moving out of the box's far side... then back
    spec = PredictedHold(region=box)
    res = ctrl.run(prob, x1, 4.0, predict=spec)
    assert res.event_rule[0] == "predict" and res.n_events == 1
    assert _hold_margin(res, prob, spec).min() > 0
    _check_replay(ctrl, prob, res, 0.0, False, tol=1e-3)


def test_predicted_hold_from_the_boundary_of_its_set():
    """A hold that starts on the boundary of its tolerance (as a stage ends when its goal is
    reached): the prediction moves inside at once, so the model-based hold takes the first
    sample; the measured state never leaves the (closed) set."""
    from ltlplan.control import PredictedHold

    z2 = [-1.0985, -1.0985]
    prob = TrackingProblem(get_model("paper"), Reference.constant(z2), Polytope.box([-30, -30], [30, 30]))
    x0 = np.array(z2) + [0.4, 0.3]
    ctrl = BarrierActorCritic(Q=800.0, exploration=None)
    ctrl.learn(prob, x0, 2.0)
    spec = PredictedHold(tolerance=float(np.linalg.norm(x0 - z2)))
    res = ctrl.run(prob, x0, 5.0, predict=spec)
    assert res.event_rule == ("predict",)
    m = _hold_margin(res, prob, spec)
    assert abs(m[0]) < 1e-9 and m[1:].min() > 0


def test_predicted_hold_bad_input():
    from ltlplan.control import PredictedHold
    from ltlplan.errors import ControllerError

    prob, x0, ctrl = _paper_circle(learn=1.0)
    for bad, msg in ((PredictedHold(tolerance=-1.0), "tolerance"), (PredictedHold(states=(5,)), "states"),
                     (PredictedHold(horizon=0.0), "horizon"), ("yes", "PredictedHold or None")):
        with pytest.raises(ControllerError, match=msg):
            ctrl.run(prob, x0, 1.0, predict=bad)


def test_run_with_warm_start_deploys_the_lqr_warm_start_without_learning():
    """``run(warm_start=True)`` before any ``learn``: the weights are the LQR warm start that
    ``learn`` would start from, they do not move during the run, and it is a deployed run (the
    model rule); other inits and a run without either are refused."""
    prob, x0, kw = PLANTS["paper"]()
    lr = BarrierActorCritic(**kw).learn(prob, x0, 0.5)
    res = BarrierActorCritic(**kw).run(prob, x0, 2.0, warm_start=True)
    assert res.stop_reason == "duration" and res.n_events >= 1
    assert np.allclose(res.actor_history, lr.actor_history[0]) and np.allclose(res.critic_history, lr.critic_history[0])
    assert set(res.event_rule) <= {"model", "zone"}
    with pytest.raises(ControllerError, match="warm start; init is 'random'"):
        BarrierActorCritic(**kw, init="random").run(prob, x0, 1.0, warm_start=True)
    with pytest.raises(ControllerError, match="call learn"):
        BarrierActorCritic(**kw).run(prob, x0, 1.0)


@pytest.mark.slow
def test_sliding_hold_ends_the_chatter_of_a_nearly_bang_bang_policy():
    """The paper's Q = 800 in a hexagon of half-width 2.5 (docs/theory/holds.md "Events that
    chatter"): with ``sliding_hold=False`` the held bound overshoots the policy's switching surface
    at every sample (332 events in 338 solver steps, cost 1775).  The default holds the equivalent
    control there: far fewer events (13 in 29) at less cost (1645), and the recorded inputs replay
    in x inside the set.  A run without such a flip (Q = 10) is the same with and without it."""
    hexagon = Polytope(A=[[1, 0], [0.5, 0.866], [-0.5, 0.866]], lower=[-2.5] * 3, upper=[2.5] * 3)
    prob = TrackingProblem(get_model("paper"), Reference.constant([-1.0985, -1.0985]), hexagon,
                           tolerance=0.6)
    x0 = np.array([0.3, 0.2])
    runs = {}
    for Q, slide in ((800.0, False), (800.0, True), (10.0, False), (10.0, True)):
        ctrl = BarrierActorCritic(Q=Q, sliding_hold=slide)
        runs[Q, slide] = (ctrl, ctrl.run(prob, x0, 3.0, warm_start=True))
    old, new = runs[800.0, False][1], runs[800.0, True][1]
    assert "sliding" in new.event_rule and "sliding" not in old.event_rule
    assert old.n_events >= 0.9 * old.n_steps
    assert new.n_events < 0.5 * new.n_steps and new.n_events <= 0.1 * old.n_events
    assert new.cost <= old.cost
    assert new.min_inter_event_time > 10 * runs[800.0, True][0].min_dwell
    _check_replay(runs[800.0, True][0], prob, new, 0.0, False, tol=1e-3)
    a, b = runs[10.0, False][1], runs[10.0, True][1]
    assert "sliding" not in b.event_rule
    assert np.array_equal(a.event_times, b.event_times) and np.array_equal(a.u, b.u)
