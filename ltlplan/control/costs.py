"""The input cost of the saturated input and its Bregman divergence (the model trigger's
excess cost rate), accurate near zero.

With ``u_j = lambda tanh(a_j)``, ``a = v / lambda``, the input cost is
``R(u) = 2 gamma1 lambda^2 sum_j (a_j tanh a_j - log cosh a_j)`` (``lambda = None``:
``gamma1 u^T u``), and ``D_R(a, b) = R(a) - R(b) - grad R(b)^T (a - b)`` its Bregman divergence.

Examples
--------
>>> import numpy as np
>>> D, R = excess_cost_rate(np.array([1.0]), np.array([1.0]), 2.0, 1.0)
>>> D, round(R / saturation_cost(np.array([1.0]), 2.0, 1.0), 12)
(0.0, 1.0)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["saturation_cost", "excess_cost_rate"]


def _log_cosh(a: np.ndarray) -> np.ndarray:
    a = np.abs(a)
    return a + np.log1p(np.exp(-2.0 * a)) - math.log(2.0)


def _log_cosh_small(a: np.ndarray) -> np.ndarray:
    """``log cosh a`` to full relative precision also for small ``|a|``
    (``log1p(2 sinh^2(a/2))`` there; ``|a| + log1p(e^{-2|a|}) - log 2`` beyond)."""
    a = np.abs(np.asarray(a, dtype=float))
    small = a < 1.0
    out = np.empty_like(a)
    out[small] = np.log1p(2.0 * np.sinh(a[small] / 2.0) ** 2)
    b = a[~small]
    out[~small] = b + np.log1p(np.exp(-2.0 * b)) - math.log(2.0)
    return out


def excess_cost_rate(v_hat: np.ndarray, v: np.ndarray, lam: Any, gamma1: float) -> tuple[float, float]:
    """``(D_R(u_hat, u), R(u_hat))`` for the inputs ``u_hat = lam tanh(v_hat / lam)`` and
    ``u = lam tanh(v / lam)`` (``lam`` None, a number or one per input), with
    ``D_R(a, b) = R(a) - R(b) - grad R(b)^T (a - b) >= 0`` the Bregman divergence of the
    saturated input cost (:func:`saturation_cost`).

    Written as ``2 gamma1 lam^2 sum(d tanh a_hat - log(cosh a_hat / cosh a))``, ``d = a_hat - a``,
    ``a = v / lam``, with ``log(cosh(a + d) / cosh a) = log1p(2 sinh^2(d/2) + tanh(a) sinh d)``,
    so both values are accurate relative to their own size when the inputs and their difference
    are small (a difference of two ``R`` values loses everything there, near the reference).

    >>> D, R = excess_cost_rate(np.array([1e-7]), np.array([0.0]), 3.0, 1.0)
    >>> bool(abs(D / 1e-14 - 1) < 1e-6), bool(abs(R / 1e-14 - 1) < 1e-6)
    (True, True)
    """
    v_hat = np.asarray(v_hat, dtype=float)
    v = np.asarray(v, dtype=float)
    if lam is None:
        dv = v_hat - v
        return gamma1 * float(dv @ dv), gamma1 * float(v_hat @ v_hat)
    lv = np.broadcast_to(np.asarray(lam, dtype=float), v.shape)
    a_h, a = v_hat / lv, v / lv
    d = a_h - a
    t_h = np.tanh(a_h)
    near = np.abs(d) < 1.0
    lc = np.empty_like(d)
    lc[near] = np.log1p(2.0 * np.sinh(d[near] / 2.0) ** 2 + np.tanh(a[near]) * np.sinh(d[near]))
    lc[~near] = _log_cosh_small(a_h[~near]) - _log_cosh_small(a[~near])
    w = 2.0 * gamma1 * lv * lv
    D = float(np.sum(w * (d * t_h - lc)))
    R = float(np.sum(w * (a_h * t_h - _log_cosh_small(a_h))))
    return max(D, 0.0), R


def saturation_cost(v: np.ndarray, lam: float | None, gamma1: float) -> float:
    """``R(u)`` for ``u = lambda tanh(v / lambda)`` (``lam=None``: ``gamma1 v^T v``).

    ``R = 2 gamma1 lambda^2 sum_j (a_j tanh a_j - log cosh a_j)``, ``a = v / lambda``: finite for
    every finite ``v`` (the closed form in ``u`` is NaN once ``|u_j|`` rounds to ``lambda``).

    Examples
    --------
    >>> round(saturation_cost(np.array([1e-3]), 10.0, 2.0) / (2.0 * 1e-6), 6)   # ~ gamma1 u^2
    1.0
    >>> bool(np.isfinite(saturation_cost(np.array([1e6]), 1.0, 1.0)))
    True
    """
    v = np.asarray(v, dtype=float)
    if lam is None:
        return float(gamma1 * (v @ v))
    a = v / lam
    return float(2.0 * gamma1 * lam * lam * np.sum(a * np.tanh(a) - _log_cosh(a)))
