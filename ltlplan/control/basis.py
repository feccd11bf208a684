"""Critic bases ``phi_c(X)`` for ``V_hat = theta_c^T phi_c(X)``, ``X = [e_s; z_s]``.

* :class:`QuadraticBasis` -- all monomials of degree 2 in a subset of the coordinates of
  ``X`` (default: all of them), vectorised with index arrays.
* :class:`CallableBasis` -- any basis from two callables (value and Jacobian).

``basis="quadratic"`` (the default of the learner) is ``QuadraticBasis`` over all of
``X``; ``basis="quadratic-error"`` over ``e_s`` only.

Examples
--------
>>> import numpy as np
>>> b = QuadraticBasis(2, labels=["x1", "x2"])
>>> b.labels
('x1^2', 'x1*x2', 'x2^2')
>>> b.phi(np.array([1.0, 2.0]))
array([1., 2., 4.])
>>> b.jac(np.array([1.0, 2.0]))
array([[2., 0.],
       [2., 1.],
       [0., 4.]])
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..errors import ControllerError

__all__ = ["Basis", "QuadraticBasis", "CallableBasis"]


class Basis:
    """Interface of a critic basis on ``R^dim`` with ``size`` functions.

    Subclasses provide ``phi``, ``jac``; the others have generic implementations.
    """

    dim: int
    size: int
    labels: tuple[str, ...]

    def phi(self, X: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        """``phi(X)``: ``(dim,) -> (size,)`` (batch ``(N, dim) -> (N, size)``)."""
        raise NotImplementedError

    def jac(self, X: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        """``d phi / d X`` at one point: ``(size, dim)``."""
        raise NotImplementedError

    def omega(self, X: np.ndarray, Xdot: np.ndarray, gamma: float) -> np.ndarray:
        """``dphi(X) Xdot - gamma phi(X)`` (size,)."""
        return self.jac(X) @ Xdot - gamma * self.phi(X)

    def grad(self, X: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """``dV/dX = dphi(X)^T theta`` (dim,)."""
        return self.jac(X).T @ theta

    def input_features(self, X: np.ndarray, Ga: np.ndarray) -> np.ndarray:
        """``Ga^T dphi(X)^T`` (m, size) for ``Ga = G_aug(X)`` (dim, m)."""
        return Ga.T @ self.jac(X).T

    def check(self, dim: int) -> None:
        """Raise ControllerError if the basis is not defined on ``R^dim``."""
        if self.dim != dim:
            raise ControllerError(f"critic basis has dimension {self.dim} but the augmented state "
                                  f"X = [e_s; z_s] has dimension {dim}")


class QuadraticBasis(Basis):
    """Monomials ``X_i X_j`` (``i <= j``, both in ``indices``) on ``R^dim``.

    Parameters
    ----------
    dim : int
        Dimension of ``X``.
    indices : sequence of int, optional
        Coordinates used (default all).
    labels : sequence of str, optional
        Names of the ``dim`` coordinates (default ``X1``...).
    """

    def __init__(self, dim: int, indices: Sequence[int] | None = None,
                 labels: Sequence[str] | None = None) -> None:
        self.dim = int(dim)
        idx = np.arange(self.dim) if indices is None else np.asarray(indices, dtype=int)
        if idx.size == 0 or np.any(idx < 0) or np.any(idx >= self.dim) or len(set(idx.tolist())) != idx.size:
            raise ControllerError(f"QuadraticBasis: bad indices {list(idx)} for dimension {self.dim}")
        self.indices = idx
        I, J = np.triu_indices(idx.size)
        self.I, self.J = idx[I], idx[J]
        self.size = self.I.size
        names = list(labels) if labels is not None else [f"X{i + 1}" for i in range(self.dim)]
        if len(names) != self.dim:
            raise ControllerError(f"QuadraticBasis: {len(names)} labels for dimension {self.dim}")
        self.coord_labels = tuple(names)
        self.labels = tuple(f"{names[i]}^2" if i == j else f"{names[i]}*{names[j]}"
                            for i, j in zip(self.I, self.J))
        self._rows = np.arange(self.size)
        self._diag = self.I == self.J

    def phi(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        return X[..., self.I] * X[..., self.J]

    def jac(self, X: np.ndarray) -> np.ndarray:
        out = np.zeros((self.size, self.dim))
        np.add.at(out, (self._rows, self.I), X[self.J])
        np.add.at(out, (self._rows, self.J), X[self.I])
        return out

    def omega(self, X: np.ndarray, Xdot: np.ndarray, gamma: float) -> np.ndarray:
        XI, XJ = X[self.I], X[self.J]
        return XI * Xdot[self.J] + XJ * Xdot[self.I] - gamma * (XI * XJ)

    def matrix(self, theta: np.ndarray) -> np.ndarray:
        """Symmetric ``P`` with ``theta^T phi(X) = X^T P X``."""
        P = np.zeros((self.dim, self.dim))
        half = np.where(self._diag, theta, 0.5 * theta)
        P[self.I, self.J] = half
        P[self.J, self.I] = half
        return P

    def weights_from_matrix(self, P: np.ndarray) -> np.ndarray:
        """``theta`` with ``theta^T phi(X) = X^T P X`` restricted to ``indices``
        (diagonal terms ``P_ii``, cross terms ``2 P_ij``)."""
        P = 0.5 * (P + P.T)
        return np.where(self._diag, P[self.I, self.J], 2.0 * P[self.I, self.J])

    def grad(self, X: np.ndarray, theta: np.ndarray) -> np.ndarray:
        return 2.0 * (self.matrix(theta) @ X)

    def input_features(self, X: np.ndarray, Ga: np.ndarray) -> np.ndarray:
        # [j, p] = Ga[I_p, j] X[J_p] + Ga[J_p, j] X[I_p]
        return (Ga[self.I, :] * X[self.J, None] + Ga[self.J, :] * X[self.I, None]).T


class CallableBasis(Basis):
    """A basis from callables.

    Parameters
    ----------
    phi : callable
        ``(dim,) -> (size,)``; batches ``(N, dim) -> (N, size)`` if used for evaluation on grids.
    jac : callable
        ``(dim,) -> (size, dim)``.
    labels : sequence of str
    dim : int

    Examples
    --------
    >>> import numpy as np
    >>> b = CallableBasis(lambda X: X**2, lambda X: np.diag(2 * X), ["a", "b"], 2)
    >>> b.omega(np.array([1.0, 1.0]), np.array([1.0, 0.0]), 0.0)
    array([2., 0.])
    """

    def __init__(self, phi: Callable[[np.ndarray], np.ndarray], jac: Callable[[np.ndarray], np.ndarray],
                 labels: Sequence[str], dim: int) -> None:
        self._phi, self._jac = phi, jac
        self.labels = tuple(str(s) for s in labels)
        self.size = len(self.labels)
        self.dim = int(dim)
        x = np.linspace(0.1, 0.3, self.dim)
        v = np.asarray(phi(x), dtype=float)
        j = np.asarray(jac(x), dtype=float)
        if v.shape != (self.size,) or j.shape != (self.size, self.dim):
            raise ControllerError(f"CallableBasis: phi gave shape {v.shape} and jac {j.shape}; "
                                  f"expected ({self.size},) and ({self.size}, {self.dim})")

    def phi(self, X: np.ndarray) -> np.ndarray:
        return np.asarray(self._phi(np.asarray(X, dtype=float)), dtype=float)

    def jac(self, X: np.ndarray) -> np.ndarray:
        return np.asarray(self._jac(np.asarray(X, dtype=float)), dtype=float)
