"""The LQR warm start: the discounted Riccati solution at the stage's reference (or the centre
of the safe set), mapped onto the critic's basis (:func:`lqr_warm_start`, :func:`weights_from_P`).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .barrier import TransformedDynamics
from .basis import Basis, QuadraticBasis

__all__ = ["lqr_warm_start", "weights_from_P"]


def _care(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray | None:
    try:
        P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    except (np.linalg.LinAlgError, ValueError):
        return None
    if not np.all(np.isfinite(P)):
        return None
    return 0.5 * (P + P.T)


def lqr_warm_start(dyn: TransformedDynamics, Qm: np.ndarray, gamma: float, gamma1: float,
                   X0: np.ndarray | None = None, *, error_only: bool = False
                   ) -> tuple[np.ndarray, np.ndarray, str | None]:
    """``(P_aug, K, note)`` from ``CARE(A - gamma/2 I, B, diag(Q, 0), gamma1 I)`` at ``X0``.

    ``A, B`` linearise ``F_aug, G_aug`` at ``X0`` (central differences; default ``X = 0``, the
    centre of the safe set).  The controller passes the stage's reference, ``X0 = [0; z_s(t0)]``
    (``warm_start_at: reference``): that is where the closed loop has to be stable.  With
    :class:`~ltlplan.control.feedforward.FeedforwardDynamics` the drift includes ``G u_d``, so this
    is the linearisation of the error dynamics under ``u = u_d + mu``.  ``error_only`` (the
    controller sets it with feedforward at the reference): ``P = diag(P_e, 0)`` from the error
    block alone.  On an exactly trackable reference the optimal ``mu`` is 0 at ``e_s = 0`` for
    every ``z_s``, so the value has no ``z_s`` terms; the coupling ``dF_e/dz_s`` of the
    linearisation comes only from directions to references that cannot be held (e.g. a constant
    pendulum reference with ``omega != 0``), and a gain on ``z_s`` would bias ``mu`` at the
    reference.  (``A`` is block triangular and ``B`` has no ``z_s`` rows, so ``P_e`` is also the
    error block of the augmented solution.)  Otherwise, if the augmented problem has no
    stabilising solution (e.g. ``gamma = 0`` with a constant reference), the error block alone is
    used and ``note`` says so.
    ``K = B^T P / gamma1`` (``v = -K X``).

    Examples
    --------
    A damped pendulum held at ``theta = 2`` (past horizontal) in the box ``|theta|, |omega| <= 4``:
    the gain linearised at the reference stabilises it there, the one at the box's centre does not.

    >>> import numpy as np
    >>> from ltlplan.control.base import TrackingProblem
    >>> from ltlplan.control.feedforward import FeedforwardDynamics
    >>> from ltlplan.systems import ControlAffine, Polytope, Reference
    >>> pend = ControlAffine(lambda x: np.stack([x[..., 1], -np.sin(x[..., 0]) - 0.2 * x[..., 1]], -1),
    ...                      lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)).copy(),
    ...                      ["th", "om"], ["u"])
    >>> dyn = FeedforwardDynamics(TrackingProblem(pend, Reference.constant([2.0, 0.0]),
    ...                                           Polytope.box([-4, -4], [4, 4])))
    >>> X0 = np.concatenate([np.zeros(2), dyn.transform.to_s(np.array([2.0, 0.0]))])
    >>> def worst(K):  # largest real part of the closed loop's eigenvalues at the reference
    ...     A, B = dyn.linearize_aug(X0)
    ...     return float(np.linalg.eigvals(A[:2, :2] - B[:2] @ K[:, :2]).real.max())
    >>> worst(lqr_warm_start(dyn, np.eye(2), 0.1, 1.0, X0)[1]) < 0
    True
    >>> worst(lqr_warm_start(dyn, np.eye(2), 0.1, 1.0)[1]) > 0
    True
    """
    k = dyn.k
    A, B = dyn.linearize_aug(X0)
    where = "X = 0" if X0 is None or not np.any(X0) else "the reference"
    Qa = np.zeros((2 * k, 2 * k))
    Qa[:k, :k] = Qm
    R = gamma1 * np.eye(dyn.m)
    note = None
    P = None if error_only else _care(A - 0.5 * gamma * np.eye(2 * k), B, Qa, R)
    if P is None:
        Pe = _care(A[:k, :k] - 0.5 * gamma * np.eye(k), B[:k], Qm, R)
        P = np.zeros((2 * k, 2 * k))
        if Pe is None:
            note = f"lqr warm start: no stabilising Riccati solution at {where}; started from zero weights"
        else:
            P[:k, :k] = Pe
            if not error_only:
                note = ("lqr warm start: augmented Riccati equation has no stabilising solution "
                        "(reference modes undamped?); used the error block only")
    K = B.T @ P / gamma1
    return P, K, note


def weights_from_P(basis: Basis, P: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The critic weights of the value ``X^T P X`` (exact for a quadratic basis, else a
    least-squares fit on samples around the origin)."""
    if isinstance(basis, QuadraticBasis):
        return basis.weights_from_matrix(P)
    # least-squares fit of X^T P X on samples around the origin
    Xs = rng.normal(size=(max(200, 10 * basis.size), basis.dim))
    Phi = np.stack([basis.phi(x) for x in Xs])
    target = np.einsum("ni,ij,nj->n", Xs, P, Xs)
    return np.linalg.lstsq(Phi, target, rcond=None)[0]
