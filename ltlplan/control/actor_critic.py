"""The paper's safe, intermittent actor-critic learner: ``BarrierActorCritic`` ("barrier-actor-critic").

The estimator is thin (scikit-learn's habit): flat keyword parameters, validated by the
declarative table ``BarrierActorCritic._parameter_constraints`` (:mod:`ltlplan.control.params`),
resolved against a problem into a :class:`~ltlplan.control.setup.Setup`, and run by the one loop
of :mod:`ltlplan.control.simulation` over the parts: the event rules
(:mod:`ltlplan.control.triggers`, one class each, by name), the holds
(:mod:`ltlplan.control.holds`: model-based prediction, practical zone, sliding hold, face guard),
the Simplex supervisor (:mod:`ltlplan.control.supervisor`), the plant maps
(:mod:`ltlplan.control.plant`), the held state (:mod:`ltlplan.control.state`), the critic laws
(:mod:`ltlplan.control.critic`), the exploration (:mod:`ltlplan.control.exploration`) and the LQR
warm start (:mod:`ltlplan.control.warm_start`).

Conventions are those of docs/theory/index.md "Conventions" (derived in docs/theory/).  In short:

* The plant is integrated in barrier coordinates ``s`` (so ``x`` stays inside the safe set
  for every finite ``s``); the reference ``z`` is integrated with it (in ``x`` coordinates).
  ``X = [e_s; z_s]``.
* Cost ``int exp(-gamma (tau - t)) (e_s^T Q e_s + R(u)) dtau`` with
  ``R(u) = 2 gamma1 lambda^2 sum_j (a_j tanh a_j - log cosh a_j)``, ``u_j = lambda tanh a_j``
  (``input_bound = None``: ``R(u) = gamma1 u^T u``).
* Critic ``V_hat = theta_c^T phi_c(X)``, normalised-gradient update on the Bellman residual
  ``e_c = theta_c^T omega + e_s^T Q e_s + R(u_hat)``,
  ``omega = dphi_c (F_aug + G_aug u_hat) - gamma phi_c`` -- evaluated with the actor output
  ``u_hat``, not the applied input with exploration.  The model (``F_aug``, ``G_aug``) is
  used inside ``omega`` (the paper's model-based form).
* Actor (our choice of parametrisation, documented): the actor outputs the *unsaturated*
  policy ``v_hat = Psi(X_hat) theta_u`` and the applied actor input is
  ``u_hat = lambda tanh(v_hat / lambda)`` (``u_hat = v_hat`` for ``lambda = inf``), so that
  ``|u_hat_j| <= lambda`` always (strict in exact arithmetic; ``tanh`` rounds to 1 in floating
  point).  Its target at an event is the critic's unsaturated policy
  ``v_c = -G_aug^T dphi_c^T theta_c / (2 gamma1)`` (then ``lambda tanh(v_c/lambda)`` is the
  doc's ``u_c``), and the jump is the normalised LMS step
  ``theta_u+ = theta_u - alpha_u Psi^T (Psi theta_u - v_c) / (1 + ||Psi||_2^2)``
  (stable for ``alpha_u`` in (0, 2)), followed by the pull
  ``theta_u+ = theta_c + exp(-actor_pull dt) (theta_u - theta_c)`` over the time ``dt`` since the
  actor's previous update (the exact solution of ``theta_u' = -k_a (theta_u - theta_c)``, the
  actor law of Vamvoudakis & Lewis 2010 and Kamalapurkar et al. 2016, with the critic held at
  its current weights; for an actor basis other than the critic's, the same flow towards the
  least-squares fit of the critic's policy at the sample and its extrapolation points).  ``actor_basis="critic"`` (default) uses
  ``Psi = -G_aug^T dphi_c^T / (2 gamma1)`` (the Vamvoudakis-Lewis actor: it can represent
  the critic's policy exactly, ``theta_u`` has the critic's size); ``"linear"`` uses
  ``Psi = I_m (x) X^T`` (a linear state feedback; ``theta_u`` has ``m * 2k`` entries).
* Sampling: ``"event"`` (the paper's triggering rule, located with the dense output and
  Brent's method; needs a finite ``input_bound``), ``"continuous"`` (the policy is evaluated
  continuously inside the solver and the actor jumps at every accepted solver step;
  automatic when ``input_bound`` is None), ``"periodic"`` (every ``period`` seconds).
  The trigger (derived for this cost in docs/theory/trigger.md, "How the trigger is derived"; code
  in :mod:`ltlplan.control.trigger`) fires when ``||X_hat - X||^2 > max(thr, trigger_floor)`` with
  ``thr = ((1 - beta^2) e_s^T Q e_s + R(u_hat)) / (gamma1 L^2)``, ``L`` a bound on the slope of
  the actor's unsaturated policy ``v`` over a ball around ``X_hat`` measured at each event
  (``lipschitz="auto"``), or when ``X`` leaves that ball; never earlier than ``min_dwell``
  after the previous event (events delayed by the dwell are counted and reported in ``notes``).
  ``trigger="model"`` (and ``"auto"`` from an admissible start) instead fires when the held
  input's excess cost rate, the Bregman divergence ``D_R(u_hat, u(X))`` of the input cost
  between the held input and the policy's input at the current state, exceeds
  ``(1 - model_decrease) (e_s^T Q e_s + R(u_hat))`` (no ``L``);
  ``dynamic_theta`` filters either rule's slack (Girard's dynamic triggering); with a
  tolerance, ``practical_fraction`` sets a dead zone near the reference (entered where the
  model certifies that the zone's input keeps the state in it).  ``run(predict=PredictedHold(...))``
  (a mission's hold phase, ``hold_predict``): the policy applied to the model's prediction
  where it is certified to stay in the hold's set, a sample when the state leaves a tube
  around it.
* Safeguard (``safety_guard``, event sampling): when a barrier coordinate reaches
  ``|s_i| = safety_guard`` the held input becomes the saturated push-back input (the one that
  decreases ``sum s_i^2`` over the rows near their face fastest) until every
  ``|s_i| < safety_guard - 1``; exploration fades out before (held scale, from 1 at
  ``|s_i| <= safety_guard - 2`` to 0 at ``safety_guard - 1``).
* Exploration (learning only): ``amplitude / N * sum_i sin(w_i (t - t0) + phase_ij)``
  added to ``v_hat`` before the saturation (so the applied ``|u_j| <= lambda``), switched
  off at ``t0 + until``.
* Integration: an adaptive Dormand-Prince 5(4) (:mod:`ltlplan.control.integrate`) on
  ``(s, z, theta_c, J)``.  If some ``|s_i|`` reaches ``s_max`` (or blows up faster than the
  solver can follow) the state is on a face: the plant leaves the safe set there (no admissible
  input keeps it inside), so the run stops with ``stop_reason = "safety"`` and
  ``safety_violation`` names the row, the side, the time and the state.  Non-finite states or weights
  raise :class:`~ltlplan.errors.ControllerDivergedError` with the time, last state and weights.

Examples
--------
>>> import numpy as np
>>> from ltlplan.control import TrackingProblem, get
>>> from ltlplan.systems import Polytope, Reference, get_model
>>> prob = TrackingProblem(get_model("paper"), Reference.linear([[0, .5], [-.5, 0]], [0, .5]),
...                        Polytope.box([-30, -30], [30, 30]))
>>> ctrl = get("barrier-actor-critic")(Q=800.0)
>>> res = ctrl.learn(prob, np.array([1.0, -1.0]), 10.0)
>>> res.stop_reason, bool(res.min_safety_margin > 0), bool(res.max_abs_u < ctrl.input_bound)
('duration', True, True)
>>> bool(res.n_events < res.n_steps)
True
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Mapping

import numpy as np

from ..errors import ControllerError
from .barrier import TransformedDynamics
from .base import LearningResult, Monitor, ParamsMixin, TrackingProblem, register
from .basis import Basis, QuadraticBasis
from .costs import excess_cost_rate, saturation_cost
from .critic import CRITIC_LAWS, Extrapolation
from .exploration import Exploration
from .feedforward import TRACKING_MODES, FeedforwardDynamics
from .holds.predicted import PredictedHold
from .params import AnyOf, Check, Flag, Integer, Interval, Options, validate
from .setup import Setup, coord_labels
from .simulation import simulate
from .triggers import trigger_names
from .warm_start import lqr_warm_start

#: the simulation's set-up under its former name (``from ltlplan.control.actor_critic import _Setup``)
_Setup = Setup

__all__ = ["BarrierActorCritic", "Exploration", "PredictedHold", "excess_cost_rate", "saturation_cost",
           "lqr_warm_start"]

_SAMPLING = ("event", "continuous", "periodic")
_INITS = ("lqr", "random", "zero")
_BACKUPS = ("auto", "lqr", "none")
_HOLDS = ("reference", "state")
_WARM_AT = ("auto", "reference", "centre")


# ---------------------------------------------------------------------- helpers
def _check_trigger_scale(lam: Any, L: Any, gamma1: Any) -> None:
    """The input cost ``R(u)`` scales with ``lambda`` (``2 gamma1 lambda^2 ...``, divided by
    ``lambda`` inside ``tanh``) and the static trigger's threshold divides by ``gamma1 L^2``: refuse
    values whose products are not representable (0 by underflow, inf by overflow) before anything
    runs.  ``L^2 lambda gamma1`` is checked as one product (with ``lambda = 1`` when unbounded), a
    bound that covers both."""
    tiny, huge = 1e-150, 1e150  # squares stay normal doubles
    if lam is not None and _is_real(lam) and math.isfinite(lam) and lam > 0 and not tiny <= lam <= huge:
        err = ControllerError(f"input_bound (lambda) = {lam!r} is outside [{tiny:g}, {huge:g}]: the input "
                              "cost and the trigger would divide by zero or overflow; "
                              "use null for an unsaturated input")
        err.param = "input_bound"
        raise err
    if isinstance(L, str) or not (_is_real(L) and _is_real(gamma1)):
        return
    with np.errstate(all="ignore"):
        den = float(np.float64(L) ** 2 * np.float64(lam if lam is not None else 1.0) * np.float64(gamma1))
    if not (math.isfinite(den) and den >= 1e-300):
        err = ControllerError(f"lipschitz = {L!r}: the trigger's denominator L^2 lambda gamma1 = {den:g} "
                              "is not a representable positive number; choose L (and input_bound, gamma1) "
                              "so that L^2 lambda gamma1 is between 1e-300 and 1e300, or lipschitz: auto")
        err.param = "lipschitz"
        raise err


def _check_known_weights(kw: Any) -> None:
    """``known_weights``: None, a non-empty mapping label -> finite number, or a non-empty
    sequence of finite numbers."""
    if kw is None:
        return
    if isinstance(kw, Mapping):
        if not kw:
            raise ControllerError("known_weights must not be empty (a mapping basis label -> value)")
        for key, v in kw.items():
            if not isinstance(key, str):
                raise ControllerError(f"known_weights: keys must be basis labels (strings) such as "
                                      f"'e_x1^2', got {key!r}")
            if not (_is_real(v) and math.isfinite(v)):
                raise ControllerError(f"known_weights[{key!r}] must be a finite number, got {v!r}")
        return
    if isinstance(kw, (str, bytes)):
        raise ControllerError(f"known_weights must be a mapping basis label -> value or a list of "
                              f"numbers, got {kw!r}")
    try:
        arr = np.asarray(kw, dtype=float)
    except (TypeError, ValueError):
        raise ControllerError(f"known_weights must be a mapping basis label -> value or a list of "
                              f"numbers, got {kw!r}") from None
    if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ControllerError(f"known_weights must be a non-empty flat list of finite numbers, got {kw!r}")


def _check_Q(Q: Any) -> None:
    """``Q``: a number, a vector (a diagonal) or a square matrix, finite, symmetric, PSD."""
    try:
        Qa = np.asarray(Q, dtype=float)
    except (TypeError, ValueError):
        raise ControllerError(f"Q must be a number, a vector or a square matrix, got {Q!r}") from None
    if Qa.ndim > 2 or (Qa.ndim == 2 and Qa.shape[0] != Qa.shape[1]) or Qa.size == 0:
        raise ControllerError(f"Q must be a number, a vector or a square matrix, got shape {Qa.shape}")
    if not np.all(np.isfinite(Qa)):
        raise ControllerError(f"Q must be finite, got {Q!r}")
    Qm = _Q_matrix(Qa, Qa.shape[0] if Qa.ndim else 1)
    if not np.allclose(Qm, Qm.T, atol=1e-12 * max(1.0, np.abs(Qm).max())):
        raise ControllerError(f"Q must be symmetric, got {Q!r}")
    if np.linalg.eigvalsh(Qm).min() < -1e-12 * max(1.0, np.abs(Qm).max()):
        raise ControllerError(f"Q must be positive semidefinite, got eigenvalues "
                              f"{np.round(np.linalg.eigvalsh(Qm), 6).tolist()}")


def _Q_matrix(Qa: np.ndarray, k: int) -> np.ndarray:
    if Qa.ndim == 0:
        return float(Qa) * np.eye(k)
    if Qa.ndim == 1:
        return np.diag(Qa)
    return Qa


def _check_exploration(spec: Any) -> None:
    ex = Exploration.from_spec(spec)
    if ex is not None:
        ex.check()


def _is_real(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


# ---------------------------------------------------------------------- the learner
@register("barrier-actor-critic")
class BarrierActorCritic(ParamsMixin):
    """Safe, intermittent actor-critic tracking controller (the paper's Sections II-IV).

    All parameters are keyword-only and stored unchanged; :meth:`check_params` validates them.

    Parameters
    ----------
    Q : float, sequence of k floats, or (k, k) array
        Weight of ``e_s`` (``k`` = rows of the safe set, or ``n`` without one); a scalar means
        ``Q I``.  Symmetric positive semidefinite with ``lambda_min(Q) > 0`` for event sampling.
    input_bound : float or None
        ``lambda``: ``|u_j| <= lambda`` (equal only where ``tanh`` rounds to 1).  ``None``:
        unsaturated quadratic input cost ``gamma1 u^T u`` and continuous sampling.
    discount : float
        ``gamma >= 0``.
    gamma1 : float
        Input weight ``> 0``.
    beta : float
        Trigger design parameter in ``(0, 1)``: between events the value decreases at least
        like ``-beta^2 e_s^T Q e_s + gamma V`` (docs/theory/trigger.md, "How the trigger is
        derived").
    lipschitz : float or "auto"
        ``L``, a bound on the slope of the actor's unsaturated policy ``v`` in the trigger.
        ``"auto"``: at every event, ``lipschitz_safety`` times the largest Jacobian norm of
        the current actor's ``v`` over a ball around the sample ``X_hat`` (in barrier
        coordinates); the trigger also fires when ``||X - X_hat||`` reaches the ball's radius,
        so ``L`` is never used outside the region where it was measured.  A number: used as
        given (the user vouches for it).
    lipschitz_safety : float
        Factor ``>= 1`` on the sampled Jacobian norm (covers the sampling error).
    trigger : "auto", "lipschitz" or "model"
        The event rule (docs/theory/trigger.md "How the trigger is derived").  ``"lipschitz"``: the
        static rule ``gamma1 L^2 ||X_hat - X||^2 <= (1 - beta^2) e_s^T Q e_s + R(u_hat)``.
        ``"model"``: fire when the held input costs more than ``1 - sigma`` of its running cost
        above the policy it holds,
        ``D_R(u_hat(t), u(X(t))) > (1 - sigma) (e_s^T Q e_s + R(u_hat(t)))``,
        ``sigma = model_decrease``, with ``D_R(a, b) = R(a) - R(b) - grad R(b)^T (a - b)`` the
        Bregman divergence of the input cost and ``u(X)`` the held actor's input at the current
        state: for the value ``V`` of that policy,
        ``Vdot - gamma V = -(e_s^T Q e_s + R(u_hat)) + D_R`` exactly (docs/theory/trigger.md "How
        the trigger is derived", step 1), so the rule keeps
        ``Vdot <= -sigma (e_s^T Q e_s + R(u_hat)) + gamma V``, and ``D_R`` is what holding costs
        per unit time on top of the policy's own cost (:func:`excess_cost_rate`); no ``L``, no
        bound, and ``D_R = 0`` at the sample; a gap ``||e_s - e_k||^2 <= trigger_floor`` keeps the
        input (the floor of the Lipschitz rule).  ``"auto"`` (default): the model rule wherever the
        held actor starts admissible (its value is a Lyapunov function): a learned policy (``run``)
        and learning from the LQR warm start (or weights handed on from it); the Lipschitz rule
        while learning from random or zero weights.
    model_decrease : float
        ``sigma`` in ``(0, 1)`` of the model rule: the share of the ideal decrease
        ``e_s^T Q e_s + R(u_hat)`` the held input must keep (its excess cost rate stays below
        ``1 - sigma`` of its running cost, so the cost is at most ``1/sigma`` of the continuous
        policy's to first order).  Default 0.8 (docs/theory/trigger.md "How the trigger is
        derived": the fewest events against periodic sampling at equal cost on the benchmark's
        sub-problems).
    dynamic_theta, dynamic_rate : float or None, float
        Dynamic triggering (Girard 2015): with ``dynamic_theta = theta`` the rule's slack ``S``
        (``>= 0`` where the static rule keeps the input) is filtered, ``eta' = -rate eta + S``,
        ``eta(t0) = 0``, and an event fires when ``eta + theta S < 0``.  ``None`` (default): the
        static rule.
    hold : "reference" or "state"
        What is held between samples (event and periodic sampling).  ``"state"``: the paper's
        zero-order hold of the whole sample, ``u_hat = u(X_hat)`` with ``X_hat = [e_k; z_k]``
        (and ``u_d(z_k)``).  ``"reference"`` (default): the reference part of the control
        input generator of Lunze & Lehmann (Automatica 46(1), 2010): the reference ``z(t)`` is
        generated by the controller's own exosystem model, so only the sampled error ``e_k``
        is held and the policy is evaluated at the live reference, ``u(t) = u([e_k; z_s(t)])``
        (feedforward ``u_d(z(t))`` and its bound live too); the trigger's gap is ``e - e_k``
        alone (docs/theory/trigger.md "How the trigger is derived").
    practical_fraction : float
        In ``[0, 1)``.  With a tolerance (``TrackingProblem.tolerance``, a mission stage's goal
        ``eps``), samples with ``e_s^T Q e_s < q_f = lambda_min(Q) rho^2``,
        ``rho = practical_fraction * tolerance * sigma_min(D(z) A)`` (``||e_s|| <= rho`` means
        ``||x - z|| <= practical_fraction * tolerance`` to first order), hold the zero-error input
        until ``e_s`` leaves that ellipsoid -- if the model, integrated under that input from the
        sample, stays in the ellipsoid for 10 s (or the rest of the run); else the sample uses
        the rule -- and the Lipschitz rule's budget is floored at ``q_f``: the guarantee is
        practical, with an ultimate bound set by the tolerance.  ``0``: off.
    safety_guard : float or None
        ``|s_i|`` of a barrier coordinate at which the safeguard takes over (event sampling):
        the held input becomes the saturated input that decreases ``sum s_i^2`` over the rows
        beyond ``safety_guard - 1`` fastest, until every ``|s_i| < safety_guard - 1``;
        exploration fades out linearly between ``|s_i| = safety_guard - 2`` and
        ``safety_guard - 1``.  ``None``: no safeguard.
    critic_rate : float
        ``alpha > 0``.
    actor_rate : float
        ``alpha_u`` in ``(0, 2)``: the paper's normalised jump at an event (``0`` freezes the
        actor, pull included).
    actor_pull : float
        ``k_a >= 0`` (1/s), the actor's pull towards the critic's weights
        ``theta_u' = -k_a (theta_u - theta_c)`` (the tuning laws of Vamvoudakis & Lewis,
        Automatica 2010, and Kamalapurkar, Walters & Dixon, Automatica 2016), applied at the
        actor's updates (events, or solver steps with continuous sampling) integrated exactly over
        the time since the previous one: ``theta_u+ = theta_c + e^{-k_a dt} (theta_u - theta_c)``.
        With another ``actor_basis`` the same flow runs towards the least-squares fit of the
        critic's policy at the sample and its extrapolation points.  Without it the
        paper's jump moves ``theta_u`` only along ``Psi(X_hat)``, with a step ``~ |Psi|^2`` that
        vanishes near the reference, so the deployed actor lags the critic.  ``inf``: the actor
        takes the critic's weights at every update; ``0``: the paper's jump alone.
    basis : "auto", "quadratic", "quadratic-error" or Basis
        Critic basis on ``X = [e_s; z_s]`` (``"quadratic-error"``: monomials in ``e_s`` only).
        ``"auto"``: ``"quadratic-error"`` with feedforward tracking (there ``V(0, z) = 0`` and
        ``dV/de_s (0, z) = 0`` for every ``z``; cross terms ``e_s z_s`` would leave a steady
        offset), ``"quadratic"`` otherwise.
    actor_basis : "critic", "linear" or Basis
        See the module notes.
    critic_law : "extrapolation", "gradient" or "auto"
        ``"extrapolation"`` (default, for every ``init``): Bellman-error extrapolation over
        ``N`` model-evaluated points around the state (:mod:`ltlplan.control.critic`); learns
        without exploration.  From the LQR warm start it evaluates the actor's policy with the
        recursive-least-squares law of docs/theory/learning.md "Bellman-error extrapolation"
        (policy iteration from a stabilising policy); from random or zero weights a value-iteration
        flow with a residual safeguard comes first.  ``"gradient"``: the paper's normalised
        gradient on the trajectory's Bellman residual (needs the probing signal; kept for
        fidelity). ``"auto"``: an alias of ``"extrapolation"`` (it chose ``"gradient"`` from
        ``init: lqr`` before the extrapolation law was made robust there).
    extrapolation : dict, Extrapolation or None
        Settings of ``"extrapolation"`` (keys ``points``, ``radius``, ``gain``, ``gain_min``,
        ``gain_max``, ``forgetting``, ``nu``, ``vi_rate``, ``vi_settle``, ``vi_time``,
        ``vi_margin``; see
        :class:`~ltlplan.control.critic.Extrapolation`).
    tracking : "auto", "feedforward" or "paper"
        ``"feedforward"``: ``u = u_d(z) + mu`` with ``u_d = g(z)^+ (h(z) - f(z))``, the cost on
        ``mu``, ``|u| < lambda`` (:mod:`ltlplan.control.feedforward`); ``"paper"``: the cost on
        ``u``; ``"auto"`` (default): feedforward where the reference is exactly trackable and
        ``lambda > |u_d|`` along it, else the paper's (the note says which and why).
    init : "lqr", "random" or "zero"
        Initial weights: the discounted LQR solution (linearised where ``warm_start_at``
        says) mapped onto the basis, uniform in ``[0, 1]`` (the paper's), or zero.
    hold_predict : bool
        A mission's hold phase (after acceptance) uses the model-based hold of
        :class:`PredictedHold` (default True): the policy applied to the model's prediction
        where the model certifies that it keeps the state in the goal's tolerance (or region)
        and the safe set, a sample when the measured state leaves the tube around it.  False:
        the hold samples with the run's trigger and the dead zone.  Not used by ``learn``.
    warm_start_at : "auto", "reference" or "centre"
        Where the LQR warm start (and the Simplex backup, the same weights) is linearised:
        ``"reference"`` at the stage's reference at its start, ``X0 = [0; z_s(t0)]`` (zero
        error; with feedforward the error dynamics under ``u = u_d + mu``, an equilibrium of
        the error system), where the closed loop has to be stable; ``"centre"`` at ``X = 0``,
        the centre of the safe set in barrier coordinates (unstable at the reference of a
        pendulum held past horizontal in a box centred at the bottom).  ``"auto"`` (default):
        the reference with feedforward; the centre with ``tracking: paper`` (the cost on ``u``:
        the reference is then in general no equilibrium of the error system, the constant drift
        there is dropped by the LQR, and the holding input comes from the gain on ``z_s``).
    backup : "auto", "lqr" or "none"
        Simplex architecture (Seto, Krogh, Sha & Chutinan, ACC 1998; Sha 2001): ``"lqr"``
        applies the LQR warm-start policy (the verified backup) while the learned actor is not
        certified; the critic learns off-policy meanwhile, and the learned actor takes over
        once it is certified on the extrapolation points around the state (relative Bellman
        RMS of the actor's and of the critic's greedy policy <= ``certify_tol`` and the
        decrease condition ``V' <= gamma V - r / 2`` at every point) and measured cheaper than
        the backup on the model (``certify_horizon``); it hands back to the backup when that fails (tolerance ``2 certify_tol``, or any point with ``V' > gamma V``)
        or when the largest barrier coordinate of the safe set reaches ``safety_guard - 2``
        (3 without a safeguard).  ``"auto"`` (default): ``"lqr"`` for ``init`` random or zero,
        ``"none"`` for ``init: lqr`` (the actor starts as the backup).
    certify_tol : float
        The relative Bellman-error tolerance of the certification, in ``(0, 1)``.
    certify_horizon : float
        Seconds of the performance check of the Simplex switch (default 3; 0 turns it off): the
        learned actor is applied only where, besides the certificate, the model says its closed
        loop is cheaper than the backup's (the discounted cost ``e^T Q e + R(u)`` over this
        horizon from the state and its extrapolation points, RK4 on the model; cheaper by 0.1 %
        in total to switch on, within 0.2 % to stay on; a safe-policy-improvement test: Thomas,
        Theocharous & Ghavamzadeh, ICML 2015; Laroche, Trichelair & Tachet des Combes, ICML 2019).
        After learning, :meth:`policy` is the policy applied at the end (the backup if the
        learned actor was not certified there).
    known_weights : mapping, sequence or None
        A known answer for the critic weights, drawn dashed in ``critic.png`` (not used by the
        learning): a mapping from basis label to value (e.g. ``{"e_x1^2": 0.5, "e_x2^2": 1.0}``;
        drawn on every segment whose basis has that label) or a list in the basis order (drawn
        on the segments whose basis has that many weights).
    exploration : dict, Exploration or None
        Probing signal during ``learn`` (keys ``amplitude``, ``frequencies``, ``until``, ``seed``).
    sliding_hold : bool
        Deployments (``run``) with event sampling under the model rule (default True): where
        the held input of a nearly bang-bang policy chatters about its switching surface
        ``v_j(X) = 0`` (a saturated sample right after one saturated the other way, no farther
        from the surface: the held bound overshot it within one interval), hold the equivalent
        control from then on, the input that keeps ``v_j(X)`` constant on the model (V. Utkin,
        *Sliding Modes in Control and Optimization*, Springer 1992), moved towards the sampled
        policy's input just as far as the model rule needs to keep 30 % of its budget at the
        sample, while ``e_s^T Q e_s`` does not grow above its sampled value, and not near a face;
        the rule itself is unchanged (docs/theory/holds.md "Events that chatter").  Runs without
        such a flip, and learning, are unchanged.  False: the sampled policy is always held.
    sampling : "event", "continuous" or "periodic"
    period : float
        Sampling period for ``sampling="periodic"``.
    trigger_floor : float
        Floor on the trigger threshold (in ``s``-units squared); stops the event rate growing
        without bound as the error vanishes.
    min_dwell : float
        Smallest time between events, ``> 0`` (excludes Zeno loops).
    rtol, atol, max_step : float
        Solver tolerances and largest step.
    s_max : float
        ``|s_i| >= s_max`` counts as being on the face: the run stops with
        ``stop_reason = "safety"`` and ``safety_violation`` names the row.
    seed : int
        Seed of every random number the controller draws: ``init="random"``, the sample
        points of the LQR warm start, and the exploration phases (unless ``exploration``
        has a ``seed`` of its own).  The mission executor sets it from the run's seed
        (``simulation.seed`` / ``--seed``; the seed protocol of :mod:`ltlplan.control.base`).

    Notes
    -----
    The defaults are our choices for the paper's example (Section V; the paper gives none of
    them), with ``Q = 800`` from the paper: ``lambda = 3`` (the deployed policy needs
    ``|u| < 0.4``, the transient from ``x0 = (1, -1)`` about 2), ``gamma = 0.1``,
    ``gamma1 = 1``, ``beta = 0.3``, ``L`` auto (about 63 in s-coordinates of the +-30 box),
    ``alpha = 10``, ``alpha_u = 0.5``, exploration of amplitude 1 until 50 s, LQR warm start.
    With them, 100 s of learning take about 880 solver steps and 430 events (mean inter-event
    time 0.23 s; 490 with ``hold="state"``), ``||x - z1||`` stays below 0.6 after t = 5 s (0.58
    at most, during exploration), and the learned policy deployed for 60 s takes 198 events
    (238 with ``hold="state"``) at 8 % (6 %) more cost than the same policy sampled continuously.

    Attributes
    ----------
    critic_weights_, actor_weights_ : ndarray
    basis_labels_ : tuple of str
    problem_ : TrackingProblem
        The problem of the last ``learn``/``run`` (used by ``value``/``policy``).
    lipschitz_ : float
        ``L`` in use at the end of the last run (``res.lipschitz`` has its history).
    """

    #: the declarative validation of every hyperparameter (:mod:`ltlplan.control.params`), checked
    #: in this order by :meth:`check_params`
    _parameter_constraints: dict = {
        "Q": [Check(_check_Q)],
        "input_bound": [Interval(0, None, lo_open=True, none=True, label="input_bound (lambda)",
                                 what="a finite number > 0 or None (unsaturated)")],
        "discount": [Interval(0, None)],
        "gamma1": [Interval(0, None, lo_open=True)],
        "beta": [Interval(0, 1, lo_open=True, hi_open=True)],
        "lipschitz": [AnyOf(Options(("auto",)), Interval(0, None, lo_open=True),
                            what="a finite number > 0 or 'auto'"),
                      Check(lambda L, p: _check_trigger_scale(p["input_bound"], L, p["gamma1"]),
                            with_params=True)],
        "critic_rate": [Interval(0, None)],
        "actor_rate": [Interval(0, 2, hi_open=True, what="in [0, 2) (normalised step)")],
        "actor_pull": [Interval(0, None, finite=False,
                                what="a number >= 0 (a rate in 1/s; inf: the actor takes the "
                                     "critic's weights at every event)")],
        "basis": [Options(("auto", "quadratic", "quadratic-error"), instance_of=Basis,
                          what="'auto', 'quadratic', 'quadratic-error' or a Basis")],
        "actor_basis": [Options(("critic", "linear"), instance_of=Basis, what="'critic', 'linear' or a Basis")],
        "init": [Options(_INITS)],
        "hold_predict": [Flag()],
        "sliding_hold": [Flag()],
        "warm_start_at": [Options(_WARM_AT, what="'auto' (the reference with feedforward, else the "
                                  "centre), 'reference' (linearise the LQR warm start at the stage's "
                                  "reference) or 'centre' (at the centre of the safe set, s = 0)")],
        "backup": [Options(_BACKUPS)],
        "certify_tol": [Interval(0, 1, lo_open=True, hi_open=True)],
        "certify_horizon": [Interval(0, math.inf, hi_open=True, what="a finite number of seconds >= 0 "
                                     "(0: no performance check)")],
        "known_weights": [Check(_check_known_weights)],
        "critic_law": [Options(CRITIC_LAWS + ("auto",))],
        "extrapolation": [Check(lambda v: Extrapolation.from_spec(v).check())],
        "tracking": [Options(TRACKING_MODES)],
        "exploration": [Check(_check_exploration)],
        "sampling": [Options(_SAMPLING)],
        "period": [Interval(0, None, lo_open=True)],
        "trigger_floor": [Interval(0, None)],
        "min_dwell": [Interval(0, None, lo_open=True)],
        "rtol": [Interval(0, None, lo_open=True), Interval(None, 1, hi_open=True, what="< 1")],
        "atol": [Interval(0, None, lo_open=True)],
        "max_step": [Interval(0, None, lo_open=True)],
        "s_max": [Interval(1, 36, what="in [1, 36] (b^-1 rounds onto the face beyond)")],
        "seed": [Integer()],
        "lipschitz_safety": [Interval(1, None)],
        "trigger": [Options(trigger_names)],
        "hold": [Options(_HOLDS, what="'reference' (hold the sampled error, follow the reference "
                                      "between samples) or 'state' (zero-order hold of the whole sample)")],
        "dynamic_theta": [Interval(0, None, lo_open=True, none=True,
                                   what="None (static trigger) or a finite number > 0")],
        "dynamic_rate": [Interval(0, None, lo_open=True)],
        "model_decrease": [Interval(0, 1, lo_open=True, hi_open=True)],
        "practical_fraction": [Interval(0, 1, hi_open=True)],
        "safety_guard": [Interval(2, "s_max", hi_open=True, none=True,
                                  what="None or in [2, s_max) = [2, {s_max!r})")],
    }

    def __init__(self, *, Q: Any = 1.0, input_bound: float | None = 3.0, discount: float = 0.1,
                 gamma1: float = 1.0, beta: float = 0.3, lipschitz: float | str = "auto",
                 critic_rate: float = 10.0, actor_rate: float = 0.5, actor_pull: float = 1.0,
                 critic_law: str = "extrapolation", extrapolation: Any = None,
                 tracking: str = "auto",
                 basis: str | Basis = "auto", actor_basis: str | Basis = "critic",
                 init: str = "lqr", exploration: Any = Exploration(amplitude=1.0, until=50.0),
                 sampling: str = "event", period: float = 0.05, trigger_floor: float = 1e-7,
                 min_dwell: float = 1e-3, rtol: float = 1e-5, atol: float = 1e-8,
                 max_step: float = 0.2, s_max: float = 30.0, seed: int = 0,
                 lipschitz_safety: float = 1.5, safety_guard: float | None = 5.0,
                 backup: str = "auto", certify_tol: float = 0.1, certify_horizon: float = 3.0,
                 known_weights: Any = None,
                 trigger: str = "auto", dynamic_theta: float | None = None,
                 dynamic_rate: float = 1.0, practical_fraction: float = 0.25,
                 model_decrease: float = 0.8, hold: str = "reference",
                 warm_start_at: str = "auto", hold_predict: bool = True,
                 sliding_hold: bool = True) -> None:
        self.Q = Q
        self.input_bound = input_bound
        self.discount = discount
        self.gamma1 = gamma1
        self.beta = beta
        self.lipschitz = lipschitz
        self.critic_rate = critic_rate
        self.actor_rate = actor_rate
        self.actor_pull = actor_pull
        self.critic_law = critic_law
        self.extrapolation = extrapolation
        self.tracking = tracking
        self.basis = basis
        self.actor_basis = actor_basis
        self.init = init
        self.exploration = exploration
        self.sampling = sampling
        self.period = period
        self.trigger_floor = trigger_floor
        self.min_dwell = min_dwell
        self.rtol = rtol
        self.atol = atol
        self.max_step = max_step
        self.s_max = s_max
        self.seed = seed
        self.lipschitz_safety = lipschitz_safety
        self.safety_guard = safety_guard
        self.backup = backup
        self.certify_tol = certify_tol
        self.certify_horizon = certify_horizon
        self.known_weights = known_weights
        self.trigger = trigger
        self.dynamic_theta = dynamic_theta
        self.dynamic_rate = dynamic_rate
        self.practical_fraction = practical_fraction
        self.model_decrease = model_decrease
        self.hold = hold
        self.warm_start_at = warm_start_at
        self.hold_predict = hold_predict
        self.sliding_hold = sliding_hold

    # ------------------------------------------------------------------ validation
    def check_params(self) -> None:
        """Validate every hyperparameter without a problem.

        Raises
        ------
        ControllerError
            Naming the parameter and the value.

        Examples
        --------
        >>> BarrierActorCritic(beta=1.2).check_params()
        Traceback (most recent call last):
        ...
        ltlplan.errors.ControllerError: beta must be in (0, 1), got 1.2
        """
        validate(self._parameter_constraints, self.get_params())

    _Q_matrix = staticmethod(_Q_matrix)

    # ------------------------------------------------------------------ set-up
    def _setup(self, problem: TrackingProblem, sampling: str | None = None) -> "Setup":
        self.check_params()
        if not isinstance(problem, TrackingProblem):
            raise ControllerError(f"problem must be a TrackingProblem, got {type(problem).__name__}")
        ff = self.tracking == "feedforward"  # "auto" is resolved by Setup.check_feedforward
        dyn = (FeedforwardDynamics if ff else TransformedDynamics)(problem)
        k = dyn.k
        Qa = np.asarray(self.Q, dtype=float)
        if Qa.ndim >= 1 and Qa.shape[0] != k:
            raise ControllerError(f"Q has size {Qa.shape[0]} but e_s has k = {k} components "
                                  f"({'rows of the safe set' if problem.safe_set is not None else 'states'})")
        Qm = self._Q_matrix(Qa, k)
        names = coord_labels(problem, k)
        basis: Basis
        if isinstance(self.basis, str):
            idx = range(k) if self.basis == "quadratic-error" or (self.basis == "auto" and ff) else None
            basis = QuadraticBasis(2 * k, idx, labels=names)
        else:
            basis = self.basis
            basis.check(2 * k)
        if isinstance(self.actor_basis, Basis):
            self.actor_basis.check(2 * k)
        samp = sampling or self.sampling
        notes = []
        lam = None if self.input_bound is None else float(self.input_bound)
        if lam is None and samp == "event":
            samp = "continuous"
            # the derived rule has no lambda in it (docs/theory/trigger.md "How the trigger is
            # derived"), but event sampling is implemented (and tested) for the paper's bounded
            # input only
            notes.append("lambda = inf: sampled at every solver step (event sampling is implemented "
                         "for a bounded input; set input_bound to sample at events)")
        qmin = float(np.linalg.eigvalsh(Qm).min())
        if samp == "event" and qmin <= 0:
            notes.append("lambda_min(Q) = 0: the trigger threshold reduces to R(u_hat) and the floor")
        return Setup(self, problem, dyn, Qm, qmin, basis, lam, samp, notes)

    # ------------------------------------------------------------------ public API
    def learn(self, problem: TrackingProblem, x0: np.ndarray, duration: float, t0: float = 0.0, *,
              monitor: Monitor | None = None,
              initial_weights: tuple[np.ndarray, np.ndarray] | None = None) -> LearningResult:
        """Control and learn for ``duration`` seconds from ``x0`` at global time ``t0``.

        Parameters
        ----------
        problem : TrackingProblem
        x0 : ndarray (n,)
            Must be strictly inside the safe set.
        duration : float
        t0 : float
            Global mission time of ``x0`` (the reference is sampled at global times).
        monitor : callable, optional
            ``monitor(t, x) -> bool`` after every accepted step and event; True stops the run.
        initial_weights : (critic, actor), optional
            Warm start from a previous stage; ignored with a note when the sizes differ.

        Returns
        -------
        LearningResult
        """
        S = self._setup(problem)
        x0 = np.asarray(x0, dtype=float)
        problem.validate(x0, t0, duration)
        S.check_feedforward(float(t0), float(duration))
        th_c, th_u = S.initial_weights(initial_weights, x0, t0)
        ex = Exploration.from_spec(self.exploration)
        res = simulate(S, x0, float(t0), float(duration), th_c, th_u, learning=True,
                        explore=None if ex is None else ex.compile(S.m, float(t0), int(self.seed)),
                        explore_off=None if ex is None else float(t0) + ex.until, monitor=monitor)
        self._store(S, res)
        return res

    def run(self, problem: TrackingProblem, x0: np.ndarray, duration: float, t0: float = 0.0, *,
            monitor: Monitor | None = None, sampling: str | None = None,
            predict: PredictedHold | None = None, warm_start: bool = False) -> LearningResult:
        """Deploy the learned policy (no learning, no exploration) with the configured sampling
        (or ``sampling`` to override it, e.g. ``"continuous"`` for comparison).

        ``warm_start=True`` deploys the LQR warm start of ``init: lqr`` instead, without any
        learning: for a run before (or instead of) ``learn``, e.g. a mission whose hold phase
        starts at acceptance with no stage before it.

        ``predict`` (event sampling only): the model-based hold of :class:`PredictedHold`
        (a mission's hold phase): where the model certifies that the policy applied to its
        prediction keeps the state in that set, the input between samples is generated from
        the prediction and a sample is taken only when the measured state leaves a tube around it
        (events with rule ``"predict"``)."""
        if warm_start and self.init != "lqr":
            raise ControllerError(f"run(warm_start=True) deploys the LQR warm start; init is {self.init!r} "
                                  "(use init: lqr, or call learn() first)")
        if not warm_start and not hasattr(self, "critic_weights_"):
            raise ControllerError("run() needs learned weights: call learn() first (or warm_start=True)")
        if predict is not None:
            if not isinstance(predict, PredictedHold):
                raise ControllerError(f"predict must be a PredictedHold or None, got {type(predict).__name__}")
            predict.check(problem.system.n)
        S = self._setup(problem, sampling)
        x0 = np.asarray(x0, dtype=float)
        problem.validate(x0, t0, duration)
        S.check_feedforward(float(t0), float(duration))
        given = None if warm_start else (self.critic_weights_, self.actor_weights_)
        th_c, th_u = S.initial_weights(given, x0, t0)
        res = simulate(S, x0, float(t0), float(duration), th_c, th_u, learning=False,
                        explore=None, explore_off=None, monitor=monitor, predict=predict)
        self._store(S, res)
        return res

    def _store(self, S: "Setup", res: LearningResult) -> None:
        if res.critic_weights is None or res.actor_weights is None:  # pragma: no cover
            raise ControllerError("internal: the actor-critic run reported no weights")
        self.critic_weights_ = res.critic_weights.copy()
        self.actor_weights_ = res.actor_weights.copy()
        # the deployed policy: the learned actor, or the Simplex backup where the run ended with
        # the learned actor not certified (or not cheaper)
        th_b = S.backup_weights() if res.deployed == "backup" else None
        self.deployed_ = "backup" if th_b is not None else "learned"
        self.deployed_weights_ = th_b if th_b is not None else self.actor_weights_
        self.basis_labels_ = res.basis_labels
        self.problem_ = S.problem
        Ls = res.lipschitz[np.isfinite(res.lipschitz)] if res.lipschitz.size else res.lipschitz
        self.lipschitz_ = float(Ls[-1]) if Ls.size else math.nan
        self._S = S

    def _require(self) -> "Setup":
        if not hasattr(self, "_S"):
            raise ControllerError("value()/policy() need learned weights: call learn() first")
        return self._S

    def value(self, t: float, x: np.ndarray) -> np.ndarray | float:
        """``V_hat`` at global time ``t`` and state ``x`` (``(n,)`` -> float, ``(N, n)`` -> ``(N,)``)."""
        S = self._require()
        X = S.X_of(t, x)
        v = S.basis.phi(X) @ self.critic_weights_ if X.ndim == 1 else \
            np.array([S.basis.phi(Xi) @ self.critic_weights_ for Xi in X])
        return float(v) if np.ndim(v) == 0 else v

    def policy(self, t: float, x: np.ndarray) -> np.ndarray:
        """The deployed policy's input at ``(t, x)`` (``(n,)`` -> ``(m,)``, ``(N, n)`` -> ``(N, m)``):
        the input the simulation applies, feedforward ``u_d(z)`` included where it is used.

        It is the learned actor ``u_hat``, or, with the Simplex backup, the backup (the LQR warm
        start) when the learned actor was not certified at the end of the last run
        (``deployed_``; ``certify_horizon``)."""
        S = self._require()
        X = S.X_of(t, x)
        th = self.deployed_weights_
        if X.ndim == 1:
            return S.input_at(t, S.actor_v(X, th))
        return np.stack([S.input_at(t, S.actor_v(Xi, th)) for Xi in X])

    def critic_policy(self, t: float, x: np.ndarray) -> np.ndarray:
        """The critic's greedy input ``u_c = -lambda tanh(G_aug^T dV/(2 gamma1 lambda))`` at ``(t, x)``
        (with feedforward ``u_d(z) + mu_c``, the bound ``lambda - |u_d|`` on ``mu_c``)."""
        S = self._require()
        X = S.X_of(t, x)
        if X.ndim == 1:
            return S.input_at(t, S.critic_v(X, self.critic_weights_))
        return np.stack([S.input_at(t, S.critic_v(Xi, self.critic_weights_)) for Xi in X])
