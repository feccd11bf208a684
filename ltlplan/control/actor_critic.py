"""The paper's safe, intermittent actor-critic learner: ``BarrierActorCritic`` ("barrier-actor-critic").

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
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
import scipy.integrate
import scipy.linalg

from ..errors import ControllerDivergedError, ControllerError
from .barrier import TransformedDynamics
from .base import LearningResult, Monitor, ParamsMixin, TrackingProblem, event_aware, register
from .basis import Basis, QuadraticBasis
from .integrate import _P as _DP_P
from .costs import excess_cost_rate, saturation_cost
from .critic import CRITIC_LAWS, CriticEngine, Extrapolation, convergence
from .feedforward import TRACKING_MODES, FeedforwardDynamics, check_reference
from .integrate import DormandPrince
from .plant import PlantModel
from .params import AnyOf, Check, Flag, Integer, Interval, Options, validate
from .state import Held, StepOutputs
from .trigger import ball_radius, local_lipschitz, trigger_threshold, tube_lipschitz

__all__ = ["BarrierActorCritic", "Exploration", "PredictedHold", "saturation_cost", "lqr_warm_start"]

_SAMPLING = ("event", "continuous", "periodic")
_INITS = ("lqr", "random", "zero")
_BACKUPS = ("auto", "lqr", "none")
_TRIGGERS = ("auto", "lipschitz", "model")
_HOLDS = ("reference", "state")
_WARM_AT = ("auto", "reference", "centre")
#: the practical dead zone is entered only where the model says that the zone's input keeps the
#: state in it over this many seconds (or the rest of the run): entered at its boundary where
#: the open loop is unstable, it was left 1 ms later (chatter at the dwell)
_ZONE_HORIZON = 10.0


# ---------------------------------------------------------------------- the model-based hold
@dataclass(frozen=True)
class PredictedHold:
    """The set a deployed run must keep the state in, for the model-based hold of
    :meth:`BarrierActorCritic.run` (``predict=``): a mission's hold phase after acceptance.

    At a sample the controller integrates its plant model in closed loop with the deployed
    policy over ``horizon`` seconds (or to the end of the run) and computes the prediction's
    margin ``m(x~(t))`` to the set: ``min(tolerance - ||x~_S - z_S||, safe-set margin, region
    margin)``.  If ``m > 0`` along the whole prediction, the input between samples is the policy
    evaluated at the prediction (the model-based control input generator of Lunze & Lehmann,
    Automatica 46(1), 2010), and the next sample is taken when the measured state's distance
    to the prediction reaches ``m(x~(t)) / 2`` (so the measured margin stays ``> m(x~(t)) / 2
    > 0``: every margin is 1-Lipschitz in ``x``) or at the horizon.  Where the prediction
    leaves the tolerance or the region (the policy itself cannot keep the goal) but not the
    run's safe set, it is certified on the safe set alone (a note in the result says from
    when).  Otherwise the sample uses the run's trigger as usual.

    Parameters
    ----------
    tolerance : float or None
        ``||x_S - z_S|| < tolerance`` (a tracking goal's ``eps``); None: no such condition.
    states : tuple of int or None
        The state indices ``S`` of the tolerance (None: all states).
    region : Polytope or None
        ``x`` strictly inside this polytope (a region goal); None: no such condition.
    horizon : float
        Longest prediction (seconds); a longer run samples again at its end.

    Examples
    --------
    >>> PredictedHold(tolerance=0.2, states=(0, 1)).horizon
    10.0
    """

    tolerance: float | None = None
    states: tuple[int, ...] | None = None
    region: Any = None
    horizon: float = 10.0

    def check(self, n: int) -> None:
        """Raise ControllerError on a bad value (``n``: the plant's state dimension)."""
        tol = self.tolerance
        if tol is not None and not (_is_real(tol) and math.isfinite(tol) and tol > 0):
            raise ControllerError(f"PredictedHold.tolerance must be None or a finite number > 0, got {tol!r}")
        if self.states is not None and not all(isinstance(i, numbers.Integral) and 0 <= int(i) < n
                                               for i in self.states):
            raise ControllerError(f"PredictedHold.states must be state indices in [0, {n}), got {self.states!r}")
        if self.region is not None and getattr(self.region, "n", None) != n:
            raise ControllerError(f"PredictedHold.region must be a Polytope in {n} states, got {self.region!r}")
        h = self.horizon
        if not (_is_real(h) and h > 0):
            raise ControllerError(f"PredictedHold.horizon must be a number > 0, got {h!r}")


# ---------------------------------------------------------------------- exploration
@dataclass(frozen=True)
class Exploration:
    """Probing signal ``amplitude / N * sum_i sin(w_i (t - t0) + phase_ij)`` for input ``j``.

    Parameters
    ----------
    amplitude : float
        Peak bound of the signal (before saturation), ``>= 0``.
    frequencies : tuple of float
        ``w_i`` in rad/s (incommensurate by default).
    until : float
        Switch-off time, relative to the start of ``learn`` (``inf``: never).
    seed : int or None
        Seed of the phases.  None (the default): the controller's ``seed``, so the run's
        seed changes them (``np.random.default_rng(seed)``, as an explicit seed does).

    Examples
    --------
    >>> e = Exploration(amplitude=2.0, until=5.0)
    >>> sig = e.compile(1, t0=0.0)
    >>> float(np.abs(sig(1.3)).max()) <= 2.0, float(np.abs(sig(6.0)).max())
    (True, 0.0)
    """

    amplitude: float = 1.0
    frequencies: tuple[float, ...] = (0.7, 1.3, 2.3, 3.1, 4.3, 5.9)
    until: float = math.inf
    seed: int | None = None

    @classmethod
    def from_spec(cls, spec: Any) -> "Exploration | None":
        """``None``/``False`` -> no exploration; a dict or an ``Exploration`` -> one."""
        if spec is None or spec is False:
            return None
        if isinstance(spec, Exploration):
            return spec
        if isinstance(spec, Mapping):
            unknown = set(spec) - {"amplitude", "frequencies", "until", "seed"}
            if unknown:
                raise ControllerError(f"exploration: unknown keys {sorted(unknown)}; "
                                      "valid: amplitude, frequencies, until, seed")
            kw = dict(spec)
            if "frequencies" in kw:
                f = kw["frequencies"]
                if not isinstance(f, (list, tuple, np.ndarray)) or not all(_is_real(w) for w in f):
                    raise ControllerError(f"exploration.frequencies must be a list of numbers, got {f!r}")
                kw["frequencies"] = tuple(float(w) for w in f)
            return cls(**kw)
        raise ControllerError(f"exploration must be None, a dict or an Exploration, got {spec!r}")

    def check(self) -> None:
        """Validate; raise ControllerError naming the field."""
        if not _is_real(self.amplitude) or not self.amplitude >= 0 or not math.isfinite(self.amplitude):
            raise ControllerError(f"exploration.amplitude must be finite and >= 0, got {self.amplitude!r}")
        if not self.frequencies or not all(_is_real(w) and math.isfinite(w) and w > 0 for w in self.frequencies):
            raise ControllerError(f"exploration.frequencies must be positive finite numbers, got {self.frequencies!r}")
        if not _is_real(self.until) or not self.until >= 0:
            raise ControllerError(f"exploration.until must be >= 0 (may be inf), got {self.until!r}")
        if self.seed is not None and not (isinstance(self.seed, numbers.Integral)
                                          and not isinstance(self.seed, bool) and self.seed >= 0):
            raise ControllerError(f"exploration.seed must be an integer >= 0 or null, got {self.seed!r}")

    def compile(self, m: int, t0: float, seed: int = 0):
        """The signal as a function ``t -> (m,)``; ``seed`` is the controller's (used when the
        exploration has no seed of its own)."""
        w = np.asarray(self.frequencies, dtype=float)
        gen = np.random.default_rng(self.seed if self.seed is not None else int(seed))
        ph = gen.uniform(0, 2 * np.pi, size=(m, w.size))
        amp = float(self.amplitude) / w.size
        t_off = t0 + float(self.until)
        zero = np.zeros(m)

        def signal(t: float) -> np.ndarray:
            if t >= t_off or amp == 0.0:
                return zero
            return amp * np.sin(w * (t - t0) + ph).sum(axis=1)

        return signal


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


def _care(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray | None:
    try:
        P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    except (np.linalg.LinAlgError, ValueError):
        return None
    if not np.all(np.isfinite(P)):
        return None
    return 0.5 * (P + P.T)


def lqr_warm_start(dyn: TransformedDynamics, Qm: np.ndarray, gamma: float, gamma1: float,
                   X0: np.ndarray | None = None, *, error_only: bool = False
                   ) -> tuple[np.ndarray, np.ndarray, str | None]:
    """``(P_aug, K, note)`` from ``CARE(A - gamma/2 I, B, diag(Q, 0), gamma1 I)`` at ``X0``.

    ``A, B`` linearise ``F_aug, G_aug`` at ``X0`` (central differences; default ``X = 0``, the
    centre of the safe set).  The controller passes the stage's reference, ``X0 = [0; z_s(t0)]``
    (``warm_start_at: reference``): that is where the closed loop has to be stable.  With
    :class:`~ltlplan.control.feedforward.FeedforwardDynamics` the drift includes ``G u_d``, so this
    is the linearisation of the error dynamics under ``u = u_d + mu``.  ``error_only`` (the
    controller sets it with feedforward at the reference): ``P = diag(P_e, 0)`` from the error
    block alone.  On an exactly trackable reference the optimal ``mu`` is 0 at ``e_s = 0`` for
    every ``z_s``, so the value has no ``z_s`` terms; the coupling ``dF_e/dz_s`` of the
    linearisation comes only from directions to references that cannot be held (e.g. a constant
    pendulum reference with ``omega != 0``), and a gain on ``z_s`` would bias ``mu`` at the
    reference.  (``A`` is block triangular and ``B`` has no ``z_s`` rows, so ``P_e`` is also the
    error block of the augmented solution.)  Otherwise, if the augmented problem has no
    stabilising solution (e.g. ``gamma = 0`` with a constant reference), the error block alone is
    used and ``note`` says so.
    ``K = B^T P / gamma1`` (``v = -K X``).

    Examples
    --------
    A damped pendulum held at ``theta = 2`` (past horizontal) in the box ``|theta|, |omega| <= 4``:
    the gain linearised at the reference stabilises it there, the one at the box's centre does not.

    >>> import numpy as np
    >>> from ltlplan.control.base import TrackingProblem
    >>> from ltlplan.control.feedforward import FeedforwardDynamics
    >>> from ltlplan.systems import ControlAffine, Polytope, Reference
    >>> pend = ControlAffine(lambda x: np.stack([x[..., 1], -np.sin(x[..., 0]) - 0.2 * x[..., 1]], -1),
    ...                      lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)).copy(),
    ...                      ["th", "om"], ["u"])
    >>> dyn = FeedforwardDynamics(TrackingProblem(pend, Reference.constant([2.0, 0.0]),
    ...                                           Polytope.box([-4, -4], [4, 4])))
    >>> X0 = np.concatenate([np.zeros(2), dyn.transform.to_s(np.array([2.0, 0.0]))])
    >>> def worst(K):  # largest real part of the closed loop's eigenvalues at the reference
    ...     A, B = dyn.linearize_aug(X0)
    ...     return float(np.linalg.eigvals(A[:2, :2] - B[:2] @ K[:, :2]).real.max())
    >>> worst(lqr_warm_start(dyn, np.eye(2), 0.1, 1.0, X0)[1]) < 0
    True
    >>> worst(lqr_warm_start(dyn, np.eye(2), 0.1, 1.0)[1]) > 0
    True
    """
    k = dyn.k
    A, B = dyn.linearize_aug(X0)
    where = "X = 0" if X0 is None or not np.any(X0) else "the reference"
    Qa = np.zeros((2 * k, 2 * k))
    Qa[:k, :k] = Qm
    R = gamma1 * np.eye(dyn.m)
    note = None
    P = None if error_only else _care(A - 0.5 * gamma * np.eye(2 * k), B, Qa, R)
    if P is None:
        Pe = _care(A[:k, :k] - 0.5 * gamma * np.eye(k), B[:k], Qm, R)
        P = np.zeros((2 * k, 2 * k))
        if Pe is None:
            note = f"lqr warm start: no stabilising Riccati solution at {where}; started from zero weights"
        else:
            P[:k, :k] = Pe
            if not error_only:
                note = ("lqr warm start: augmented Riccati equation has no stabilising solution "
                        "(reference modes undamped?); used the error block only")
    K = B.T @ P / gamma1
    return P, K, note


def _weights_from_P(basis: Basis, P: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    if isinstance(basis, QuadraticBasis):
        return basis.weights_from_matrix(P)
    # least-squares fit of X^T P X on samples around the origin
    Xs = rng.normal(size=(max(200, 10 * basis.size), basis.dim))
    Phi = np.stack([basis.phi(x) for x in Xs])
    target = np.einsum("ni,ij,nj->n", Xs, P, Xs)
    return np.linalg.lstsq(Phi, target, rcond=None)[0]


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
        "trigger": [Options(_TRIGGERS)],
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
    def _setup(self, problem: TrackingProblem, sampling: str | None = None) -> "_Setup":
        self.check_params()
        if not isinstance(problem, TrackingProblem):
            raise ControllerError(f"problem must be a TrackingProblem, got {type(problem).__name__}")
        ff = self.tracking == "feedforward"  # "auto" is resolved by _Setup.check_feedforward
        dyn = (FeedforwardDynamics if ff else TransformedDynamics)(problem)
        k = dyn.k
        Qa = np.asarray(self.Q, dtype=float)
        if Qa.ndim >= 1 and Qa.shape[0] != k:
            raise ControllerError(f"Q has size {Qa.shape[0]} but e_s has k = {k} components "
                                  f"({'rows of the safe set' if problem.safe_set is not None else 'states'})")
        Qm = self._Q_matrix(Qa, k)
        names = _coord_labels(problem, k)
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
        return _Setup(self, problem, dyn, Qm, qmin, basis, lam, samp, notes)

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
        res = _simulate(S, x0, float(t0), float(duration), th_c, th_u, learning=True,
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
        res = _simulate(S, x0, float(t0), float(duration), th_c, th_u, learning=False,
                        explore=None, explore_off=None, monitor=monitor, predict=predict)
        self._store(S, res)
        return res

    def _store(self, S: "_Setup", res: LearningResult) -> None:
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

    def _require(self) -> "_Setup":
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


def _coord_labels(problem: TrackingProblem, k: int) -> list[str]:
    P = problem.safe_set
    if P is None or (P.k == P.n and np.array_equal(P.A, np.eye(P.n))):
        st = problem.system.state_names
        return [f"e_{s}" for s in st] + [f"z_{s}" for s in st]
    return [f"e{i + 1}" for i in range(k)] + [f"z{i + 1}" for i in range(k)]


class _Setup:
    """Everything a simulation needs, resolved from the hyperparameters and the problem."""

    def __init__(self, ctrl: BarrierActorCritic, problem: TrackingProblem, dyn: TransformedDynamics,
                 Qm: np.ndarray, qmin: float, basis: Basis, lam: float | None, sampling: str,
                 notes: list[str]) -> None:
        self.ctrl = ctrl
        self.problem = problem
        self.dyn = dyn
        self.T = dyn.transform
        self.k, self.n, self.m = dyn.k, dyn.n, dyn.m
        self.Qm = Qm
        self.qmin = qmin
        self.basis = basis
        self.lam = lam
        self.gamma = float(ctrl.discount)
        self.gamma1 = float(ctrl.gamma1)
        self.sampling = sampling
        self.notes = notes
        self.rng = np.random.default_rng(ctrl.seed)
        self.t0 = 0.0  # the segment's start (set by check_feedforward): the warm start's reference time
        # critic_law "auto" is an alias of "extrapolation" (the default for every init)
        self.law = "extrapolation" if ctrl.critic_law == "auto" else ctrl.critic_law
        # an admissible (stabilising) start: the extrapolation law then evaluates the actor's
        # policy from the start (policy iteration); set by initial_weights
        self.admissible_start = False
        self.ext = Extrapolation.from_spec(ctrl.extrapolation)
        self.feedforward = ctrl.tracking == "feedforward"  # resolved by _setup for "auto"
        ab = ctrl.actor_basis
        self.actor_kind = ab if isinstance(ab, str) else "custom"
        self.actor_feat = ab if isinstance(ab, Basis) else None
        if self.actor_kind == "critic":
            self.q = basis.size
        elif self.actor_kind == "linear":
            self.q = self.m * 2 * self.k
        else:
            assert self.actor_feat is not None  # actor_kind "custom": actor_basis is a Basis
            self.q = self.m * self.actor_feat.size

    def check_feedforward(self, t0: float, duration: float) -> None:
        """``tracking: feedforward``: ``lambda > |u_d|`` along the reference (else
        ControllerError) and a note (and a logged warning) naming the residual where the
        reference is not exactly trackable."""
        self.t0 = float(t0)
        mode = self.ctrl.tracking
        if mode == "paper":
            return

        if mode == "auto":
            try:
                note, _ = check_reference(self.problem, t0, duration, self.lam)
            except ControllerError as exc:
                note = str(exc)
            self.feedforward = note is None
            self.dyn = (FeedforwardDynamics if self.feedforward else TransformedDynamics)(self.problem)
            self.T = self.dyn.transform
            if self.ctrl.basis == "auto" and self.feedforward:
                self.basis = QuadraticBasis(2 * self.k, range(self.k), labels=_coord_labels(self.problem, self.k))
                if self.actor_kind == "critic":
                    self.q = self.basis.size
            self.notes.append("tracking = auto: feedforward u = u_d(z) + mu (the reference is exactly "
                              "trackable)" if note is None else
                              "tracking = auto: paper (no feedforward: " + note.split(": ", 1)[-1] + ")")
            return
        note, _ = check_reference(self.problem, t0, duration, self.lam)
        if note:
            import logging

            logging.getLogger("ltlplan.control").warning(note)
            self.notes.append(note)

    # -------------------------------------------------------------- maps
    def X_of(self, t: float, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        z = self.problem.reference.sample(t)
        s = self.T.to_s(x)
        zs = self.T.to_s(z)
        return np.concatenate([s - zs, np.broadcast_to(zs, s.shape)], axis=-1)

    def G_aug(self, X: np.ndarray) -> np.ndarray:
        return self.dyn.G_aug(X)

    def critic_features(self, X: np.ndarray, Ga: np.ndarray | None = None) -> np.ndarray:
        """``-G_aug^T dphi_c^T / (2 gamma1)`` (m, p)."""
        Ga = self.G_aug(X) if Ga is None else Ga
        return -self.basis.input_features(X, Ga) / (2.0 * self.gamma1)

    def actor_features(self, X: np.ndarray, Ga: np.ndarray | None = None) -> np.ndarray:
        if self.actor_kind == "critic":
            return self.critic_features(X, Ga)
        if self.actor_kind == "linear":
            phi = X
        else:
            assert self.actor_feat is not None  # actor_kind "custom": actor_basis is a Basis
            phi = self.actor_feat.phi(X)
        return np.kron(np.eye(self.m), phi[None, :])

    def critic_v(self, X: np.ndarray, th_c: np.ndarray) -> np.ndarray:
        return self.critic_features(X) @ th_c

    def actor_v(self, X: np.ndarray, th_u: np.ndarray) -> np.ndarray:
        return self.actor_features(X) @ th_u

    def u_of(self, v: np.ndarray) -> np.ndarray:
        return v.copy() if self.lam is None else self.lam * np.tanh(v / self.lam)

    def input_at(self, t: float, v: np.ndarray) -> np.ndarray:
        """The applied input of the unsaturated feedback ``v`` at time ``t``, as in the
        simulation: ``u_d(z) + lam_mu tanh(v / lam_mu)`` with feedforward (``lam_mu = lambda -
        |u_d|``, floored at ``1e-3 lambda``), ``lambda tanh(v / lambda)`` without."""
        if not self.feedforward:
            return self.u_of(v)
        dyn = self.dyn
        assert isinstance(dyn, FeedforwardDynamics)  # built so whenever self.feedforward
        ud = np.asarray(dyn.u_d(self.problem.reference.sample(t)), dtype=np.float64).reshape(-1)
        if self.lam is None:
            return ud + v
        lv = np.maximum(self.lam - np.abs(ud), 1e-3 * self.lam)
        return ud + lv * np.tanh(v / lv)

    # -------------------------------------------------------------- weights
    def initial_weights(self, given, x0: np.ndarray, t0: float) -> tuple[np.ndarray, np.ndarray]:
        p, q = self.basis.size, self.q
        if given is not None:
            try:
                c, a = (np.asarray(w, dtype=float).reshape(-1) for w in given)
            except (TypeError, ValueError):
                raise ControllerError("initial_weights must be a pair (critic_weights, actor_weights)") from None
            if c.size == p and a.size == q:
                if not (np.all(np.isfinite(c)) and np.all(np.isfinite(a))):
                    raise ControllerError("initial_weights contain non-finite values")
                self.notes.append("warm start from the given initial_weights")
                # a chain of stages from the LQR warm start stays in policy iteration
                self.admissible_start = self.ctrl.init == "lqr"
                return c.copy(), a.copy()
            self.notes.append(f"initial_weights ignored: sizes ({c.size}, {a.size}) do not match "
                              f"the basis ({p}, {q}); used init={self.ctrl.init!r}")
        if self.ctrl.init == "random":
            return self.rng.uniform(0, 1, p), self.rng.uniform(0, 1, q)
        if self.ctrl.init == "zero":
            return np.zeros(p), np.zeros(q)
        th_c, th_u, note = self.lqr_weights(self.rng)
        if note:
            self.notes.append(note)
        self.admissible_start = not (note and "started from zero weights" in note)
        return th_c, th_u

    def warm_start_point(self) -> np.ndarray | None:
        """``X0`` of the LQR warm start: ``[0; z_s(t0)]`` (``warm_start_at: reference``, or
        ``auto`` with feedforward) or None (``X = 0``: ``centre``, ``auto`` without feedforward,
        and where the reference is not strictly inside the set)."""
        at = self.ctrl.warm_start_at
        if at == "centre" or (at == "auto" and not self.feedforward):
            return None
        z = np.asarray(self.problem.reference.sample(self.t0), dtype=float).reshape(-1)
        try:
            zs = np.asarray(self.T.to_s(z), dtype=float).reshape(-1)
        except (ValueError, ControllerError, FloatingPointError):
            return None
        if not np.all(np.isfinite(zs)):
            return None
        return np.concatenate([np.zeros(self.k), zs])

    def lqr_weights(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, str | None]:
        """``(critic, actor, note)`` weights of the LQR warm start (:func:`lqr_warm_start`,
        linearised at :meth:`warm_start_point`)."""
        X0 = self.warm_start_point()
        P, K, note = lqr_warm_start(self.dyn, self.Qm, self.gamma, self.gamma1, X0,
                                    error_only=X0 is not None and self.feedforward)
        th_c = _weights_from_P(self.basis, P, rng)
        if self.actor_kind == "critic":
            th_u = th_c.copy()
        elif self.actor_kind == "linear":
            th_u = (-K).reshape(-1)
        else:
            Xs = rng.normal(size=(max(200, 10 * self.q), 2 * self.k)) * 0.1
            F = np.concatenate([self.actor_features(x) for x in Xs])
            tgt = np.concatenate([-K @ x for x in Xs])
            th_u = np.linalg.lstsq(F, tgt, rcond=None)[0]
        return th_c, th_u, note

    def backup_weights(self) -> np.ndarray | None:
        """The Simplex backup's actor weights (the LQR warm start), or None without a backup."""
        mode = self.ctrl.backup
        if mode == "none" or (mode == "auto" and self.ctrl.init == "lqr" and self.law == "gradient"):
            return None
        _, th_b, note = self.lqr_weights(np.random.default_rng([int(self.ctrl.seed), 7]))
        if note and "no stabilising" in note and "error block" not in note:
            self.notes.append("simplex: no LQR backup (" + note + "); the learned actor is applied")
            return None
        return th_b


# ---------------------------------------------------------------------- the simulation loop
def _root(fun, a: float, b: float, fa: float, fb: float, xtol: float) -> float:
    """Illinois (modified regula falsi) root of ``fun`` on ``[a, b]`` with ``fa < 0 < fb``;
    returns the left end of the final bracket's right point so that ``fun(root) >= 0``."""
    side = 0
    for _ in range(60):
        if b - a <= xtol:
            break
        c = b - fb * (b - a) / (fb - fa)
        if not a < c < b:
            c = 0.5 * (a + b)
        fc = fun(c)
        if fc >= 0.0:
            b, fb = c, fc
            if side == 1:
                fa *= 0.5
            side = 1
        else:
            a, fa = c, fc
            if side == -1:
                fb *= 0.5
            side = -1
    return b


def _partial_record(rec_t, rec_y, rec_u, events, T, i_s: slice, i_z: slice, m: int) -> dict:
    """What a run recorded before it stopped (``t, x, z, u, event_times``), for the report."""
    if not rec_t:
        return {}
    Y = np.asarray(rec_y)
    with np.errstate(all="ignore"):
        return {"t": np.asarray(rec_t, float), "x": T.to_x(Y[:, i_s]), "z": Y[:, i_z].copy(),
                "u": np.asarray(rec_u, float).reshape(-1, m),
                "event_times": np.asarray(events, float)}


def _dense_x(stepper: DormandPrince, T, i_s: slice, t_prev: float, t: float):
    """The accepted step's quartic interpolant on ``[t_prev, t]``, in plant coordinates:
    ``fn(ts) -> (len(ts), n)`` (the monitor's ``dense`` argument, see :func:`event_aware`)."""
    if stepper.K is None or stepper._y is None:  # pragma: no cover - called after a step
        raise ControllerError("internal: dense output before the first solver step")
    K, t0, h, y0 = stepper.K.copy(), stepper._t, stepper._h, stepper._y.copy()
    KP = K.T @ _DP_P

    def fn(ts: np.ndarray) -> np.ndarray:
        w = (np.asarray(ts, float) - t0) / h
        Y = y0[None, :] + h * (np.stack([w, w * w, w ** 3, w ** 4], axis=1) @ KP.T)
        return T.to_x(Y[:, i_s])

    return fn


def _simulate(S: _Setup, x0: np.ndarray, t0: float, duration: float, th_c0: np.ndarray,
              th_u0: np.ndarray, *, learning: bool, explore, explore_off: float | None,
              monitor: Monitor | None, predict: PredictedHold | None = None) -> LearningResult:
    monitor = event_aware(monitor)  # called as monitor(t, x, event)
    ctrl = S.ctrl
    T, dyn = S.T, S.dyn
    k, n, m, p = S.k, S.n, S.m, S.basis.size
    A, r, c, C, pinv = T.A, T.r, T.c, T.C, T.pinv
    ident = T.identity
    allb = ident or T.all_barrier
    kb = k if ident else T.k_barrier            # barrier rows come first; the rest are identity rows
    cb, Cb = (c, C) if ident else (T._cb, T._Cb)
    cC = cb * Cb
    cCcmC = cb * Cb * (cb - Cb)
    CmC = Cb - cb
    f, g = dyn._f, dyn._g
    hfun = dyn._h
    Qm = S.Qm
    gamma, gamma1, lam = S.gamma, S.gamma1, S.lam
    alpha = float(ctrl.critic_rate) if learning else 0.0
    alpha_u = float(ctrl.actor_rate) if learning else 0.0
    pull = float(ctrl.actor_pull)
    basis = S.basis
    quad = isinstance(basis, QuadraticBasis)
    if isinstance(basis, QuadraticBasis):
        BI, BJ = basis.I, basis.J
    sampling = S.sampling
    continuous = sampling == "continuous"
    critic_actor = S.actor_kind == "critic"
    # the actor's pull: in weight space when the actor shares the critic's weights, else towards
    # the least-squares fit of the critic's policy at the sample and the extrapolation points
    pull_on = learning and alpha_u > 0.0 and pull > 0.0
    notes = list(S.notes)
    t_end = t0 + duration
    s_max = float(ctrl.s_max)
    zero_m = np.zeros(m)
    s0 = T.to_s(x0)
    z0 = np.asarray(S.problem.reference.sample(t0), dtype=float)
    X0 = np.concatenate((s0 - T.to_s(z0), T.to_s(z0)))
    eng = CriticEngine(S, X0, learning=learning and alpha > 0.0)
    ext = eng.active
    eng.t_vi_end = t0 + float(eng.spec.vi_time)
    ng = eng.size
    i_s, i_z, i_th = slice(0, k), slice(k, k + n), slice(k + n, k + n + p)
    i_G, i_J = slice(k + n + p, k + n + p + ng), k + n + p + ng
    i_eta = i_J + 1                              # the dynamic trigger's filter state
    ff = S.feedforward
    # the plant in barrier coordinates, its input map and cost (ltlplan.control.plant)
    PM = PlantModel(S)
    ud_of, lam_of, sat, applied, Rcost = PM.ud_of, PM.lam_of, PM.sat, PM.applied, PM.Rcost
    xD_of_s, G_from, plant_terms, X_at = PM.xD_of_s, PM.G_from, PM.plant_terms, PM.X_at
    omega_of, v_tilde, eQe_of, sbar_max = PM.omega_of, PM.v_tilde, PM.eQe_of, PM.sbar_max
    Q_diag, eyeA = PM.Q_diag, PM.eyeA
    # hold "reference" (Lunze & Lehmann 2010): only the sampled error e_k is held; the policy is
    # evaluated at X~(t) = [e_k; z_s(t)], the reference generated by the exosystem model
    hold_ref = (not continuous) and ctrl.hold == "reference"
    # ---- Simplex (Seto et al. 1998): the LQR backup is applied until the learned actor is certified
    th_b = S.backup_weights()
    simplex = th_b is not None
    # held (sampled) quantities (ltlplan.control.state); with feedforward u = u_d(z) + mu,
    # mu = lam_mu tanh(v / lam_mu); u_c, R_c: the learned actor's held input and cost (the critic
    # evaluates that policy); they differ from u, R (the applied ones) only while the Simplex
    # backup is applied
    held = Held.initial(th_u0, m, k, lam, t0, th_b)
    cert_tol = float(ctrl.certify_tol)
    perf_h = float(ctrl.certify_horizon)
    perf_tol = 1e-3        # the relative cost margin of the performance check (2x to stay on)
    perf_every = 0.5       # seconds between two performance checks with the same verdict
    perf_cache: dict = {"t": None, "keep": None, "ok": False, "why": ""}
    perf_n = [0]
    ev_backup: list = []
    simplex_log: list = []            # (time, "learned" | "backup", reason)
    ev_L: list = []
    ev_v: list = []
    ev_sig: list = []
    ev_guard: list = []
    ev_rule: list = []
    ev_e: list = []
    ev_pm: list = []
    n_guard = [0]
    aux = StepOutputs(zero_m, zero_m, 0.0)

    quad_actor = critic_actor and quad

    def held_live(X, z):
        """``(v, u, R, u_c, R_c, ud, lam_mu)`` of the held policy now.  ``hold="state"`` (and
        the safeguard's push-back): the values sampled at the event.  ``hold="reference"``: the
        held actor at ``[e_k; z_s(t)]`` with ``u_d(z(t))`` and ``lambda - |u_d(z(t))|``."""
        if not held.follow:   # the values sampled at the event
            return held.v, held.u, held.R, held.u_c, held.R_c, held.ud, held.lam
        Xt = np.concatenate((held.e, X[k:]))
        ud = ud_of(z) if ff else zero_m
        lv = lam_of(ud)
        v = v_tilde(Xt, held.th_app, held.Pa)
        u = applied(v, ud, lv)
        R = Rcost(v, lv)
        if held.th_app is held.th_u:
            return v, u, R, u, R, ud, lv
        v_c = v_tilde(Xt, held.th_u, held.Pc)
        return v, u, R, applied(v_c, ud, lv), Rcost(v_c, lv), ud, lv

    def rhs(t, y):
        s = y[i_s]
        z = y[i_z]
        F, G, zsd, e, X, hz = plant_terms(s, z)
        if continuous:
            Ga = np.zeros((2 * k, m))
            Ga[:k] = G
            th_a = held.th_app
            if critic_actor:
                v_hat = -(basis.input_features(X, Ga) @ th_a) / (2.0 * gamma1)
            else:
                v_hat = S.actor_features(X, Ga) @ th_a
            ud = ud_of(z) if ff else zero_m
            lv = lam_of(ud)
            u_hat = applied(v_hat, ud, lv)
            R_hat = Rcost(v_hat, lv)
            if th_a is held.th_u:
                u_c, R_c = u_hat, R_hat
            else:  # Simplex backup applied: the critic still evaluates the learned actor
                th_l = held.th_u
                v_c = (-(basis.input_features(X, Ga) @ th_l) / (2.0 * gamma1) if critic_actor
                       else S.actor_features(X, Ga) @ th_l)
                u_c = applied(v_c, ud, lv)
                R_c = Rcost(v_c, lv)
        elif held.pred is not None:
            v_hat, u_hat, R_hat, u_c, R_c, ud, lv = pred_live(t)
        else:
            v_hat, u_hat, R_hat, u_c, R_c, ud, lv = held_live(X, z)
        if continuous or held.follow or held.pred is not None:
            v_base = v_hat
        else:
            v_base = held.v_app
        if explore is not None and held.sigma > 0.0:
            v_app = v_base + held.sigma * explore(t)
            u = applied(v_app, ud, lv)
            R_app = Rcost(v_app, lv)
        elif continuous or not held.guard:
            u, R_app = u_hat, R_hat
        else:
            u, R_app = sat(v_base, lam), Rcost(v_base, lam)  # the safeguard pushes back with the whole bound
        sdot = F + G @ u
        eQe = float(Q_diag @ (e * e)) if Q_diag is not None else float(e @ Qm @ e)
        out = np.empty_like(y)
        out[i_s] = sdot
        out[i_z] = hz
        th = y[i_th]
        Xd = np.concatenate((F + G @ u_c - zsd, zsd))
        om = omega_of(X, Xd)
        ec = float(th @ om) + eQe + R_c
        if ext:
            if eng.phase == "vi":
                out[i_th] = eng.rates_vi(X, th)
                out[i_G] = 0.0
            else:
                out[i_th], out[i_G] = eng.rates(X, om, ec, th, y[i_G], held.th_u)
        elif alpha > 0.0:
            nrm = float(om @ om) + 1.0
            out[i_th] = (-alpha * ec / (nrm * nrm)) * om
        else:
            out[i_th] = 0.0
        out[i_J] = eQe + R_app
        if dyn_on:  # Girard's filter of the trigger's slack: eta' = -rate eta + slack
            out[i_eta] = -dyn_rate * y[i_eta] + (
                model_slack(X, z, t) if held.model else slack(X, e, R=R_hat))
        else:
            out[i_eta] = 0.0
        aux.u, aux.u_hat, aux.ec = u, u_hat, ec
        return out

    # ---- the trigger (docs/theory/trigger.md "How the trigger is derived";
    # ltlplan.control.trigger)
    beta = float(ctrl.beta)
    c1 = 1.0 - beta * beta
    floor = float(ctrl.trigger_floor)
    auto_L = ctrl.lipschitz == "auto"
    L_fixed = None if auto_L else float(ctrl.lipschitz)
    L_safety = float(ctrl.lipschitz_safety)
    rng_L = np.random.default_rng(12345)
    guard_on = (ctrl.safety_guard is not None) and (not ident) and sampling == "event" and lam is not None
    s_guard = float(ctrl.safety_guard) if guard_on and ctrl.safety_guard is not None else math.inf
    lam_guard = float(lam) if guard_on and lam is not None else 0.0  # guard_on needs an input bound
    s_release = s_guard - 1.0
    s_fade0 = s_guard - 2.0
    rho_guard2 = 0.05 ** 2           # the safeguard re-samples its push-back direction every 0.05 in s
    max_step = float(ctrl.max_step)
    tube_w = np.linspace(0.0, 1.0, 5)  # the reference path's sample points over the horizon

    def v_batch_for(th_u):
        if critic_actor and isinstance(basis, QuadraticBasis):
            Pm = basis.matrix(th_u)

            def vb_quadratic(P):
                Ga = dyn.G_aug(P)
                return -np.einsum("nim,ni->nm", Ga, P @ Pm) / gamma1
            return vb_quadratic

        def vb(P):
            return np.stack([S.actor_features(Xi) @ th_u for Xi in P])
        return vb

    e_dims = np.arange(k)

    def lipschitz_at(t, X, e, R, th_u, y):
        """(L, radius^2, t_H) for the actor th_u around the sample X.  Zero-order hold: the
        Jacobian of v over the ball ||X - X_hat|| <= radius.  Reference hold: the Jacobian
        in e over the tube ||e - e_k|| <= radius around the reference path [e_k; z_s(tau)],
        tau in [t, t_H] (one point for a reference at rest, t_H = inf), t_H - t twice the last
        inter-event time (the first: max_step)."""
        if not auto_L:
            return L_fixed, math.inf, math.inf
        vb = v_batch_for(th_u)
        L_prev = held.L
        t_H = math.inf
        if hold_ref:
            z = y[i_z]
            if np.any(hfun(z)):   # a moving reference: its path over the horizon
                H = 2.0 * (t - events[-2]) if len(events) > 1 and t > events[-2] else max_step
                t_H = t + H
                Z = np.asarray(S.problem.reference.sample(t + H * tube_w), dtype=float)
                with np.errstate(all="ignore"):
                    ZS = T.to_s(Z, check=False)
                centers = np.concatenate((np.broadcast_to(X[:k], ZS.shape), ZS), axis=1)
                centers[0] = X
                centers = centers[np.all(np.isfinite(centers), axis=1)]
            else:
                centers = X[None, :]

            def lip(rad, rng=None):
                return tube_lipschitz(vb, centers, rad, e_dims, safety=L_safety, rng=rng)
        else:
            def lip(rad, rng=None):
                return local_lipschitz(vb, X, rad, safety=L_safety, rng=rng)
        if not (L_prev and math.isfinite(L_prev)):
            L_prev = lip(0.0)
        eQe = max(eQe_of(e), held.qf)
        for _ in range(4):
            rho = ball_radius(trigger_threshold(eQe, R, L_prev, gamma1, beta), floor)
            L = lip(rho, rng_L)
            if L >= L_prev / 1.5:
                break
            L_prev = L
        return L, rho * rho, t_H

    # "auto": the model rule wherever the held actor's value is a Lyapunov function: a learned
    # policy (run), and learning from an admissible start (the LQR warm start, or weights handed
    # on along a chain of stages from it: policy iteration keeps the actor stabilising); the
    # Lipschitz rule while learning from random or zero weights (docs/theory/trigger.md "How the
    # trigger is derived")
    model = ctrl.trigger == "model" or (ctrl.trigger == "auto" and (not learning or S.admissible_start))
    sig2 = float(ctrl.model_decrease)
    dyn_on = sampling == "event" and ctrl.dynamic_theta is not None and lam is not None
    dyn_theta = float(ctrl.dynamic_theta) if dyn_on and ctrl.dynamic_theta is not None else math.inf
    dyn_rate = float(ctrl.dynamic_rate)
    tol = getattr(S.problem, "tolerance", None)
    tol_f = float(tol) if tol is not None else 0.0
    pfrac = float(ctrl.practical_fraction)
    practical = sampling == "event" and tol is not None and pfrac > 0 and S.qmin > 0

    def practical_floor(y):
        """``lambda_min(Q) rho^2`` with ``rho = practical_fraction * tolerance * sigma_min(D(z) A)``:
        ``||e_s|| <= rho`` means ``||x - z|| <= practical_fraction * tolerance`` to first order."""
        if not practical:
            return 0.0
        if ident:
            smin = 1.0
        else:
            zq = y[i_z] + r if eyeA else A @ y[i_z] + r
            Dz = np.ones(k)
            Dz[:kb] = CmC / ((zq[:kb] - cb) * (Cb - zq[:kb]))
            smin = float(Dz.min()) if eyeA else float(np.linalg.svd(Dz[:, None] * A, compute_uv=False).min())
        rho = pfrac * tol_f * smin
        return S.qmin * rho * rho

    def slack(X, e, om=None, th_c=None, R=None):
        """What the held input leaves of the decrease budget (``>= 0``: keep it).

        Lipschitz rule: ``max(budget, gamma1 L^2 floor) - gamma1 L^2 ||X_hat - X||^2`` with
        ``budget = (1 - beta^2) max(e^T Q e, q_f) + R(u_hat)`` (the model rule: :func:`model_slack`).
        A sample inside the practical ellipsoid ``e^T Q e < q_f`` holds the zero-error input until
        ``e`` leaves it (slack ``beta^2 (q_f - e^T Q e)``)
        with ``Vdot`` the derivative of the held value under the held input (``om`` = omega at X).
        ``R``: ``R(u_hat)`` of the held input now (live with ``hold="reference"``); the gap is
        ``e_k - e`` there, ``X_hat - X`` with the zero-order hold."""
        if held.pred is not None:
            return 0.0      # the model-based hold has its own trigger (trig)
        if held.ball:
            return sig2 * (held.qf - eQe_of(e))
        R = held.R if R is None else R
        budget = c1 * max(eQe_of(e), held.qf) + R
        d = held.e - e if hold_ref else held.X - X
        L2 = gamma1 * held.L * held.L
        return max(budget, L2 * floor) - L2 * float(d @ d)

    def model_slack(X, z, t):
        """The model rule's slack (``>= 0``: keep the input):
        ``(1 - sigma) (e^T Q e + R(u_hat)) - D_R(u_hat, u(X))``, with ``D_R`` the Bregman divergence
        of the input cost ``R`` between the held input ``u_hat`` (generated now) and the held
        actor's input ``u(X)`` at the current state: ``Vdot - gamma V = -(e^T Q e + R(u_hat)) +
        D_R`` for the value ``V`` of the policy (docs/theory/trigger.md "How the trigger is derived", step 1), so
        the rule keeps ``Vdot <= -sigma (e^T Q e + R(u_hat)) + gamma V`` and the cost of the held
        input exceeds the continuous policy's by ``D_R`` per unit time."""
        v_h, _, _, _, _, _, lv = held_live(X, z)
        ud = ud_of(z) if ff and not held.follow else None
        if ud is not None and not np.array_equal(ud, held.ud):
            # the sampled input u_d(z_k) + mu_k against the live feedforward (the zero-order
            # hold of a moving reference): the held part is mu = u_hat - u_d(z(t)), measured in
            # the live bound lambda - |u_d(z(t))|
            lv = lam_of(ud)
            mu = held.u - ud
            if lv is None:
                v_h = mu
            elif np.any(np.abs(mu) >= lv):
                return -math.inf    # the held input is outside the live bound of mu
            else:
                v_h = lv * np.arctanh(mu / lv)
        v_x = v_tilde(X, held.th_app, held.Pa)
        if explore is not None and held.sigma > 0.0:
            w = held.sigma * explore(t)
            v_h = v_h + w
            v_x = v_x + w
        D, R_h = excess_cost_rate(v_h, v_x, lv, gamma1)
        return (1.0 - sig2) * (eQe_of(X[:k]) + R_h) - D


    # ---- the sliding hold (equivalent control; V. Utkin, Sliding Modes in Control and
    # Optimization, Springer 1992, ch. 2): see docs/theory/holds.md "Events that chatter"
    # deployment only: the hold's excess cost at the sample is budgeted with the model rule's
    # identity, which needs V to be the held actor's value (assumption (a): after learning)
    slide_on = bool(ctrl.sliding_hold) and sampling == "event" and lam is not None and not learning
    sat_a = 2.6466524123622457        # tanh(2.6467) = 0.99: |u_j| >= 0.99 of its bound
    slide_keep = 0.3                  # the share of the model rule's budget left at the sample

    def sigma_rate(s, z, X, u):
        """``(sigma_dot(u), B)`` of the surface ``sigma = v(X)`` (the held actor's unsaturated
        output) at ``X`` under the input ``u``: ``sigma_dot = dv/dX (F_aug + G_aug u)`` is affine in
        ``u`` with ``B = dv/dX G_aug`` (m x m); central differences along the two directions."""
        F, G, zsd, _, _, _ = plant_terms(s, z)
        th_a, Pa = held.th_app, held.Pa

        def ddir(d):
            nd = float(np.sqrt(d @ d))
            if not nd > 0.0:
                return np.zeros(m)
            hh = 1e-6 * max(1.0, float(np.abs(X).max())) / nd
            return (v_tilde(X + hh * d, th_a, Pa) - v_tilde(X - hh * d, th_a, Pa)) / (2.0 * hh)

        a = ddir(np.concatenate((F + G @ u - zsd, zsd)))
        B = np.empty((m, m))
        for j in range(m):
            B[:, j] = ddir(np.concatenate((G[:, j], np.zeros(k))))
        return a, B

    def equivalent_v(s, z, X, v, ud, lv, J):
        """The equivalent control of the components ``J`` at the sample, as the held ``v``, or
        None: the input that keeps ``sigma_J = v_J(X)`` constant, ``sigma_dot_J = 0``
        (Utkin's equivalent control: the average input of an ideal switching about the surface),
        ``B_JJ (u_J - u_J(X)) = -sigma_dot_J(u(X))``.  None where the surface does not attract
        (``B_jj >= 0``) or the equivalent input is not inside 0.99 of its bound (no sliding
        motion exists there)."""
        u_now = applied(v, ud, lv)
        a, B = sigma_rate(s, z, X, u_now)
        iJ = np.flatnonzero(J)
        BJ = B[np.ix_(iJ, iJ)]
        if not (np.all(np.isfinite(BJ)) and np.all(np.isfinite(a)) and np.all(np.diag(BJ) < 0.0)):
            return None
        try:
            du = np.linalg.solve(BJ, -a[iJ])
        except np.linalg.LinAlgError:
            return None
        mu = (u_now - ud) / lv
        mu[iJ] = mu[iJ] + du / (lv[iJ] if np.ndim(lv) else lv)
        if not np.all(np.abs(mu[iJ]) < 0.99):
            return None
        v_eq = v.copy()
        v_eq[iJ] = (lv[iJ] if np.ndim(lv) else lv) * np.arctanh(mu[iJ])
        return v_eq

    def sliding_sample(y, X, v, ud, lv):
        """At a model-rule sample of a deployment: the ``v`` to hold (the sampled policy's, or
        the sliding hold's; docs/theory/holds.md "Events that chatter").

        The held input chatters about a switching surface ``v_j(X) = 0`` of a nearly bang-bang
        policy where a saturated sample follows one saturated the other way, no farther from
        the surface (``|u_j| >= 0.99`` of its bound: the held bound overshot the surface within
        one interval).  From such a sample on (an episode: it ends where the equivalent control
        does not exist or is not held) the components ``J`` concerned hold the equivalent
        control (:func:`equivalent_v`), moved towards the policy's input just as far as needed
        for its excess cost rate at the sample to stay within ``1 - slide_keep`` of the model
        rule's budget: ``D_R(u, u(X_k)) <= (1 - slide_keep) (1 - sigma) (e^T Q e + R(u))`` with
        ``u = u_eq + kappa (u(X_k) - u_eq)``, the smallest such ``kappa`` in ``[0, 1]``
        (bisection; ``kappa = 1``, the policy, has ``D_R = 0``).  It is held only where it
        decreases ``e^T Q e`` at the sample, and (``trig``) only until ``e^T Q e`` exceeds its
        sampled value; not near a face (``|s_i| >= safety_guard - 2``).  The model rule itself
        is unchanged: its identity holds for any held input (docs/theory/trigger.md "How the
        trigger is derived")."""
        vp, J_prev = held.v_pol, held.slide
        held.slide = None
        held.v_pol = v.copy()
        if not ident and sbar_max(y) >= s_fade0:
            return v             # near a face (where exploration would fade out): the policy
        if J_prev is not None:   # the episode goes on
            J = J_prev
        else:   # a saturated sample right after one saturated the other way, no farther from
            # the surface (the held bound overshot it: not a reaching hold still on its way)
            sat = np.abs(v) >= sat_a * lv
            J = sat & (vp * v < 0.0) & (np.abs(vp) >= sat_a * lv) & (np.abs(v) <= np.abs(vp))
        if not J.any():
            return v
        v_eq = equivalent_v(y[i_s], y[i_z], X, v, ud, lv, J)
        if v_eq is None:         # no sliding motion here: the episode is over
            return v
        held.slide = J
        mu_p = np.tanh(v / lv)
        mu_e = np.tanh(v_eq / lv)
        lvv = np.broadcast_to(np.asarray(lv, dtype=float), v.shape)
        budget_share = (1.0 - slide_keep) * (1.0 - sig2)
        eQe_k = eQe_of(X[:k])

        def v_at(kap):
            return lvv * np.arctanh(np.clip(mu_e + kap * (mu_p - mu_e), -1.0 + 1e-15, 1.0 - 1e-15))

        def excess(kap):
            D, R_h = excess_cost_rate(v_at(kap), v, lv, gamma1)
            return D - budget_share * (eQe_k + R_h)

        if excess(0.0) <= 0.0:
            v_h = v_eq
        else:
            lo_, hi_ = 0.0, 1.0
            for _ in range(30):
                mid = 0.5 * (lo_ + hi_)
                if excess(mid) > 0.0:
                    lo_ = mid
                else:
                    hi_ = mid
            v_h = v if hi_ >= 1.0 - 1e-9 else v_at(hi_)
        # kept only while e^T Q e does not grow (trig): held only where it decreases now
        F, G, zsd, e_k, _, _ = plant_terms(y[i_s], y[i_z])
        ed = F + G @ applied(v_h, ud, lv) - zsd
        if not float(e_k @ Qm @ ed) < 0.0:
            held.slide = None
            return v
        held.slide_q = max(eQe_k, 1e-300)
        return v_h

    def held_R(X, y):
        return held_live(X, y[i_z])[2] if hold_ref else held.R

    # ---- the model-based hold (PredictedHold; Lunze & Lehmann, Automatica 46(1), 2010)
    pred_on = predict is not None and sampling == "event" and not learning
    P_hold = S.problem.safe_set
    pred_tol = None if predict is None or predict.tolerance is None else float(predict.tolerance)
    pred_idx = (np.arange(n) if predict is None or predict.states is None
                else np.asarray(predict.states, dtype=int))
    pred_reg = None if predict is None else predict.region
    pred_grid = 0.01                 # the certificate's check points along the prediction (s)
    # where the goal cannot be certified, the safe set alone (needs a safe set: its margin is
    # what bounds the tube; without one the prediction would never be corrected)
    pred_relax = P_hold is not None and (pred_tol is not None or pred_reg is not None)
    n_relaxed, t_relaxed = [0], [math.nan]

    def hold_margin(xs, zs, goal=True):
        """The margin (N,) of the states ``xs`` (N, n) to the hold's set, reference ``zs``:
        ``min(tolerance - ||x_S - z_S||, safe-set margin, region margin)``; 1-Lipschitz in x.
        ``goal=False``: the safe set's margin alone (the goal's tolerance and region dropped)."""
        out = np.full(xs.shape[0], math.inf)
        if goal and pred_tol is not None:
            out = np.minimum(out, pred_tol - np.linalg.norm(xs[:, pred_idx] - zs[:, pred_idx], axis=1))
        if P_hold is not None:
            out = np.minimum(out, np.asarray(P_hold.margin(xs), dtype=float).reshape(-1))
        if goal and pred_reg is not None:
            out = np.minimum(out, np.asarray(pred_reg.margin(xs), dtype=float).reshape(-1))
        return out

    def predict_from(t, y, goal=True):
        """(dense solution, end time, smallest margin) of the model's closed loop under the
        applied policy from the sample ``y``, or None where the prediction leaves the hold's set
        (or comes within 1 of the safeguard's band in s) before its end.  ``goal=False``: the
        set is the safe set alone (:func:`hold_margin`)."""
        H = min(t_end - t, float(predict.horizon)) if predict is not None else 0.0
        if not H > 10.0 * float(ctrl.min_dwell):
            return None
        th_a, Pa = held.th_app, held.Pa

        def prhs(tt, w):
            s_, z_ = w[:k], w[k:]
            F, G, _, _, X, hz = plant_terms(s_, z_)
            ud = ud_of(z_) if ff else zero_m
            return np.concatenate((F + G @ applied(v_tilde(X, th_a, Pa), ud, lam_of(ud)), hz))
        w0 = np.concatenate((y[i_s], y[i_z]))

        def out(tt, w):   # leaving the set ends a failed prediction early
            return float(hold_margin(T.to_x(w[:k])[None, :], w[k:][None, :], goal)[0])
        out.terminal = True  # type: ignore[attr-defined]
        out.direction = -1   # type: ignore[attr-defined]   # a start on the boundary is no exit
        try:
            sol = scipy.integrate.solve_ivp(prhs, (t, t + H), w0, method="DOP853", rtol=1e-9,
                                            atol=1e-11, dense_output=True, events=out)
        except (FloatingPointError, ValueError, OverflowError):
            return None
        if sol.status != 0:
            return None
        tg = np.union1d(sol.t, np.linspace(t, t + H, int(math.ceil(H / pred_grid)) + 1))
        W = sol.sol(tg).T
        if not np.all(np.isfinite(W)):
            return None
        if guard_on and float(np.max(np.abs(W[:, :kb]))) >= s_release:
            return None
        m_ = hold_margin(T.to_x(W[:, :k]), W[:, k:], goal)
        # the sample itself may lie on the boundary up to rounding (a stage ends as its goal is
        # reached, boundary included); the prediction must be strictly inside after it
        on = -1e-9 * (1.0 + float(np.max(np.abs(T.to_x(y[i_s])))))
        if not (np.all(np.isfinite(m_)) and m_[0] >= on and (m_.size == 1 or float(m_[1:].min()) > 0.0)):
            return None
        return sol, t + H, float(m_.min())

    def zone_certified(t, y, qf):
        """Whether the zone's input (the policy at zero error, ``u([0; z_s(t)])``, with
        feedforward ``u_d(z(t))``; held as sampled on a reference at rest or with the
        zero-order hold) keeps the model's state in the ellipsoid ``e^T Q e < q_f`` from the
        sample ``y`` over ``min(ZONE_HORIZON, time left)``: the dead zone is entered only there."""
        H = min(t_end - t, _ZONE_HORIZON)
        if not H > 0.0:
            return True
        th_a, Pa = held.th_app, held.Pa
        e0 = np.zeros(k)
        live = hold_ref and bool(np.any(hfun(y[i_z])))
        if not live:
            Xk, _ = X_at(y)
            ud_k = ud_of(y[i_z]) if ff else zero_m
            u_k = applied(v_tilde(np.concatenate((e0, Xk[k:])), th_a, Pa), ud_k, lam_of(ud_k))

        def zrhs(tt, w):
            F, G, _, _, X, hz = plant_terms(w[:k], w[k:])
            if live:
                ud = ud_of(w[k:]) if ff else zero_m
                u_ = applied(v_tilde(np.concatenate((e0, X[k:])), th_a, Pa), ud, lam_of(ud))
            else:
                u_ = u_k
            return np.concatenate((F + G @ u_, hz))

        def leave(tt, w):
            return qf - eQe_of(X_at(w)[1])
        leave.terminal = True  # type: ignore[attr-defined]
        try:
            sol = scipy.integrate.solve_ivp(zrhs, (t, t + H), np.concatenate((y[i_s], y[i_z])),
                                            method="DOP853", rtol=1e-9, atol=1e-11, events=leave,
                                            max_step=max(10.0 * float(ctrl.min_dwell), 0.02))
        except (FloatingPointError, ValueError, OverflowError):
            return False
        return bool(sol.status == 0)

    def pred_live(t):
        """``(v, u, R, u_c, R_c, ud, lam_mu)`` of the policy at the model's prediction at ``t``."""
        w = held.pred.sol(min(t, held.tP))
        Xt, _ = X_at(w)
        z_ = w[k:]
        ud = ud_of(z_) if ff else zero_m
        lv = lam_of(ud)
        v = v_tilde(Xt, held.th_app, held.Pa)
        u, R = applied(v, ud, lv), Rcost(v, lv)
        if held.th_app is held.th_u:
            return v, u, R, u, R, ud, lv
        v_c = v_tilde(Xt, held.th_u, held.Pc)
        return v, u, R, applied(v_c, ud, lv), Rcost(v_c, lv), ud, lv

    def pred_gap(t, y):
        """``||x - x~(t)|| - m(x~(t)) / 2``: the measured state's distance to the prediction
        minus half the prediction's margin (``< 0``: the measured margin is ``> m / 2``)."""
        w = held.pred.sol(min(t, held.tP))
        xt = T.to_x(w[:k])
        d = T.to_x(y[i_s]) - xt
        return float(np.sqrt(d @ d)) - 0.5 * float(hold_margin(xt[None, :], y[i_z][None, :], held.pgoal)[0])

    def trig(t, y):
        if held.pred is not None:
            g_ = max(pred_gap(t, y), t - held.tP)
            return max(g_, sbar_max(y) - s_guard) if guard_on else g_
        X, e = X_at(y)
        d = held.X - X
        dd = float(d @ d)
        if held.guard:
            return max(dd - rho_guard2, s_release - sbar_max(y))
        if hold_ref:  # the held policy follows the reference: the gap is the error's alone
            d = held.e - e
            dd = float(d @ d)
        # L was measured on the ball ||gap||^2 <= rho2 (and, holding the error, along the
        # reference path up to t_H): leaving that region is an event
        out = max(dd - held.rho2, t - held.tH)
        if held.ball:
            g_ = eQe_of(e) - held.qf     # the zero-error input until e leaves the ellipsoid
        elif held.model:
            # the held input's excess cost rate D_R against (1 - sigma) of its running cost,
            # scaled by the running cost at the sample (a positive time scale)
            Sl = model_slack(X, y[i_z], t)
            g_ = (-(y[i_eta] + dyn_theta * Sl) if dyn_on else -Sl) / held.r0
            # the floor (as the Lipschitz rule's): a gap below sqrt(trigger_floor) keeps the
            # input, so the rule does not chase the solver's noise once the error is at atol
            g_ = min(g_, dd - floor)
        elif dyn_on:
            L2 = gamma1 * held.L * held.L
            g_ = max(-(y[i_eta] + dyn_theta * slack(X, e, R=held_R(X, y))) / L2, out)
        else:
            L = held.L
            thr = (c1 * max(eQe_of(e), held.qf) + held_R(X, y)) / (gamma1 * L * L)
            g_ = max(dd - max(thr, floor), out)
        if held.slide is not None:
            # the sliding hold is kept while the error's cost does not grow above its sample's
            g_ = max(g_, (eQe_of(e) - held.slide_q) / held.slide_q)
        if guard_on:
            g_ = max(g_, sbar_max(y) - s_guard)
        return g_

    def wall(y):
        return sbar_max(y) - s_max

    def event(t, y):
        X, _ = X_at(y)
        th_u = held.th_u
        if learning and alpha_u > 0.0:
            Ga = S.G_aug(X)
            Psi = S.actor_features(X, Ga)
            target = (Psi if critic_actor else S.critic_features(X, Ga)) @ y[i_th]
            if ext:
                th_u = eng.actor_step(X, th_u, y[i_th], alpha_u, Psi, target)
            else:
                err = Psi @ th_u - target
                nrm = float(np.linalg.eigvalsh(Psi @ Psi.T).max()) if m > 1 else float(Psi[0] @ Psi[0])
                th_u = th_u - (alpha_u / (1.0 + nrm)) * (Psi.T @ err)
            dt = t - held.t_a
            if pull_on and dt > 0.0:
                # the pull towards the critic (Vamvoudakis & Lewis 2010; Kamalapurkar, Walters &
                # Dixon 2016): th_u' = -k (th_u - th_c), integrated exactly over the time since
                # the actor's last update with th_c at its current value
                w = math.exp(-pull * dt) if math.isfinite(pull) else 0.0
                if critic_actor:
                    th_u = y[i_th] + w * (th_u - y[i_th])
                else:  # th_u' = -k M^+ grad E_u over the points: the same flow towards the LS fit
                    th_u = eng.actor_step(X, th_u, y[i_th], 1.0 - w, Psi, target)
            held.th_u = th_u
        held.t_a = t
        held.X = X
        if simplex:
            simplex_switch(t, y, X, th_u, y[i_th])
            ev_backup.append(held.mode == "backup")
        th_a = held.th_app = th_b if held.mode == "backup" else th_u
        if not continuous:
            held.ball = False
            held.pred = None
            if quad_actor:   # v = -G^T (P X~)_{1..k} / gamma1 (the reference hold, the model rule)
                assert isinstance(basis, QuadraticBasis) and th_a is not None  # quad_actor: quadratic basis
                held.Pa = basis.matrix(th_a)[:k].copy()
                held.Pc = None if th_a is th_u else basis.matrix(th_u)[:k].copy()
            pm = None
            if pred_on:   # the model-based hold where its prediction is certified
                pm = predict_from(t, y)
                held.pgoal = True
                if pm is None and pred_relax:
                    # the policy's own closed loop (the model's prediction) leaves the goal's
                    # tolerance or region: no sampled hold of the same policy keeps it either, so
                    # the prediction is certified on the safe set alone (its tube keeps that)
                    pm = predict_from(t, y, goal=False)
                    if pm is not None:
                        held.pgoal = False
                        if n_relaxed[0] == 0:
                            t_relaxed[0] = t
                        n_relaxed[0] += 1
                if pm is not None:
                    held.pred, held.tP, pm = pm
                    held.model = False
            if sampling == "event" and held.pred is None:
                held.qf = practical_floor(y)
                # entered only where the model keeps the state in it under the zone's input
                held.ball = eQe_of(X[:k]) < held.qf and zone_certified(t, y, held.qf)
            # inside the practical ellipsoid the zero-error input is held (a dead zone on e_s)
            Xv = np.concatenate((np.zeros(k), X[k:])) if held.ball else X
            held.e = Xv[:k].copy()
            Psi_a = S.actor_features(Xv)
            v = Psi_a @ th_a
            ud = ud_of(y[i_z]) if ff else zero_m
            lv = lam_of(ud)
            if slide_on and model and not held.ball and held.pred is None:
                v = sliding_sample(y, X, v, ud, lv)
            else:
                held.slide = None
            held.v, held.R, held.ud, held.lam = v, Rcost(v, lv), ud, lv
            held.u = applied(v, ud, lv)
            if th_a is th_u:
                held.u_c, held.R_c = held.u, held.R
            else:
                v_c = Psi_a @ th_u
                held.u_c, held.R_c = applied(v_c, ud, lv), Rcost(v_c, lv)
            if sampling == "event" and not held.ball and held.pred is None:
                # the model rule needs no L (D_R = 0 at the sample: its slack is
                # (1 - sigma) (e^T Q e + R(u_hat)) > 0 there); the Lipschitz rule measures L
                held.model = model
                if model:
                    held.L, held.rho2, held.tH = None, math.inf, math.inf
                    held.r0 = max(eQe_of(Xv[:k]) + held.R, 1e-300)
                else:
                    held.L, held.rho2, held.tH = lipschitz_at(t, X, X[:k], held.R, th_a, y)
            # safeguard: near a face, push back; exploration fades out before that
            v_app = v
            sig = 1.0
            if guard_on:
                sm = sbar_max(y)
                in_guard = sm >= s_guard * (1.0 - 1e-9) or (held.guard and sm > s_release)
                held.guard = in_guard
                if in_guard:
                    held.pred, pm = None, None
                    sb = y[i_s][:kb]
                    act = np.abs(sb) > s_release
                    G_full = S.dyn.G(y[i_s])
                    Gb = G_full[:kb]
                    w = sb[act] @ Gb[act]
                    # rows the input does not reach directly (G_i = 0: relative degree 2, a position
                    # row of a double integrator): push back through the velocity, d/dt of
                    # sum s_i s_i' over those rows, whose input term is s_i (dF_i/ds G)
                    scale = float(np.abs(sb[act]).sum() * max(np.abs(Gb).max(), 1e-300))
                    flat = np.abs(w) <= 1e-9 * scale
                    if flat.any():
                        s_now = y[i_s]
                        hG = 1e-6 * max(1.0, float(np.abs(s_now).max()))
                        for j in np.flatnonzero(flat):
                            col = G_full[:, j] / max(float(np.abs(G_full[:, j]).max()), 1e-300)
                            dF = (S.dyn.F(s_now + hG * col) - S.dyn.F(s_now - hG * col)) / (2.0 * hG)
                            w[j] = sb[act] @ dF[:kb][act]
                    v_app = -lam_guard * 2.6466524123622457 * np.sign(w)  # u = -0.99 lam sign(w)
                    sig = 0.0
                    n_guard[0] += 1
                else:
                    sig = min(1.0, max(0.0, (s_release - sm) / (s_release - s_fade0)))
            held.v_app, held.sigma = v_app, sig
            # the held input follows the reference only if it moves (h(z_k) = 0: z stays at z_k,
            # and the generated input is the sampled one)
            if held.guard:
                held.slide = None
            held.follow = (hold_ref and not held.guard and held.slide is None
                              and bool(np.any(hfun(y[i_z]))))
            ev_L.append(math.nan if held.L is None or held.ball or held.pred is not None
                        else held.L)
            ev_pm.append(math.nan if pm is None else pm)
            ev_v.append(np.array(v_app, dtype=float))
            ev_sig.append(sig)
            ev_guard.append(bool(held.guard))
            ev_e.append(np.full(k, math.nan) if held.guard or not hold_ref or held.slide is not None
                        else held.e.copy())
            ev_rule.append(held.rule())

    s_back = (s_guard - 2.0) if guard_on else 3.0

    def certificate(X, th_u, th_c):
        """(relative Bellman RMS of the actor, of the critic's greedy policy, max_i (delta_i / r_i))
        at the extrapolation points around X: delta_i / r_i <= 1/2 is V' <= gamma V - r/2."""
        Xp = eng.points(X)  # the diagnostics' points (one cached evaluation serves both)
        om_a, r_a, _, _ = eng.evaluate(Xp, th_u)
        d_a = om_a @ th_c + r_a
        om_g, r_g, _, _ = eng.evaluate(Xp, th_c, th_c, policy="critic")
        d_g = om_g @ th_c + r_g
        ra, rg = float(np.sqrt(np.mean(r_a * r_a))), float(np.sqrt(np.mean(r_g * r_g)))
        if not (ra > 0 and rg > 0):
            return math.inf, math.inf, math.inf
        rel_a = float(np.sqrt(np.mean(d_a * d_a))) / ra
        rel_g = float(np.sqrt(np.mean(d_g * d_g))) / rg
        dec = float(np.max(d_a / np.maximum(r_a, 1e-12 * ra)))
        return rel_a, rel_g, dec

    def cheaper(t, X, th_u, keep):
        """The performance check of the switch (safe policy improvement): the discounted cost of
        the learned actor's and of the backup's closed loop over ``certify_horizon`` seconds from
        X and its extrapolation points, integrated on the model; the learned actor passes where it
        is cheaper in total and at X (by ``perf_tol`` to switch on; within ``2 perf_tol`` to stay on).
        Evaluated at most once every ``perf_every`` seconds per mode (the verdict is kept between)."""
        c = perf_cache
        if c["t"] is not None and c["keep"] == keep and t - c["t"] < perf_every:
            return c["ok"], c["why"]
        Xp = np.concatenate([X[None, :], eng.points(X)])
        Ja, Jb = eng.rollout_cost(Xp, [th_u, th_b], perf_h)
        fin = np.isfinite(Jb)
        tol = perf_tol * (2.0 if keep else 1.0)
        if not fin[0] or not np.any(fin):
            ok, why = keep, "backup's cost not finite"
        else:
            sa, sb = float(np.sum(Ja[fin])), float(np.sum(Jb[fin]))
            # at the state itself within tol of the larger of its cost and the points' mean
            # (the state can sit where both costs vanish)
            slack = tol * max(float(Jb[0]), sb / int(np.sum(fin)))
            ok = bool(np.isfinite(sa) and sa <= (1.0 + (tol if keep else -tol)) * sb
                      and Ja[0] <= Jb[0] + slack)
            why = (f"model cost over {perf_h:g} s: learned/backup {sa / max(sb, 1e-300):.4g} (points), "
                   f"{Ja[0]:.4g} vs {Jb[0]:.4g} (state)")
        # a pass of the stricter switch-on test also passes the test to stay on
        perf_cache.update(t=float(t), keep=keep or ok, ok=ok, why=why)
        perf_n[0] += 1
        return ok, why

    def simplex_switch(t, y, X, th_u, th_c, force=False):
        """Decide at a sample whether the learned actor or the LQR backup is applied."""
        if not (np.all(np.isfinite(th_u)) and np.all(np.isfinite(th_c))):
            ok_on = ok_keep = False
            why = "non-finite weights"
        else:
            rel_a, rel_g, dec = certificate(X, th_u, th_c)
            margin_ok = ident or sbar_max(y) < s_back
            ok_on = margin_ok and rel_a <= cert_tol and rel_g <= cert_tol and dec <= 0.5
            ok_keep = margin_ok and rel_a <= 2 * cert_tol and rel_g <= 2 * cert_tol and dec <= 1.0
            why = (f"relative Bellman RMS {rel_a:.3g} (actor), {rel_g:.3g} (greedy), "
                   f"max delta/r {dec:.3g}" + ("" if margin_ok else f", |s| >= {s_back:g}"))
            # the certificate says the learned actor is stabilising; the performance check
            # that it is cheaper than the backup (only where a switch is considered)
            if perf_h > 0 and (ok_on if held.mode == "backup" else ok_keep):
                if force:
                    perf_cache["t"] = None
                ok_p, why_p = cheaper(t, X, th_u, held.mode == "learned")
                why += "; " + why_p
                if held.mode == "backup":
                    ok_on = ok_p
                else:
                    ok_keep = ok_p
        if held.mode == "backup" and ok_on:
            held.mode = "learned"
            simplex_log.append((float(t), "learned", why))
        elif held.mode == "learned" and not ok_keep:
            held.mode = "backup"
            simplex_log.append((float(t), "backup", why))

    def diverged(msg, t, y):
        x_last = T.to_x(y[i_s]) if np.all(np.isfinite(y[i_s])) else None
        err = ControllerDivergedError(
            f"controller diverged at t = {t:.6g}: {msg}; last finite state x = "
            f"{None if x_last is None else np.round(x_last, 6).tolist()}, critic weights = "
            f"{np.round(y[i_th], 6).tolist()}, actor weights = {np.round(held.th_u, 6).tolist()}",
            time=t, state=x_last, weights={"critic": y[i_th].copy(), "actor": held.th_u.copy()})
        err.partial = _partial_record(rec_t, rec_y, rec_u, events, T, i_s, i_z, m)
        raise err

    # initial state
    y = np.concatenate((s0, z0, th_c0.astype(float), eng.initial_gain(), [0.0, 0.0]))
    t = t0
    atol = np.full(y.size, float(ctrl.atol))
    if ext:  # the gain's own scale: its error control must not throttle the step
        atol[i_G] = float(ctrl.rtol) * float(eng.spec.gain)
    stepper = DormandPrince(rhs, rtol=float(ctrl.rtol), atol=atol, max_step=float(ctrl.max_step))

    rec_t, rec_y, rec_u, rec_uh, rec_thu, rec_ec = [], [], [], [], [], []
    rec_diag = []
    events = [t0]
    event(t, y)
    fcur = rhs(t, y)

    def record(t, y):
        rec_t.append(t)
        rec_y.append(y.copy())
        rec_u.append(np.array(aux.u, dtype=float))
        rec_uh.append(np.array(aux.u_hat, dtype=float))
        rec_thu.append(held.th_u.copy())
        rec_ec.append(aux.ec)
        if np.all(np.isfinite(y)):
            Xr, _ = X_at(y)
            rec_diag.append(eng.diagnose(Xr, y[i_th], y[i_G] if ext else None, held.th_u))
        else:  # pragma: no cover - diverged runs raise before recording
            rec_diag.append((math.nan, math.nan, math.nan))

    record(t, y)
    if not np.all(np.isfinite(fcur)):
        diverged("the vector field is not finite at the initial state", t, y)
    h = stepper.initial_step(t, y, fcur)
    if not (np.isfinite(h) and h > 0):
        diverged("no valid initial step (the vector field is not finite near the initial state)", t, y)
    n_steps = 0
    n_dwell = 0
    stop = "duration"
    violation = None
    P_safe = S.problem.safe_set

    def face_reached(t, y, how):
        sb = y[i_s][:kb]
        sb = np.where(np.isfinite(sb), sb, np.sign(sb) * np.inf)
        i = int(np.argmax(np.abs(sb)))
        side = "upper" if sb[i] > 0 else "lower"
        name = P_safe.names[i] if P_safe is not None and i < len(P_safe.names) else f"row {i + 1}"
        x_last = T.to_x(np.clip(y[i_s], -s_max, s_max))
        info = {"time": float(t), "row": i, "name": str(name), "side": side,
                "state": [float(v) for v in x_last]}
        notes.append(f"safety violation at t = {t:.6g}: the state reached the {side} face of "
                     f"row {i + 1} ({name}) of the safe set ({how}); x = "
                     f"{np.round(x_last, 6).tolist()}")
        return info
    period = float(ctrl.period)
    dwell = float(ctrl.min_dwell)
    next_sample = t0 + period
    breaks = [b for b in ([explore_off] if explore_off is not None else []) if t0 < b < t_end]
    th_big = 1e12
    tol_t = 1e-12 * max(1.0, abs(t_end))
    if monitor is not None and monitor(t, T.to_x(y[i_s]), True):  # t0 is the first sample
        stop = "monitor"
        t_end = t  # skip the loop
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        while t < t_end - tol_t:
            t_lim = t_end
            for b in breaks:
                if b > t + tol_t:
                    t_lim = min(t_lim, b)
                    break
            if sampling == "periodic":
                t_lim = min(t_lim, next_sample)
            h = min(h, t_lim - t)
            ok, tn, yn, fn, h_next = stepper.step(t, y, fcur, h)
            if not ok:
                if not h_next >= 1e-12 * max(1.0, abs(t)):  # also catches NaN
                    if not ident and sbar_max(y) >= 10.0:
                        # finite-time blow-up of s: the plant is driven into a face
                        stop = "safety"
                        violation = face_reached(t, y, "growing faster than the solver can follow")
                        break
                    diverged("step size underflow (the solution is not finite or blows up)", t, y)
                h = h_next
                continue
            if not np.all(np.isfinite(yn)):
                diverged("non-finite state or weights", t, y)
            if np.max(np.abs(yn[i_th])) > th_big:
                diverged(f"critic weights exceed {th_big:g}", t, y)
            is_event = False
            hit_wall = False
            if not ident and wall(yn) >= 0.0:
                w0 = wall(y)
                tw = _root(lambda tt: wall(stepper.dense(tt)), t, tn, w0, wall(yn), 1e-12) if w0 < 0 else t
                tn, yn = tw, stepper.dense(tw) if tw > t else y
                hit_wall = True
            elif sampling == "event":
                g_end = trig(tn, yn)
                if g_end > 0.0:
                    t_min = events[-1] + dwell
                    if t_min < tn:
                        a = max(t, t_min)
                        ya = stepper.dense(a) if a > t else y
                        ga = trig(a, ya)
                        if ga >= 0.0:
                            te = a
                            if a > t + tol_t:
                                n_dwell += 1
                        else:
                            te = _root(lambda tt: trig(tt, stepper.dense(tt)), a, tn, ga, g_end,
                                       1e-8 * max(1.0, abs(tn)))
                        if te < tn:
                            tn, yn = te, stepper.dense(te)
                        is_event = True
            elif sampling == "periodic":
                if tn >= next_sample - tol_t:
                    tn = next_sample
                    is_event = True
                    next_sample = tn + period
            else:  # continuous
                is_event = True
            projected = False
            if ext:
                gp = eng.project(yn[i_G])
                if gp is not None:
                    yn = yn.copy()
                    yn[i_G] = gp
                    projected = True
            if not ident and k > n:
                sp = T.project(yn[i_s])
                if not np.all(np.isfinite(sp)):
                    hit_wall = True
                else:
                    yn = yn.copy()
                    yn[i_s] = sp
                    projected = True
            truncated = tn != t + h
            t_prev = t
            t, y = tn, yn
            n_steps += 1
            if hit_wall:
                fcur = rhs(t, y)
                record(t, y)
                stop = "safety"
                violation = face_reached(t, y, f"|s| reached s_max = {s_max:g}")
                break
            if is_event:
                if not continuous:
                    events.append(t)
                event(t, y)
                fcur = rhs(t, y)
            elif truncated or projected:
                fcur = rhs(t, y)
            else:
                fcur = fn
            if ext and eng.maybe_switch(t, y[i_th], fcur[i_th]):  # value iteration -> least squares
                notes.append(f"critic: value-iteration phase ended at t = {t:.4g}; least-squares "
                             "extrapolation law from there")
                fcur = rhs(t, y)
            record(t, y)
            h = h_next
            # continuous sampling: every accepted step is a sample (an "event"); the monitor
            # gets the step's dense output to check the predicates on all of [t_prev, t]
            if monitor is not None and monitor(t, T.to_x(y[i_s]), bool(is_event or continuous),
                                               dense=_dense_x(stepper, T, i_s, t_prev, t)):
                stop = "monitor"
                break
    if continuous:
        events = list(rec_t[:-1]) if len(rec_t) > 1 else [t0]
    if ext:
        notes.append("critic: least-squares evaluation of the actor's policy from the start (policy "
                     "iteration from the admissible LQR warm start)" if eng.kappa == 0.0 else
                     f"critic: value iteration (rate {eng.kappa:g}) from t = {t0:.4g}"
                     + ("" if eng.margin is None or not eng.n_vi else
                        f"; residual safeguard blended in at {eng.n_residual} of {eng.n_vi} evaluations"))
    if eng.n_projected:
        notes.append(f"the least-squares gain was projected back into [gain_min, gain_max] at "
                     f"{eng.n_projected} steps")
    if n_dwell:
        notes.append(f"{n_dwell} events were delayed to the minimum dwell time min_dwell = {dwell:g} s "
                     "(the triggering rule asked for faster sampling)")
    deployed = "learned"
    if simplex:
        # the policy deployed after the run: a fresh decision at the final state.  The learned
        # actor is deployed where it is measurably cheaper than the backup (the performance
        # check, switch-on margin) and decreases V at every point (V' <= gamma V); the Bellman
        # RMS tolerance, which gates the switch during the run, is not required here: the
        # cost comparison is the direct test of what the deployment is for
        th_uf, th_cf = held.th_u, y[i_th]
        ok = stop != "safety" and bool(np.all(np.isfinite(y)) and np.all(np.isfinite(th_uf)))
        why = "the run ended in a safety stop or with non-finite values"
        if ok:
            Xf = X_at(y)[0]
            dec = certificate(Xf, th_uf, th_cf)[2]
            ok = (ident or sbar_max(y) < s_back) and dec <= 1.0
            why = f"max delta/r {dec:.3g}"
            if ok and perf_h > 0:
                perf_cache["t"] = None
                ok, why_p = cheaper(t, Xf, th_uf, False)
                why += "; " + why_p
        deployed = "learned" if ok else "backup"
        notes.append(f"simplex: deployed after the run: the {'learned actor' if ok else 'LQR backup'} "
                     f"({why})")
    if n_relaxed[0]:
        what = "tolerance" if pred_tol is not None else "region"
        notes.append(f"model-based hold: from t = {t_relaxed[0]:.4g} the policy's own closed loop (the "
                     f"model's prediction) leaves the goal's {what}; {n_relaxed[0]} sample(s) certified "
                     "on the safe set alone, whose margin bounds the tube (no sampled hold of the same "
                     "policy keeps the goal either)")
    if perf_n[0]:
        notes.append(f"simplex: {perf_n[0]} performance checks (learned vs backup, model cost over "
                     f"{perf_h:g} s)")
    ev_arr = np.asarray(events, dtype=float)
    bk = np.asarray(ev_backup[:ev_arr.size], dtype=bool) if simplex else np.zeros(ev_arr.size, bool)
    t_last = float(rec_t[-1])
    backup_time = float(np.sum(np.diff(np.append(ev_arr[:bk.size], t_last))[bk])) if bk.size else 0.0
    if simplex:
        on = [t_ for t_, mode, _ in simplex_log if mode == "learned"]
        notes.append(f"simplex: LQR backup applied for {backup_time:.4g} s of {t_last - t0:.4g} s; "
                     + (f"learned actor certified at t = {on[0]:.4g}" if on else
                        "the learned actor was never certified")
                     + (f", {len(simplex_log)} switches" if len(simplex_log) > 1 else ""))
    if n_guard[0]:
        notes.append(f"safeguard: {n_guard[0]} samples near a face (|s_i| >= {s_guard:g}) held the "
                     "push-back input instead of the actor's")

    Y = np.asarray(rec_y)
    ts = np.asarray(rec_t)
    xs = T.to_x(Y[:, i_s])
    zs_ = Y[:, i_z]
    U = np.asarray(rec_u).reshape(-1, m)
    Uh = np.asarray(rec_uh).reshape(-1, m)
    ev = np.asarray(events, dtype=float)
    iet = np.diff(ev)
    P = S.problem.safe_set
    th_c = Y[-1, i_th].copy()
    th_u = held.th_u.copy()
    diag = np.asarray(rec_diag, dtype=float).reshape(-1, 3)
    converged, rule = convergence(ts, Y[:, i_th], diag[:, 1], learning=learning and alpha > 0.0)
    return LearningResult(
        t=ts, x=xs, z=zs_, u=U, u_hat=Uh, tracking_error=np.linalg.norm(xs - zs_, axis=1),
        event_times=ev, n_steps=n_steps, n_events=int(ev.size),
        min_inter_event_time=float(iet.min()) if iet.size else math.nan,
        mean_inter_event_time=float(iet.mean()) if iet.size else math.nan,
        critic_history=Y[:, i_th].copy(), actor_history=np.asarray(rec_thu),
        critic_error=np.asarray(rec_ec, dtype=float),
        min_safety_margin=float(np.min(P.margin(xs))) if P is not None else math.inf,
        max_abs_u=float(np.abs(U).max()) if U.size else 0.0, cost=float(Y[-1, i_J]),
        stop_reason=stop, t_final=float(ts[-1]), x_final=xs[-1].copy(), critic_weights=th_c,
        actor_weights=th_u, basis_labels=tuple(basis.labels),
        controller=getattr(type(ctrl), "registered_name", type(ctrl).__name__), notes=tuple(notes),
        lipschitz=np.asarray(ev_L[:ev.size], dtype=float) if not continuous else np.full(ev.size, math.nan),
        held_input=(np.asarray(ev_v[:ev.size], dtype=float).reshape(-1, m) if not continuous
                    else np.zeros((0, m))),
        explore_scale=np.asarray(ev_sig[:ev.size], dtype=float) if not continuous else np.ones(ev.size),
        guard_active=np.asarray(ev_guard[:ev.size], dtype=bool) if not continuous else np.zeros(ev.size, bool),
        event_rule=tuple(ev_rule[:ev.size]) if sampling == "event" else (),
        hold="" if continuous else str(ctrl.hold),
        held_error=(np.asarray(ev_e[:ev.size], dtype=float).reshape(-1, k) if not continuous
                    else np.zeros((0, k))),
        predicted_margin=(np.asarray(ev_pm[:ev.size], dtype=float) if sampling == "event"
                          else np.zeros(0)),
        safety_violation=violation,
        critic_law=S.law if learning else "frozen", bellman_rms=diag[:, 0], bellman_rms_relative=diag[:, 1],
        rank_condition=diag[:, 2], converged=converged, convergence_rule=rule,
        extrapolation_points=eng.N, extrapolation_radius=eng.radius,
        tracking="feedforward" if S.feedforward else "paper",
        backup_active=bk, backup_time=backup_time,
        simplex_switches=tuple((float(a), str(b), str(c)) for a, b, c in simplex_log),
        deployed=deployed)
