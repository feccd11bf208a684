"""The model rule (``trigger="model"``, and ``"auto"`` from an admissible start;
docs/theory/trigger.md "How the trigger is derived").

For the value ``V`` of the held actor's policy, ``Vdot - gamma V = -(e^T Q e + R(u_hat)) +
D_R(u_hat, u(X))`` exactly, with ``D_R`` the Bregman divergence of the input cost between the
held input ``u_hat`` and the policy's input at the current state (:func:`excess_cost_rate`).  The
rule keeps the input while ``D_R <= (1 - sigma) (e^T Q e + R(u_hat))`` (``sigma =
model_decrease``), i.e. ``Vdot <= -sigma (e^T Q e + R(u_hat)) + gamma V``: no ``L``, and
``D_R = 0`` at the sample; a gap ``||e - e_k||^2 <= trigger_floor`` keeps the input (the floor of
the Lipschitz rule).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..costs import excess_cost_rate
from .base import Trigger

__all__ = ["ModelTrigger"]


class ModelTrigger(Trigger):
    """The excess-cost rule; see the module notes.

    Examples
    --------
    An unbounded input (``lambda = None``: ``R(u) = gamma1 u^2``, ``D_R = gamma1 (u_hat - u)^2``)
    held at ``v_hat = 1`` where the policy is now ``v = 0.5``, ``e^T Q e = 1``, ``sigma = 0.8``:
    the slack is ``0.2 (1 + 1) - 0.25 = 0.15``.

    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> from ltlplan.control.triggers.base import TriggerContext
    >>> held = SimpleNamespace(follow=True, th_app=None, Pa=None, sigma=0.0, R=1.0)
    >>> plant = SimpleNamespace(k=1, i_z=slice(1, 2), ff=False, eQe_of=lambda e: float(e @ e),
    ...                         v_tilde=lambda X, th, Pk: np.array([0.5]))
    >>> live = lambda X, z: (np.array([1.0]),) + (None,) * 5 + (None,)
    >>> ctx = TriggerContext(plant, held, live, [0.0], gamma1=1.0, beta=0.3, floor=1e-7,
    ...                      hold_ref=True, model_decrease=0.8)
    >>> round(ModelTrigger(ctx).slack(0.0, np.zeros(2), np.array([1.0, 0.0]), None, 1.0), 12)
    0.15
    """

    name = "model"
    sliding = True
    slack_in_zone = True

    def arm(self, t: float, y: np.ndarray, X: np.ndarray, Xv: np.ndarray, th_a: Any) -> None:
        # the model rule needs no L (D_R = 0 at the sample: its slack is
        # (1 - sigma) (e^T Q e + R(u_hat)) > 0 there)
        held = self.ctx.held
        held.L, held.rho2, held.tH = None, math.inf, math.inf
        held.r0 = max(self.ctx.plant.eQe_of(Xv[:self.ctx.plant.k]) + held.R, 1e-300)

    def condition(self, t: float, y: np.ndarray, X: np.ndarray, e: np.ndarray, dd: float) -> float:
        ctx = self.ctx
        # the held input's excess cost rate D_R against (1 - sigma) of its running cost,
        # scaled by the running cost at the sample (a positive time scale)
        Sl = self.slack(t, y, X, e, math.nan)
        g_ = (-(y[ctx.i_eta] + ctx.dyn_theta * Sl) if ctx.dyn_on else -Sl) / ctx.held.r0
        # the floor (as the Lipschitz rule's): a gap below sqrt(trigger_floor) keeps the
        # input, so the rule does not chase the solver's noise once the error is at atol
        return min(g_, dd - ctx.floor)

    def slack(self, t: float, y: np.ndarray, X: np.ndarray, e: np.ndarray, R_hat: float) -> float:
        """``(1 - sigma) (e^T Q e + R(u_hat)) - D_R(u_hat, u(X))`` (``>= 0``: keep the input),
        ``u_hat`` the held input generated now, ``u(X)`` the held actor's input at the state
        (``R_hat`` is not used: the rule evaluates the cost of the input it holds)."""
        ctx = self.ctx
        held, P = ctx.held, ctx.plant
        z = y[P.i_z]
        v_h, _, _, _, _, _, lv = ctx.held_live(X, z)
        ud = P.ud_of(z) if P.ff and not held.follow else None
        if ud is not None and not np.array_equal(ud, held.ud):
            # the sampled input u_d(z_k) + mu_k against the live feedforward (the zero-order
            # hold of a moving reference): the held part is mu = u_hat - u_d(z(t)), measured in
            # the live bound lambda - |u_d(z(t))|
            lv = P.lam_of(ud)
            mu = held.u - ud
            if lv is None:
                v_h = mu
            elif np.any(np.abs(mu) >= lv):
                return -math.inf    # the held input is outside the live bound of mu
            else:
                v_h = lv * np.arctanh(mu / lv)
        v_x = P.v_tilde(X, held.th_app, held.Pa)
        explore = ctx.explore
        if explore is not None and held.sigma > 0.0:
            w = held.sigma * explore(t)
            v_h = v_h + w
            v_x = v_x + w
        D, R_h = excess_cost_rate(v_h, v_x, lv, ctx.gamma1)
        return (1.0 - ctx.model_decrease) * (P.eQe_of(X[:P.k]) + R_h) - D
