"""The sliding hold (docs/theory/holds.md "Events that chatter"): the equivalent control where a
nearly bang-bang policy's held input chatters about its switching surface (V. Utkin, *Sliding Modes in
Control and Optimization*, Springer 1992, ch. 2).

Deployment only, with the model rule (``sliding_hold``): the hold's excess cost at the sample is
budgeted with the model rule's identity, which needs ``V`` to be the held actor's value
(assumption (a): after learning).
"""

from __future__ import annotations

import numpy as np

from ..costs import excess_cost_rate
from ..plant import PlantModel
from ..state import Held

__all__ = ["SlidingHold"]


class SlidingHold:
    """The sliding hold of one run (:meth:`sample` at a model-rule sample, :meth:`condition`
    along the solution while an episode is held).

    Parameters
    ----------
    plant : PlantModel
    held : Held
        The held state (``slide``, ``v_pol``, ``slide_q``, ``th_app``, ``Pa`` are read/written).
    model_decrease : float
        ``sigma`` of the model rule.
    s_fade0 : float
        ``|s_i|`` from which the hold is not used (near a face: ``safety_guard - 2``).
    """

    #: ``tanh(SAT_A) = 0.99``: ``|u_j| >= 0.99`` of its bound counts as saturated
    SAT_A = 2.6466524123622457
    #: the share of the model rule's budget left at the sample
    KEEP = 0.3

    def __init__(self, plant: PlantModel, held: Held, *, model_decrease: float, s_fade0: float) -> None:
        self.plant, self.held = plant, held
        self.model_decrease, self.s_fade0 = model_decrease, s_fade0

    def condition(self, e: np.ndarray) -> float:
        """``> 0`` once ``e^T Q e`` exceeds its value at the sample (the episode's event)."""
        q = self.held.slide_q
        return (self.plant.eQe_of(e) - q) / q

    def sigma_rate(self, s, z, X, u):
        """``(sigma_dot(u), B)`` of the surface ``sigma = v(X)`` (the held actor's unsaturated
        output) at ``X`` under the input ``u``: ``sigma_dot = dv/dX (F_aug + G_aug u)`` is affine in
        ``u`` with ``B = dv/dX G_aug`` (m x m); central differences along the two directions."""
        P, held, m, k = self.plant, self.held, self.plant.m, self.plant.k
        v_tilde = P.v_tilde
        F, G, zsd, _, _, _ = P.plant_terms(s, z)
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

    def equivalent_v(self, s, z, X, v, ud, lv, J):
        """The equivalent control of the components ``J`` at the sample, as the held ``v``, or
        None: the input that keeps ``sigma_J = v_J(X)`` constant, ``sigma_dot_J = 0``
        (Utkin's equivalent control: the average input of an ideal switching about the surface),
        ``B_JJ (u_J - u_J(X)) = -sigma_dot_J(u(X))``.  None where the surface does not attract
        (``B_jj >= 0``) or the equivalent input is not inside 0.99 of its bound (no sliding
        motion exists there)."""
        u_now = self.plant.applied(v, ud, lv)
        a, B = self.sigma_rate(s, z, X, u_now)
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

    def sample(self, y, X, v, ud, lv):
        """At a model-rule sample of a deployment: the ``v`` to hold (the sampled policy's, or
        the sliding hold's; docs/theory/holds.md "Events that chatter").

        The held input chatters about a switching surface ``v_j(X) = 0`` of a nearly bang-bang
        policy where a saturated sample follows one saturated the other way, no farther from
        the surface (``|u_j| >= 0.99`` of its bound: the held bound overshot the surface within
        one interval).  From such a sample on (an episode: it ends where the equivalent control
        does not exist or is not held) the components ``J`` concerned hold the equivalent
        control (:meth:`equivalent_v`), moved towards the policy's input just as far as needed
        for its excess cost rate at the sample to stay within ``1 - KEEP`` of the model
        rule's budget: ``D_R(u, u(X_k)) <= (1 - slide_keep) (1 - sigma) (e^T Q e + R(u))`` with
        ``u = u_eq + kappa (u(X_k) - u_eq)``, the smallest such ``kappa`` in ``[0, 1]``
        (bisection; ``kappa = 1``, the policy, has ``D_R = 0``).  It is held only where it
        decreases ``e^T Q e`` at the sample, and (``trig``) only until ``e^T Q e`` exceeds its
        sampled value; not near a face (``|s_i| >= safety_guard - 2``).  The model rule itself
        is unchanged: its identity holds for any held input (docs/theory/trigger.md "How the trigger is
        derived")."""
        P, held, k = self.plant, self.held, self.plant.k
        i_s, i_z = P.i_s, P.i_z
        sat_a, sig2 = self.SAT_A, self.model_decrease
        vp, J_prev = held.v_pol, held.slide
        held.slide = None
        held.v_pol = v.copy()
        if not P.ident and P.sbar_max(y) >= self.s_fade0:
            return v             # near a face (where exploration would fade out): the policy
        if J_prev is not None:   # the episode goes on
            J = J_prev
        else:   # a saturated sample right after one saturated the other way, no farther from
            # the surface (the held bound overshot it: not a reaching hold still on its way)
            sat = np.abs(v) >= sat_a * lv
            J = sat & (vp * v < 0.0) & (np.abs(vp) >= sat_a * lv) & (np.abs(v) <= np.abs(vp))
        if not J.any():
            return v
        v_eq = self.equivalent_v(y[i_s], y[i_z], X, v, ud, lv, J)
        if v_eq is None:         # no sliding motion here: the episode is over
            return v
        held.slide = J
        mu_p = np.tanh(v / lv)
        mu_e = np.tanh(v_eq / lv)
        lvv = np.broadcast_to(np.asarray(lv, dtype=float), v.shape)
        budget_share = (1.0 - self.KEEP) * (1.0 - sig2)
        eQe_k = P.eQe_of(X[:k])
        gamma1 = P.gamma1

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
        F, G, zsd, e_k, _, _ = P.plant_terms(y[i_s], y[i_z])
        ed = F + G @ P.applied(v_h, ud, lv) - zsd
        if not float(e_k @ P.Qm @ ed) < 0.0:
            held.slide = None
            return v
        held.slide_q = max(eQe_k, 1e-300)
        return v_h
