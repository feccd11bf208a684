"""The Lipschitz rule (``trigger="lipschitz"``; docs/theory/trigger.md "How the trigger is derived").

Keep the held input while ``gamma1 L^2 ||X_hat - X||^2 <= max((1 - beta^2) max(e^T Q e, q_f) +
R(u_hat), gamma1 L^2 floor)`` (``q_f`` the practical zone's floor), with ``L`` a bound on the slope
of the held actor's unsaturated policy measured at the sample over the ball (or, holding the
error, the tube along the reference path) that the rule may use (:func:`local_lipschitz`,
:func:`tube_lipschitz`); leaving that region, or its horizon ``t_H``, is an event too.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..basis import QuadraticBasis
from ..trigger import ball_radius, local_lipschitz, trigger_threshold, tube_lipschitz
from .base import Trigger, TriggerContext

__all__ = ["LipschitzTrigger"]

#: the reference path's sample points over the horizon (fractions of it)
_TUBE_W = np.linspace(0.0, 1.0, 5)


class LipschitzTrigger(Trigger):
    """The static rule with a measured (or given) Lipschitz bound; see the module notes.

    Examples
    --------
    The threshold recomputed by hand (``L`` given: ``lipschitz=2``): ``((1 - 0.5^2) 2 + 0.5) /
    (1 * 2^2) = 0.5``, so a gap ``dd = 0.6`` fires and ``dd = 0.4`` does not:

    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> held = SimpleNamespace(L=None, qf=0.0, R=0.5, rho2=None, tH=None)
    >>> plant = SimpleNamespace(k=2, eQe_of=lambda e: 2.0)
    >>> ctx = TriggerContext(plant, held, None, [0.0], gamma1=1.0, beta=0.5, floor=1e-7,
    ...                      hold_ref=False, lipschitz=2.0)
    >>> rule = LipschitzTrigger(ctx)
    >>> rule.arm(0.0, None, np.zeros(2), np.zeros(2), None)
    >>> held.L, held.rho2
    (2.0, inf)
    >>> round(rule.condition(0.1, None, None, None, 0.6), 12), round(rule.condition(0.1, None, None, None, 0.4), 12)
    (0.1, -0.1)
    """

    name = "lipschitz"

    def __init__(self, ctx: TriggerContext) -> None:
        super().__init__(ctx)
        self.c1 = 1.0 - ctx.beta * ctx.beta
        self.auto = ctx.lipschitz == "auto"
        self.L_fixed = None if self.auto else float(ctx.lipschitz)
        self.rng = np.random.default_rng(12345)

    # ---------------------------------------------------------------- at the sample
    def arm(self, t: float, y: np.ndarray, X: np.ndarray, Xv: np.ndarray, th_a: Any) -> None:
        held = self.ctx.held
        held.L, held.rho2, held.tH = self.measure(t, X, X[:self.ctx.plant.k], held.R, th_a, y)

    def v_batch_for(self, th_u: np.ndarray):
        """``P (N, 2k) -> v (N, m)``: the unsaturated policy of the actor weights ``th_u``."""
        S = self.ctx.plant.S
        basis, dyn, gamma1 = S.basis, S.dyn, self.ctx.gamma1
        if S.actor_kind == "critic" and isinstance(basis, QuadraticBasis):
            Pm = basis.matrix(th_u)

            def vb_quadratic(P):
                Ga = dyn.G_aug(P)
                return -np.einsum("nim,ni->nm", Ga, P @ Pm) / gamma1
            return vb_quadratic

        def vb(P):
            return np.stack([S.actor_features(Xi) @ th_u for Xi in P])
        return vb

    def measure(self, t, X, e, R, th_u, y):
        """(L, radius^2, t_H) for the actor th_u around the sample X.  Zero-order hold: the
        Jacobian of v over the ball ||X - X_hat|| <= radius.  Reference hold: the Jacobian
        in e over the tube ||e - e_k|| <= radius around the reference path [e_k; z_s(tau)],
        tau in [t, t_H] (one point for a reference at rest, t_H = inf), t_H - t twice the last
        inter-event time (the first: max_step)."""
        if not self.auto:
            return self.L_fixed, math.inf, math.inf
        ctx = self.ctx
        held, P = ctx.held, ctx.plant
        k, gamma1, beta, floor = P.k, ctx.gamma1, ctx.beta, ctx.floor
        L_safety, events = ctx.lipschitz_safety, ctx.events
        vb = self.v_batch_for(th_u)
        L_prev = held.L
        t_H = math.inf
        if ctx.hold_ref:
            z = y[P.i_z]
            if np.any(P.hfun(z)):   # a moving reference: its path over the horizon
                H = 2.0 * (t - events[-2]) if len(events) > 1 and t > events[-2] else ctx.max_step
                t_H = t + H
                Z = np.asarray(P.S.problem.reference.sample(t + H * _TUBE_W), dtype=float)
                with np.errstate(all="ignore"):
                    ZS = P.T.to_s(Z, check=False)
                centers = np.concatenate((np.broadcast_to(X[:k], ZS.shape), ZS), axis=1)
                centers[0] = X
                centers = centers[np.all(np.isfinite(centers), axis=1)]
            else:
                centers = X[None, :]
            e_dims = np.arange(k)

            def lip(rad, rng=None):
                return tube_lipschitz(vb, centers, rad, e_dims, safety=L_safety, rng=rng)
        else:
            def lip(rad, rng=None):
                return local_lipschitz(vb, X, rad, safety=L_safety, rng=rng)
        if not (L_prev and math.isfinite(L_prev)):
            L_prev = lip(0.0)
        eQe = max(P.eQe_of(e), held.qf)
        for _ in range(4):
            rho = ball_radius(trigger_threshold(eQe, R, L_prev, gamma1, beta), floor)
            L = lip(rho, self.rng)
            if L >= L_prev / 1.5:
                break
            L_prev = L
        return L, rho * rho, t_H

    # ---------------------------------------------------------------- along the solution
    def held_R(self, X: np.ndarray, y: np.ndarray) -> float:
        """``R(u_hat)`` of the held input now (live with ``hold="reference"``)."""
        ctx = self.ctx
        return ctx.held_live(X, y[ctx.plant.i_z])[2] if ctx.hold_ref else ctx.held.R

    def condition(self, t: float, y: np.ndarray, X: np.ndarray, e: np.ndarray, dd: float) -> float:
        ctx = self.ctx
        held, gamma1 = ctx.held, ctx.gamma1
        # L was measured on the ball ||gap||^2 <= rho2 (and, holding the error, along the
        # reference path up to t_H): leaving that region is an event
        out = max(dd - held.rho2, t - held.tH)
        if ctx.dyn_on:
            L2 = gamma1 * held.L * held.L
            return max(-(y[ctx.i_eta] + ctx.dyn_theta * self.slack(t, y, X, e, self.held_R(X, y))) / L2, out)
        L = held.L
        thr = (self.c1 * max(ctx.plant.eQe_of(e), held.qf) + self.held_R(X, y)) / (gamma1 * L * L)
        return max(dd - max(thr, ctx.floor), out)

    def slack(self, t: float, y: np.ndarray, X: np.ndarray, e: np.ndarray, R_hat: float) -> float:
        """``max(budget, gamma1 L^2 floor) - gamma1 L^2 ||gap||^2`` with ``budget = (1 - beta^2)
        max(e^T Q e, q_f) + R(u_hat)``; the gap is ``e_k - e`` holding the error, ``X_hat - X``
        with the zero-order hold."""
        ctx = self.ctx
        held, gamma1 = ctx.held, ctx.gamma1
        budget = self.c1 * max(ctx.plant.eQe_of(e), held.qf) + R_hat
        d = held.e - e if ctx.hold_ref else held.X - X
        L2 = gamma1 * held.L * held.L
        return max(budget, L2 * ctx.floor) - L2 * float(d @ d)
