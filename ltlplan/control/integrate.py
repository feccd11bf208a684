"""A small adaptive Dormand-Prince 5(4) stepper with dense output, for hybrid simulation loops.

``scipy.integrate.solve_ivp`` restarts are expensive when the right-hand side
changes at every event (an intermittent controller resamples hundreds of
times); this stepper is driven one step at a time by the caller, which keeps
the FSAL stage, handles events with the quartic dense output, and restarts
cheaply after a jump.  The tableau is scipy's (``scipy.integrate.RK45``), the
step-size control the standard one (Hairer, Norsett & Wanner, II.4), with the
error measured in the RMS norm of ``err / (atol + rtol max(|y|, |y_new|))``.

Examples
--------
>>> import numpy as np
>>> st = DormandPrince(lambda t, y: -y, rtol=1e-8, atol=1e-10)
>>> t, y, f = 0.0, np.array([1.0]), np.array([-1.0])
>>> h = 0.1
>>> while t < 1.0 - 1e-12:
...     ok, t_new, y_new, f_new, h = st.step(t, y, f, min(h, 1.0 - t))
...     if ok:
...         t, y, f = t_new, y_new, f_new
>>> bool(abs(float(y[0]) - np.exp(-1.0)) < 1e-8)
True
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from scipy.integrate import RK45

__all__ = ["DormandPrince"]

_C = np.asarray(RK45.C, dtype=float)
_A = np.asarray(RK45.A, dtype=float)
_B = np.asarray(RK45.B, dtype=float)
_E = np.asarray(RK45.E, dtype=float)
_P = np.asarray(RK45.P, dtype=float)

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0


class DormandPrince:
    """One-step driver of the Dormand-Prince 5(4) pair.

    Parameters
    ----------
    fun : callable
        ``fun(t, y) -> ydot``.
    rtol, atol : float or ndarray
        Tolerances (``atol`` may be per component).
    max_step : float
        Largest step.

    Attributes
    ----------
    K : ndarray (7, d)
        The stages of the last attempted step (for :meth:`dense`).
    n_rejected : int
    """

    def __init__(self, fun: Callable[[float, np.ndarray], np.ndarray], *, rtol: float = 1e-6,
                 atol: float | np.ndarray = 1e-9, max_step: float = np.inf) -> None:
        self.fun = fun
        self.rtol = rtol
        self.atol = atol
        self.max_step = max_step
        self.K: np.ndarray | None = None
        self.n_rejected = 0
        self._t = 0.0
        self._h = 0.0
        self._y: np.ndarray | None = None

    def initial_step(self, t: float, y: np.ndarray, f: np.ndarray) -> float:
        """Hairer's starting step estimate (one extra evaluation)."""
        scale = self.atol + np.abs(y) * self.rtol
        d0 = np.sqrt(np.mean((y / scale) ** 2))
        d1 = np.sqrt(np.mean((f / scale) ** 2))
        h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        h0 = min(h0, self.max_step)
        f1 = self.fun(t + h0, y + h0 * f)
        d2 = np.sqrt(np.mean(((f1 - f) / scale) ** 2)) / h0
        h1 = max(1e-6, h0 * 1e-3) if d1 <= 1e-15 and d2 <= 1e-15 else (0.01 / max(d1, d2)) ** 0.2
        return float(min(100 * h0, h1, self.max_step))

    def step(self, t: float, y: np.ndarray, f: np.ndarray, h: float
             ) -> tuple[bool, float, np.ndarray, np.ndarray, float]:
        """Attempt one step of size ``h`` from ``(t, y)`` with ``f = fun(t, y)``.

        Returns
        -------
        accepted : bool
        t_new, y_new, f_new : the end point (meaningful only if accepted; ``f_new`` is
            ``fun(t_new, y_new)``, the FSAL stage)
        h_next : float
            Proposed next step (or the retry step after a rejection).
        """
        fun = self.fun
        d = y.size
        K = np.empty((7, d))
        K[0] = f
        for s in range(1, 6):
            dy = K[:s].T @ _A[s, :s]
            K[s] = fun(t + _C[s] * h, y + h * dy)
        y_new = y + h * (K[:6].T @ _B)
        f_new = fun(t + h, y_new)
        K[6] = f_new
        err = h * (K.T @ _E)
        scale = self.atol + self.rtol * np.maximum(np.abs(y), np.abs(y_new))
        with np.errstate(invalid="ignore", over="ignore"):
            en = float(np.sqrt(np.mean((err / scale) ** 2)))
        self.K = K
        self._t, self._h, self._y = t, h, y
        if not np.isfinite(en):
            self.n_rejected += 1
            return False, t, y, f, 0.25 * h
        if en <= 1.0:
            fac = MAX_FACTOR if en == 0 else min(MAX_FACTOR, SAFETY * en ** -0.2)
            return True, t + h, y_new, f_new, min(h * fac, self.max_step)
        self.n_rejected += 1
        return False, t, y, f, h * max(MIN_FACTOR, SAFETY * en ** -0.2)

    def dense(self, t: float) -> np.ndarray:
        """State at ``t`` inside the last attempted step (quartic interpolant)."""
        if self.K is None or self._y is None:
            raise RuntimeError("DormandPrince.dense() before the first step")
        x = (t - self._t) / self._h
        p = np.array([x, x * x, x ** 3, x ** 4])
        return self._y + self._h * (self.K.T @ (_P @ p))
