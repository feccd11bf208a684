"""Polytopic safe sets ``{x : lower <= A x <= upper}`` (rowwise).

Both bounds of every row must be finite: the barrier transformation of
:mod:`ltlplan.control.barrier` needs ``c < 0 < C`` on every row.  A one-sided
constraint is written with a wide second bound.  ``A`` may be rank deficient
here (``is_full_rank`` says so); the barrier transformation refuses such a set,
and :meth:`Polytope.with_bounds_for_free_states` adds the wide bounds
``|x_i| <= M`` of the paper's remark to fix it.

Examples
--------
>>> import numpy as np
>>> P = Polytope.box([-1, -2], [1, 2])
>>> P.k, P.n, P.is_full_rank
(2, 2, True)
>>> bool(P.contains([0.5, 1.9])), round(float(P.margin([0.5, 1.9])), 12)
(True, 0.1)
>>> P.interior_point()
array([0., 0.])
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ControllerError
from ._args import floats

__all__ = ["Polytope"]


@dataclass(frozen=True, eq=False)
class Polytope:
    """``{x in R^n : lower_i <= a_i^T x <= upper_i, i = 1..k}``.

    Parameters
    ----------
    A : array_like, shape (k, n)
    lower, upper : array_like, shape (k,)
        Finite, ``lower < upper`` rowwise.
    names : sequence of str, optional
        One label per row (used in error messages); default ``row 0``, ``row 1``...

    Raises
    ------
    ControllerError
        Non-finite entries, zero rows, ``lower >= upper``, or an empty interior;
        the message names the row.
    """

    A: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    names: tuple[str, ...] = field(default=())

    def __init__(self, A: ArrayLike, lower: ArrayLike, upper: ArrayLike,
                 *, names: Sequence[str] | None = None) -> None:
        mat = np.atleast_2d(np.array(floats(A, "polytope A"), dtype=float))
        lo = np.array(floats(lower, "polytope lower"), dtype=float).reshape(-1)
        hi = np.array(floats(upper, "polytope upper"), dtype=float).reshape(-1)
        if mat.ndim != 2 or mat.size == 0:
            raise ControllerError(f"polytope: A must be a non-empty (k, n) matrix, got shape {mat.shape}")
        k, n = mat.shape
        if lo.size != k or hi.size != k:
            raise ControllerError(f"polytope: A has {k} rows but lower has {lo.size} and upper {hi.size}")
        labels = tuple(str(s) for s in names) if names is not None else tuple(f"row {i}" for i in range(k))
        if len(labels) != k:
            raise ControllerError(f"polytope: {len(labels)} names for {k} rows")
        for i in range(k):
            if not np.all(np.isfinite(mat[i])):
                raise ControllerError(f"polytope {labels[i]}: A has a non-finite entry {mat[i].tolist()}")
            if not np.isfinite(lo[i]) or not np.isfinite(hi[i]):
                raise ControllerError(
                    f"polytope {labels[i]}: bounds must be finite (got lower={lo[i]}, upper={hi[i]}); "
                    "the barrier needs c < 0 < C on every row: write a wide finite bound instead")
            if not np.any(mat[i]):
                raise ControllerError(f"polytope {labels[i]}: the row of A is zero")
            if not lo[i] < hi[i]:
                raise ControllerError(f"polytope {labels[i]}: lower = {lo[i]} is not below upper = {hi[i]}")
        for arr in (mat, lo, hi):
            arr.setflags(write=False)
        object.__setattr__(self, "A", mat)
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        object.__setattr__(self, "names", labels)
        self._chebyshev()  # raises on an empty interior

    # ------------------------------------------------------------------ constructors
    @classmethod
    def box(cls, lo: ArrayLike, hi: ArrayLike, *, names: Sequence[str] | None = None) -> "Polytope":
        """The box ``lo <= x <= hi`` (``A = I``)."""
        low = np.asarray(lo, dtype=float).reshape(-1)
        return cls(np.eye(low.size), low, hi, names=names)

    # ------------------------------------------------------------------ properties
    @property
    def k(self) -> int:
        """Number of rows (constraints)."""
        return self.A.shape[0]

    @property
    def n(self) -> int:
        """State dimension."""
        return self.A.shape[1]

    @property
    def is_full_rank(self) -> bool:
        """Whether ``A`` has full column rank (so that ``A^T A`` is invertible)."""
        return bool(np.linalg.matrix_rank(self.A) == self.n)

    @property
    def row_norms(self) -> np.ndarray:
        """``||a_i||`` for each row, shape (k,)."""
        return np.linalg.norm(self.A, axis=1)

    # ------------------------------------------------------------------ queries
    def _check_x(self, x: ArrayLike) -> np.ndarray:
        arr = floats(x, "the point x")
        if arr.shape[-1:] != (self.n,):
            raise ControllerError(f"polytope of dimension {self.n} given a point of shape {arr.shape}")
        return arr

    def margin(self, x: ArrayLike) -> np.ndarray | float:
        """Smallest distance from ``x`` to the faces, in ``x`` units; negative outside.

        ``min_i min(a_i x - lower_i, upper_i - a_i x) / ||a_i||``; ``x`` of shape
        ``(n,)`` gives a float, ``(N, n)`` an array ``(N,)``.
        """
        q = self._check_x(x) @ self.A.T
        d = np.minimum(q - self.lower, self.upper - q) / self.row_norms
        out = d.min(axis=-1)
        return float(out) if np.ndim(out) == 0 else out

    def contains(self, x: ArrayLike, *, strict: bool = True) -> bool | np.ndarray:
        """Whether ``x`` is inside (``strict``: in the open interior)."""
        m = self.margin(x)
        res = (np.asarray(m) > 0) if strict else (np.asarray(m) >= 0)
        return bool(res) if np.ndim(res) == 0 else res

    def violated_row(self, x: ArrayLike) -> tuple[int, str, float] | None:
        """``(index, name, signed distance)`` of the worst row at ``x`` if ``x`` is not strictly inside."""
        q = self.A @ self._check_x(x)
        d = np.minimum(q - self.lower, self.upper - q) / self.row_norms
        i = int(np.argmin(d))
        return None if d[i] > 0 else (i, self.names[i], float(d[i]))

    def _chebyshev(self) -> tuple[np.ndarray, float]:
        from scipy.optimize import linprog

        k, n = self.A.shape
        nrm = self.row_norms
        # variables (x, rho): maximise rho s.t. a x + rho |a| <= hi, -a x + rho |a| <= -lo
        A_ub = np.block([[self.A, nrm[:, None]], [-self.A, nrm[:, None]]])
        b_ub = np.concatenate([self.upper, -self.lower])
        # bounds beyond 1e15 (the LP solver reads |b| >= 1e20 as infinite): solve the LP scaled
        S = float(np.max(np.abs(b_ub)))
        S = S if S > 1e15 else 1.0
        b_ub = b_ub / S
        scale = 2.0 * float(np.max(self.upper / S / 2 - self.lower / S / 2))  # no overflow
        bounds = [(None, None)] * n + [(None, scale)]
        res = linprog(np.r_[np.zeros(n), -1.0], A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
        if S != 1.0 and (res.status != 0 or res.x[-1] <= 1e-12 * max(1.0, scale)):
            raise ControllerError(f"polytope: bounds as large as {S:.3g} next to small ones cannot be checked "
                                  "for an interior in floating point; keep every |bound| below 1e15 "
                                  "(leave a state out to leave it unconstrained)")
        if res.status == 2 or (res.status == 0 and res.x[-1] <= 1e-12 * max(1.0, scale)):
            rows = []
            marg = getattr(getattr(res, "ineqlin", None), "marginals", None)
            if marg is not None:
                rows = sorted({int(i % k) for i in np.flatnonzero(np.abs(marg) > 1e-12)})
            which = ", ".join(self.names[i] for i in rows) if rows else "the rows"
            raise ControllerError(f"polytope has an empty interior: {which} cannot hold strictly together")
        if res.status != 0:
            raise ControllerError(f"polytope: Chebyshev centre LP failed: {res.message}")
        return res.x[:n] * S, float(res.x[-1]) * S

    def interior_point(self) -> np.ndarray:
        """A point well inside: the midpoint ``A^+ (lower + upper)/2`` when it satisfies
        ``A x = (lower + upper)/2`` (so a box gives its centre), else the Chebyshev centre
        (``scipy.optimize.linprog``)."""
        mid = 0.5 * (self.lower + self.upper)
        x, *_ = np.linalg.lstsq(self.A, mid, rcond=None)
        if np.allclose(self.A @ x, mid, rtol=1e-12, atol=1e-12 * max(1.0, float(np.abs(mid).max()))):
            return x
        return self._chebyshev()[0]

    def chebyshev_radius(self) -> float:
        """Radius of the largest ball inside (``inf``-free for full-rank ``A``)."""
        return self._chebyshev()[1]

    # ------------------------------------------------------------------ combinators
    def intersect(self, other: "Polytope") -> "Polytope":
        """Both sets of rows stacked (raises if the intersection has an empty interior)."""
        if other.n != self.n:
            raise ControllerError(f"cannot intersect polytopes of dimension {self.n} and {other.n}")
        return Polytope(np.vstack([self.A, other.A]), np.r_[self.lower, other.lower],
                        np.r_[self.upper, other.upper], names=self.names + other.names)

    def with_bounds_for_free_states(self, M: float | Sequence[float] = 1e3,
                                    state_names: Sequence[str] | None = None) -> "Polytope":
        """Add wide bounds ``-M_i <= x_i <= M_i`` on states not yet constrained (the paper's
        remark), as few as make ``A`` of full column rank.  Returns ``self`` when already
        full rank.  The added rows are named ``free bound on <state>``."""
        if self.is_full_rank:
            return self
        Ms = np.broadcast_to(np.asarray(M, dtype=float), (self.n,))
        if not np.all(np.isfinite(Ms)) or np.any(Ms <= 0):
            raise ControllerError(f"with_bounds_for_free_states: M must be finite and positive, got {M}")
        labels = list(state_names) if state_names is not None else [f"x{i}" for i in range(self.n)]
        A, lo, hi, names = self.A.copy(), list(self.lower), list(self.upper), list(self.names)
        rank = np.linalg.matrix_rank(A)
        for i in range(self.n):
            cand = np.vstack([A, np.eye(self.n)[i]])
            r = np.linalg.matrix_rank(cand)
            if r > rank:
                A, rank = cand, r
                lo.append(-Ms[i])
                hi.append(Ms[i])
                names.append(f"free bound on {labels[i]}")
            if rank == self.n:
                break
        return Polytope(A, lo, hi, names=names)

    def __repr__(self) -> str:
        return f"Polytope(k={self.k}, n={self.n}, names={list(self.names)})"
