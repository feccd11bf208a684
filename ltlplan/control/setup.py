"""What a simulation needs, resolved from the controller's hyperparameters and the problem
(:class:`Setup`: the dynamics, ``Q``, the bases, ``lambda``, the feedforward decision, the
initial and the backup's weights).
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ControllerError
from .barrier import TransformedDynamics
from .base import TrackingProblem
from .basis import Basis, QuadraticBasis
from .critic import Extrapolation
from .feedforward import FeedforwardDynamics, check_reference
from .warm_start import lqr_warm_start, weights_from_P

if TYPE_CHECKING:  # the controller builds a Setup (a module-level import would be a cycle)
    from .actor_critic import BarrierActorCritic

__all__ = ["Setup", "coord_labels"]


def coord_labels(problem: TrackingProblem, k: int) -> list[str]:
    P = problem.safe_set
    if P is None or (P.k == P.n and np.array_equal(P.A, np.eye(P.n))):
        st = problem.system.state_names
        return [f"e_{s}" for s in st] + [f"z_{s}" for s in st]
    return [f"e{i + 1}" for i in range(k)] + [f"z{i + 1}" for i in range(k)]


class Setup:
    """Everything a simulation needs, resolved from the hyperparameters and the problem."""

    def __init__(self, ctrl: "BarrierActorCritic", problem: TrackingProblem, dyn: TransformedDynamics,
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
                self.basis = QuadraticBasis(2 * self.k, range(self.k), labels=coord_labels(self.problem, self.k))
                if self.actor_kind == "critic":
                    self.q = self.basis.size
            self.notes.append("tracking = auto: feedforward u = u_d(z) + mu (the reference is exactly "
                              "trackable)" if note is None else
                              "tracking = auto: paper (no feedforward: " + note.split(": ", 1)[-1] + ")")
            return
        note, _ = check_reference(self.problem, t0, duration, self.lam)
        if note:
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
        th_c = weights_from_P(self.basis, P, rng)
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
