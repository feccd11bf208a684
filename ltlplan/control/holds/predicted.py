"""The model-based hold (``run(predict=PredictedHold(...))``, a mission's hold phase; the
model-based control input generator of Lunze & Lehmann, Automatica 46(1), 2010).

:class:`PredictedHold` is the specification (the set to keep the state in); :class:`Prediction`
is the part of one run: at a sample it integrates the model's closed loop under the applied
policy and certifies it on the set; the input between samples is then the policy at the
prediction, and the next sample is taken when the measured state leaves the tube around it.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.integrate

from ...errors import ControllerError
from ..params import is_real
from ..plant import PlantModel
from ..state import Held

__all__ = ["PredictedHold", "Prediction"]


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
        if tol is not None and not (is_real(tol) and math.isfinite(tol) and tol > 0):
            raise ControllerError(f"PredictedHold.tolerance must be None or a finite number > 0, got {tol!r}")
        if self.states is not None and not all(isinstance(i, numbers.Integral) and 0 <= int(i) < n
                                               for i in self.states):
            raise ControllerError(f"PredictedHold.states must be state indices in [0, {n}), got {self.states!r}")
        if self.region is not None and getattr(self.region, "n", None) != n:
            raise ControllerError(f"PredictedHold.region must be a Polytope in {n} states, got {self.region!r}")
        h = self.horizon
        if not (is_real(h) and h > 0):
            raise ControllerError(f"PredictedHold.horizon must be a number > 0, got {h!r}")


class Prediction:
    """The model-based hold of one run (see the module notes).

    Parameters
    ----------
    spec : PredictedHold
    plant : PlantModel
    held : Held
        ``held.pred``, ``held.tP``, ``held.pgoal`` (the prediction, its end, certified on the
        goal or on the safe set alone) are written by :meth:`sample`.
    t_end, min_dwell : float
        The end of the run; predictions shorter than ``10 min_dwell`` are not made.
    s_release : float or None
        With the face guard: a prediction that comes within 1 of its band (``|s_i| >=
        safety_guard - 1``) is not certified.
    """

    #: the certificate's check points along the prediction (s)
    GRID = 0.01

    def __init__(self, spec: PredictedHold, plant: PlantModel, held: Held, *, t_end: float,
                 min_dwell: float, s_release: float | None) -> None:
        self.spec, self.plant, self.held = spec, plant, held
        self.t_end, self.min_dwell, self.s_release = t_end, min_dwell, s_release
        self.safe = plant.S.problem.safe_set
        self.tol = None if spec.tolerance is None else float(spec.tolerance)
        self.idx = np.arange(plant.n) if spec.states is None else np.asarray(spec.states, dtype=int)
        self.region = spec.region
        # where the goal cannot be certified, the safe set alone (needs a safe set: its margin is
        # what bounds the tube; without one the prediction would never be corrected)
        self.relax = self.safe is not None and (self.tol is not None or self.region is not None)
        self.n_relaxed, self.t_relaxed = 0, math.nan

    def margin(self, xs: np.ndarray, zs: np.ndarray, goal: bool = True) -> np.ndarray:
        """The margin (N,) of the states ``xs`` (N, n) to the hold's set, reference ``zs``:
        ``min(tolerance - ||x_S - z_S||, safe-set margin, region margin)``; 1-Lipschitz in x.
        ``goal=False``: the safe set's margin alone (the goal's tolerance and region dropped)."""
        pred_tol, pred_idx, P_hold, pred_reg = self.tol, self.idx, self.safe, self.region
        out = np.full(xs.shape[0], math.inf)
        if goal and pred_tol is not None:
            out = np.minimum(out, pred_tol - np.linalg.norm(xs[:, pred_idx] - zs[:, pred_idx], axis=1))
        if P_hold is not None:
            out = np.minimum(out, np.asarray(P_hold.margin(xs), dtype=float).reshape(-1))
        if goal and pred_reg is not None:
            out = np.minimum(out, np.asarray(pred_reg.margin(xs), dtype=float).reshape(-1))
        return out

    def predict_from(self, t: float, y: np.ndarray, goal: bool = True) -> Any:
        """(dense solution, end time, smallest margin) of the model's closed loop under the
        applied policy from the sample ``y``, or None where the prediction leaves the hold's set
        (or comes within 1 of the safeguard's band in s) before its end.  ``goal=False``: the
        set is the safe set alone (:meth:`margin`)."""
        H = min(self.t_end - t, float(self.spec.horizon))
        if not H > 10.0 * self.min_dwell:
            return None
        P, held = self.plant, self.held
        k, kb, ff, T = P.k, P.kb, P.ff, P.T
        plant_terms, applied, v_tilde, ud_of, lam_of = P.plant_terms, P.applied, P.v_tilde, P.ud_of, P.lam_of
        zero_m, hold_margin = P.zero_m, self.margin
        th_a, Pa = held.th_app, held.Pa

        def prhs(tt, w):
            s_, z_ = w[:k], w[k:]
            F, G, _, _, X, hz = plant_terms(s_, z_)
            ud = ud_of(z_) if ff else zero_m
            return np.concatenate((F + G @ applied(v_tilde(X, th_a, Pa), ud, lam_of(ud)), hz))
        w0 = np.concatenate((y[P.i_s], y[P.i_z]))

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
        tg = np.union1d(sol.t, np.linspace(t, t + H, int(math.ceil(H / self.GRID)) + 1))
        W = sol.sol(tg).T
        if not np.all(np.isfinite(W)):
            return None
        if self.s_release is not None and float(np.max(np.abs(W[:, :kb]))) >= self.s_release:
            return None
        m_ = hold_margin(T.to_x(W[:, :k]), W[:, k:], goal)
        # the sample itself may lie on the boundary up to rounding (a stage ends as its goal is
        # reached, boundary included); the prediction must be strictly inside after it
        on = -1e-9 * (1.0 + float(np.max(np.abs(T.to_x(y[P.i_s])))))
        if not (np.all(np.isfinite(m_)) and m_[0] >= on and (m_.size == 1 or float(m_[1:].min()) > 0.0)):
            return None
        return sol, t + H, float(m_.min())

    def sample(self, t: float, y: np.ndarray) -> float | None:
        """At a sample: certify a prediction (on the goal, else on the safe set alone) and hold
        it (``held.pred``; the event rule is disarmed); returns its smallest margin, or None."""
        held = self.held
        pm = self.predict_from(t, y)
        held.pgoal = True
        if pm is None and self.relax:
            # the policy's own closed loop (the model's prediction) leaves the goal's
            # tolerance or region: no sampled hold of the same policy keeps it either, so
            # the prediction is certified on the safe set alone (its tube keeps that)
            pm = self.predict_from(t, y, goal=False)
            if pm is not None:
                held.pgoal = False
                if self.n_relaxed == 0:
                    self.t_relaxed = t
                self.n_relaxed += 1
        if pm is None:
            return None
        held.pred, held.tP, margin = pm
        held.trigger = None
        return margin

    def live(self, t: float) -> tuple:
        """``(v, u, R, u_c, R_c, ud, lam_mu)`` of the policy at the model's prediction at ``t``."""
        P, held = self.plant, self.held
        applied, Rcost, v_tilde = P.applied, P.Rcost, P.v_tilde
        w = held.pred.sol(min(t, held.tP))
        Xt, _ = P.X_at(w)
        z_ = w[P.k:]
        ud = P.ud_of(z_) if P.ff else P.zero_m
        lv = P.lam_of(ud)
        v = v_tilde(Xt, held.th_app, held.Pa)
        u, R = applied(v, ud, lv), Rcost(v, lv)
        if held.th_app is held.th_u:
            return v, u, R, u, R, ud, lv
        v_c = v_tilde(Xt, held.th_u, held.Pc)
        return v, u, R, applied(v_c, ud, lv), Rcost(v_c, lv), ud, lv

    def gap(self, t: float, y: np.ndarray) -> float:
        """``||x - x~(t)|| - m(x~(t)) / 2``: the measured state's distance to the prediction
        minus half the prediction's margin (``< 0``: the measured margin is ``> m / 2``)."""
        P, held = self.plant, self.held
        T = P.T
        w = held.pred.sol(min(t, held.tP))
        xt = T.to_x(w[:P.k])
        d = T.to_x(y[P.i_s]) - xt
        return float(np.sqrt(d @ d)) - 0.5 * float(self.margin(xt[None, :], y[P.i_z][None, :], held.pgoal)[0])

    def condition(self, t: float, y: np.ndarray) -> float:
        """``> 0``: the state left the tube around the prediction, or the prediction ended."""
        return max(self.gap(t, y), t - self.held.tP)

    def note(self) -> str | None:
        """The result's note where samples were certified on the safe set alone."""
        if not self.n_relaxed:
            return None
        what = "tolerance" if self.tol is not None else "region"
        return (f"model-based hold: from t = {self.t_relaxed:.4g} the policy's own closed loop (the "
                f"model's prediction) leaves the goal's {what}; {self.n_relaxed} sample(s) certified "
                "on the safe set alone, whose margin bounds the tube (no sampled hold of the same "
                "policy keeps the goal either)")
