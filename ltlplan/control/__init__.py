"""Controllers: the protocol and registry, the barrier transformation, the learner, baselines.

* :func:`get`, :func:`available`, :func:`register` -- the registry (entry-point group
  ``ltlplan.controllers`` for third-party controllers).
* :class:`TrackingProblem`, :class:`LearningResult`, :class:`Controller` -- the protocol.
* :class:`Polytope`, :class:`BarrierTransform` -- the safe set and the barrier transformation.
* :class:`BarrierActorCritic` (``"barrier-actor-critic"``) -- the paper's learner.
* :class:`BarrierLQR` (``"barrier-lqr"``) -- the model-based periodic baseline.

Examples
--------
>>> import ltlplan.control as control
>>> control.get("barrier-lqr").__name__
'BarrierLQR'
"""

from __future__ import annotations

import importlib

from .base import (Controller, LearningResult, Monitor, TrackingProblem, available, get,
                   register)
from ..systems.polytope import Polytope

_LAZY = {
    "BarrierTransform": "ltlplan.control.barrier",
    "BarrierActorCritic": "ltlplan.control.actor_critic",
    "Exploration": "ltlplan.control.actor_critic",
    "QuadraticBasis": "ltlplan.control.basis",
    "Basis": "ltlplan.control.basis",
    "BarrierLQR": "ltlplan.control.baselines",
}

__all__ = sorted(["Controller", "LearningResult", "Monitor", "TrackingProblem", "available", "get",
                  "register", "Polytope", *_LAZY])


def __getattr__(name: str):
    try:
        module = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'ltlplan.control' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
