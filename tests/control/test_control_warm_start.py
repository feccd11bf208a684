"""The LQR warm start (and the Simplex backup, the same weights) is linearised at the stage's
reference, ``X0 = [0; z_s(t0)]`` (``warm_start_at: auto``, the default, with feedforward), not at
the centre of the safe set: a damped pendulum held at theta = 2 in the box |theta|, |omega| <= 4 was
unstable under the centre's gain (closed-loop eigenvalue +0.30 at the reference).

The reference answer is computed independently: the error dynamics linearised by hand in plant
coordinates (``df/dx`` of the pendulum, the feedforward ``u_d = sin 2``), carried into barrier
coordinates by the Jacobian ``J = ds/dx`` at the reference, and scipy's CARE."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from ltlplan.control import TrackingProblem
from ltlplan.control.actor_critic import BarrierActorCritic
from ltlplan.errors import ControllerError
from ltlplan.systems import ControlAffine, Polytope, Reference

B_DAMP = 0.2


def pendulum() -> ControlAffine:
    return ControlAffine(lambda x: np.stack([x[..., 1], -np.sin(x[..., 0]) - B_DAMP * x[..., 1]], axis=-1),
                         lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)).copy(),
                         ["th", "om"], ["u"], name="pendulum")


def _setup(z, box=4.0, **kw):
    ctrl = BarrierActorCritic(**kw)
    prob = TrackingProblem(pendulum(), Reference.constant(z), Polytope.box([-box, -box], [box, box]))
    S = ctrl._setup(prob)
    S.check_feedforward(0.0, 10.0)
    return ctrl, S


def _reference_gain(S, z):
    """K_e of the discounted CARE of the error dynamics at the reference, by hand."""
    z = np.asarray(z, float)
    T = S.T
    J = np.zeros((2, 2))  # ds/dx at z, central differences of the barrier map
    for i in range(2):
        d = np.zeros(2)
        d[i] = 1e-6
        J[:, i] = (T.to_s(z + d) - T.to_s(z - d)) / 2e-6
    Ax = np.array([[0.0, 1.0], [-math.cos(z[0]), -B_DAMP]])  # g is constant: d(g u_d)/dx = 0
    Bx = np.array([[0.0], [1.0]])
    Ae, Be = J @ Ax @ np.linalg.inv(J), J @ Bx
    P = scipy.linalg.solve_continuous_are(Ae - 0.5 * S.gamma * np.eye(2), Be, S.Qm, S.gamma1 * np.eye(1))
    return Be.T @ P / S.gamma1, Ae, Be


def _warm_gain(S):
    # the linear actor is -K X: read K back from the weights the controller builds
    return -S.lqr_weights(np.random.default_rng(0))[1].reshape(S.m, 2 * S.k)


@pytest.mark.parametrize("z", [[2.0, 0.0], [-2.5, 0.0], [0.0, 0.0]])
def test_the_warm_start_is_the_riccati_gain_of_the_error_dynamics_at_the_reference(z):
    _, S = _setup(z, actor_basis="linear")
    assert S.feedforward
    K = _warm_gain(S)
    Kref, Ae, Be = _reference_gain(S, z)
    np.testing.assert_allclose(K[:, :2], Kref, rtol=1e-4, atol=1e-6)
    # e_s' does not depend on z_s at e_s = 0 with an exact feedforward: no gain on z_s
    assert np.abs(K[:, 2:]).max() < 1e-6 * np.abs(K).max()
    assert np.linalg.eigvals(Ae - Be @ K[:, :2]).real.max() < 0


def test_the_centre_linearisation_is_unstable_at_a_reference_past_horizontal():
    """What ``warm_start_at: centre`` (the behaviour before) gives on the probe's pendulum, and the
    default's gain, both checked on the hand-made linearisation at theta = 2."""
    z = [2.0, 0.0]
    _, Sc = _setup(z, actor_basis="linear", warm_start_at="centre")
    _, Sr = _setup(z, actor_basis="linear")
    _, Ae, Be = _reference_gain(Sr, z)
    worst = {name: float(np.linalg.eigvals(Ae - Be @ _warm_gain(S)[:, :2]).real.max())
             for name, S in (("centre", Sc), ("reference", Sr))}
    assert worst["centre"] > 0.1 and worst["reference"] < -0.1, worst


def test_the_simplex_backup_is_the_warm_start_at_the_reference():
    _, S = _setup([2.0, 0.0], init="random", actor_basis="linear")
    assert S.ctrl.backup == "auto"
    th_b = S.backup_weights()
    assert th_b is not None
    Kref, _, _ = _reference_gain(S, [2.0, 0.0])
    np.testing.assert_allclose(-th_b.reshape(1, 4)[:, :2], Kref, rtol=1e-4, atol=1e-6)


def test_the_default_warm_start_holds_the_pendulum_past_horizontal_without_learning():
    """Deployed frozen from the reference's neighbourhood for 20 s (no exploration, no learning):
    the default stays within 0.01 of theta = 2; the centre's drifts away (> 0.3)."""
    drift = {}
    for at in ("auto", "centre"):
        ctrl = BarrierActorCritic(warm_start_at=at, critic_rate=0.0, actor_rate=0.0, actor_pull=0.0,
                                  exploration=None, backup="none", critic_law="gradient")
        prob = TrackingProblem(pendulum(), Reference.constant([2.0, 0.0]), Polytope.box([-4, -4], [4, 4]))
        res = ctrl.learn(prob, np.array([2.02, 0.0]), 20.0)
        drift[at] = float(np.abs(res.x_final - [2.0, 0.0]).max()) if res.stop_reason == "duration" else math.inf
    assert drift["auto"] < 0.01 and drift["centre"] > 0.3, drift


def test_warm_start_at_is_validated():
    with pytest.raises(ControllerError, match="warm_start_at must be 'auto'"):
        BarrierActorCritic(warm_start_at="middle").check_params()


def test_auto_linearises_at_the_centre_with_the_cost_on_u():
    """tracking: paper (no feedforward): the reference is in general no equilibrium of the error
    system there, and auto keeps X = 0; warm_start_at: reference is honoured."""
    z = [2.0, 0.0]
    _, Sa = _setup(z, actor_basis="linear", tracking="paper")
    _, Sc = _setup(z, actor_basis="linear", tracking="paper", warm_start_at="centre")
    _, Sr = _setup(z, actor_basis="linear", tracking="paper", warm_start_at="reference")
    assert not Sa.feedforward and Sa.warm_start_point() is None
    np.testing.assert_array_equal(_warm_gain(Sa), _warm_gain(Sc))
    X0 = Sr.warm_start_point()
    assert X0 is not None
    np.testing.assert_allclose(X0[2:], Sr.T.to_s(np.array(z)))
    assert np.abs(_warm_gain(Sr) - _warm_gain(Sc)).max() > 0.1


FACE_MISSION = """
name: face
system: {states: [p, v], inputs: [a], f: ["v", "0"], g: [["0"], ["1"]]}
initial_state: [0.0, 0.0]
trajectories:
  out: {type: constant, point: [0.999, 0.0]}
regions:
  box: {type: box, bounds: {p: [-1, 1], v: [-1, 1]}}
predicates:
  there: {track: out, epsilon: 0.2}
  safe_box: {inside: box}
specification: {cosafe: "F there", safe: "G safe_box"}
controller: {name: barrier-actor-critic, params: {Q: 20, input_bound: 2}}
simulation: {stage_time: 10, total_time: 20, hold_time: 2, horizon: 20}
"""


@pytest.mark.slow
def test_a_reference_next_to_a_face_is_held(tmp_path):
    """A double integrator holding p = 0.999 in |p|, |v| <= 1 (no braking room at the centre's
    gain: with warm_start_at: centre it reaches the face at 1.27 s, the check of the verdict in
    tests/control/test_control_trigger.py); the default's gain at the reference holds it."""
    import json

    from ltlplan.cli import main

    path = tmp_path / "face.yaml"
    path.write_text(FACE_MISSION)
    out = tmp_path / "out"
    assert main([str(path), "--out", str(out), "--no-plots", "--quiet"]) == 0
    rep = json.loads((out / "report.json").read_text())
    assert rep["satisfied"] is True and rep["totals"]["min_safety_margin"] > 0
