"""The event-triggering rule's threshold and the local Lipschitz bound of the held policy.

The rule is derived for this project's cost (docs/theory/cost.md; docs/theory/trigger.md "How the
trigger is derived"): with the value ``V``, the policy ``u = lambda tanh(v(X) / lambda)`` greedy
for ``V`` (``v = -G_aug^T dV / (2 gamma1)``, the *unsaturated* policy), the input held at the
last event ``u_hat = u(X_hat)`` and ``R(u) = 2 gamma1 sum_j int_0^{u_j} lambda atanh(w/lambda) dw``,

    Vdot = -e_s^T Q e_s + gamma V - R(u_hat) + D_R(u_hat, u(X))
    D_R(u_hat, u(X)) <= gamma1 ||v(X_hat) - v(X)||^2 <= gamma1 L^2 ||X_hat - X||^2

(``D_R`` is the Bregman divergence of the convex ``R``; the bound holds because the conjugate
of ``R`` has curvature at most ``1 / (2 gamma1)`` in ``p = 2 gamma1 v``).  So as long as

    gamma1 L^2 ||X_hat - X||^2 <= (1 - beta^2) e_s^T Q e_s + R(u_hat),      0 < beta < 1,

``Vdot <= -beta^2 e_s^T Q e_s + gamma V``.  An event fires when the inequality is about to fail.

``L`` must bound the slope of ``v`` between ``X_hat`` and every state reached before the next
event.  :func:`local_lipschitz` takes the largest Jacobian norm of ``v`` over a ball around
``X_hat`` (the held sample) in barrier coordinates, times a safety factor; the trigger also
fires when ``||X_hat - X||`` reaches the ball's radius, so the bound is never used outside the
region where it was measured.

The rules themselves are parts in :mod:`ltlplan.control.triggers` (one class each, by name:
:class:`~ltlplan.control.triggers.lipschitz.LipschitzTrigger` uses the functions here).  The
model rule (``trigger="model"``, and ``"auto"`` for a learned policy;
:class:`~ltlplan.control.triggers.model.ModelTrigger`) checks the decrease itself: with the
held actor's value ``V_a = theta_u^T phi`` and the held input, ``Vdot_a - gamma V_a =
theta_u^T omega(X, u_hat)`` (the critic's regressor), and the event fires when that exceeds
``-sigma (e_s^T Q e_s + R(u_hat))``.  Where ``V_a`` solves the policy equation this is
``D_R(u_hat, u(X)) <= (1 - sigma) (e_s^T Q e_s + R(u_hat))``: the rule above without its two
bounds.  Dynamic triggering (Girard 2015) filters either rule's slack ``S``:
``eta' = -rate eta + S``, event when ``eta + theta S < 0``.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from .costs import saturation_cost

__all__ = ["trigger_threshold", "local_lipschitz", "tube_lipschitz", "ball_radius", "bregman_bound_holds"]


def trigger_threshold(eQe: float, R_hat: float, L: float, gamma1: float, beta: float) -> float:
    """Largest admissible ``||X_hat - X||^2``: ``((1 - beta^2) e_s^T Q e_s + R(u_hat)) / (gamma1 L^2)``.

    Parameters
    ----------
    eQe : float
        ``e_s^T Q e_s`` at the current state.
    R_hat : float
        ``R(u_hat)`` of the held input.
    L : float
        Lipschitz bound of the unsaturated policy ``v`` (``> 0``).
    gamma1 : float
        Input weight.
    beta : float
        Design parameter in ``(0, 1)``: the guaranteed decrease is ``beta^2 e_s^T Q e_s``.

    Examples
    --------
    >>> trigger_threshold(2.0, 0.5, 2.0, 1.0, 0.5)    # (0.75 * 2 + 0.5) / 4
    0.5
    """
    return ((1.0 - beta * beta) * eQe + R_hat) / (gamma1 * L * L)


def ball_radius(threshold: float, floor: float, factor: float = 2.0) -> float:
    """Radius of the ball around ``X_hat`` over which ``L`` is measured.

    ``factor * sqrt(max(threshold, floor))``: the trigger threshold at the event, with room for
    the threshold to grow (``e_s`` may grow) before the next event.

    Examples
    --------
    >>> ball_radius(0.04, 1e-6)
    0.4
    """
    return factor * math.sqrt(max(threshold, floor))


def _jacobian_norms(v_batch: Callable[[np.ndarray], np.ndarray], P: np.ndarray,
                    dims: np.ndarray | None = None) -> np.ndarray:
    """Spectral norms of the Jacobians of ``v`` at the rows of ``P`` with respect to the
    coordinates ``dims`` (all by default; central differences, one batched call with
    ``2 len(dims) N`` points)."""
    N, d = P.shape
    dims = np.arange(d) if dims is None else np.asarray(dims, dtype=int)
    nd = dims.size
    h = 1e-6 * np.maximum(1.0, np.abs(P[:, dims]))              # (N, nd)
    E = np.zeros((N, nd, d))
    E[:, np.arange(nd), dims] = h
    pts = np.concatenate([(P[:, None, :] + E).reshape(-1, d), (P[:, None, :] - E).reshape(-1, d)])
    # points of the ball beyond a face overflow the barrier map: their norms come out non-finite
    # and local_lipschitz drops them (no RuntimeWarning for what is handled)
    with np.errstate(over="ignore", invalid="ignore"):
        V = np.asarray(v_batch(pts), dtype=float)
        m = V.shape[-1]
        Vp = V[:N * nd].reshape(N, nd, m)
        Vm = V[N * nd:].reshape(N, nd, m)
        J = ((Vp - Vm) / (2.0 * h[:, :, None])).transpose(0, 2, 1)  # (N, m, nd)
    if m == 1:
        return np.linalg.norm(J[:, 0, :], axis=1)
    out = np.full(N, np.nan)  # non-finite Jacobians (points beyond a face) stay NaN, as for m = 1
    ok = np.all(np.isfinite(J), axis=(1, 2))
    if ok.any():
        out[ok] = np.linalg.svd(J[ok], compute_uv=False)[:, 0]
    return out


def local_lipschitz(v_batch: Callable[[np.ndarray], np.ndarray], X_hat: np.ndarray, radius: float,
                    *, safety: float = 1.5, n_random: int = 8,
                    rng: np.random.Generator | None = None) -> float:
    """``safety * max ||dv/dX||_2`` over sample points of the ball ``||X - X_hat|| <= radius``.

    The points are ``X_hat``, ``X_hat +- radius e_i`` and ``n_random`` points drawn uniformly in
    the ball.  By the mean-value theorem the largest Jacobian norm over the (convex) ball bounds
    ``||v(X) - v(X_hat)|| / ||X - X_hat||`` for every ``X`` in it; the sampled maximum is an
    estimate of that supremum, hence the safety factor.

    Parameters
    ----------
    v_batch : callable
        ``(N, d) -> (N, m)``: the unsaturated policy on a batch of points.
    X_hat : ndarray (d,)
    radius : float
    safety : float
        Factor ``>= 1`` on the sampled maximum.
    n_random : int
    rng : numpy Generator, optional

    Returns
    -------
    float
        The bound (``> 0``; a policy with zero slope gives ``1e-12``).

    Examples
    --------
    >>> import numpy as np
    >>> K = np.array([[3.0, 4.0]])                    # v = -K X: slope exactly 5
    >>> round(local_lipschitz(lambda P: -P @ K.T, np.zeros(2), 1.0, safety=1.0), 6)
    5.0
    >>> cube = lambda P: P[:, :1] ** 3               # slope 3 x^2: 3 at x = 1, 12 at x = 2
    >>> round(local_lipschitz(cube, np.array([1.0]), 1.0, safety=1.0), 3)
    12.0
    """
    X_hat = np.asarray(X_hat, dtype=float)
    return tube_lipschitz(v_batch, X_hat[None, :], radius, np.arange(X_hat.size), safety=safety,
                          n_random=n_random, rng=rng)


def tube_lipschitz(v_batch: Callable[[np.ndarray], np.ndarray], centers: np.ndarray, radius: float,
                   dims: np.ndarray, *, safety: float = 1.5, n_random: int = 8,
                   rng: np.random.Generator | None = None) -> float:
    """``safety * max ||dv/dX_dims||_2`` over sample points of the tube
    ``{c + delta : c a row of centers, delta in span(e_i, i in dims), ||delta|| <= radius}``.

    The slope bound of the reference hold (``hold="reference"``): between events the policy is
    evaluated at ``X_tilde(t) = [e_k; z_s(t)]`` and the state is ``X(t) = [e(t); z_s(t)]``; the
    two differ only in the error coordinates ``dims``, so by the mean-value theorem on the
    segment between them ``||v(X) - v(X_tilde)|| <= sup ||dv/de|| ||e - e_k||``, the supremum
    over the ball ``||e - e_k|| <= radius`` around each point ``[e_k; z_s(t)]`` of the known
    reference path (``centers``: that path sampled over the interval).  The points are every
    center, ``center +- radius e_i`` for ``i`` in ``dims`` and ``n_random`` random points of the
    balls (around centers taken in turn).

    Parameters
    ----------
    v_batch : callable
        ``(N, d) -> (N, m)``: the unsaturated policy on a batch of points.
    centers : ndarray (N_c, d)
    radius : float
    dims : sequence of int
        The coordinates in which the points may differ (all ``d`` for a plain ball).
    safety, n_random, rng
        As in :func:`local_lipschitz`.

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> v = lambda P: -(3.0 * P[:, :1] + 4.0 * P[:, 1:2] * P[:, :1])   # dv/de = -(3 + 4 z)
    >>> path = np.array([[0.0, 0.0], [0.0, 0.5], [0.0, 1.0]])         # [e_k; z(t)], z from 0 to 1
    >>> round(tube_lipschitz(v, path, 0.1, [0], safety=1.0), 6)       # largest at z = 1
    7.0
    """
    C = np.atleast_2d(np.asarray(centers, dtype=float))
    Nc, d = C.shape
    dims = np.asarray(dims, dtype=int).reshape(-1)
    nd = dims.size
    rng = np.random.default_rng(0) if rng is None else rng
    pts = [C]
    if radius > 0:
        I = np.zeros((nd, d))
        I[np.arange(nd), dims] = radius
        pts += [(C[:, None, :] + I[None]).reshape(-1, d), (C[:, None, :] - I[None]).reshape(-1, d)]
        if n_random > 0:
            u = rng.normal(size=(n_random, nd))
            u /= np.linalg.norm(u, axis=1, keepdims=True)
            rad = radius * rng.uniform(size=(n_random, 1)) ** (1.0 / nd)
            R = C[np.arange(n_random) % Nc].copy()
            R[:, dims] += u * rad
            pts.append(R)
    P = np.concatenate(pts)
    norms = _jacobian_norms(v_batch, P, dims)
    norms = norms[np.isfinite(norms)]
    top = float(norms.max()) if norms.size else math.inf
    return max(safety * top, 1e-12)


def bregman_bound_holds(v_hat: np.ndarray, v: np.ndarray, lam: float | None, gamma1: float) -> bool:
    """Check ``D_R(u(v_hat), u(v)) <= gamma1 ||v_hat - v||^2`` (the step of the derivation that
    turns the saturated input cost into a quadratic bound); used by the tests.

    Examples
    --------
    >>> import numpy as np
    >>> bregman_bound_holds(np.array([2.5]), np.array([-1.0]), 1.0, 2.0)
    True
    """
    v_hat = np.asarray(v_hat, dtype=float)
    v = np.asarray(v, dtype=float)
    R_hat = saturation_cost(v_hat, lam, gamma1)
    R_v = saturation_cost(v, lam, gamma1)
    u_hat = v_hat if lam is None else lam * np.tanh(v_hat / lam)
    u = v if lam is None else lam * np.tanh(v / lam)
    grad = 2.0 * gamma1 * v          # dR/du at u(v) is 2 gamma1 lambda atanh(u/lambda) = 2 gamma1 v
    D = R_hat - R_v - float(grad @ (u_hat - u))
    return D <= gamma1 * float((v_hat - v) @ (v_hat - v)) * (1 + 1e-12) + 1e-15
