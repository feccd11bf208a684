"""Goal distance and per-segment statistics: what both the runner and the report compute.

Only numpy and the segment's fields are used here (no runner, no report), so the report can
import it without an import cycle.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .records import Segment

__all__ = ["goal_distance", "goal_predicate", "segment_stats", "stage_goal", "stage_epsilon"]


def stage_goal(stage):
    """The stage's goal predicate name (None for a move or a stay)."""
    return getattr(stage, "goal", None)


def goal_predicate(stage, mission):
    """The tracking predicate the stage makes true (its goal, else one of its letter), or None."""
    goal = stage_goal(stage)
    names = [goal] if isinstance(goal, str) else sorted(getattr(stage, "letter", ()) or ())
    for name in names:
        p = mission.predicates.get(name) if isinstance(name, str) else None
        if p is not None and getattr(p, "kind", None) == "track":
            return p
    return None


def stage_epsilon(stage, mission) -> float | None:
    """The tolerance ``eps`` of the stage's tracking goal, or None."""
    p = goal_predicate(stage, mission)
    return None if p is None else float(p.epsilon)


def goal_distance(seg: "Segment", mission) -> np.ndarray | None:
    """``||x_S - z_S(t)||`` of the segment's goal tracking predicate at every sample, (T,).

    This is what the predicate compares with its ``eps`` (only the states ``S`` it names, e.g.
    the positions), unlike the controller's tracking error ``||x - z||`` over all states.  None
    when the goal is not a tracking predicate.
    """
    p = goal_predicate(seg.stage, mission) if seg.stage is not None else None
    if p is None or not len(seg.t):
        return None
    z = np.atleast_2d(mission.trajectories[p.trajectory].sample(seg.t)).reshape(len(seg.t), -1)
    return np.asarray(p.distance(seg.x, z), float).reshape(-1)


def segment_stats(seg: Segment, mission) -> dict[str, Any]:
    """Per-segment statistics, as in report.json.

    Keys: ``duration``, ``events``, ``solver_steps``, ``events_per_step``,
    ``min_inter_event_time``, ``mean_inter_event_time``, ``min_safety_margin``, ``max_abs_u``,
    ``final_tracking_error`` (``||x - z||`` over all states), ``final_goal_distance`` (what the
    goal predicate compares with its ``eps``, see :func:`goal_distance`), ``epsilon`` (the goal
    predicate's), ``outcome``.
    """
    r = seg.result
    dur = float(seg.t_final - seg.t0)

    def get(name, default=None):
        v = getattr(r, name, default) if r is not None else default
        return None if v is None else v

    n_events = get("n_events", len(seg.event_times))
    n_steps = get("n_steps", max(len(seg.t) - 1, 0))
    ev = np.asarray(seg.event_times, float)
    dts = np.diff(ev) if len(ev) > 1 else np.zeros(0)
    min_iet = get("min_inter_event_time", float(dts.min()) if len(dts) else None)
    mean_iet = get("mean_inter_event_time", float(dts.mean()) if len(dts) else None)
    margin = get("min_safety_margin", None)
    if margin is None and seg.stage is not None and getattr(seg.stage, "safe_set", None) is not None \
            and len(seg.x):
        margin = float(np.min(seg.stage.safe_set.margin(seg.x)))
    u = seg.u[np.all(np.isfinite(seg.u), axis=1)] if len(seg.u) else seg.u
    max_u = get("max_abs_u", float(np.max(np.abs(u))) if u.size else None)
    err = seg.tracking_error
    return {
        "outcome": seg.outcome,
        "duration": dur,
        "events": int(n_events) if n_events is not None else None,
        "solver_steps": int(n_steps) if n_steps is not None else None,
        "events_per_step": (float(n_events) / n_steps) if n_steps else None,
        "min_inter_event_time": _f(min_iet),
        "mean_inter_event_time": _f(mean_iet),
        "min_safety_margin": _f(margin),
        "max_abs_u": _f(max_u),
        "final_tracking_error": float(err[-1]) if len(err) else None,
        "final_goal_distance": _last(goal_distance(seg, mission)),
        "epsilon": stage_epsilon(seg.stage, mission) if seg.stage is not None else None,
    }


def _last(a) -> float | None:
    return None if a is None or not len(a) else float(a[-1])


def _f(v) -> float | None:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None
