"""What every event rule is: :class:`Trigger`, and the :class:`TriggerContext` it reads.

A rule is armed at a sample (:meth:`Trigger.arm`: it measures what it needs there, e.g. a
Lipschitz bound) and then evaluated along the solution (:meth:`Trigger.condition`, ``> 0``: the
held input must go; the simulation locates the first crossing of zero with the solver's dense
output).  :meth:`Trigger.slack` is the rule's slack (``>= 0``: keep the input), the input of
Girard's dynamic filter ``eta' = -rate eta + slack`` (``dynamic_theta``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, ClassVar

import numpy as np

from ..plant import PlantModel
from ..state import Held

__all__ = ["Trigger", "TriggerContext"]


@dataclass(eq=False)
class TriggerContext:
    """What a rule reads besides the state: the plant, the held sample and the settings.

    ``held_live(X, z)`` is the held policy now, ``(v, u, R, u_c, R_c, ud, lam_mu)``
    (``hold="reference"``: the held actor at ``[e_k; z_s(t)]``; else the sampled values);
    ``events`` the sample times so far; ``explore(t)`` the probing signal (or None).
    """

    plant: PlantModel
    held: Held
    held_live: Callable[[np.ndarray, np.ndarray], tuple]
    events: list
    gamma1: float
    beta: float
    floor: float
    hold_ref: bool
    model_decrease: float = 0.8
    dyn_on: bool = False
    dyn_theta: float = float("inf")
    i_eta: int = -1
    explore: Callable[[float], np.ndarray] | None = None
    lipschitz: Any = "auto"
    lipschitz_safety: float = 1.5
    max_step: float = 0.2


class Trigger:
    """An event rule (subclass it and register it with
    :func:`ltlplan.control.triggers.register_trigger`).

    Class attributes: ``name`` (the ``trigger=`` value), ``sliding`` (the sliding hold may be
    used with this rule: its budget is the rule's own) and ``slack_in_zone`` (the dynamic filter
    keeps this rule's slack while the practical zone holds the input).
    """

    name: ClassVar[str] = ""
    sliding: ClassVar[bool] = False
    slack_in_zone: ClassVar[bool] = False

    def __init__(self, ctx: TriggerContext) -> None:
        self.ctx = ctx

    def arm(self, t: float, y: np.ndarray, X: np.ndarray, Xv: np.ndarray, th_a: Any) -> None:
        """At a sample ``(t, y)`` (``X`` the sample, ``Xv`` the held one, ``th_a`` the applied
        actor's weights): write what the rule needs into ``ctx.held``."""

    def condition(self, t: float, y: np.ndarray, X: np.ndarray, e: np.ndarray, dd: float) -> float:
        """``> 0``: an event (``dd`` is the squared gap between the sample and the state)."""
        raise NotImplementedError  # pragma: no cover - interface

    def slack(self, t: float, y: np.ndarray, X: np.ndarray, e: np.ndarray, R_hat: float) -> float:
        """The rule's slack at ``(t, y)`` (``R_hat``: the held input's cost now)."""
        raise NotImplementedError  # pragma: no cover - interface
