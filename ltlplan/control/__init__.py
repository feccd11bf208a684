"""Controllers: the protocol and registry, the barrier transformation, the learner, baselines.

* :func:`get`, :func:`available`, :func:`register` -- the registry (entry-point group
  ``ltlplan.controllers`` for third-party controllers).
* :class:`TrackingProblem`, :class:`LearningResult`, :class:`Controller` -- the protocol.
* :func:`takes_seed`, :func:`seeded_params`, :func:`seed_stream` -- the seed protocol (how a
  controller receives the run's seed; see :mod:`ltlplan.control.base`).
* :class:`Polytope`, :class:`BarrierTransform` -- the safe set and the barrier transformation.
* :class:`BarrierActorCritic` (``"barrier-actor-critic"``) -- the paper's learner, a thin
  estimator over parts: :mod:`~ltlplan.control.triggers` (the event rules, by name),
  :mod:`~ltlplan.control.holds`, :mod:`~ltlplan.control.supervisor` (Simplex), and the loop of
  :mod:`~ltlplan.control.simulation`.
* :class:`BarrierLQR` (``"barrier-lqr"``) -- the model-based periodic baseline.

Examples
--------
>>> import ltlplan.control as control
>>> control.get("barrier-lqr").__name__
'BarrierLQR'
"""

from __future__ import annotations

from .._lazy import lazy_names
from .base import (Controller, LearningResult, Monitor, TrackingProblem, available, get,
                   register, seed_stream, seeded_params, takes_seed)
from ..systems.polytope import Polytope

_LAZY = {
    "BarrierTransform": "ltlplan.control.barrier",
    "BarrierActorCritic": "ltlplan.control.actor_critic",
    "Exploration": "ltlplan.control.exploration",
    "PredictedHold": "ltlplan.control.holds.predicted",
    "QuadraticBasis": "ltlplan.control.basis",
    "Basis": "ltlplan.control.basis",
    "BarrierLQR": "ltlplan.control.baselines",
}

__all__ = sorted(["Controller", "LearningResult", "Monitor", "TrackingProblem", "available", "get",
                  "register", "Polytope", "seed_stream", "seeded_params", "takes_seed", *_LAZY])

__getattr__, __dir__ = lazy_names(__name__, _LAZY, __all__)
