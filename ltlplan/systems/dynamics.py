"""Control-affine plants ``xdot = f(x) + g(x) u`` and reference exosystems ``zdot = h(z)``.

Both wrap plain, vectorised callables (the same convention as the safe
expression compiler in :mod:`ltlplan.systems.expr`):

* ``f(x)``: ``x`` of shape ``(n,)`` -> ``(n,)``; a batch ``(N, n)`` -> ``(N, n)``.
* ``g(x)``: ``(n,)`` -> ``(n, m)``; ``(N, n)`` -> ``(N, n, m)``.
* ``h(z)``: like ``f``.

Write them with ``x[..., i]`` indexing so that one function serves both cases.
The constructors check the shapes on probe points, and that a batch gives the
same numbers as single points, and raise :class:`~ltlplan.errors.ControllerError`
with the offending shape otherwise.

Examples
--------
>>> import numpy as np
>>> sys = ControlAffine(lambda x: np.stack([x[..., 1], -x[..., 0]], axis=-1),
...                     lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)),
...                     ["p", "v"], ["a"])
>>> sys.n, sys.m
(2, 1)
>>> sys.xdot(np.array([1.0, 0.0]), np.array([2.0]))
array([0., 1.])
>>> ref = Reference.linear([[0.0, 0.5], [-0.5, 0.0]], [0.0, 0.5])
>>> np.round(ref.sample(np.pi), 6) + 0.0
array([0.5, 0. ])
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike
import scipy.linalg
from scipy.integrate import solve_ivp

from .. import budget
from ..errors import ControllerError
from ._args import floats

__all__ = ["ControlAffine", "Reference", "finite_difference_jacobian"]

ArrayFn = Callable[[np.ndarray], np.ndarray]


def _names(names: Sequence[str], what: str) -> tuple[str, ...]:
    if isinstance(names, str):
        raise ControllerError(f"{what} must be a list of names, not the string {names!r}")
    out = tuple(str(s) for s in names)
    if not out:
        raise ControllerError(f"{what} must not be empty")
    if len(set(out)) != len(out):
        dup = sorted({s for s in out if out.count(s) > 1})
        raise ControllerError(f"{what} contains duplicates: {dup}")
    return out


def _probe_points(n: int) -> np.ndarray:
    """Three distinct, generic, small probe points of dimension n (shape (3, n))."""
    base = np.array([0.0, 0.137, -0.291])
    offs = 0.01 * (np.arange(n) + 1.0)
    return base[:, None] + offs[None, :] * np.array([0.0, 1.0, -1.0])[:, None]


def _call_checked(fn: ArrayFn, x: np.ndarray, shape: tuple[int, ...], name: str) -> np.ndarray:
    try:
        val = np.asarray(fn(x), dtype=float)
    except ControllerError:
        raise
    except Exception as exc:  # user code: report what failed and where
        raise ControllerError(f"{name} failed on the probe point x = {x.tolist()}: "
                              f"{type(exc).__name__}: {exc}") from exc
    if val.shape != shape:
        raise ControllerError(f"{name} returned shape {val.shape} for input shape {x.shape}; "
                              f"expected {shape} (write it vectorised, with x[..., i] indexing)")
    return val


def _check_vectorised(fn: ArrayFn, n: int, out: tuple[int, ...], name: str) -> None:
    pts = _probe_points(n)
    singles = np.stack([_call_checked(fn, p, out, name) for p in pts])
    batch = _call_checked(fn, pts, (3,) + out, f"{name} on a batch")
    if not np.allclose(batch, singles, rtol=1e-10, atol=1e-12, equal_nan=True):
        raise ControllerError(f"{name} on a batch of shape (3, {n}) differs from {name} applied to "
                              "each point; write it with x[..., i] indexing so that it is vectorised")


def finite_difference_jacobian(fn: ArrayFn, x: np.ndarray, out_shape: tuple[int, ...]) -> np.ndarray:
    """Central finite-difference Jacobian of a vectorised ``fn`` at ``x``.

    One batched call with ``2 n`` points; step ``h_i = eps**(1/3) * max(1, |x_i|)``
    (error O(h^2), about 1e-10 relative for smooth functions).

    Parameters
    ----------
    fn : callable
        Vectorised: ``(N, n) -> (N, *out_shape)``.
    x : ndarray, shape (n,)
    out_shape : tuple of int
        Shape of ``fn`` at a single point.

    Returns
    -------
    ndarray, shape (*out_shape[:1], n, *out_shape[1:])
        ``J[i, l, ...] = d fn(x)[i, ...] / d x_l``.

    Examples
    --------
    >>> import numpy as np
    >>> J = finite_difference_jacobian(lambda x: x**2, np.array([1.0, 2.0]), (2,))
    >>> np.round(J, 6)
    array([[2., 0.],
           [0., 4.]])
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    h = np.cbrt(np.finfo(float).eps) * np.maximum(1.0, np.abs(x))
    pts = np.concatenate([x + np.diag(h), x - np.diag(h)])
    vals = np.asarray(fn(pts), dtype=float).reshape((2 * n,) + tuple(out_shape))
    d = (vals[:n] - vals[n:]) / (2.0 * h.reshape((n,) + (1,) * len(out_shape)))
    # d[l, i, ...] -> J[i, l, ...]
    return np.moveaxis(d, 0, 1)


class ControlAffine:
    """A control-affine plant ``xdot = f(x) + g(x) u``.

    Parameters
    ----------
    f : callable
        Drift, vectorised: ``(n,) -> (n,)`` and ``(N, n) -> (N, n)``.
    g : callable
        Input matrix, vectorised: ``(n,) -> (n, m)`` and ``(N, n) -> (N, n, m)``.
    state_names, input_names : sequence of str
        Names of the states (``n`` of them) and inputs (``m``).
    jac_f : callable, optional
        ``x (n,) -> df/dx (n, n)``.  Default: central finite differences.
    jac_g : callable, optional
        ``x (n,) -> dg/dx (n, n, m)`` with ``[i, l, j] = d g_ij / d x_l``.
        Default: central finite differences.
    name : str, optional

    Raises
    ------
    ControllerError
        When ``f`` or ``g`` fail or return the wrong shape on probe points, or are
        not vectorised.

    Examples
    --------
    >>> import numpy as np
    >>> from ltlplan.systems.models import get_model
    >>> plant = get_model("paper")
    >>> A, B = plant.linearize(np.zeros(2), np.zeros(1))
    >>> np.round(A, 6), B
    (array([[-1. ,  1. ],
           [-0.5,  4. ]]), array([[0.],
           [3.]]))
    """

    def __init__(self, f: ArrayFn, g: ArrayFn, state_names: Sequence[str],
                 input_names: Sequence[str], *, jac_f: ArrayFn | None = None,
                 jac_g: ArrayFn | None = None, name: str | None = None) -> None:
        if not callable(f) or not callable(g):
            raise ControllerError("f and g must be callables")
        self.state_names = _names(state_names, "state_names")
        self.input_names = _names(input_names, "input_names")
        self.name = name or "plant"
        self._f, self._g = f, g
        self._jac_f, self._jac_g = jac_f, jac_g
        n, m = self.n, self.m
        _check_vectorised(f, n, (n,), "f")
        _check_vectorised(g, n, (n, m), "g")
        x = _probe_points(n)[1]
        if jac_f is not None:
            _call_checked(jac_f, x, (n, n), "jac_f")
        if jac_g is not None:
            _call_checked(jac_g, x, (n, n, m), "jac_g")

    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.state_names)

    @property
    def m(self) -> int:
        """Number of inputs."""
        return len(self.input_names)

    @property
    def raw(self) -> tuple[ArrayFn, ArrayFn]:
        """The unchecked callables ``(f, g)`` (for inner loops)."""
        return self._f, self._g

    def f(self, x: np.ndarray) -> np.ndarray:
        """Drift at ``x`` (``(n,)`` -> ``(n,)``, ``(N, n)`` -> ``(N, n)``)."""
        return np.asarray(self._f(np.asarray(x, dtype=float)), dtype=float)

    def g(self, x: np.ndarray) -> np.ndarray:
        """Input matrix at ``x`` (``(n,)`` -> ``(n, m)``, ``(N, n)`` -> ``(N, n, m)``)."""
        return np.asarray(self._g(np.asarray(x, dtype=float)), dtype=float)

    def xdot(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``f(x) + g(x) u``; ``x (n,), u (m,)`` or batches ``(N, n), (N, m)``."""
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        return self.f(x) + np.einsum("...ij,...j->...i", self.g(x), u)

    def jacobians(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(df/dx (n, n), dg/dx (n, n, m))`` at ``x``; ``dg[i, l, j] = d g_ij / d x_l``.

        Uses ``jac_f`` / ``jac_g`` when given, else central finite differences
        (:func:`finite_difference_jacobian`, about 1e-10 relative accuracy).
        """
        x = np.asarray(x, dtype=float)
        n, m = self.n, self.m
        jf = (np.asarray(self._jac_f(x), dtype=float) if self._jac_f is not None
              else finite_difference_jacobian(self._f, x, (n,)))
        jg = (np.asarray(self._jac_g(x), dtype=float) if self._jac_g is not None
              else finite_difference_jacobian(self._g, x, (n, m)))
        return jf, jg

    def linearize(self, x0: np.ndarray, u0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` of ``d(xdot) = A dx + B du`` at ``(x0, u0)`` (``u0`` default 0)."""
        x0 = np.asarray(x0, dtype=float)
        u0 = np.zeros(self.m) if u0 is None else np.asarray(u0, dtype=float).reshape(self.m)
        jf, jg = self.jacobians(x0)
        return jf + jg @ u0, self.g(x0)

    def __repr__(self) -> str:
        return (f"ControlAffine(name={self.name!r}, states={list(self.state_names)}, "
                f"inputs={list(self.input_names)})")


class _ReferenceStop(Exception):
    """Internal: the integration of a reference is abandoned (message says why)."""


class Reference:
    """A reference exosystem ``zdot = h(z)``, ``z(t0) = z0``, sampled in global mission time.

    Parameters
    ----------
    h : callable
        Vectorised like ``f`` of :class:`ControlAffine`.
    z0 : array_like, shape (n,)
    t0 : float
        The time at which ``z = z0``.
    name : str, optional
    jac_h : callable, optional
        ``z (n,) -> dh/dz (n, n)``; default finite differences.

    Notes
    -----
    General references are sampled by integrating with ``solve_ivp`` (DOP853,
    ``rtol=1e-11``, ``atol=1e-12``) on demand, forwards and backwards from ``t0``,
    and caching the dense solution.  :meth:`linear` references are sampled exactly
    with ``expm``.

    Examples
    --------
    >>> import numpy as np
    >>> r = Reference(lambda z: -z, [1.0], t0=1.0)
    >>> round(float(r.sample(2.0)[0]), 8) == round(float(np.exp(-1.0)), 8)
    True
    >>> Reference.constant([1.0, 2.0]).sample(np.array([0.0, 5.0]))
    array([[1., 2.],
           [1., 2.]])
    """

    def __init__(self, h: ArrayFn, z0: ArrayLike, t0: float = 0.0, *,
                 name: str | None = None, jac_h: ArrayFn | None = None,
                 _H: np.ndarray | None = None) -> None:
        if not callable(h):
            raise ControllerError("h must be a callable")
        z = np.asarray(z0, dtype=float).reshape(-1)
        if z.size == 0 or not np.all(np.isfinite(z)):
            raise ControllerError(f"reference z0 must be a non-empty finite vector, got {z.tolist()}")
        if not np.isfinite(t0):
            raise ControllerError(f"reference t0 must be finite, got {t0}")
        self._h = h
        self.z0 = z
        self.t0 = float(t0)
        self.name = name or "reference"
        self._jac_h = jac_h
        self._H = None if _H is None else np.asarray(_H, dtype=float)
        n = z.size
        if self._H is None:
            _check_vectorised(h, n, (n,), "h")
        self._fwd: tuple[float, Any] | None = None  # (t_end, OdeSolution)
        self._bwd: tuple[float, Any] | None = None

    # ------------------------------------------------------------------ constructors
    @classmethod
    def constant(cls, point: ArrayLike, *, name: str | None = None) -> "Reference":
        """A fixed point (regulation): ``h = 0``."""
        p = floats(point, "the point").reshape(-1)
        return cls.linear(np.zeros((p.size, p.size)), p, 0.0, name=name or "constant")

    @classmethod
    def linear(cls, H: ArrayLike, z0: ArrayLike, t0: float = 0.0, *,
               name: str | None = None) -> "Reference":
        """``zdot = H z``, sampled exactly as ``expm(H (t - t0)) z0``."""
        Hc = np.atleast_2d(floats(H, "H")).copy()
        z = floats(z0, "z0").reshape(-1)
        if Hc.shape != (z.size, z.size):
            raise ControllerError(f"H has shape {Hc.shape}; expected ({z.size}, {z.size}) to match z0")
        if not np.all(np.isfinite(Hc)):
            raise ControllerError("H must be finite")
        return cls(lambda z: z @ Hc.T, z, t0, name=name or "linear", jac_h=lambda z: Hc, _H=Hc)

    # ------------------------------------------------------------------ properties
    @property
    def dim(self) -> int:
        """Dimension of ``z``."""
        return self.z0.size

    @property
    def is_linear(self) -> bool:
        """True for :meth:`linear` and :meth:`constant` references."""
        return self._H is not None

    @property
    def H(self) -> np.ndarray | None:
        """The matrix of a linear reference, else None."""
        return None if self._H is None else self._H.copy()

    @property
    def raw(self) -> ArrayFn:
        """The unchecked callable ``h``."""
        return self._h

    def h(self, z: np.ndarray) -> np.ndarray:
        """``zdot`` at ``z`` (vectorised)."""
        return np.asarray(self._h(np.asarray(z, dtype=float)), dtype=float)

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        """``dh/dz (n, n)`` at ``z`` (given, exact for linear, else finite differences)."""
        z = np.asarray(z, dtype=float)
        if self._jac_h is not None:
            return np.asarray(self._jac_h(z), dtype=float)
        return finite_difference_jacobian(self._h, z, (self.dim,))

    # ------------------------------------------------------------------ sampling
    def _solve(self, t_end: float):
        calls = [0]
        max_calls = 12 * budget.REFERENCE_MAX_STEPS  # DOP853: 12 evaluations per step

        def rhs(t, z):
            calls[0] += 1
            if calls[0] > max_calls:
                raise _ReferenceStop(
                    f"reference {self.name!r} needs more than {budget.REFERENCE_MAX_STEPS:,} solver steps to "
                    f"integrate up to t = {t_end:.6g} s (it was at t = {t:.6g} s): it changes too fast to "
                    "follow (a huge angular speed or a stiff expression?); slow it down or shorten "
                    "simulation.horizon and the stage times")
            if calls[0] % 1000 == 0:
                budget.check_wall(f"the integration of reference {self.name!r}")
            out = np.asarray(self._h(z), dtype=float)
            if not np.all(np.isfinite(out)):
                raise _ReferenceStop(f"reference {self.name!r} is not finite at t = {t:.6g} s "
                                     f"(zdot = {np.round(out, 6).tolist()} at z = "
                                     f"{np.round(np.asarray(z, dtype=float), 6).tolist()}): its expression "
                                     "leaves its domain there (NaN or infinity)")
            return out

        try:
            with np.errstate(all="ignore"):
                sol = solve_ivp(rhs, (self.t0, t_end), self.z0, method="DOP853", rtol=1e-11,
                                atol=1e-12, dense_output=True)
        except _ReferenceStop as stop:
            raise ControllerError(str(stop)) from None
        if not sol.success:
            raise ControllerError(f"reference {self.name!r}: integration failed: {sol.message}")
        return sol.sol

    def sample(self, t: float | np.ndarray) -> np.ndarray:
        """``z(t)`` at global time ``t``: scalar -> ``(n,)``, array ``(T,)`` -> ``(T, n)``."""
        ts = floats(t, "the sample times t")
        scalar = ts.ndim == 0
        ts = ts.reshape(-1)
        if not np.all(np.isfinite(ts)):
            raise ControllerError("reference sample times must be finite")
        if self._H is not None:
            if not np.any(self._H):
                out = np.broadcast_to(self.z0, (ts.size, self.dim)).copy()
            else:
                out = self._sample_linear(ts - self.t0)
        else:
            out = np.empty((ts.size, self.dim))
            fw = ts >= self.t0
            if np.any(fw):
                hi = float(ts[fw].max())
                if self._fwd is None or self._fwd[0] < hi:
                    span = max(hi - self.t0, 2.0 * (self._fwd[0] - self.t0) if self._fwd else 0.0, 1e-9)
                    self._fwd = (self.t0 + span, self._solve(self.t0 + span))
                out[fw] = self._fwd[1](ts[fw]).T
            if np.any(~fw):
                lo = float(ts[~fw].min())
                if self._bwd is None or self._bwd[0] > lo:
                    span = max(self.t0 - lo, 2.0 * (self.t0 - self._bwd[0]) if self._bwd else 0.0)
                    self._bwd = (self.t0 - span, self._solve(self.t0 - span))
                out[~fw] = self._bwd[1](ts[~fw]).T
        return out[0] if scalar else out

    def _sample_linear(self, dt: np.ndarray) -> np.ndarray:
        """``expm(H dt) z0`` for many ``dt``: through the eigendecomposition of ``H`` when it is
        well conditioned (checked once against ``expm`` at ``dt = 1`` and ``dt = 10``, and at
        the largest ``|dt|`` of each call), else one ``expm`` per time."""
        H = self._H
        if H is None:
            raise ControllerError("internal: _sample_linear called on a reference that is not linear")
        if not hasattr(self, "_eig"):
            w, V = np.linalg.eig(H)
            self._eig: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
            if np.linalg.cond(V) < 1e6:
                cz = np.linalg.solve(V, self.z0.astype(complex))
                self._eig = (w, V, cz)
                for d in (1.0, 10.0):
                    if not self._eig_ok(np.array([d]))[0]:
                        self._eig = None
                        break
        if self._eig is not None:
            ok, out = self._eig_ok(dt, check=dt.size > 8)
            if ok:
                return out
        return scipy.linalg.expm(H[None, :, :] * dt[:, None, None]) @ self.z0

    def _eig_ok(self, dt: np.ndarray, check: bool = True) -> tuple[bool, np.ndarray]:
        if self._eig is None or self._H is None:
            raise ControllerError("internal: _eig_ok called without an eigendecomposition")
        w, V, cz = self._eig
        out = (np.exp(np.outer(dt, w)) * cz) @ V.T
        if not check:
            return True, out.real
        j = int(np.argmax(np.abs(dt)))
        ref = scipy.linalg.expm(self._H * dt[j]) @ self.z0
        scale = max(1.0, float(np.abs(ref).max()))
        good = bool(np.all(np.abs(out[j].real - ref) <= 1e-11 * scale) and
                    np.all(np.abs(out.imag) <= 1e-11 * max(1.0, float(np.abs(out.real).max()))))
        return good, out.real

    def __repr__(self) -> str:
        kind = "linear" if self.is_linear else "general"
        return f"Reference(name={self.name!r}, {kind}, dim={self.dim}, t0={self.t0})"
