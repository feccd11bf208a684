"""Critic update laws and learning diagnostics for :class:`~ltlplan.control.actor_critic.BarrierActorCritic`.

Two laws (``critic_law``), in the notation of docs/theory/learning.md ("Critic laws"):

* ``"gradient"`` -- the paper's normalised gradient on the Bellman residual along the
  trajectory, ``theta' = -alpha omega e_c / (omega^T omega + 1)^2``.  Needs persistence of
  excitation (the probing signal); its effective rate scales with ``|omega|^2``.
* ``"extrapolation"`` (default) -- model-based Bellman-error extrapolation with a
  recursive least-squares gain (Kamalapurkar, Walters & Dixon, Automatica 2016):

      delta(X)  = theta^T omega(X) + e_s^T Q e_s + R(u_hat(X))
      omega(X)  = dphi(X) (F_aug(X) + G_aug(X) u_hat(X)) - gamma phi(X)
      rho       = 1 + nu omega^T Gamma omega
      theta'    = -eta Gamma ( omega delta / rho + (1/N) sum_i omega_i delta_i / rho_i )
      Gamma'    = beta(Gamma) Gamma - eta Gamma ( omega omega^T / rho^2
                                                 + (1/N) sum_i omega_i omega_i^T / rho_i^2 ) Gamma

  with ``eta = critic_rate``, ``u_hat(X)`` the actor's policy at ``X`` (its weights held
  between events), and ``omega_i, delta_i, rho_i`` at ``N`` extrapolation points
  ``X_i(t) = X(t) + r d_i`` (see :class:`Extrapolation`).  ``Gamma`` is part of the ODE state
  (``p x p``, integrated by the same Dormand-Prince step with its own absolute tolerance
  ``rtol * gain``, so the error control stays meaningful on the critic weights), and is
  kept between two positive bounds: the forgetting factor fades out as the gain grows,
  ``beta(Gamma) = forgetting * max(0, 1 - ||Gamma||_2 / gain_max)`` (so
  ``||Gamma|| <= gain_max``), and an accepted step whose ``Gamma`` has an eigenvalue
  below ``gain_min`` is projected back (counted in the notes).  Persistence of excitation
  is replaced by the rank condition ``lambda_min((1/N) sum_i omega_i omega_i^T / rho_i) > 0``,
  recorded over time (``LearningResult.rank_condition``).

Which rates are integrated (:class:`CriticEngine`): from an admissible start (``init: lqr``,
``vi_rate: "auto"``) the least-squares law above evaluates the actor's policy from the start
(policy iteration; each evaluation is a least-squares problem, so it stays bounded); from random
or zero weights a value-iteration flow (:meth:`CriticEngine.rates_vi`) comes first, because
policy evaluation of a policy that does not stabilise the plant converges to the
anti-stabilising root of the HJB equation.

With ``"extrapolation"`` the actor's jump at an event also fits the critic's policy at the
extrapolation points (a normalised least-squares step, our extension; see
:func:`actor_step`), so that the actor keeps learning after the state has settled.

Examples
--------
>>> import numpy as np
>>> from ltlplan.control import TrackingProblem
>>> from ltlplan.control.actor_critic import BarrierActorCritic
>>> from ltlplan.systems import Reference, get_model
>>> prob = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]))
>>> ctrl = BarrierActorCritic(Q=1.0, input_bound=None, discount=0.0, basis="quadratic-error",
...                           init="zero", exploration=None, critic_law="extrapolation")
>>> res = ctrl.learn(prob, np.array([0.5, -0.5]), 20.0)
>>> bool(np.allclose(res.critic_weights, [0.5, 0.0, 1.0], atol=1e-6)), res.converged
(True, True)
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, replace
from typing import Any, Mapping

import numpy as np

from ..errors import ControllerError
from .basis import Basis, QuadraticBasis

__all__ = ["Extrapolation", "CRITIC_LAWS", "extrapolation_offsets", "convergence", "gradient_rate"]

CRITIC_LAWS = ("extrapolation", "gradient")

_KEYS = ("points", "radius", "gain", "gain_min", "gain_max", "forgetting", "nu", "vi_rate", "vi_settle",
         "vi_time", "vi_margin")


def _is_real(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


@dataclass(frozen=True)
class Extrapolation:
    """Settings of the Bellman-error extrapolation and of the least-squares gain.

    Parameters
    ----------
    points : int or "auto"
        ``N``; ``"auto"``: ``max(20, 2 p)`` for a critic of ``p`` weights.
    radius : float or "auto"
        ``r``, in barrier coordinates (the state's own units without a safe set).  The
        offsets ``d_i`` are drawn once per run (from the controller's ``seed``) uniformly in
        the unit ball of ``R^{2k}`` and the points move with the state,
        ``X_i(t) = X(t) + r d_i`` (both the error and the reference part are perturbed, so the
        points cover the neighbourhood of the augmented state that the value function is
        needed on; for ``k > n`` each point is projected onto the consistent manifold, and
        every ``|s|`` is clipped to ``s_max / 2``, so every point is inside the safe set).
        ``"auto"``: ``r = max(||e_s(t0)||, 0.05)``, the size of the stage's transient.
    gain : float
        ``Gamma(t0) = gain I`` (a large initial gain: the first second of data already pins
        the weights down, as in recursive least squares).
    gain_min, gain_max : float
        The bounds of ``Gamma`` (``0 < gain_min < gain <= gain_max``).
    forgetting : float
        ``beta_0 >= 0`` of ``beta(Gamma)``; keeps the gain from vanishing so that the critic
        keeps tracking a changing actor.
    nu : float
        Normalisation ``nu > 0`` of ``rho``.
    vi_rate : float or "auto"
        ``kappa >= 0``: speed (pseudo-time per second) of the value-iteration phase
        (0: no value iteration, the least-squares law from the start).  ``"auto"`` (default):
        0 from an admissible (stabilising) start, ``init: lqr`` with a stabilising Riccati
        solution, where evaluating the actor's policy is policy iteration (Kleinman 1968;
        Abu-Khalaf & Lewis 2005 for this saturated cost); 1 from ``init`` random or zero, whose
        policy is not known to stabilise the plant (policy evaluation would converge to the
        anti-stabilising root there).
    vi_settle : float
        The phase ends once ``||theta'|| <= vi_settle * kappa * ||theta||``, or at the latest
        ``vi_time`` seconds after the start.
    vi_margin : float in [0, 1) or None
        ``mu`` of the residual safeguard of the value-iteration step (Baird's residual
        algorithm, ICML 1995): where the value-iteration direction would not decrease the
        Bellman error of the greedy policy over the points, it is blended with the
        Gauss-Newton residual-gradient direction, just enough that the error falls at least at
        ``mu`` times the residual-gradient's rate.  ``None``: the plain value-iteration flow
        (which can diverge once the greedy input saturates; see
        :meth:`CriticEngine.rates_vi`).

    Examples
    --------
    >>> Extrapolation.from_spec({"points": 30}).points
    30
    >>> Extrapolation.from_spec({"radius": -1}).check()
    Traceback (most recent call last):
    ...
    ltlplan.errors.ControllerError: extrapolation.radius must be a finite number > 0 or 'auto', got -1
    """

    points: int | str = "auto"
    radius: float | str = "auto"
    gain: float = 1000.0
    gain_min: float = 1e-6
    gain_max: float = 1e4
    forgetting: float = 1.0
    nu: float = 1.0
    vi_rate: float | str = "auto"
    vi_settle: float = 0.0
    vi_time: float = math.inf
    vi_margin: float | None = None

    @classmethod
    def from_spec(cls, spec: Any) -> "Extrapolation":
        """``None`` -> defaults; a dict (keys as the fields) or an ``Extrapolation`` -> one."""
        if spec is None:
            return cls()
        if isinstance(spec, Extrapolation):
            return spec
        if isinstance(spec, Mapping):
            unknown = set(spec) - set(_KEYS)
            if unknown:
                raise ControllerError(f"extrapolation: unknown keys {sorted(unknown)}; valid: {', '.join(_KEYS)}")
            return replace(cls(), **dict(spec))
        raise ControllerError(f"extrapolation must be None, a dict or an Extrapolation, got {spec!r}")

    def check(self) -> None:
        """Validate; raise ControllerError naming the field."""
        N = self.points
        if not (N == "auto" if isinstance(N, str) else
                (isinstance(N, numbers.Integral) and not isinstance(N, bool) and 1 <= N <= 100000)):
            raise ControllerError(f"extrapolation.points must be an integer in [1, 100000] or 'auto', got {N!r}")
        r = self.radius
        if not (r == "auto" if isinstance(r, str) else (_is_real(r) and r > 0 and math.isfinite(r))):
            raise ControllerError(f"extrapolation.radius must be a finite number > 0 or 'auto', got {r!r}")
        for name in ("gain", "gain_min", "gain_max", "nu"):
            v = getattr(self, name)
            if not (_is_real(v) and v > 0 and math.isfinite(v)):
                raise ControllerError(f"extrapolation.{name} must be a finite number > 0, got {v!r}")
        if not self.gain_min < self.gain <= self.gain_max:
            raise ControllerError(f"extrapolation: need gain_min < gain <= gain_max, got "
                                  f"{self.gain_min!r}, {self.gain!r}, {self.gain_max!r}")
        for name in ("forgetting", "vi_rate", "vi_settle", "vi_time"):
            b = getattr(self, name)
            if name == "vi_rate" and b == "auto":
                continue
            if not (_is_real(b) and b >= 0 and (math.isfinite(b) or name == "vi_time")):
                raise ControllerError(f"extrapolation.{name} must be a finite number >= 0"
                                      + (" or 'auto'" if name == "vi_rate" else "") + f", got {b!r}")
        mu = self.vi_margin
        if mu is not None and not (_is_real(mu) and 0.0 <= mu < 1.0):
            raise ControllerError(f"extrapolation.vi_margin must be a number in [0, 1) or null, got {mu!r}")

    def vi_rate_for(self, admissible: bool) -> float:
        """``kappa``: ``vi_rate``, or for ``"auto"`` 0 from an admissible start and 1 otherwise."""
        if self.vi_rate == "auto":
            return 0.0 if admissible else 1.0
        return float(self.vi_rate)

    def n_points(self, p: int) -> int:
        """``N`` for a critic of ``p`` weights."""
        return max(20, 2 * p) if self.points == "auto" else int(self.points)

    def radius_for(self, e0: np.ndarray) -> float:
        """``r`` for the initial error ``e_s(t0)``."""
        if self.radius == "auto":
            return max(float(np.linalg.norm(e0)), 0.05)
        return float(self.radius)


def gradient_rate(alpha: float, ec: float, om: np.ndarray) -> np.ndarray:
    """The paper's critic law (``critic_law="gradient"``): the normalised gradient step on the
    Bellman residual ``e_c = theta^T omega + r``, ``theta' = -alpha e_c omega / (1 + omega^T omega)^2``.

    >>> gradient_rate(2.0, 0.5, np.array([1.0, 1.0])).tolist()    # -2 * 0.5 / 9 per component
    [-0.1111111111111111, -0.1111111111111111]
    """
    nrm = float(om @ om) + 1.0
    return (-alpha * ec / (nrm * nrm)) * om


def extrapolation_offsets(N: int, dim: int, seed: int) -> np.ndarray:
    """``N`` offsets uniform in the unit ball of ``R^dim`` (``(N, dim)``), reproducible.

    Examples
    --------
    >>> d = extrapolation_offsets(500, 4, 0)
    >>> d.shape, bool(np.all(np.linalg.norm(d, axis=1) <= 1.0))
    ((500, 4), True)
    """
    rng = np.random.default_rng([int(seed), 9])
    v = rng.normal(size=(N, dim))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return v * rng.uniform(0.0, 1.0, size=(N, 1)) ** (1.0 / dim)


# ---------------------------------------------------------------------- batched basis maps
def batch_phi_omega(basis: Basis, X: np.ndarray, Xd: np.ndarray, gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """``(phi(X_i), omega_i)`` for a batch ``X, Xd`` of shape ``(N, d)``."""
    if isinstance(basis, QuadraticBasis):
        XI, XJ = X[:, basis.I], X[:, basis.J]
        phi = XI * XJ
        return phi, XI * Xd[:, basis.J] + XJ * Xd[:, basis.I] - gamma * phi
    phi = np.stack([basis.phi(x) for x in X])
    om = np.stack([basis.jac(x) @ xd for x, xd in zip(X, Xd)]) - gamma * phi
    return phi, om


def batch_input_features(basis: Basis, X: np.ndarray, Ga: np.ndarray) -> np.ndarray:
    """``Ga_i^T dphi(X_i)^T`` for batches ``X (N, d)``, ``Ga (N, d, m)``: ``(N, m, p)``."""
    if isinstance(basis, QuadraticBasis):
        return np.transpose(Ga[:, basis.I, :] * X[:, basis.J, None] + Ga[:, basis.J, :] * X[:, basis.I, None],
                            (0, 2, 1))
    return np.stack([basis.input_features(x, g) for x, g in zip(X, Ga)])


# ---------------------------------------------------------------------- convergence
def convergence(t: np.ndarray, theta: np.ndarray, rel_bellman: np.ndarray, *, learning: bool
                ) -> tuple[bool, str]:
    """The ``converged`` flag and its rule.

    Rule: over the final window ``[t_end - w, t_end]`` with ``w = max(5 s, 10 %`` of the run),
    the critic weights move by at most 1 % of ``||theta(t_end)||`` (plus ``1e-9``), and the
    Bellman-error RMS over the extrapolation points at the end is at most 5 % of the RMS of the
    running cost there.  A run shorter than 10 s, or one without learning, is not converged.

    Examples
    --------
    >>> t = np.linspace(0, 20, 201)
    >>> convergence(t, np.ones((201, 2)), np.zeros(201), learning=True)[0]
    True
    """
    rule = ("critic weights within 1% of their final value over the last max(5 s, 10% of the run), "
            "and Bellman-error RMS over the extrapolation points <= 5% of the running cost's RMS there")
    if not learning or t.size < 2 or t[-1] - t[0] < 10.0:
        return False, rule + " (needs a learning run of at least 10 s)"
    w = max(5.0, 0.1 * (t[-1] - t[0]))
    sel = t >= t[-1] - w
    th_end = theta[-1]
    drift = float(np.max(np.linalg.norm(theta[sel] - th_end, axis=1)))
    ok_w = drift <= 0.01 * float(np.linalg.norm(th_end)) + 1e-9
    rb = float(rel_bellman[-1]) if rel_bellman.size else math.nan
    ok_b = bool(np.isfinite(rb) and rb <= 0.05)
    return bool(ok_w and ok_b), rule


# ---------------------------------------------------------------------- the engine
class CriticEngine:
    """The critic law's part of the simulation: rates, the actor's extrapolated step, diagnostics.

    Built by the learner's simulation loop from its set-up ``S`` (model, basis, costs) for one
    run; ``X0`` is the augmented state at ``t0`` (it fixes the ``"auto"`` radius).
    """

    def __init__(self, S: Any, X0: np.ndarray, *, learning: bool) -> None:
        self.S = S
        self.k, self.m, self.p = S.k, S.m, S.basis.size
        self.dim = 2 * self.k
        self.spec = S.ext
        self.law = S.law
        self.active = learning and self.law == "extrapolation"
        self.N = self.spec.n_points(self.p)
        self.radius = self.spec.radius_for(X0[:self.k])
        # spread the points over the coordinates the basis depends on (a basis in e_s only, e.g.
        # "quadratic-error", asserts that V does not depend on z_s: moving z_s would pose other
        # problems, not sample this one)
        used = np.asarray(S.basis.indices) if isinstance(S.basis, QuadraticBasis) else np.arange(self.dim)
        self.z_moves = bool(np.any(used >= self.k))
        self.offsets = np.zeros((self.N, self.dim))
        self.offsets[:, used] = self.radius * extrapolation_offsets(self.N, used.size, int(S.ctrl.seed))
        self.eta = float(S.ctrl.critic_rate)
        self.nu = float(self.spec.nu)
        self.beta0 = float(self.spec.forgetting)
        self.gmax = float(self.spec.gain_max)
        self.gmin = float(self.spec.gain_min)
        self.size = self.p * self.p if self.active else 0
        self.s_clip = 0.5 * float(S.ctrl.s_max)
        self.n_projected = 0
        self._ud_key: bytes | None = None
        self._cache_key: tuple | None = None
        self._cache_val: Any = None
        self._ud_val = np.zeros((1, self.m))
        self._cl_key: bytes | None = None
        self._cl_ud = np.zeros((1, self.m))
        self._eyeA = (not S.T.identity) and S.k == S.n and np.array_equal(S.T.A, np.eye(S.n))
        self.kappa = self.spec.vi_rate_for(bool(getattr(S, "admissible_start", False)))
        self.margin = None if self.spec.vi_margin is None else float(self.spec.vi_margin)
        self.n_residual = 0  # value-iteration evaluations blended with the residual gradient
        self.n_vi = 0
        self.settle = float(self.spec.vi_settle)
        self.phase = "vi" if self.active and self.kappa > 0 else "rls"
        self.t_switch = math.nan
        self.t_vi_end = math.inf  # set by the simulation: t0 + vi_time
        lam = S.lam
        self.lam = lam
        self.R_scale = 0.0 if lam is None else 2.0 * S.gamma1 * lam * lam
        Qm = S.Qm
        self.Q_diag = np.diag(Qm).copy() if np.count_nonzero(Qm - np.diag(np.diag(Qm))) == 0 else None

    # -------------------------------------------------------------- state
    def initial_gain(self) -> np.ndarray:
        return (float(self.spec.gain) * np.eye(self.p)).reshape(-1) if self.active else np.zeros(0)

    def project(self, gflat: np.ndarray) -> np.ndarray | None:
        """``Gamma`` symmetrised with eigenvalues clipped to ``[gain_min, gain_max]``, or None when
        already inside."""
        G = gflat.reshape(self.p, self.p)
        G = 0.5 * (G + G.T)
        w, V = np.linalg.eigh(G)
        if w[0] >= self.gmin and w[-1] <= self.gmax:
            return None
        self.n_projected += 1
        return ((V * np.clip(w, self.gmin, self.gmax)) @ V.T).reshape(-1)

    # -------------------------------------------------------------- points
    def points(self, X: np.ndarray) -> np.ndarray:
        """The extrapolation points around ``X``: ``(N, 2k)``, inside the safe set.

        With more rows than states (``k > n``) the points whose coordinates have no state in
        the set are dropped; where that drops all of them (``X`` at a face), ``X`` itself is the
        one point, so every consumer (critic law, actor step, diagnostics) has a point to use."""
        S, k = self.S, self.k
        P = X[None, :] + self.offsets
        if S.T.identity:
            return P
        s = np.clip(P[:, :k] + P[:, k:], -self.s_clip, self.s_clip)
        zs = np.clip(P[:, k:], -self.s_clip, self.s_clip)
        if S.k > S.n:
            s, zs = S.T.project(s), S.T.project(zs)
            bad = ~(np.all(np.isfinite(s), axis=1) & np.all(np.isfinite(zs), axis=1))
            if np.any(bad):
                s, zs = s[~bad], zs[~bad]
                if s.shape[0] == 0:
                    return X[None, :].copy()
        return np.concatenate([s - zs, zs], axis=1)

    def _model(self, s: np.ndarray, zs: np.ndarray):
        """``F(s) (N, k), G(s) (N, k, m), f_d(z_s) (N, k), z (N, n)`` with one coordinate map each
        (``b^{-1}`` with ``e^s`` directly: the points have ``|s| <= s_max / 2 <= 18``)."""
        S = self.S
        T = S.T
        f, g = S.dyn._f, S.dyn._g
        h = S.dyn._h
        if T.identity:
            return (np.asarray(f(s), dtype=float), np.asarray(g(s), dtype=float),
                    np.asarray(h(zs), dtype=float), zs)
        r = T.r
        if T.all_barrier:
            q, Ds = self._binv(s, T.c, T.C)
            qz, Dz = self._binv(zs, T.c, T.C)
        else:  # identity rows of free states (s_i = q_i, D = 1) after the barrier rows
            kb = T.k_barrier
            q, Ds, qz, Dz = s.copy(), np.ones_like(s), zs.copy(), np.ones_like(zs)
            q[:, :kb], Ds[:, :kb] = self._binv(s[:, :kb], T._cb, T._Cb)
            qz[:, :kb], Dz[:, :kb] = self._binv(zs[:, :kb], T._cb, T._Cb)
        if self._eyeA:
            x, z = q - r, qz - r
            fx, gx, hz = (np.asarray(f(x), dtype=float), np.asarray(g(x), dtype=float),
                          np.asarray(h(z), dtype=float))
            return Ds * fx, Ds[..., None] * gx, Dz * hz, z
        x, z = (q - r) @ T.pinv.T, (qz - r) @ T.pinv.T
        fx, gx, hz = (np.asarray(f(x), dtype=float), np.asarray(g(x), dtype=float),
                      np.asarray(h(z), dtype=float))
        A = T.A
        return Ds * (fx @ A.T), Ds[..., None] * np.einsum("ki,nim->nkm", A, gx), Dz * (hz @ A.T), z

    @staticmethod
    def _binv(s: np.ndarray, c: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``q = b^{-1}(s)`` and ``D = db/dq`` there, on barrier rows (``e^s`` directly)."""
        cC = c * C
        E = np.exp(s)
        den = C - c * E
        return cC * (1.0 - E) / den, den * den / (cC * (c - C) * E)

    def sat(self, v: np.ndarray, lamv: np.ndarray | None) -> np.ndarray:
        return v if lamv is None else lamv * np.tanh(v / lamv)

    def Rcost(self, v: np.ndarray, lamv: np.ndarray | None) -> np.ndarray:
        """``R`` per row of ``v (N, m)``."""
        g1 = self.S.gamma1
        if lamv is None:
            return g1 * np.einsum("ij,ij->i", v, v)
        a = v / lamv
        return 2.0 * g1 * np.sum(lamv * lamv * (a * np.tanh(a) - np.logaddexp(a, -a) + math.log(2.0)), axis=1)

    def evaluate(self, Xp: np.ndarray, th_u: np.ndarray, th_c: np.ndarray | None = None,
                 policy: str = "actor", with_phi: bool = False):
        """See :meth:`_evaluate` (floating-point warnings at points where the model is not
        defined are silenced: those points are skipped)."""
        # a one-entry cache: the Simplex certificate and the diagnostics of the same sample ask
        # for the same evaluation
        key = (Xp.tobytes(), th_u.tobytes(), None if th_c is None else th_c.tobytes(), policy, with_phi)
        if self._cache_key == key:
            return self._cache_val
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            out = self._evaluate(Xp, th_u, th_c, policy, with_phi)
        self._cache_key, self._cache_val = key, out
        return out

    def _evaluate(self, Xp: np.ndarray, th_u: np.ndarray, th_c: np.ndarray | None = None,
                  policy: str = "actor", with_phi: bool = False):
        """Model at the points: ``(omega (N, p), r (N,), Psi (N, m, q), target (N, m) or None)``.

        ``r = e^T Q e + R(v_hat)`` is the running cost of the actor's policy (``policy="critic"``:
        of the critic's greedy policy with ``th_c``), ``Psi`` the actor features, ``target`` the
        critic's unsaturated policy (with ``th_c``)."""
        S, k = self.S, self.k
        dyn = S.dyn
        s, zs = Xp[:, :k] + Xp[:, k:], Xp[:, k:]
        F, G, fd, z = self._model(s, zs)
        if S.feedforward:
            if self.z_moves:
                ud = dyn.u_d(z)
            else:  # every point has the reference's z: one u_d, cached while z stays (constant references)
                key = z[0].tobytes()
                if self._ud_key != key:
                    self._ud_key, self._ud_val = key, dyn.u_d(z[:1])
                ud = np.broadcast_to(self._ud_val, (z.shape[0], self.m))
            lamv = None if self.lam is None else np.maximum(self.lam - np.abs(ud), 1e-3 * self.lam)
        else:
            ud = None
            lamv = None if self.lam is None else np.full((Xp.shape[0], self.m), self.lam)
        Ga = np.concatenate([G, np.zeros_like(G)], axis=1)
        crit_feat = -batch_input_features(S.basis, Xp, Ga) / (2.0 * S.gamma1)  # (N, m, p)
        Psi = self._actor_psi(Xp, Ga, crit_feat)
        if policy == "critic":
            assert th_c is not None, "policy='critic' needs th_c"
            v = np.einsum("njp,p->nj", crit_feat, th_c)
        else:
            v = np.einsum("njq,q->nj", Psi, th_u)
        u = self.sat(v, lamv)
        if ud is not None:
            u = u + ud
        e = Xp[:, :k]
        Xd = np.concatenate([F + np.einsum("nij,nj->ni", G, u) - fd, fd], axis=1)
        phi, om = batch_phi_omega(S.basis, Xp, Xd, S.gamma)
        eQe = e * e @ self.Q_diag if self.Q_diag is not None else np.einsum("ni,ij,nj->n", e, S.Qm, e)
        r = eQe + self.Rcost(v, lamv)
        target = None if th_c is None else np.einsum("njp,p->nj", crit_feat, th_c)
        ok = np.isfinite(r) & np.all(np.isfinite(om), axis=1)
        if not np.all(ok):  # the model is not defined there: skip those points
            om, r, Psi, phi = om[ok], r[ok], Psi[ok], phi[ok]
            target = None if target is None else target[ok]
            if om.shape[0] == 0:
                om, r, phi = np.zeros((1, self.p)), np.zeros(1), np.zeros((1, self.p))
        if with_phi:
            return om, r, Psi, target, phi
        return om, r, Psi, target

    def _actor_psi(self, Xp: np.ndarray, Ga: np.ndarray, crit_feat: np.ndarray | None = None) -> np.ndarray:
        """The actor's features ``Psi (N, m, q)`` at the points (``v = Psi @ theta_u``);
        ``crit_feat``: the critic's input features there, when already computed."""
        S = self.S
        if S.actor_kind == "critic":
            return crit_feat if crit_feat is not None else \
                -batch_input_features(S.basis, Xp, Ga) / (2.0 * S.gamma1)
        if S.actor_kind == "linear":
            return np.einsum("jl,ni->njli", np.eye(self.m), Xp).reshape(Xp.shape[0], self.m, -1)
        return np.stack([S.actor_features(x, g) for x, g in zip(Xp, Ga)])

    # -------------------------------------------------------------- policy comparison
    def _closed_loop(self, Xp: np.ndarray, th_u: np.ndarray, reps: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """``(X' (N, 2k), r (N,))`` of the actor's policy with weights ``th_u (N, q)`` (one row per
        point) at the points ``Xp`` (every point kept: non-finite rows where the model is not
        defined).  ``reps``: ``Xp`` is ``reps`` blocks with the same ``z_s`` (one ``u_d`` per block
        row: the reference does not depend on the policy)."""
        S, k = self.S, self.k
        s, zs = Xp[:, :k] + Xp[:, k:], Xp[:, k:]
        F, G, fd, z = self._model(s, zs)
        ud = None
        if S.feedforward:
            nb = z.shape[0] // reps
            key = z[:nb].tobytes()   # a constant reference keeps z_s: one u_d per rollout
            if self._cl_key != key:
                self._cl_key, self._cl_ud = key, S.dyn.u_d(z[:nb])
            ud = np.tile(self._cl_ud, (reps, 1))
        if self.lam is None:
            lamv = None
        elif ud is not None:
            lamv = np.maximum(self.lam - np.abs(ud), 1e-3 * self.lam)
        else:
            lamv = np.full((Xp.shape[0], self.m), self.lam)
        Ga = np.concatenate([G, np.zeros_like(G)], axis=1)
        v = np.einsum("njq,nq->nj", self._actor_psi(Xp, Ga), th_u)
        u = self.sat(v, lamv)
        if ud is not None:
            u = u + ud
        e = Xp[:, :k]
        Xd = np.concatenate([F + np.einsum("nij,nj->ni", G, u) - fd, fd], axis=1)
        eQe = e * e @ self.Q_diag if self.Q_diag is not None else np.einsum("ni,ij,nj->n", e, S.Qm, e)
        return Xd, eQe + self.Rcost(v, lamv)

    def rollout_cost(self, X0: np.ndarray, weights: list, horizon: float,
                     steps: int = 24) -> np.ndarray:
        """Discounted cost ``int_0^H e^{-gamma t} (e^T Q e + R(u)) dt`` of the closed loop of the
        actor's policy with each of ``weights`` from each row of ``X0 (N, 2k)``: ``(len(weights),
        N)`` (the model, classical RK4 with ``steps`` steps, one batch over policies and rows;
        ``inf`` where the model or the step is not finite or ``|s|`` passes ``2 s_max``).  The
        performance check of the Simplex switch."""
        X0 = np.asarray(X0, dtype=float)
        N, P = X0.shape[0], len(weights)
        TH = np.repeat(np.stack([np.asarray(w, dtype=float) for w in weights]), N, axis=0)
        J = self._rollout(np.tile(X0, (P, 1)), TH, horizon, steps, P)
        return J.reshape(P, N)

    def _rollout(self, X0: np.ndarray, th_u: np.ndarray, horizon: float, steps: int,
                 reps: int) -> np.ndarray:
        h = float(horizon) / steps
        g, k = float(self.S.gamma), self.k
        X = np.array(X0, dtype=float)
        J = np.zeros(X.shape[0])
        bad = np.zeros(X.shape[0], dtype=bool)
        # the s-coordinates of the model are bounded where x is inside: |s| past s_max is a face
        lim = 2.0 * float(self.S.ctrl.s_max)
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            for i in range(steps):
                t = i * h
                k1, c1 = self._closed_loop(X, th_u, reps)
                k2, c2 = self._closed_loop(X + 0.5 * h * k1, th_u, reps)
                k3, c3 = self._closed_loop(X + 0.5 * h * k2, th_u, reps)
                k4, c4 = self._closed_loop(X + h * k3, th_u, reps)
                X = X + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
                J = J + (h / 6.0) * (math.exp(-g * t) * c1 + 4.0 * math.exp(-g * (t + 0.5 * h)) * 0.5 * (c2 + c3)
                                     + math.exp(-g * (t + h)) * c4)
                bad |= ~(np.all(np.isfinite(X), axis=1) & np.isfinite(J))
                if not self.S.T.identity:
                    bad |= np.any(np.abs(X[:, :k] + X[:, k:]) > lim, axis=1)
                # park the lost rows at zero error (z_s is the reference's, the same in every
                # block of ``reps``: u_d stays that of the block's first rows)
                X[bad, :k] = 0.0
                X[~np.isfinite(X)] = 0.0
        J[bad] = math.inf
        return J

    # -------------------------------------------------------------- the critic law
    def rates(self, X: np.ndarray, om: np.ndarray, ec: float, th: np.ndarray, gflat: np.ndarray,
              th_u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(theta', vec Gamma')`` of the extrapolation law at the trajectory point ``X``."""
        G = gflat.reshape(self.p, self.p)
        G = 0.5 * (G + G.T)
        omp, r, _, _ = self.evaluate(self.points(X), th_u)
        dp = omp @ th + r
        Gom = omp @ G
        rho_p = 1.0 + self.nu * np.einsum("ni,ni->n", Gom, omp)
        Gw = G @ om
        rho = 1.0 + self.nu * float(om @ Gw)
        N = omp.shape[0]
        grad = om * (ec / rho) + (omp * (dp / rho_p)[:, None]).sum(axis=0) / N
        dth = -self.eta * (G @ grad)
        W = omp / rho_p[:, None]
        M2 = np.outer(om, om) / (rho * rho) + (W.T @ W) / N
        beta = self.beta0 * max(0.0, 1.0 - float(np.trace(G)) / self.gmax)
        dG = beta * G - self.eta * (G @ M2 @ G)
        return dth, dG.reshape(-1)

    def rates_vi(self, X: np.ndarray, th: np.ndarray) -> np.ndarray:
        """``theta'`` of the value-iteration phase over ``X`` and the points, ``delta_i`` with
        the critic's own greedy policy.

        The value-iteration direction ``d_VI = (Phi^T W Phi + eps I)^{-1} Phi^T W delta`` is the
        continuous-time Riccati / HJB flow ``dV/dtau = min_u H`` projected on the basis.  The
        projection does not keep the exact flow's contraction: measured on the paper plant
        holding ``(-1.5, -1.5)`` with the cost on ``u`` (``lambda = 3``), ``V_hat`` turns
        negative at some points, the greedy input saturates there (``d u / d theta = 0``, so
        the flow's Jacobian is the projected generator of a fixed input, eigenvalues up to
        +1.7), and the weights grow past 1e12 from every start.  So (``vi_margin = mu``, Baird,
        "Residual algorithms", ICML 1995) with ``E = (1/N) sum_i w_i delta_i^2``, whose
        gradient is ``2 Omega^T W delta / N`` (envelope theorem: the greedy input minimises
        the Hamiltonian), and the Gauss-Newton residual-gradient direction
        ``d_RG = -(Omega^T W Omega + eps I)^{-1} Omega^T W delta``: where
        ``a = grad E . d_VI > mu b`` (``b = grad E . d_RG < 0``), the step is
        ``(1 - phi) d_VI + phi d_RG`` with ``phi = (a - mu b) / (a - b)``, the least blend
        with ``dE/dtau <= mu b < 0``.  Where value iteration decreases ``E`` (the LQ / Riccati
        case near its solution) nothing changes; ``phi`` is continuous in ``theta``."""
        self.n_vi += 1
        Xp = np.concatenate([X[None], self.points(X)], axis=0)
        omp, r, _, _, phi = self.evaluate(Xp, th, th, policy="critic", with_phi=True)
        dp = omp @ th + r
        w = 1.0 / (1.0 + self.nu * np.einsum("ni,ni->n", omp, omp))  # normalised like rho_i
        N = phi.shape[0]
        pw = phi * w[:, None]
        M = pw.T @ phi / N
        eps = 1e-9 * float(np.trace(M)) / self.p + 1e-300
        d = np.linalg.solve(M + eps * np.eye(self.p), pw.T @ dp / N)
        if self.margin is not None:
            ow = omp * w[:, None]
            gE = ow.T @ dp / N                    # half the gradient of E
            MO = ow.T @ omp / N
            d_rg = -np.linalg.solve(MO + (1e-9 * float(np.trace(MO)) / self.p + 1e-300) * np.eye(self.p), gE)
            a, b = float(gE @ d), float(gE @ d_rg)
            if b < 0.0 and a > self.margin * b:
                blend = (a - self.margin * b) / (a - b)
                d = (1.0 - blend) * d + blend * d_rg
                self.n_residual += 1
        # relative-rate normalisation: ||theta'|| <= kappa (1 + ||theta||); the flow's direction
        # (and its fixed points) unchanged, its speed bounded where the model is steep
        return self.kappa * d / (1.0 + float(np.linalg.norm(d)) / (1.0 + float(np.linalg.norm(th))))

    def maybe_switch(self, t: float, th: np.ndarray, dth: np.ndarray) -> bool:
        """End the value-iteration phase once it has settled:
        ``||theta'|| <= settle * kappa * ||theta||`` (True when the phase changes)."""
        if self.phase != "vi":
            return False
        if t >= self.t_vi_end or \
                float(np.linalg.norm(dth)) <= self.settle * self.kappa * float(np.linalg.norm(th)):
            self.phase = "rls"
            self.t_switch = t
            return True
        return False

    # -------------------------------------------------------------- the actor
    def actor_step(self, X: np.ndarray, th_u: np.ndarray, th_c: np.ndarray, alpha_u: float,
                   Psi0: np.ndarray, target0: np.ndarray) -> np.ndarray:
        """Normalised least-squares step of the actor towards the critic's policy at ``X`` and
        the extrapolation points around it:
        ``theta_u+ = theta_u - alpha_u (M + eps I)^{-1} (1/(N+1)) sum_i Psi_i^T (Psi_i theta_u - v_c,i)``,
        ``M = (1/(N+1)) sum_i Psi_i^T Psi_i``, ``eps = 1e-8 tr M / q`` (stable for ``alpha_u`` in
        (0, 2); directions no point excites are left alone)."""
        _, _, Psi, target = self.evaluate(self.points(X), th_u, th_c)
        Psi = np.concatenate([Psi0[None], Psi], axis=0)
        target = np.concatenate([target0[None], target], axis=0)
        err = np.einsum("njq,q->nj", Psi, th_u) - target
        n = Psi.shape[0]
        M = np.einsum("njq,njr->qr", Psi, Psi) / n
        g = np.einsum("njq,nj->q", Psi, err) / n
        q = M.shape[0]
        eps = 1e-8 * float(np.trace(M)) / q + 1e-300
        try:
            step = np.linalg.solve(M + eps * np.eye(q), g)
        except np.linalg.LinAlgError:  # pragma: no cover - M + eps I is positive definite
            step = np.linalg.lstsq(M, g, rcond=None)[0]
        return th_u - alpha_u * step

    # -------------------------------------------------------------- diagnostics
    def diagnose(self, X: np.ndarray, th: np.ndarray, gflat: np.ndarray | None, th_u: np.ndarray
                 ) -> tuple[float, float, float]:
        """``(Bellman-error RMS, RMS relative to the running cost's, rank condition)`` at the
        points around ``X`` (``Gamma = I`` in ``rho_i`` when there is no gain matrix)."""
        omp, r, _, _ = self.evaluate(self.points(X), th_u)
        ok = np.all(np.isfinite(omp), axis=1) & np.isfinite(r)
        if not np.all(ok):   # points where the model is not finite (it overflows there) are skipped
            omp, r = omp[ok], r[ok]
            if not omp.shape[0]:
                return math.nan, math.nan, math.nan
        dp = omp @ th + r
        rms = float(np.sqrt(np.mean(dp * dp)))
        rr = float(np.sqrt(np.mean(r * r)))
        rel = rms / rr if rr > 0 else (0.0 if rms == 0 else math.inf)
        if gflat is not None and gflat.size:
            G = gflat.reshape(self.p, self.p)
            rho_p = 1.0 + self.nu * np.einsum("ni,ij,nj->n", omp, G, omp)
        else:
            rho_p = 1.0 + self.nu * np.einsum("ni,ni->n", omp, omp)
        M1 = (omp / rho_p[:, None]).T @ omp / omp.shape[0]
        if not np.all(np.isfinite(M1)):     # regressors too large to square (a model that overflows)
            return rms, rel, math.nan
        return rms, rel, float(np.linalg.eigvalsh(0.5 * (M1 + M1.T))[0])
