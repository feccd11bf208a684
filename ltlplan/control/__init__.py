"""Controllers: the protocol and registry, the barrier transformation, the learner, baselines.

* :func:`get`, :func:`available`, :func:`register` -- the registry (entry-point group
  ``ltlplan.controllers`` for third-party controllers).
* :class:`TrackingProblem`, :class:`LearningResult`, :class:`Controller` -- the protocol.
* :func:`takes_seed`, :func:`seeded_params`, :func:`seed_stream` -- the seed protocol (how a
  controller receives the run's seed; see :mod:`ltlplan.control.base`).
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
                   register, seed_stream, seeded_params, takes_seed)
from ..systems.polytope import Polytope

_LAZY = {
    "BarrierTransform": "ltlplan.control.barrier",
    "BarrierActorCritic": "ltlplan.control.actor_critic",
    "Exploration": "ltlplan.control.actor_critic",
    "PredictedHold": "ltlplan.control.actor_critic",
    "QuadraticBasis": "ltlplan.control.basis",
    "Basis": "ltlplan.control.basis",
    "BarrierLQR": "ltlplan.control.baselines",
}

__all__ = sorted(["Controller", "LearningResult", "Monitor", "TrackingProblem", "available", "get",
                  "register", "Polytope", "seed_stream", "seeded_params", "takes_seed", *_LAZY])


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
