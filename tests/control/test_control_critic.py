"""The critic laws (docs/theory/learning.md "Critic laws"; docs/theory/known-answers.md): learning
from random and zero weights with Bellman-error extrapolation, negative checks for the plain
gradient law, feedforward tracking, the learning diagnostics and their validation."""

import numpy as np
import pytest
import scipy.linalg

from ltlplan.control import TrackingProblem
from ltlplan.control.actor_critic import BarrierActorCritic
from ltlplan.control.basis import QuadraticBasis
from ltlplan.control.critic import Extrapolation
from ltlplan.control.feedforward import check_reference, steady_input
from ltlplan.errors import ControllerError
from ltlplan.systems import ControlAffine, Polytope, Reference, get_model

G = np.linspace(-1, 1, 21)
GRID = np.array([[a, b] for a in G for b in G])
V_STAR = 0.5 * GRID[:, 0] ** 2 + GRID[:, 1] ** 2
U_STAR = -(np.cos(2 * GRID[:, 0]) + 2) * GRID[:, 1]

# the 3-state, 1-input linear example of Vamvoudakis & Lewis (2010)
A3 = np.array([[-1.01887, 0.90506, -0.00215], [0.82225, -1.07741, -0.17555], [0.0, 0.0, -1.0]])
B3 = np.array([[0.0], [0.0], [1.0]])


def linear_system(A, B):
    return ControlAffine(lambda x: x @ A.T, lambda x: np.broadcast_to(B, x.shape[:-1] + B.shape).copy(),
                         [f"x{i + 1}" for i in range(A.shape[0])], ["u"])


def vl_errors(ctrl):
    V = ctrl.value(0.0, GRID)
    u = ctrl.policy(0.0, GRID)[:, 0]
    return (float(np.abs(V - V_STAR).max() / np.abs(V_STAR).max()),
            float(np.abs(u - U_STAR).max() / np.abs(U_STAR).max()))


def vl_learn(duration, **kw):
    prob = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]))
    kw.setdefault("critic_law", "extrapolation")
    ctrl = BarrierActorCritic(Q=1.0, input_bound=None, discount=0.0, basis="quadratic-error", **kw)
    res = ctrl.learn(prob, np.array([0.5, -0.5]), duration)
    return ctrl, res


# ---------------------------------------------------------------- 1. VL2010 from random and zero weights
@pytest.mark.slow
@pytest.mark.parametrize("init, seed", [("zero", 0)] + [("random", s) for s in range(5)])
def test_vl2010_learns_from_random_and_zero_weights_without_probing(init, seed):
    """No exploration at all: the extrapolated Bellman errors replace persistence of excitation.
    Measured: every case exact to 1e-9 after 20 s; the known answer within 2% on [-1, 1]^2."""
    ctrl, res = vl_learn(20.0, init=init, seed=seed, exploration=None)
    eV, eu = vl_errors(ctrl)
    assert eV <= 0.02 and eu <= 0.02
    assert res.critic_law == "extrapolation" and res.converged
    np.testing.assert_allclose(res.critic_weights, [0.5, 0.0, 1.0], atol=1e-4)
    # the start is really far off (random weights are not the answer)
    assert np.abs(res.critic_history[0] - [0.5, 0.0, 1.0]).max() > 0.1
    # diagnostics: the Bellman error over the points vanishes, the rank condition holds
    assert res.bellman_rms.shape == res.t.shape == res.rank_condition.shape
    assert res.bellman_rms_relative[-1] < 1e-6 < res.bellman_rms_relative[0]
    assert res.rank_condition.min() > 0


def test_vl2010_gradient_law_from_random_weights_without_probing_is_far_off():
    """Negative check: the paper's normalised gradient law, same problem and start, no exploration
    (5 s: the plant is unstable under the initial policy, longer runs only take long; measured
    72% off in value, 129% in policy)."""
    ctrl, res = vl_learn(5.0, init="random", seed=0, exploration=None, critic_law="gradient",
                         critic_rate=100.0)
    eV, eu = vl_errors(ctrl)
    assert max(eV, eu) > 0.1
    assert not res.converged


@pytest.mark.slow
def test_extrapolation_least_squares_law_alone_reaches_the_wrong_root_from_zero():
    """The RLS law (docs/theory/learning.md "Bellman-error extrapolation") evaluates the actor's
    policy (policy iteration): from zero weights on this open-loop unstable plant it converges to
    the anti-stabilising solution of the HJB equation (measured (-0.59, -1.37, 0.25)), which is why
    the law starts with value iteration (``vi_rate > 0``, the default)."""
    _, res = vl_learn(3.0, init="zero", exploration=None, extrapolation={"vi_rate": 0.0})
    assert res.critic_weights[2] < 0.5 and np.abs(res.critic_weights - [0.5, 0.0, 1.0]).max() > 0.3


@pytest.mark.slow
def test_rls_phase_after_value_iteration_keeps_the_answer():
    """Value iteration for 5 s, then the least-squares (RLS) law of section 8: still the answer."""
    ctrl, res = vl_learn(20.0, init="random", seed=3, exploration=None, extrapolation={"vi_time": 5.0})
    assert any("value-iteration phase ended at t = 5" in n for n in res.notes)
    assert max(vl_errors(ctrl)) <= 0.02


# ---------------------------------------------------------------- 2. the 3-state linear example
def _lin3(critic_law, duration, seed=0):
    P = scipy.linalg.solve_continuous_are(A3, B3, np.eye(3), np.eye(1))
    prob = TrackingProblem(linear_system(A3, B3), Reference.constant(np.zeros(3)))
    ctrl = BarrierActorCritic(Q=1.0, input_bound=None, discount=0.0, basis="quadratic-error",
                              init="random", seed=seed, exploration=None, critic_law=critic_law,
                              critic_rate=10.0 if critic_law == "extrapolation" else 100.0)
    res = ctrl.learn(prob, np.ones(3), duration)
    Pl = QuadraticBasis(6, range(3)).matrix(res.critic_weights)[:3, :3]
    return float(np.linalg.norm(Pl - P) / np.linalg.norm(P)), res


@pytest.mark.slow
def test_vl2010_linear_3_state_from_random_weights_matches_care():
    """Measured: 1e-11 relative after 60 s from random weights (no exploration)."""
    for seed in (0, 1):
        err, res = _lin3("extrapolation", 60.0, seed)
        assert err <= 0.02
        assert res.converged


@pytest.mark.slow
def test_vl2010_linear_3_state_gradient_law_without_probing_is_far_off():
    err, _ = _lin3("gradient", 60.0)
    assert err > 0.2


# ---------------------------------------------------------------- 3. feedforward tracking
HOLD = np.array([-1.5, -1.5])


def _hold(tracking):
    prob = TrackingProblem(get_model("paper"), Reference.constant(HOLD), Polytope.box([-30, -30], [30, 30]))
    ctrl = BarrierActorCritic(Q=800.0, tracking=tracking, exploration=dict(amplitude=1.0, until=15.0))
    res = ctrl.learn(prob, np.array([-1.0, -1.0]), 30.0)
    dep = ctrl.run(prob, res.x_final, 20.0, t0=res.t_final)
    return ctrl, res, dep


@pytest.mark.slow
def test_feedforward_holds_a_target_that_needs_a_holding_input():
    """(-1.5, -1.5) needs u = -0.728: with feedforward the deployed policy settles on it
    (measured 0.002), within the bound; tracking="auto" picks feedforward here."""
    ctrl, res, dep = _hold("auto")
    assert res.tracking == "feedforward" and any("tracking = auto: feedforward" in n for n in res.notes)
    assert dep.tracking_error[dep.t > dep.t[-1] - 5].max() < 0.05
    assert max(res.max_abs_u, dep.max_abs_u) < ctrl.input_bound
    np.testing.assert_allclose(dep.u[-1], steady_input(get_model("paper"), lambda z: 0 * z, HOLD)[0],
                               atol=0.02)
    # policy() gives the input the simulation applies: u_d(z) + mu (mu = 0 on the reference)
    ud = steady_input(get_model("paper"), lambda z: 0 * z, HOLD)[0]
    np.testing.assert_allclose(ctrl.policy(dep.t[-1], HOLD), ud, atol=1e-9)
    np.testing.assert_allclose(ctrl.policy(dep.t[-1], np.stack([HOLD, HOLD]))[:, 0], [ud[0], ud[0]], atol=1e-9)
    np.testing.assert_allclose(ctrl.policy(dep.t[-1], dep.x[-1]), dep.u[-1], atol=0.02)


@pytest.mark.slow
def test_paper_tracking_keeps_an_offset_on_the_same_target():
    """The same run with the cost on the whole input: a steady offset remains (measured 0.19)."""
    _, _, dep = _hold("paper")
    assert dep.tracking_error[-1] > 0.1


def test_feedforward_checks_the_bound_and_the_residual():
    prob = TrackingProblem(get_model("paper"), Reference.constant(HOLD))
    with pytest.raises(ControllerError, match=r"at t = 0 the steady input u = -0\.7276 \(input row 0\) "
                                              r"has \|u_d\| >= lambda = 0\.5"):
        BarrierActorCritic(input_bound=0.5, tracking="feedforward").learn(prob, np.zeros(2), 1.0)
    circle = TrackingProblem(get_model("paper"), Reference.linear([[0, 0.5], [-0.5, 0]], [0, 0.5]))
    note, rmax = check_reference(circle, 0.0, 20.0, 3.0)
    assert "not exactly trackable" in note and "derivative of x1" in note and rmax == pytest.approx(0.559, abs=1e-3)
    # auto falls back to the paper's tracking there and says why
    res = BarrierActorCritic(Q=800.0, exploration=None).learn(circle, np.array([1.0, -1.0]), 1.0)
    assert res.tracking == "paper" and any("tracking = auto: paper" in n for n in res.notes)


# ---------------------------------------------------------------- 4. parameters
@pytest.mark.parametrize("kwargs, msg", [
    (dict(critic_law="rls"), r"critic_law must be one of \['extrapolation', 'gradient', 'auto'\], got 'rls'"),
    (dict(backup="pid"), r"backup must be one of \['auto', 'lqr', 'none'\], got 'pid'"),
    (dict(certify_tol=1.5), r"certify_tol must be in \(0, 1\), got 1.5"),
    (dict(tracking="ff"), r"tracking must be one of \['auto', 'feedforward', 'paper'\], got 'ff'"),
    (dict(extrapolation={"points": 0}), r"extrapolation.points must be an integer in \[1, 100000\]"),
    (dict(extrapolation={"radius": "big"}), r"extrapolation.radius must be a finite number > 0 or 'auto'"),
    (dict(extrapolation={"gain": 1e9}), r"need gain_min < gain <= gain_max"),
    (dict(extrapolation={"vi_rate": -1}), r"extrapolation.vi_rate must be a finite number >= 0"),
    (dict(extrapolation={"pts": 3}), r"extrapolation: unknown keys \['pts'\]"),
    (dict(extrapolation=[1]), r"extrapolation must be None, a dict or an Extrapolation"),
])
def test_bad_learning_parameters_name_the_key(kwargs, msg):
    with pytest.raises(ControllerError, match=msg):
        BarrierActorCritic(**kwargs).check_params()


def test_extrapolation_points_and_radius_reported():
    e = Extrapolation()
    assert e.n_points(3) == 20 and e.n_points(21) == 42
    assert e.radius_for(np.array([0.3, 0.4])) == pytest.approx(0.5) and e.radius_for(np.zeros(2)) == 0.05
    _, res = vl_learn(2.0, init="zero", exploration=None)
    assert res.extrapolation_points == 20 and res.extrapolation_radius == pytest.approx(np.sqrt(0.5))


# ---------------------------------------------------------------- 5. diagnostics in report.json and critic.png
@pytest.mark.slow
def test_learning_diagnostics_reach_the_report_and_the_plot():
    from ltlplan.report.summary import _learning_diagnostics

    _, res = vl_learn(12.0, init="zero", exploration=None)
    d = _learning_diagnostics(res)
    assert d["critic_law"] == "extrapolation" and d["converged"] is True
    assert d["bellman_rms_relative_final"] < 1e-6 and d["rank_condition_min"] > 0
    assert "within 1%" in d["convergence_rule"] and d["extrapolation_points"] == 20
    assert _learning_diagnostics(object()) is None  # a controller without a critic law


# ---------------------------------------------------------------- 6. Simplex backup (learning from random safely)
def _regulate(init, backup, duration, seed=0, **kw):
    """The paper plant regulated to 0 in the +-30 box with the paper's Q = 800, no exploration: from
    random weights its open-loop instability (x2' ~ 4 x2) reaches the face in about 2 s."""
    prob = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]), Polytope.box([-30, -30], [30, 30]))
    ctrl = BarrierActorCritic(Q=800.0, init=init, seed=seed, exploration=None, backup=backup, **kw)
    return ctrl, ctrl.learn(prob, np.array([1.0, -1.0]), duration)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_simplex_backup_keeps_random_init_safe_while_the_critic_learns(seed):
    """With the LQR backup applied until the learned actor is certified, the run stays inside; the
    critic (extrapolation law, chosen by critic_law auto) learns off-policy from its random start to
    LQR-like weights (measured 0.1-0.2 relative; the LQR weights are not the exact answer of the
    saturated barrier problem) and the learned actor takes over (measured at 6.3-6.5 s) once
    certified, without the performance check (``certify_horizon: 0``; with it the backup stays:
    the learned actor costs 0.2-0.3 % more than the LQR backup here, tests/control/
    test_simplex_performance.py)."""
    ctrl, res = _regulate("random", "auto", 12.0, seed, certify_horizon=0.0)
    assert res.stop_reason == "duration" and res.critic_law == "extrapolation"
    switches = [(t, m) for t, m, _ in res.simplex_switches]
    assert switches and switches[0][1] == "learned" and 1.0 < switches[0][0] < 11.0
    assert res.backup_active[0] and not res.backup_active[-1]
    assert 1.0 < res.backup_time < 11.0
    assert any("simplex: LQR backup applied for" in n and "certified at" in n for n in res.notes)
    S = ctrl._S
    lqr_c, _, _ = S.lqr_weights(np.random.default_rng(0))
    start, final = res.critic_history[0], res.critic_weights
    assert np.linalg.norm(start - lqr_c) > 0.9 * np.linalg.norm(lqr_c)      # the start is far off
    assert np.linalg.norm(final - lqr_c) < 0.35 * np.linalg.norm(lqr_c)     # it learned the answer's shape
    assert res.tracking_error[-1] < 0.05
    # the deployed learned policy needs no backup here (it stays certified)
    dep = ctrl.run(ctrl.problem_, res.x_final, 5.0, t0=res.t_final)
    assert dep.stop_reason == "duration" and dep.tracking_error[-1] < 0.05


@pytest.mark.slow
def test_paper_example_from_random_weights_is_satisfied_with_the_backup():
    """missions/paper_example.yaml with init: random (two seeds here; bench/simplex.py runs 0-9):
    satisfied with the default backup, a safety violation without it."""
    import ltlplan

    for seed in (0, 3):
        res = ltlplan.run("missions/paper_example.yaml", seed=seed, plots=False,
                          overrides={"controller.params.init": "random"})
        assert res.satisfied, res.verdict
        seg = res.segments[0].result
        assert seg.backup_time > 0 and seg.backup_active[0]
    res = ltlplan.run("missions/paper_example.yaml", seed=0, plots=False,
                      overrides={"controller.params.init": "random", "controller.params.backup": "none"})
    assert not res.satisfied and "safety violation" in res.verdict


# ---------------------------------------------------------------- 7. a known answer from the mission
@pytest.mark.slow
def test_known_weights_from_the_mission_are_drawn_in_critic_png(tmp_path):
    """controller.params.known_weights (basis label -> value) reaches critic.png (dashed, per segment
    whose basis has the label); bad values are exit 2 with file:line:column."""
    import subprocess
    import sys

    import ltlplan
    from ltlplan.report.plots import plot_critic

    res = ltlplan.run("missions/paper_example.yaml", plots=False,
                      overrides={"controller.params.known_weights": {"e_x1^2": 354.5, "e_x2^2": 275.1}})
    fig = plot_critic(res)
    ax = fig.axes[0]
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    labs = [s.basis_labels for s in res.segments]
    n_expected = sum(("e_x1^2" in b) + ("e_x2^2" in b) for b in labs)
    assert n_expected >= 2 and len(dashed) == n_expected
    assert sorted({float(ln.get_ydata()[0]) for ln in dashed}) == [275.1, 354.5]
    assert any(h.get_label() == "known answer" for h in ax.get_legend().legend_handles)
    # a list in the basis order is drawn on the segments of that size only
    fig = plot_critic(res, known_weights=[1.0, 2.0, 3.0])
    n3 = sum(1 for s in res.segments if s.critic_history is not None and s.critic_history.shape[1] == 3)
    assert len([ln for ln in fig.axes[0].get_lines() if ln.get_linestyle() == "--"]) == 3 * n3
    # bad input: where and what
    text = open("missions/paper_example.yaml").read().replace(
        "    init: lqr ", "    known_weights: {e_x1^2: oops}\n    init: lqr ", 1)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    line = text.splitlines().index("    known_weights: {e_x1^2: oops}") + 1
    p = subprocess.run([sys.executable, "-m", "ltlplan", str(bad), "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert f"bad.yaml:{line}:" in p.stderr and "known_weights['e_x1^2'] must be a finite number" in p.stderr
    with pytest.raises(ControllerError, match="known_weights must be a non-empty flat list"):
        BarrierActorCritic(known_weights=[[1.0], [2.0]]).check_params()


# ---------------------------------------------------------------- 8. the default from init lqr under saturation
def _saturating_hold(duration, **kw):
    """The paper plant holding (-1.5, -1.5) with the cost on u (tracking paper, lambda = 3, Q = 800):
    the greedy input saturates at the extrapolation points (the case that made value iteration
    diverge from the LQR warm start)."""
    prob = TrackingProblem(get_model("paper"), Reference.constant(HOLD), Polytope.box([-30, -30], [30, 30]))
    ctrl = BarrierActorCritic(Q=800.0, tracking="paper", **kw)
    return ctrl, ctrl.learn(prob, np.array([-1.0, -1.0]), duration)


def test_extrapolation_is_the_default_and_evaluates_the_actor_from_the_lqr_warm_start():
    """critic_law defaults to extrapolation for every init ('auto' is an alias); from the admissible
    LQR warm start it is policy iteration (least-squares evaluation of the actor, no value
    iteration); from random or zero weights value iteration comes first."""
    from ltlplan.control.setup import Setup  # noqa: F401  (the resolution lives there)

    assert BarrierActorCritic().critic_law == "extrapolation"
    for law in ("extrapolation", "auto"):
        _, res = _saturating_hold(2.0, critic_law=law)
        assert res.critic_law == "extrapolation"
        assert any("least-squares evaluation of the actor's policy from the start" in n for n in res.notes)
    _, res = _saturating_hold(2.0, init="zero")
    assert any("critic: value iteration (rate 1)" in n for n in res.notes)


@pytest.mark.slow
def test_policy_iteration_from_lqr_stays_bounded_where_value_iteration_diverges():
    """From init lqr on the saturating hold the default law stays bounded and its Bellman-error RMS
    over the points falls (measured 0.67 -> 0.13 relative in 40 s, no exploration); the old default
    from lqr, value iteration (vi_rate 1, no safeguard), passes 1e12 at t = 28 s on the same run
    (26 s with the default exploration)."""
    from ltlplan.errors import ControllerDivergedError

    _, res = _saturating_hold(40.0, exploration=None)
    assert res.stop_reason == "duration"
    assert np.abs(res.critic_history).max() < 1e5
    rel = res.bellman_rms_relative
    assert rel[0] > 0.5 and rel[-1] < 0.3 * rel[0]
    with pytest.raises(ControllerDivergedError, match="critic weights exceed"):
        _saturating_hold(40.0, exploration=None, extrapolation={"vi_rate": 1.0})


@pytest.mark.slow
def test_residual_safeguard_keeps_value_iteration_bounded_from_every_start():
    """vi_margin (Baird's residual algorithm): on the saturating hold, value iteration from lqr and
    zero weights ends at the same weights with a relative Bellman RMS below 0.15 (measured 0.098
    after 60 s from lqr, zero and random); without it each start diverges (lqr shown above; zero
    and random at 41 s)."""
    finals = []
    for init in ("lqr", "zero"):
        # one sampling rule for both starts ("auto" takes the model rule from the LQR start only)
        _, res = _saturating_hold(60.0, init=init, extrapolation={"vi_rate": 1.0, "vi_margin": 0.1},
                                  trigger="lipschitz")
        assert res.stop_reason == "duration"
        assert res.bellman_rms_relative[-1] < 0.15
        assert any("residual safeguard blended in at" in n for n in res.notes)
        finals.append(res.critic_weights)
    F = np.array(finals)
    assert np.abs(F - F[0]).max() < 0.01 * np.abs(F[0]).max()


@pytest.mark.slow
def test_bounded_gain_keeps_the_evaluated_value_positive_after_the_state_settles():
    """Policy iteration on the feedforward hold: once the state sits on the reference the points
    excite some directions little; with gain_max 1e8 the gain winds up there and the e_x1^2 weight
    (which the policy does not use) drifts through zero (measured 132 -> -163 over 120 s); with the
    default bound 1e4 it settles (measured 234) and V_hat stays positive definite."""
    prob = TrackingProblem(get_model("paper"), Reference.constant(HOLD), Polytope.box([-30, -30], [30, 30]))
    out = {}
    for gmax in (1e4, 1e8):
        ctrl = BarrierActorCritic(Q=800.0, sampling="continuous", exploration=dict(amplitude=0.5, until=20.0),
                                  extrapolation={"gain_max": gmax})
        res = ctrl.learn(prob, np.array([-1.0, -1.0]), 80.0)
        out[gmax] = res
    P_ok = QuadraticBasis(4, range(2)).matrix(out[1e4].critic_weights)[:2, :2]
    P_bad = QuadraticBasis(4, range(2)).matrix(out[1e8].critic_weights)[:2, :2]
    assert np.linalg.eigvalsh(P_ok)[0] > 0
    assert np.linalg.eigvalsh(P_bad)[0] < 0


def test_run_into_a_face_of_a_polytope_with_more_rows_than_states_is_reported_not_a_crash():
    # a hexagon (k = 3 rows for n = 2 states) and a periodic hold of 2 s: the plant reaches a
    # face, where every extrapolation point around the sample leaves the set (their
    # coordinates have no state); the critic's diagnostics then used an empty point set and
    # crashed (IndexError in the critic's evaluation) instead of reporting the face
    hexagon = Polytope(np.array([[1.0, 0.0], [0.5, 0.866], [-0.5, 0.866]]), -2.5 * np.ones(3), 2.5 * np.ones(3))
    prob = TrackingProblem(get_model("paper"), Reference.constant([-1.0985, -1.0985]), hexagon)
    ctrl = BarrierActorCritic(Q=800.0, sampling="periodic", period=2.0)
    ctrl.learn(prob, np.array([0.3, 0.2]), 0.01)
    res = ctrl.run(prob, np.array([0.3, 0.2]), 3.0, sampling="periodic")
    assert res.stop_reason == "safety" and res.safety_violation is not None
    assert res.n_events == 1 and res.t_final < 2.0       # the face, before the second sample
    assert np.all(np.asarray(hexagon.margin(res.x)) > -1e-9)
