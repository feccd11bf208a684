"""BarrierActorCritic: the known answers of docs/theory/known-answers.md, events, safety."""

import numpy as np
import pytest
import scipy.linalg

from ltlplan.control import TrackingProblem, get
from ltlplan.control.actor_critic import BarrierActorCritic, saturation_cost
from ltlplan.control.basis import QuadraticBasis
from ltlplan.systems import ControlAffine, Polytope, Reference, get_model

CIRCLE = [[0.0, 0.5], [-0.5, 0.0]]


def linear_system(A, B):
    A = np.asarray(A, float)
    B = np.asarray(B, float)
    n, m = B.shape
    return ControlAffine(lambda x: x @ A.T, lambda x: np.broadcast_to(B, x.shape[:-1] + B.shape).copy(),
                         [f"x{i + 1}" for i in range(n)], [f"u{j + 1}" for j in range(m)])


# ---------------------------------------------------------------- 1. Vamvoudakis & Lewis 2010
def _vl(exploration):
    prob = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]))
    ctrl = BarrierActorCritic(Q=1.0, input_bound=None, discount=0.0, gamma1=1.0,
                              basis="quadratic-error", critic_rate=100.0, actor_rate=0.5,
                              exploration=exploration, critic_law="gradient")
    res = ctrl.learn(prob, np.array([0.5, -0.5]), 30.0, initial_weights=(np.ones(3), np.ones(3)))
    return ctrl, res


@pytest.mark.slow
def test_vamvoudakis_lewis_known_weights_and_policy():
    ctrl, res = _vl(dict(amplitude=5.0, until=24.0))
    assert res.basis_labels == ("e_x1^2", "e_x1*e_x2", "e_x2^2")
    np.testing.assert_allclose(res.critic_weights, [0.5, 0.0, 1.0], atol=0.02)
    g = np.linspace(-1, 1, 21)
    grid = np.array([[a, b] for a in g for b in g])
    ustar = -(np.cos(2 * grid[:, 0]) + 2) * grid[:, 1]
    u = ctrl.policy(0.0, grid)[:, 0]
    assert np.abs(u - ustar).max() <= 0.02 * np.abs(ustar).max()
    # value function too
    V = ctrl.value(0.0, grid)
    np.testing.assert_allclose(V, 0.5 * grid[:, 0] ** 2 + grid[:, 1] ** 2, atol=0.02)
    assert any("lambda = inf" in n for n in res.notes)


def test_without_probing_noise_the_weights_are_wrong():
    _, res = _vl(None)
    assert np.abs(res.critic_weights - [0.5, 0.0, 1.0]).max() > 0.1


# ---------------------------------------------------------------- 2. linear-quadratic
SYSTEMS = {
    "2-state": ([[0.0, 1.0], [-1.0, -0.5]], [[0.0], [1.0]]),
    "3-state": ([[-0.5, 1.0, 0.0], [0.0, -0.2, 1.0], [0.3, 0.0, -1.0]], [[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]),
}


def _lq_case(A, B, H, gamma, duration, amp, alpha, z0=1.0, actor_rate=0.5):
    A, B = np.asarray(A, float), np.asarray(B, float)
    n = A.shape[0]
    sysm = linear_system(A, B)
    Q = np.eye(n)
    if H is None:
        ref = Reference.constant(np.zeros(n))
        Aa, Ba, Qa = A, B, Q
        basis = "quadratic-error"
    else:
        ref = Reference.linear(H, np.r_[z0, np.zeros(n - 1)] if np.ndim(z0) == 0 else z0)
        Aa = np.block([[A, A - H], [np.zeros((n, n)), H]])
        Ba = np.r_[B, np.zeros_like(B)]
        Qa = scipy.linalg.block_diag(Q, np.zeros((n, n)))
        basis = "quadratic"
    P = scipy.linalg.solve_continuous_are(Aa - gamma / 2 * np.eye(Aa.shape[0]), Ba, Qa, np.eye(B.shape[1]))
    ctrl = BarrierActorCritic(Q=1.0, input_bound=None, discount=gamma, gamma1=1.0, basis=basis,
                              critic_rate=alpha, actor_rate=actor_rate, critic_law="gradient", tracking="paper",
                              exploration=dict(amplitude=amp, until=0.9 * duration,
                                               frequencies=(1.0, 2.3, 3.7, 5.3, 7.9, 11.3)),
                              rtol=1e-6, max_step=0.1)
    prob = TrackingProblem(sysm, ref)
    qb = QuadraticBasis(Aa.shape[0], None if H is None else None)
    if H is None:
        qb = QuadraticBasis(2 * n, range(n))
        Pfull = scipy.linalg.block_diag(P, np.zeros((n, n)))
    else:
        Pfull = P
    theta_true = qb.weights_from_matrix(Pfull)
    theta0 = 0.6 * theta_true  # a stabilising but wrong start
    res = ctrl.learn(prob, np.r_[0.5, np.zeros(n - 1)], duration, initial_weights=(theta0, theta0))
    P_learned = qb.matrix(res.critic_weights)
    return P_learned, Pfull, ctrl, res


@pytest.mark.slow
@pytest.mark.parametrize("name, alpha", [("2-state", 400.0), ("3-state", 400.0), ("3-state, 3 inputs", 100.0)])
def test_lq_regulation_matches_care(name, alpha):
    A, B = (SYSTEMS["3-state"][0], np.eye(3)) if name == "3-state, 3 inputs" else SYSTEMS[name]
    Pl, Pt, _, _ = _lq_case(A, B, None, 0.0, 40.0, 3.0, alpha)
    assert np.linalg.norm(Pl - Pt) <= 0.02 * np.linalg.norm(Pt)


@pytest.mark.slow
def test_lq_tracking_2_state_matches_discounted_augmented_care():
    """Tracking a circle z' = H z: the whole augmented P within 2%."""
    A, B = SYSTEMS["2-state"]
    H = np.array([[0.0, 1.5], [-1.5, 0.0]])
    Pl, Pt, _, _ = _lq_case(A, B, H, 1.0, 90.0, 3.0, 30.0, z0=0.3)
    assert np.linalg.norm(Pl - Pt) <= 0.02 * np.linalg.norm(Pt)


# The 3-state tracking case: the 3-state plant above with all three states actuated (B = I), and a
# mixed-mode exosystem: a rotation in (z1, z2) (eigenvalues +-1.5i) and a slowly growing z3 mode
# (eigenvalue +0.004 < gamma/2, so the discounted augmented CARE is well posed).
A3_TRACK = SYSTEMS["3-state"][0]
B3_TRACK = np.eye(3)
H3_TRACK = np.array([[0.0, 1.5, 0.0], [-1.5, 0.0, 0.0], [0.0, 0.0, 0.004]])
Z0_3_TRACK = np.array([0.3, 0.0, 0.15])


def _rel(Pl, Pt, rows, cols):
    ix = np.ix_(rows, cols)
    return np.linalg.norm(Pl[ix] - Pt[ix]) / np.linalg.norm(Pt[ix])


@pytest.mark.slow
def test_lq_tracking_3_state_matches_discounted_augmented_care():
    """3 states, 3 inputs, mixed-mode exosystem: the whole augmented P within 2%.

    Why this exosystem: under a pure rotation with z3 constant, ``z1^2 + z2^2`` and ``z3^2`` are
    both constant along the reference, so their difference has a zero critic regressor and is
    never learned (docs/theory/known-answers.md, "4. Excitation matters"); the policy rows then
    missed 2% too (2.9%). A slowly growing z3 mode makes every quadratic in z vary differently in
    time, so all 21 weights are excited, and it stays excited over the horizon (a decaying mode
    dies out and leaves its weights unlearned: with eigenvalue -0.01 P_zz stayed 5% off).  Three
    inputs speed up the e-blocks (with the plant's two inputs the policy rows plateau at about
    2.3%).

    Measured (350 s, about 2.5 s): whole P 0.5%, policy rows [P_ee, P_ez] 0.4%, P_ee 0.3%,
    P_zz 0.5%.  The policy rows are robust: 0.1-1.3% for amplitude 2.5-3.5, z3(0) in 0.12-0.2,
    exploration up to 0.7-1.0 of the run, 350-450 s.  The reference-reference block is the fragile
    part: ``z1^2 + z2^2`` against ``z3^2`` is only weakly excited, so in those neighbouring settings
    P_zz ends 1-5% off (whole P 1.3-3.3%); it does not enter the policy v = -B^T (P_ee e + P_ez z).
    """
    Pl, Pt, _, _ = _lq_case(A3_TRACK, B3_TRACK, H3_TRACK, 1.0, 350.0, 3.0, 60.0, z0=Z0_3_TRACK)
    e = range(3)
    assert _rel(Pl, Pt, range(6), range(6)) <= 0.02
    assert _rel(Pl, Pt, e, range(6)) <= 0.02
    assert _rel(Pl, Pt, e, e) <= 0.02


@pytest.mark.slow
def test_lq_tracking_3_state_without_exploration_is_far_off():
    """The same run without probing noise: the policy rows stay about 30% off (measured 32%)."""
    Pl, Pt, _, _ = _lq_case(A3_TRACK, B3_TRACK, H3_TRACK, 1.0, 350.0, 0.0, 60.0, z0=Z0_3_TRACK)
    assert _rel(Pl, Pt, range(3), range(6)) > 0.15


# ---------------------------------------------------------------- 3. safety
@pytest.mark.slow
def test_tight_box_aggressive_exploration_never_leaves():
    box = Polytope.box([-0.62, -0.62], [0.62, 0.62])
    prob = TrackingProblem(get_model("paper"), Reference.linear(CIRCLE, [0.0, 0.5]), box)
    # exploration six times the input bound: the applied input is saturated most of the time
    # the paper's gradient law: the extrapolation law's value iteration diverges in this box when
    # the exploration saturates the input (a known limitation: docs/theory/learning.md
    # "Bellman-error extrapolation")
    ctrl = BarrierActorCritic(Q=50.0, input_bound=2.0, critic_rate=1.0, critic_law="gradient",
                              exploration=dict(amplitude=12.0, until=10.0))
    res = ctrl.learn(prob, np.array([0.55, -0.55]), 10.0)
    assert res.stop_reason == "duration"
    assert np.all(box.contains(res.x)) and res.min_safety_margin > 0
    assert np.all(np.abs(res.u) <= 2.0) and res.max_abs_u <= 2.0
    assert res.max_abs_u > 1.9  # the exploration really saturates
    # the reference comes within 0.12 of the faces
    assert box.margin(res.z).min() < 0.13


@pytest.mark.slow
def test_drift_into_a_face_is_a_reported_safety_violation():
    # xdot = 1 + u with |u| < 0.1: no admissible input keeps the state inside
    drift = ControlAffine(lambda x: np.ones_like(x), lambda x: np.ones(x.shape + (1,)), ["x"], ["u"])
    box = Polytope.box([-1.0], [1.0])
    prob = TrackingProblem(drift, Reference.constant([0.0]), box)
    ctrl = BarrierActorCritic(Q=1.0, input_bound=0.1, exploration=None, tracking="paper")
    res = ctrl.learn(prob, np.array([0.0]), 5.0)
    assert res.stop_reason == "safety"
    v = res.safety_violation
    assert v["row"] == 0 and v["side"] == "upper" and 0.9 < v["time"] < 1.2
    assert v["state"][0] == pytest.approx(1.0, abs=1e-6)
    assert np.all(res.x <= 1.0) and res.t_final < 1.2
    assert any("safety violation" in n and "upper face" in n for n in res.notes)
    # the safeguard engaged first (push-back input at the bound) but could not help
    assert res.guard_active.any()
    assert np.all(res.held_input[res.guard_active] < 0)


# ---------------------------------------------------------------- 4. intermittent, paper example
@pytest.fixture(scope="module")
def paper_learned():
    prob = TrackingProblem(get_model("paper"), Reference.linear(CIRCLE, [0.0, 0.5]),
                           Polytope.box([-30, -30], [30, 30]))
    ctrl = BarrierActorCritic(Q=800.0)
    res = ctrl.learn(prob, np.array([1.0, -1.0]), 100.0)
    return prob, ctrl, res


@pytest.mark.slow
def test_paper_example_learning_run(paper_learned):
    prob, ctrl, res = paper_learned
    assert res.min_safety_margin > 0 and res.max_abs_u < ctrl.input_bound
    assert res.n_events < res.n_steps
    assert res.tracking_error[res.t > 5].max() < 0.6  # inside eps after the transient
    assert res.tracking_error[0] > 1.5
    # the actor changes only at events
    jumps = np.flatnonzero(np.any(np.diff(res.actor_history, axis=0) != 0, axis=1)) + 1
    assert set(res.t[jumps]) <= set(res.event_times)


@pytest.mark.slow
def test_paper_example_intermittent_vs_continuous(paper_learned):
    prob, ctrl, res = paper_learned
    ev = ctrl.run(prob, res.x_final, 60.0, t0=res.t_final)
    co = ctrl.run(prob, res.x_final, 60.0, t0=res.t_final, sampling="continuous")
    assert ev.mean_inter_event_time >= 0.1
    assert ev.min_inter_event_time > 0
    assert abs(ev.cost - co.cost) <= 0.1 * co.cost
    assert ev.tracking_error.max() < 1.0  # bounded (not -> 0)


@pytest.mark.slow
def test_event_times_are_located_on_the_trigger_surface(paper_learned):
    prob, ctrl, res = paper_learned
    ctrl.trigger = "lipschitz"  # the static rule (the model rule: tests/control/test_control_trigger.py)
    try:
        run = ctrl.run(prob, res.x_final, 10.0, t0=res.t_final)
    finally:
        ctrl.trigger = "auto"
    T = __import__("ltlplan.control.barrier", fromlist=["BarrierTransform"]).BarrierTransform(prob.safe_set)
    S = T.to_s(run.x)
    Zs = T.to_s(run.z)
    X = np.c_[S - Zs, Zs]
    lam, g1, beta = ctrl.input_bound, ctrl.gamma1, ctrl.beta
    on_surface = checked = 0
    for j in range(1, run.n_events - 1):
        i0 = np.searchsorted(run.t, run.event_times[j - 1])
        i1 = np.searchsorted(run.t, run.event_times[j])
        if run.event_times[j] - run.event_times[j - 1] <= ctrl.min_dwell * 1.01:
            continue
        L = run.lipschitz[j - 1]
        v_hat = lam * np.arctanh(run.u_hat[i1 - 1] / lam)
        X_hat = X[i0]
        if run.hold == "reference":   # the held error at the live reference: the gap is e_k - e
            X_hat = np.r_[X[i0, :2], X[i1, 2:]]
            # the applied actor: the Simplex backup's (LQR) weights while it is active
            th = (ctrl._S.backup_weights() if run.backup_active.size and run.backup_active[j - 1]
                  else run.actor_history[i0])
            v_hat = ctrl._S.actor_v(X_hat, th)
        R = saturation_cost(v_hat, lam, g1)
        e = X[i1, :2]
        # the rule derived for our cost: gamma1 L^2 ||X_hat - X||^2 = (1 - beta^2) e^T Q e + R(u_hat)
        thr = max(((1 - beta ** 2) * 800.0 * e @ e + R) / (L ** 2 * g1), ctrl.trigger_floor)
        lhs = np.sum((X_hat - X[i1]) ** 2)
        # an event fires on the trigger surface, or earlier when X leaves the ball where L holds
        assert lhs <= thr * (1 + 1e-4)
        on_surface += lhs == pytest.approx(thr, rel=1e-5)
        checked += 1
    assert checked > 20 and on_surface > 0.5 * checked


# ---------------------------------------------------------------- 5. cost and policy agree
@pytest.mark.parametrize("lam", [None, 0.7, 5.0])
def test_dH_du_vanishes_at_the_policy(lam):
    rng = np.random.default_rng(1)
    g1 = 1.7
    for _ in range(5):
        Gt_dV = rng.normal(size=2) * 3
        v = -Gt_dV / (2 * g1)
        u_star = v if lam is None else lam * np.tanh(v / lam)

        def H(u):
            a = u if lam is None else lam * np.arctanh(u / lam)
            return Gt_dV @ u + saturation_cost(a, lam, g1)

        for j in range(2):
            h = 1e-6 * (1 if lam is None else min(1.0, lam - abs(u_star[j])))
            e = np.zeros(2)
            e[j] = h
            assert (H(u_star + e) - H(u_star - e)) / (2 * h) == pytest.approx(0.0, abs=1e-5)


# ---------------------------------------------------------------- 6. monitor, warm start, baseline
@pytest.mark.slow
def test_monitor_stops_and_warm_start_notes():
    prob = TrackingProblem(get_model("paper"), Reference.linear(CIRCLE, [0.0, 0.5]),
                           Polytope.box([-30, -30], [30, 30]))
    ctrl = BarrierActorCritic(Q=800.0)
    seen = []

    def mon(t, x):
        seen.append(t)
        return t >= 7.0

    res = ctrl.learn(prob, np.array([1.0, -1.0]), 10.0, t0=5.0, monitor=mon)
    assert res.stop_reason == "monitor" and 7.0 <= res.t_final < 7.2
    assert seen[0] == 5.0 and res.t[0] == 5.0 and res.t_final == seen[-1]
    np.testing.assert_allclose(res.z[0], [0.5 * np.sin(2.5), 0.5 * np.cos(2.5)], atol=1e-12)
    res2 = ctrl.learn(prob, res.x_final, 1.0, t0=res.t_final, initial_weights=res.weights)
    assert "warm start from the given initial_weights" in res2.notes
    np.testing.assert_allclose(res2.critic_history[0], res.critic_weights)
    res3 = ctrl.learn(prob, res.x_final, 1.0, t0=res.t_final, initial_weights=(np.ones(3), np.ones(3)))
    assert any("initial_weights ignored" in n for n in res3.notes)


def test_lqr_baseline_periodic_and_saturated():
    prob = TrackingProblem(get_model("paper"), Reference.linear(CIRCLE, [0.0, 0.5]),
                           Polytope.box([-30, -30], [30, 30]))
    base = get("barrier-lqr")(Q=800.0, input_bound=1.5, period=0.1)
    res = base.learn(prob, np.array([1.0, -1.0]), 10.0)
    assert res.controller == "barrier-lqr" and res.n_events == 101
    np.testing.assert_allclose(np.diff(res.event_times), 0.1, atol=1e-9)
    assert res.max_abs_u <= 1.5 and res.max_abs_u > 1.4  # saturated at the start
    assert res.tracking_error[-1] < 0.6
    np.testing.assert_array_equal(res.critic_history[0], res.critic_history[-1])


def test_critic_residual_uses_the_actor_output_not_the_noisy_input():
    """With the exact V* and u*, the Bellman residual is zero along a trajectory driven by a
    strong probing signal: the residual is evaluated at u_hat (docs/theory/learning.md "Critic
    laws")."""
    prob = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]))
    ctrl = BarrierActorCritic(Q=1.0, input_bound=None, discount=0.0, basis="quadratic-error",
                              critic_rate=0.0, actor_rate=0.0, exploration=dict(amplitude=5.0))
    exact = np.array([0.5, 0.0, 1.0])
    res = ctrl.learn(prob, np.array([0.5, -0.5]), 5.0, initial_weights=(exact, exact))
    assert np.abs(res.u - res.u_hat).max() > 1.0  # the noise is really applied
    assert np.abs(res.critic_error).max() < 1e-9
    np.testing.assert_allclose(res.u_hat[:, 0], -(np.cos(2 * res.x[:, 0]) + 2) * res.x[:, 1], atol=1e-12)
