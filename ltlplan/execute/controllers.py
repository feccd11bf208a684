"""The controllers of a run: each stage's controller built from the mission, the warm start
passed from one stage to the next, and what a controller's ``run`` can do in the hold phase.

Examples
--------
>>> same_safe_set(None, None)
True
"""

from __future__ import annotations

import dataclasses
import inspect
import math

import numpy as np

from ..control import PredictedHold, get, seeded_params
from ..results.records import Segment
from ..results.stats import goal_predicate

__all__ = ["build_controller", "input_bound", "warm_weights", "same_safe_set", "warm_compatible",
           "run_takes", "can_deploy_warm_start", "hold_prediction"]


def build_controller(mission):
    """``mission.controller.build()`` with the simulation's settings filled in.

    The run's seed (``simulation.seed``) goes to the controller through the seed protocol
    (:func:`ltlplan.control.base.seeded_params`); ``rtol``, ``atol`` and ``max_step`` are
    passed to a controller that takes a parameter of that name, unless the mission's controller
    parameters set it already.
    """
    spec, sim = mission.controller, mission.simulation
    cls = get(spec.name)
    try:
        accepted = {p.name for p in inspect.signature(cls).parameters.values()
                    if p.kind in (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)}
    except (TypeError, ValueError):
        accepted = set()
    params = seeded_params(cls, spec.params, getattr(sim, "seed", None))
    for name in ("rtol", "atol", "max_step"):
        value = getattr(sim, name, None)
        if name in accepted and name not in params and value is not None:
            params[name] = value
    if params == dict(spec.params):
        return spec.build()
    return dataclasses.replace(spec, params=params).build()


def input_bound(ctrl) -> float | None:
    for name in ("input_bound", "lambda_", "lam", "u_max"):
        v = getattr(ctrl, name, None)
        if isinstance(v, (int, float)) and v is not None:
            return float(v) if math.isfinite(float(v)) else None
    return None


def warm_weights(result, ctrl) -> tuple[np.ndarray, np.ndarray] | None:
    """``(critic_weights, actor_weights)`` of the previous stage as a warm start."""
    if result is None:
        return None
    wc = getattr(result, "critic_weights", None)
    wa = getattr(result, "actor_weights", None)
    if wc is None or wa is None:
        return None
    return np.array(wc, float), np.array(wa, float)


def same_safe_set(a, b) -> bool:
    """Whether two safety sets define the same barrier transformation: both None, or polytopes
    with equal ``A``, ``lower`` and ``upper`` (relative tolerance 1e-12)."""
    if a is None or b is None:
        return a is None and b is None
    A1, A2 = np.asarray(a.A, float), np.asarray(b.A, float)
    if A1.shape != A2.shape:
        return False
    scale = max(1.0, float(np.max(np.abs(A1))), float(np.max(np.abs(a.upper))),
                float(np.max(np.abs(a.lower))))
    tol = 1e-12 * scale
    return bool(np.allclose(A1, A2, rtol=0, atol=tol)
                and np.allclose(a.lower, b.lower, rtol=0, atol=tol)
                and np.allclose(a.upper, b.upper, rtol=0, atol=tol))


def warm_compatible(prev_seg: Segment | None, stage) -> bool:
    """Whether the previous segment's learned weights may start ``stage`` (``warm_start``).

    The critic and the actor are functions of ``X = [e_s; z_s]`` in the barrier coordinates
    ``s = b(A x + r)`` of the stage's safety set, so weights learned under one barrier mean
    something else under another, even with the same number of rows (the cells of a workspace:
    same row count, other bounds).  They are reused only when the safety sets are equal (same
    ``A``, ``lower``, ``upper``, hence the same ``r``, ``c``, ``C``); the plant, the cost and
    the bases come from the same mission and controller settings.  The reference may differ:
    its point ``z_s`` is an argument of the learned functions, which is what the paper's
    example relies on (a circle, then a point, in one box).  Otherwise the stage starts from
    the controller's own initialisation (the LQR warm start by default)."""
    if prev_seg is None or prev_seg.result is None or prev_seg.stage is None:
        return False
    return same_safe_set(getattr(prev_seg.stage, "safe_set", None),
                          getattr(stage, "safe_set", None))


def run_takes(ctrl, name: str) -> bool:
    """Whether the controller's ``run`` has the keyword ``name`` (third-party controllers may not)."""
    try:
        return name in inspect.signature(ctrl.run).parameters
    except (TypeError, ValueError):
        return False


def can_deploy_warm_start(ctrl) -> bool:
    """Whether ``ctrl.run(..., warm_start=True)`` deploys a warm start without learning (the
    barrier actor-critic with ``init: lqr``)."""
    return run_takes(ctrl, "warm_start") and getattr(ctrl, "init", None) == "lqr"


def hold_prediction(stage, mission, ctrl):
    """The set the hold phase keeps the state in, for the controller's model-based hold
    (:class:`~ltlplan.control.PredictedHold`): the goal's tolerance on the states its tracking
    predicate names, or the goal's region (the safe set always; the controller adds it); None
    for a controller whose ``run`` has no ``predict`` option."""
    if not run_takes(ctrl, "predict"):
        return None
    n = mission.system.n
    p = goal_predicate(stage, mission)
    if p is not None:
        eps = float(p.epsilon)
        if math.isfinite(eps) and eps > 0:
            return PredictedHold(tolerance=eps, states=tuple(int(i) for i in p.states))
    goal = getattr(stage, "goal", None)
    pred = mission.predicates.get(goal) if isinstance(goal, str) else None
    if pred is not None and getattr(pred, "kind", None) == "inside":
        region = mission.regions.get(pred.region)
        if region is not None and getattr(region, "n", None) == n:
            return PredictedHold(region=region)
    return PredictedHold()
