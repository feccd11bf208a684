"""The face guard (``safety_guard``, event sampling): near a face of the safe set the held input
becomes the saturated push-back input, the one that decreases ``sum s_i^2`` over the rows near
their face fastest, until every ``|s_i| < safety_guard - 1``; exploration fades out before
(its scale falls from 1 at ``|s_i| <= safety_guard - 2`` to 0 at ``safety_guard - 1``).
"""

from __future__ import annotations

import numpy as np

from ..plant import PlantModel
from ..state import Held

__all__ = ["FaceGuard"]


class FaceGuard:
    """The guard of one run: :meth:`sample` at every sample, :meth:`condition` along the solution.

    Parameters
    ----------
    plant : PlantModel
    held : Held
        ``held.guard`` says whether the guard pushes back (written by :meth:`sample`).
    s_guard : float
        ``|s_i|`` at which the guard takes over (``safety_guard``).
    lam : float
        The input bound (the push-back input is ``0.99 lam`` per input).

    Examples
    --------
    A double integrator's position row (no direct input: the push-back acts through the
    velocity): at ``s = (5.2, 0)`` the input that decreases ``s_1 s_1'`` fastest is negative.

    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> dyn = SimpleNamespace(G=lambda s: np.array([[0.0], [1.0]]),
    ...                       F=lambda s: np.array([s[1], 0.0]))
    >>> plant = SimpleNamespace(dyn=dyn, kb=2, i_s=slice(0, 2), sbar_max=lambda y: float(np.abs(y[:2]).max()))
    >>> held = SimpleNamespace(guard=False)
    >>> v, sig = FaceGuard(plant, held, s_guard=5.0, lam=2.0).sample(np.array([5.2, 0.0]))
    >>> held.guard, bool(v[0] < 0), sig
    (True, True, 0.0)
    """

    #: the guard re-samples its push-back direction every 0.05 in s
    RHO2 = 0.05 ** 2
    #: ``u = -0.99 lam sign(w)``: ``tanh(2.6466524123622457) = 0.99``
    PUSH = 2.6466524123622457

    def __init__(self, plant: PlantModel, held: Held, *, s_guard: float, lam: float) -> None:
        self.plant, self.held = plant, held
        self.s_guard, self.lam = s_guard, lam
        self.s_release = s_guard - 1.0
        self.s_fade0 = s_guard - 2.0
        self.n_samples = 0          # samples that held the push-back input

    def sample(self, y: np.ndarray) -> tuple[np.ndarray | None, float]:
        """``(v, scale)``: the push-back's unsaturated output (None: not in the guard) and the
        exploration's scale at the sample ``y``; sets ``held.guard``."""
        P, held = self.plant, self.held
        s_guard, s_release, s_fade0 = self.s_guard, self.s_release, self.s_fade0
        sm = P.sbar_max(y)
        in_guard = sm >= s_guard * (1.0 - 1e-9) or (held.guard and sm > s_release)
        held.guard = in_guard
        if not in_guard:
            return None, min(1.0, max(0.0, (s_release - sm) / (s_release - s_fade0)))
        kb, i_s, dyn = P.kb, P.i_s, P.dyn
        sb = y[i_s][:kb]
        act = np.abs(sb) > s_release
        G_full = dyn.G(y[i_s])
        Gb = G_full[:kb]
        w = sb[act] @ Gb[act]
        # rows the input does not reach directly (G_i = 0: relative degree 2, a position
        # row of a double integrator): push back through the velocity, d/dt of
        # sum s_i s_i' over those rows, whose input term is s_i (dF_i/ds G)
        scale = float(np.abs(sb[act]).sum() * max(np.abs(Gb).max(), 1e-300))
        flat = np.abs(w) <= 1e-9 * scale
        if flat.any():
            s_now = y[i_s]
            hG = 1e-6 * max(1.0, float(np.abs(s_now).max()))
            for j in np.flatnonzero(flat):
                col = G_full[:, j] / max(float(np.abs(G_full[:, j]).max()), 1e-300)
                dF = (dyn.F(s_now + hG * col) - dyn.F(s_now - hG * col)) / (2.0 * hG)
                w[j] = sb[act] @ dF[:kb][act]
        self.n_samples += 1
        return -self.lam * self.PUSH * np.sign(w), 0.0

    def condition(self, y: np.ndarray) -> float:
        """``> 0``: a barrier coordinate reached the guard (an event)."""
        return self.plant.sbar_max(y) - self.s_guard

    def active_condition(self, y: np.ndarray, dd: float) -> float:
        """While pushing back: ``> 0`` once the state moved ``0.05`` from the sample (a new
        direction) or left the band (``max |s_i| < safety_guard - 1``)."""
        return max(dd - self.RHO2, self.s_release - self.plant.sbar_max(y))
