"""The simulation's mutable state, as dataclasses: what a sample holds until the next one.

:class:`Held` is what the event handler of the actor-critic's simulation writes at a sample and
the vector field, the trigger and the holds read until the next sample (it replaces a dict of
32 string keys: a misspelt field is now an ``AttributeError``, not a silent new key).
:class:`StepOutputs` is what the last evaluation of the vector field computed besides the
derivative (recorded at every accepted step).

Examples
--------
>>> import numpy as np
>>> h = Held.initial(np.zeros(2), 1, 2, lam=3.0, t0=0.0)
>>> h.mode, h.L is None, h.rho2, h.th_app is h.th_u
('learned', True, inf, True)
>>> h.rule()
'lipschitz'
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Held", "StepOutputs"]


@dataclass(eq=False)
class Held:
    """What is held between two samples (set at a sample, read until the next).

    The sample
        ``X`` the sampled ``[e_s; z_s]``; ``e`` the held error (zero in the dead zone);
        ``v``, ``u``, ``R`` the held policy's unsaturated output, input and input cost;
        ``u_c``, ``R_c`` the learned actor's (they differ only while the Simplex backup is
        applied: the critic evaluates the learned actor); ``ud``, ``lam`` the feedforward and
        the bound of ``mu`` at the sample; ``v_app`` the unsaturated output applied (the
        safeguard's push-back in the guard); ``sigma`` the exploration's scale.
    The actor
        ``th_u`` the learned actor's weights, ``th_app`` the applied ones (``th_u`` itself, or
        the backup's), ``mode`` ``"learned"`` or ``"backup"``, ``t_a`` the time of the actor's
        last update; ``Pa``, ``Pc`` the first ``k`` rows of the quadratic actor's matrix of the
        applied and of the learned weights (None: not a quadratic critic-basis actor).
    The trigger
        ``trigger`` the armed rule (:mod:`ltlplan.control.triggers`); ``L``, ``rho2``, ``tH`` the
        Lipschitz rule's bound, the squared radius and the horizon where it was measured;
        ``r0`` the model rule's scale (the running cost at the sample).
    The holds
        ``qf``, ``ball`` the practical zone's floor and whether the sample is in it; ``follow``
        the held policy follows the live reference (``hold="reference"``); ``pred``, ``tP``,
        ``pgoal`` the model-based hold's prediction (a dense solution), its end and whether it
        is certified on the goal (else on the safe set alone); ``slide``, ``v_pol``,
        ``slide_q`` the sliding hold's components, the previous sample's policy output and the
        error cost at its sample; ``guard`` the face guard is pushing back.
    """

    X: np.ndarray | None
    v: np.ndarray
    u: np.ndarray
    R: float
    th_u: np.ndarray
    v_app: np.ndarray
    sigma: float
    guard: bool
    L: Any  # float, or None before the Lipschitz rule measured it
    rho2: float
    ud: np.ndarray
    lam: Any
    u_c: np.ndarray
    R_c: float
    qf: float
    ball: bool
    t_a: float
    e: np.ndarray
    Pa: np.ndarray | None
    Pc: np.ndarray | None
    tH: float
    follow: bool
    pred: Any
    tP: float
    r0: float
    pgoal: bool
    slide: np.ndarray | None
    v_pol: np.ndarray
    slide_q: float
    mode: str = "learned"
    trigger: Any = None  # the armed rule (a Trigger); None before a rule is armed or under `pred`
    th_app: Any = field(default_factory=lambda: np.zeros(0))  # ndarray (set by initial)

    @classmethod
    def initial(cls, th_u0: np.ndarray, m: int, k: int, lam: Any, t0: float,
                th_backup: np.ndarray | None = None) -> "Held":
        """The state before the first sample: nothing held, the backup applied if there is one."""
        zero_m = np.zeros(m)
        held = cls(X=None, v=zero_m, u=zero_m, R=0.0, th_u=np.asarray(th_u0).astype(float).copy(),
                   v_app=zero_m, sigma=1.0, guard=False, L=None, rho2=math.inf, ud=zero_m, lam=lam,
                   u_c=zero_m, R_c=0.0, qf=0.0, ball=False, t_a=t0, e=np.zeros(k),
                   Pa=None, Pc=None, tH=math.inf, follow=False, pred=None, tP=math.inf, r0=1.0,
                   pgoal=True, slide=None, v_pol=zero_m, slide_q=1.0)
        held.mode = "backup" if th_backup is not None else "learned"
        held.th_app = th_backup if th_backup is not None else held.th_u
        return held

    def rule(self) -> str:
        """The rule of the current sample, as recorded in ``LearningResult.event_rule``."""
        return ("guard" if self.guard else "predict" if self.pred is not None else
                "zone" if self.ball else "sliding" if self.slide is not None else
                self.trigger.name if self.trigger is not None else "lipschitz")


@dataclass(eq=False)
class StepOutputs:
    """What the last evaluation of the vector field computed besides the derivative: the
    applied input ``u``, the actor's input ``u_hat`` and the Bellman residual ``ec``."""

    u: np.ndarray
    u_hat: np.ndarray
    ec: float = 0.0
