"""The plant as the actor-critic's simulation evaluates it: barrier coordinates, the input map
and the input cost, specialised once per run for speed (the hot path of every solver stage).

:class:`PlantModel` is built from a resolved set-up (:class:`~ltlplan.control.setup.Setup`) and offers the
maps the parts share: ``x, D(s)`` from ``s`` (:meth:`~PlantModel.xD_of_s`), the vector field
terms :meth:`~PlantModel.plant_terms` (``F, G, z_s', e_s, X, h(z)``), the applied input
``u = u_d + lam_mu tanh(v / lam_mu)`` (:meth:`~PlantModel.applied`) and its cost ``R``
(:meth:`~PlantModel.Rcost`), the critic's regressor ``omega`` (:meth:`~PlantModel.omega_of`) and
the held actor's output at ``[e_k; z_s]`` (:meth:`~PlantModel.v_tilde`).  The simulation's
state vector starts ``y = [s; z; ...]`` (``s``: ``k`` barrier coordinates, ``z``: the ``n``
reference states).

Examples
--------
>>> import numpy as np
>>> from ltlplan.control import TrackingProblem
>>> from ltlplan.control.actor_critic import BarrierActorCritic
>>> from ltlplan.systems import Polytope, Reference, get_model
>>> prob = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]),
...                        Polytope.box([-3, -3], [3, 3]))
>>> P = PlantModel(BarrierActorCritic(tracking="paper")._setup(prob))
>>> s = P.T.to_s(np.array([1.0, -1.0]))
>>> x, Ds = P.xD_of_s(s)
>>> bool(np.allclose(x, [1.0, -1.0])), bool(np.allclose(Ds, P.T.D(s)))
(True, True)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .basis import QuadraticBasis
from .feedforward import FeedforwardDynamics
from .setup import Setup

__all__ = ["PlantModel"]

_LOG2 = 0.6931471805599453


class PlantModel:
    """The maps of the plant in barrier coordinates for one run (see the module notes).

    Parameters
    ----------
    S : Setup
        The controller's resolved set-up (transformation, dynamics, ``Q``, basis, ``lambda``).
    """

    def __init__(self, S: Setup) -> None:
        T, dyn = S.T, S.dyn
        self.S, self.T, self.dyn = S, T, dyn
        k, n, m = S.k, S.n, S.m
        self.k, self.n, self.m = k, n, m
        self.A, self.r, self.pinv = T.A, T.r, T.pinv
        self.ident = T.identity
        self.allb = self.ident or T.all_barrier
        # barrier rows come first; the rest are identity rows
        self.kb = k if self.ident else T.k_barrier
        self.cb, self.Cb = (T.c, T.C) if self.ident else (T._cb, T._Cb)
        self.cC = self.cb * self.Cb
        self.cCcmC = self.cb * self.Cb * (self.cb - self.Cb)
        self.CmC = self.Cb - self.cb
        self.f, self.g, self.hfun = dyn._f, dyn._g, dyn._h
        self.Qm = S.Qm
        self.gamma, self.gamma1, self.lam = S.gamma, S.gamma1, S.lam
        self.ff = S.feedforward
        self.basis = S.basis
        self.quad = isinstance(S.basis, QuadraticBasis)
        if isinstance(S.basis, QuadraticBasis):
            self.BI, self.BJ = S.basis.I, S.basis.J
        self.zero_m = np.zeros(m)
        self._ud_z: Any = None
        self._ud: Any = self.zero_m
        Qm = self.Qm
        self.Q_diag = np.diag(Qm).copy() if np.count_nonzero(Qm - np.diag(np.diag(Qm))) == 0 else None
        self.eyeA = (not self.ident) and k == n and np.array_equal(self.A, np.eye(n))
        self.i_s, self.i_z = slice(0, k), slice(k, k + n)

    # -------------------------------------------------------------- inputs and their cost
    def ud_of(self, z: np.ndarray) -> np.ndarray:
        """u_d(z), cached for the last z (a constant reference is evaluated once)."""
        if self._ud_z is None or not np.array_equal(self._ud_z, z):
            dyn = self.dyn
            assert isinstance(dyn, FeedforwardDynamics)  # u_d is only asked for with feedforward
            self._ud_z, self._ud = z.copy(), dyn.u_d(z)
        return self._ud

    def lam_of(self, ud: np.ndarray) -> Any:
        """The bound of mu: lambda - |u_d| (floored), or lambda."""
        lam = self.lam
        if lam is None or not self.ff:
            return lam
        return np.maximum(lam - np.abs(ud), 1e-3 * lam)

    def sat(self, v: np.ndarray, lv: Any) -> np.ndarray:
        """``lv tanh(v / lv)`` (``v`` itself for ``lv`` None)."""
        if lv is None:
            return v
        if self.m == 1 and not self.ff:
            return np.array([lv * math.tanh(float(v[0]) / lv)])
        return lv * np.tanh(v / lv)

    def applied(self, v: np.ndarray, ud: np.ndarray, lv: Any) -> np.ndarray:
        """The input applied for ``v``: ``u_d + lam_mu tanh(v / lam_mu)`` with feedforward, else
        ``lam tanh(v / lam)``."""
        return self.sat(v, lv) + ud if self.ff else self.sat(v, lv)

    def Rcost(self, v: np.ndarray, lv: Any) -> float:
        """The input cost ``R`` of ``u = lv tanh(v / lv)`` (``gamma1 v^T v`` for ``lv`` None)."""
        gamma1 = self.gamma1
        if lv is None:
            return gamma1 * float(v @ v)
        if self.m == 1 and not self.ff:
            a = abs(float(v[0])) / lv
            # a tanh a - log cosh a, with log cosh a = a + log1p(e^{-2a}) - log 2
            return 2.0 * gamma1 * lv * lv * (a * math.tanh(a) - a - math.log1p(math.exp(-2.0 * a)) + _LOG2)
        a = v / lv
        return 2.0 * gamma1 * float((lv * lv * (a * np.tanh(a) - np.logaddexp(a, -a) + _LOG2)).sum())

    # -------------------------------------------------------------- coordinates
    def xD_of_s(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """x, D(s).  b^{-1} is evaluated directly with e^s: inside the loop |s| < s_max <= 36
        on barrier rows (trial stages beyond overflow to inf and are rejected); identity rows
        (free states) pass through."""
        allb, kb, cb, Cb = self.allb, self.kb, self.cb, self.Cb
        sb = s if allb else s[:kb]
        E = np.exp(sb)
        den = Cb - cb * E
        qb = self.cC * (1.0 - E) / den
        Dsb = den * den / (self.cCcmC * E)
        if allb:
            q, Ds = qb, Dsb
        else:
            q = s.copy()
            q[:kb] = qb
            Ds = np.ones(self.k)
            Ds[:kb] = Dsb
        return (q - self.r if self.eyeA else self.pinv @ (q - self.r)), Ds

    def G_from(self, x: np.ndarray, Ds: np.ndarray | None) -> np.ndarray:
        """``G = D(s) A g(x)`` from the plant point and the barrier map's derivative."""
        gx = self.g(x)
        if self.ident:
            return gx
        assert Ds is not None  # D(s) exists off the identity transformation
        return Ds[:, None] * gx if self.eyeA else Ds[:, None] * (self.A @ gx)

    def coords(self, s: np.ndarray, z: np.ndarray) -> tuple[Any, Any, Any, Any]:
        """x, D(s), z_s, D(z_s) (:meth:`xD_of_s` for the state)."""
        if self.ident:
            return s, None, z, None
        cb, Cb, CmC, kb = self.cb, self.Cb, self.CmC, self.kb
        x, Ds = self.xD_of_s(s)
        zq = z + self.r if self.eyeA else self.A @ z + self.r
        if self.allb:
            zs = np.log1p(-zq / cb) - np.log1p(-zq / Cb)
            Dz = CmC / ((zq - cb) * (Cb - zq))
        else:
            zb = zq[:kb]
            zs = zq.copy()
            zs[:kb] = np.log1p(-zb / cb) - np.log1p(-zb / Cb)
            Dz = np.ones(self.k)
            Dz[:kb] = CmC / ((zb - cb) * (Cb - zb))
        return x, Ds, zs, Dz

    def plant_terms(self, s: np.ndarray, z: np.ndarray) -> tuple[Any, Any, Any, Any, Any, Any]:
        """``F, G`` (in s), the reference's ``z_s'``, ``e_s``, ``X`` and ``h(z)``."""
        x, Ds, zs, Dz = self.coords(s, z)
        fx = self.f(x)
        gx = self.g(x)
        hz = self.hfun(z)
        if self.ident:
            F, G, zsd = fx, gx, hz
        elif self.eyeA:
            F = Ds * fx
            G = Ds[:, None] * gx
            zsd = Dz * hz
        else:
            A = self.A
            F = Ds * (A @ fx)
            G = Ds[:, None] * (A @ gx)
            zsd = Dz * (A @ hz)
        e = s - zs
        return F, G, zsd, e, np.concatenate((e, zs)), hz

    def X_at(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``X = [e_s; z_s]`` and ``e_s`` of the state vector ``y = [s; z; ...]``."""
        s = y[self.i_s]
        z = y[self.i_z]
        if self.ident:
            zs = z
        else:
            cb, Cb, kb = self.cb, self.Cb, self.kb
            zq = z + self.r if self.eyeA else self.A @ z + self.r
            if self.allb:
                zs = np.log1p(-zq / cb) - np.log1p(-zq / Cb)
            else:
                zs = zq.copy()
                zs[:kb] = np.log1p(-zq[:kb] / cb) - np.log1p(-zq[:kb] / Cb)
        return np.concatenate((s - zs, zs)), s - zs

    def sbar_max(self, y: np.ndarray) -> float:
        """The largest ``|s_i|`` over the barrier rows of ``y = [s; ...]``."""
        sb = y[self.i_s] if self.allb else y[self.i_s][:self.kb]
        return float(np.max(np.abs(sb)))

    # -------------------------------------------------------------- cost and value
    def eQe_of(self, e: np.ndarray) -> float:
        """``e^T Q e``."""
        Q_diag = self.Q_diag
        return float(Q_diag @ (e * e)) if Q_diag is not None else float(e @ self.Qm @ e)

    def omega_of(self, X: np.ndarray, Xd: np.ndarray) -> np.ndarray:
        """``dphi Xd - gamma phi``: ``w @ omega_of(X, Xd)`` is ``Vdot - gamma V`` of ``V = w^T phi``."""
        if self.quad:
            XI, XJ = X[self.BI], X[self.BJ]
            return XI * Xd[self.BJ] + XJ * Xd[self.BI] - self.gamma * (XI * XJ)
        return self.basis.omega(X, Xd, self.gamma)

    def v_tilde(self, Xt: np.ndarray, th: np.ndarray, Pk: np.ndarray | None) -> np.ndarray:
        """The unsaturated policy of the weights ``th`` at ``X~ = [e_k; z_s]``, its features
        (``G``) at the predicted state ``s~ = e_k + z_s``.  For the quadratic critic-basis actor
        ``v = -G(s~)^T (P X~)_{1..k} / gamma1`` with ``Pk`` the first k rows of ``P``."""
        if Pk is not None:
            k = self.k
            xt, Dt = self.xD_of_s(Xt[:k] + Xt[k:]) if not self.ident else (Xt[:k] + Xt[k:], None)
            return -(self.G_from(xt, Dt).T @ (Pk @ Xt)) / self.gamma1
        return self.S.actor_features(Xt) @ th
