"""The barrier transformation of a polytopic safe set (docs/theory/barrier.md).

For each row ``i`` of the safe set ``lower <= A x <= upper`` we pick ``r = -A x_c``
from an interior point ``x_c`` (:meth:`Polytope.interior_point`; a box gives its
centre) so that ``q = A x + r`` lies in ``(c, C)`` with ``c = lower + r < 0 < C = upper + r``,
and map

    b(q; c, C)      = log( (C/c) (c - q) / (C - q) )          b(0) = 0
    b^{-1}(y; c, C) = c C (1 - e^y) / (C - c e^y)
    db/dq           = (C - c) / ((q - c)(C - q))              > 0 on (c, C)

``s = b(A x + r)``, ``x = (A^T A)^{-1} A^T (b^{-1}(s) - r)``.  Every finite ``s`` maps
to a point inside the set, so a controller that integrates in ``s`` stays safe
numerically.  ``b^{-1}`` and its derivative are evaluated with ``e^{-|y|}`` (no
overflow); ``b`` of a point on or outside a face raises :class:`ControllerError`.

Transformed dynamics: ``sdot = D(s) A (f(x) + g(x) u) = F(s) + G(s) u`` with
``D = diag(db/dq)``; reference ``z_s = b(A z + r)``, ``zdot_s = D(z_s) A h(z) = f_d(z_s)``;
tracking error ``e_s = s - z_s`` and ``X = [e_s; z_s]`` with

    F_aug(X) = [F(e_s + z_s) - f_d(z_s); f_d(z_s)],   G_aug(X) = [G(e_s + z_s); 0].

Without a safe set the transformation is the identity (``A = I``, ``r = 0``, ``b(q) = q``).
States that no row of the safe set constrains (``A`` not of full column rank) get identity
rows: ``s_i = x_i`` (no barrier, ``D = 1``), so that ``x = A^+ (b^{-1}(s) - r)`` stays defined
without inventing bounds for them.

Examples
--------
>>> import numpy as np
>>> T = BarrierTransform(Polytope.box([-30, -30], [30, 30]))
>>> T.r, T.c, T.C
(array([0., 0.]), array([-30., -30.]), array([30., 30.]))
>>> s = T.to_s(np.array([1.0, -29.0]))
>>> np.allclose(T.to_x(s), [1.0, -29.0])
True
>>> float(T.to_x(np.array([20.0, 0.0]))[0]) < 30.0      # inside for every moderate s
True
>>> float(T.to_x(np.array([800.0, 0.0]))[0])   # no overflow, but rounds onto the wall
30.0
"""

from __future__ import annotations


import numpy as np

from ..errors import ControllerError
from ..systems.polytope import Polytope
from .base import TrackingProblem

__all__ = ["Polytope", "BarrierTransform", "TransformedDynamics", "barrier", "barrier_inv",
           "barrier_dq", "barrier_inv_dy"]


# ---------------------------------------------------------------------- scalar maps (vectorised)
def barrier(q: np.ndarray, c: np.ndarray, C: np.ndarray, *, check: bool = True) -> np.ndarray:
    """``b(q; c, C) = log((C/c)(c - q)/(C - q))``, computed as ``log1p(-q/c) - log1p(-q/C)``.

    Raises
    ------
    ControllerError
        If some ``q`` is not strictly inside ``(c, C)`` and ``check`` (else NaN/inf there).

    Examples
    --------
    >>> float(barrier(0.0, -1.0, 2.0))
    0.0
    >>> barrier(2.0, -1.0, 2.0)
    Traceback (most recent call last):
    ...
    ltlplan.errors.ControllerError: barrier: q = 2.0 is not strictly inside (-1.0, 2.0) (component 0)
    """
    q = np.asarray(q, dtype=float)
    if check:
        bad = ~((q > c) & (q < C))
        if np.any(bad):
            idx = np.unravel_index(int(np.flatnonzero(bad)[0]), bad.shape) if bad.ndim else ()
            qi = q[idx] if q.ndim else q
            ci = np.broadcast_to(c, bad.shape)[idx] if bad.ndim else c
            Ci = np.broadcast_to(C, bad.shape)[idx] if bad.ndim else C
            comp = idx[-1] if idx else 0
            raise ControllerError(f"barrier: q = {float(qi)} is not strictly inside "
                                  f"({float(ci)}, {float(Ci)}) (component {comp})")
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.log1p(-q / c) - np.log1p(-q / C)


def barrier_inv(y: np.ndarray, c: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``b^{-1}(y) = c C (1 - e^y)/(C - c e^y)``, overflow-free (uses ``e^{-|y|}``).

    Examples
    --------
    >>> float(barrier_inv(1e4, -1.0, 2.0)), float(barrier_inv(-1e4, -1.0, 2.0))
    (2.0, -1.0)
    """
    y = np.asarray(y, dtype=float)
    e = np.exp(-np.abs(y))
    pos = y > 0
    num = np.where(pos, e - 1.0, 1.0 - e) * (c * C)
    den = np.where(pos, C * e - c, C - c * e)
    return num / den


def barrier_inv_dy(y: np.ndarray, c: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``d b^{-1}/dy = c C (c - C) e^y / (C - c e^y)^2 > 0``, overflow-free."""
    y = np.asarray(y, dtype=float)
    e = np.exp(-np.abs(y))
    den = np.where(y > 0, C * e - c, C - c * e)
    return (c * C * (c - C)) * e / (den * den)


def barrier_dq(q: np.ndarray, c: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``db/dq = (C - c)/((q - c)(C - q))``."""
    q = np.asarray(q, dtype=float)
    return (C - c) / ((q - c) * (C - q))


def _dq_of_y(y: np.ndarray, c: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``db/dq`` at ``q = b^{-1}(y)``, i.e. ``1 / (d b^{-1}/dy)``, without forming ``q``:
    ``(den^2 / (c C (c - C))) e^{|y|}`` (finite for ``|y| < 709``)."""
    e_abs = np.exp(np.abs(y))
    den = np.where(y > 0, C / e_abs - c, C - c / e_abs)
    return den * den / (c * C * (c - C)) * e_abs


# ---------------------------------------------------------------------- the transformation
class BarrierTransform:
    """The coordinate change ``x <-> s`` of a safe set (identity when ``polytope`` is None).

    Parameters
    ----------
    polytope : Polytope or None
    n : int, optional
        State dimension; required when ``polytope`` is None.

    Attributes
    ----------
    A : ndarray (k, n)
        The safe set's rows, then one identity row ``e_i`` for each free state.
    r, c, C : ndarray (k,)
        ``c = lower + r < 0 < C = upper + r``; ``-inf, inf`` (and ``r = 0``) on identity rows.
    pinv : ndarray (n, k)
        ``(A^T A)^{-1} A^T``.
    k, n : int
    k_barrier : int
        Rows of the safe set (the first ``k_barrier`` coordinates are barrier coordinates).
    free_states : tuple of int
        States no row of the safe set constrains (as few as make ``A`` of full column rank,
        lowest index first).  They stay in their own coordinates (``s_i = x_i``, ``D = 1``): no
        artificial bound, so they add nothing to the policy's slope or the event rate.
    identity : bool

    Examples
    --------
    >>> import numpy as np
    >>> P = Polytope(np.array([[1.0, 0.0]]), [-1.0], [1.0])       # x2 is free
    >>> T = BarrierTransform(P)
    >>> T.free_states, T.k
    ((1,), 2)
    >>> s = T.to_s(np.array([0.5, 123.0]))
    >>> float(s[1]), bool(np.allclose(T.to_x(s), [0.5, 123.0])), float(T.D(s)[1])
    (123.0, True, 1.0)
    """

    def __init__(self, polytope: Polytope | None, n: int | None = None) -> None:
        self.polytope = polytope
        if polytope is None:
            if n is None:
                raise ControllerError("BarrierTransform without a polytope needs n")
            self.identity = True
            self.n = self.k = int(n)
            self.A = np.eye(self.n)
            self.r = np.zeros(self.n)
            self.c = np.full(self.n, -np.inf)
            self.C = np.full(self.n, np.inf)
            self.pinv = np.eye(self.n)
            return
        self.identity = False
        A0 = np.asarray(polytope.A, dtype=float)
        k0, self.n = A0.shape
        if n is not None and n != self.n:
            raise ControllerError(f"safe set has dimension {self.n}, expected {n}")
        # states no row constrains keep their own coordinates: identity rows (s_i = x_i, D = 1)
        free: list[int] = []
        rank = np.linalg.matrix_rank(A0) if k0 else 0
        A = A0
        for i in range(self.n):
            if rank == self.n:
                break
            cand = np.vstack([A, np.eye(self.n)[i]])
            r_ = np.linalg.matrix_rank(cand)
            if r_ > rank:
                A, rank = cand, r_
                free.append(i)
        self.free_states = tuple(free)
        self.k = A.shape[0]
        self.k_barrier = k0
        self.barrier_rows = np.arange(self.k) < k0
        self.all_barrier = not free
        sv = np.linalg.svd(A, compute_uv=False)
        if sv.size < self.n or sv[-1] <= 1e-12 * sv[0]:  # pragma: no cover - identity rows make it full rank
            raise ControllerError(f"safe set matrix A ({self.k}x{self.n}) is not of full column rank")
        AtA = A.T @ A
        self.A = A
        full = polytope if not free else polytope.with_bounds_for_free_states(1e6)
        xc = full.interior_point()
        r = np.zeros(self.k)
        r[:k0] = -A0 @ xc
        self.r = r
        self.c = np.full(self.k, -np.inf)
        self.C = np.full(self.k, np.inf)
        self.c[:k0] = polytope.lower + r[:k0]
        self.C[:k0] = polytope.upper + r[:k0]
        self._cb, self._Cb = self.c[:k0], self.C[:k0]
        if not (np.all(self._cb < 0) and np.all(self._Cb > 0)):  # pragma: no cover - interior point is inside
            raise ControllerError("barrier: interior point is not strictly inside the safe set")
        self.pinv = np.linalg.solve(AtA, A.T)
        self.x_center = xc

    # -------------------------------------------------------------- maps
    def q(self, x: np.ndarray) -> np.ndarray:
        """``A x + r`` (batch ok)."""
        return np.asarray(x, dtype=float) @ self.A.T + self.r

    def to_s(self, x: np.ndarray, *, check: bool = True) -> np.ndarray:
        """``s = b(A x + r)``; raises ControllerError for ``x`` on or outside the set."""
        x = np.asarray(x, dtype=float)
        if self.identity:
            return x.copy()
        q = self.q(x)
        if self.all_barrier:
            return barrier(q, self.c, self.C, check=check)
        kb = self.k_barrier
        q[..., :kb] = barrier(q[..., :kb], self._cb, self._Cb, check=check)
        return q

    def to_q(self, s: np.ndarray) -> np.ndarray:
        """``b^{-1}(s)`` (the constrained coordinates ``A x + r``)."""
        s = np.asarray(s, dtype=float)
        if self.identity:
            return s.copy()
        if self.all_barrier:
            return barrier_inv(s, self.c, self.C)
        kb = self.k_barrier
        q = s.copy()
        q[..., :kb] = barrier_inv(s[..., :kb], self._cb, self._Cb)
        return q

    def to_x(self, s: np.ndarray) -> np.ndarray:
        """``x = (A^T A)^{-1} A^T (b^{-1}(s) - r)`` (batch ok)."""
        s = np.asarray(s, dtype=float)
        if self.identity:
            return s.copy()
        return (self.to_q(s) - self.r) @ self.pinv.T

    def D(self, s: np.ndarray) -> np.ndarray:
        """Diagonal of ``D(s) = db/dq`` at ``q = b^{-1}(s)``, shape like ``s`` (1 on identity rows)."""
        s = np.asarray(s, dtype=float)
        if self.identity:
            return np.ones_like(s)
        if self.all_barrier:
            return _dq_of_y(s, self.c, self.C)
        kb = self.k_barrier
        out = np.ones_like(s)
        out[..., :kb] = _dq_of_y(s[..., :kb], self._cb, self._Cb)
        return out

    def barrier_part(self, s: np.ndarray) -> np.ndarray:
        """The coordinates of the safe set's rows (the identity rows of free states dropped)."""
        s = np.asarray(s, dtype=float)
        return s if self.all_barrier or self.identity else s[..., :self.k_barrier]

    def project(self, s: np.ndarray) -> np.ndarray:
        """Make redundant coordinates (``k > n``) consistent: ``b(A x(s) + r)``.  Identity for
        ``k == n``.  Returns NaN where the projected point is not inside (at the wall)."""
        if self.k == self.n:
            return s
        return self.to_s(self.to_x(s), check=False)

    def __repr__(self) -> str:
        if self.identity:
            return "BarrierTransform(identity)"
        extra = "" if self.all_barrier else f", free states {list(self.free_states)}"
        return f"BarrierTransform(k={self.k}, n={self.n}{extra})"


class TransformedDynamics:
    """The plant and reference of a :class:`TrackingProblem` in ``s``-coordinates.

    All methods accept a single point or a batch (leading axis).

    Examples
    --------
    >>> import numpy as np
    >>> from ltlplan.systems import get_model, Reference
    >>> p = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]))
    >>> T = TransformedDynamics(p)
    >>> T.F(np.array([0.0, 1.0])), T.G(np.array([0.0, 1.0]))[:, 0]
    (array([1., 4.]), array([0., 3.]))
    """

    def __init__(self, problem: TrackingProblem) -> None:
        self.problem = problem
        self.system = problem.system
        self.reference = problem.reference
        self.transform = BarrierTransform(problem.safe_set, problem.system.n)
        self.k = self.transform.k
        self.n = self.system.n
        self.m = self.system.m
        self._f, self._g = self.system.raw
        self._h = self.reference.raw

    def F(self, s: np.ndarray) -> np.ndarray:
        """``D(s) A f(x(s))`` (k,) or (N, k)."""
        T = self.transform
        x = T.to_x(s)
        fx = np.asarray(self._f(x), dtype=float)
        return fx if T.identity else T.D(s) * (fx @ T.A.T)

    def G(self, s: np.ndarray) -> np.ndarray:
        """``D(s) A g(x(s))`` (k, m) or (N, k, m)."""
        T = self.transform
        x = T.to_x(s)
        gx = np.asarray(self._g(x), dtype=float)
        return gx if T.identity else T.D(s)[..., None] * (T.A @ gx)

    def f_d(self, z_s: np.ndarray) -> np.ndarray:
        """``D(z_s) A h(z(z_s))`` (k,) or (N, k)."""
        T = self.transform
        z = T.to_x(z_s)
        hz = np.asarray(self._h(z), dtype=float)
        return hz if T.identity else T.D(z_s) * (hz @ T.A.T)

    def split(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(e_s, z_s)`` from ``X = [e_s; z_s]``."""
        X = np.asarray(X, dtype=float)
        return X[..., :self.k], X[..., self.k:]

    def F_aug(self, X: np.ndarray) -> np.ndarray:
        """``[F(e_s + z_s) - f_d(z_s); f_d(z_s)]`` (2k,) or (N, 2k)."""
        e, zs = self.split(X)
        fd = self.f_d(zs)
        return np.concatenate([self.F(e + zs) - fd, fd], axis=-1)

    def G_aug(self, X: np.ndarray) -> np.ndarray:
        """``[G(e_s + z_s); 0]`` (2k, m) or (N, 2k, m)."""
        e, zs = self.split(X)
        G = self.G(e + zs)
        return np.concatenate([G, np.zeros_like(G)], axis=-2)

    def X_of(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        """``X = [s - z_s; z_s]`` from plant state and reference (raises outside the set)."""
        s = self.transform.to_s(x)
        zs = self.transform.to_s(z)
        return np.concatenate([s - zs, zs], axis=-1)

    def linearize_aug(self, X0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(dF_aug/dX, G_aug)`` at ``X0`` (default 0) by central differences."""
        from ..systems.dynamics import finite_difference_jacobian

        X0 = np.zeros(2 * self.k) if X0 is None else np.asarray(X0, dtype=float)
        A = finite_difference_jacobian(self.F_aug, X0, (2 * self.k,))
        return A, self.G_aug(X0)
