"""The practical zone (``practical_fraction``, with a tolerance): samples with ``e_s^T Q e_s <
q_f = lambda_min(Q) rho^2``, ``rho = practical_fraction * tolerance * sigma_min(D(z) A)``, hold the
zero-error input until ``e_s`` leaves that ellipsoid, if the model, integrated under that input
from the sample, stays in it for ``HORIZON`` seconds (or the rest of the run); the Lipschitz
rule's budget is floored at ``q_f``.
"""

from __future__ import annotations


import numpy as np
import scipy.integrate

from ..plant import PlantModel
from ..state import Held

__all__ = ["PracticalZone"]


class PracticalZone:
    """The dead zone of one run: :meth:`sample` at a sample, :meth:`condition` along the solution.

    Parameters
    ----------
    plant : PlantModel
    held : Held
        ``held.qf`` (the floor) and ``held.ball`` (in the zone) are written by :meth:`sample`.
    on : bool
        The zone is used (event sampling, a tolerance, ``practical_fraction > 0``, ``Q > 0``).
    tolerance, fraction, qmin : float
        The goal's ``eps``, ``practical_fraction`` and ``lambda_min(Q)``.
    t_end : float
        The end of the run.
    min_dwell : float
    hold_ref : bool
        ``hold="reference"`` (a moving reference: the zone's input follows it).
    """

    #: the zone is entered only where the model says that the zone's input keeps the state in it
    #: over this many seconds (or the rest of the run): entered at its boundary where the open
    #: loop is unstable, it was left 1 ms later (chatter at the dwell)
    HORIZON = 10.0

    def __init__(self, plant: PlantModel, held: Held, *, on: bool, tolerance: float, fraction: float,
                 qmin: float, t_end: float, min_dwell: float, hold_ref: bool) -> None:
        self.plant, self.held = plant, held
        self.on, self.tolerance, self.fraction, self.qmin = on, tolerance, fraction, qmin
        self.t_end, self.min_dwell, self.hold_ref = t_end, min_dwell, hold_ref

    def floor(self, y: np.ndarray) -> float:
        """``lambda_min(Q) rho^2`` with ``rho = practical_fraction * tolerance * sigma_min(D(z) A)``:
        ``||e_s|| <= rho`` means ``||x - z|| <= practical_fraction * tolerance`` to first order."""
        if not self.on:
            return 0.0
        P = self.plant
        if P.ident:
            smin = 1.0
        else:
            k, kb, A, r, cb, Cb = P.k, P.kb, P.A, P.r, P.cb, P.Cb
            zq = y[P.i_z] + r if P.eyeA else A @ y[P.i_z] + r
            Dz = np.ones(k)
            Dz[:kb] = P.CmC / ((zq[:kb] - cb) * (Cb - zq[:kb]))
            smin = float(Dz.min()) if P.eyeA else float(np.linalg.svd(Dz[:, None] * A, compute_uv=False).min())
        rho = self.fraction * self.tolerance * smin
        return self.qmin * rho * rho

    def certified(self, t: float, y: np.ndarray, qf: float) -> bool:
        """Whether the zone's input (the policy at zero error, ``u([0; z_s(t)])``, with
        feedforward ``u_d(z(t))``; held as sampled on a reference at rest or with the
        zero-order hold) keeps the model's state in the ellipsoid ``e^T Q e < q_f`` from the
        sample ``y`` over ``min(HORIZON, time left)``: the dead zone is entered only there."""
        H = min(self.t_end - t, self.HORIZON)
        if not H > 0.0:
            return True
        P, held = self.plant, self.held
        k, ff, i_z = P.k, P.ff, P.i_z
        plant_terms, applied, v_tilde, ud_of, lam_of = P.plant_terms, P.applied, P.v_tilde, P.ud_of, P.lam_of
        zero_m = P.zero_m
        th_a, Pa = held.th_app, held.Pa
        e0 = np.zeros(k)
        live = self.hold_ref and bool(np.any(P.hfun(y[i_z])))
        if not live:
            Xk, _ = P.X_at(y)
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
            return qf - P.eQe_of(P.X_at(w)[1])
        leave.terminal = True  # type: ignore[attr-defined]
        try:
            sol = scipy.integrate.solve_ivp(zrhs, (t, t + H), np.concatenate((y[P.i_s], y[i_z])),
                                            method="DOP853", rtol=1e-9, atol=1e-11, events=leave,
                                            max_step=max(10.0 * self.min_dwell, 0.02))
        except (FloatingPointError, ValueError, OverflowError):
            return False
        return bool(sol.status == 0)

    def sample(self, t: float, y: np.ndarray, X: np.ndarray) -> None:
        """At a sample: the floor, and whether the zone holds (entered only where the model
        keeps the state in it under the zone's input)."""
        held = self.held
        held.qf = self.floor(y)
        held.ball = self.plant.eQe_of(X[:self.plant.k]) < held.qf and self.certified(t, y, held.qf)

    def condition(self, e: np.ndarray) -> float:
        """``> 0`` once ``e`` leaves the ellipsoid (the zero-error input until then)."""
        return self.plant.eQe_of(e) - self.held.qf

    def slack(self, e: np.ndarray, sigma: float) -> float:
        """The dynamic filter's input while the zone holds: ``sigma (q_f - e^T Q e)``."""
        return sigma * (self.held.qf - self.plant.eQe_of(e))
