"""``report.json`` and the terminal summary table of a run.

Examples
--------
>>> print(format_table(["a", "bb"], [["1", "x"], ["22", "y"]]))
a   bb
--  --
1   x
22  y
"""

from __future__ import annotations

import math
from typing import Any, Sequence

from .. import __version__
from ..logic.printing import formula_text
from .atomic import to_jsonable

__all__ = ["report_dict", "summary_table", "format_table", "stage_row"]


def _state(v: Any) -> Any:
    return v if isinstance(v, (int, str)) or v is None else str(v)


def _stage_desc(stage) -> dict[str, Any]:
    if stage is None:
        return {}
    d: dict[str, Any] = {}
    for key in ("index", "source", "target", "safe_source", "safe_target", "goal", "trajectory"):
        if hasattr(stage, key):
            v = getattr(stage, key)
            d[key] = _state(v) if key in ("source", "target", "safe_source", "safe_target") else v
    for key in ("letter", "avoid", "inside"):
        if hasattr(stage, key):
            d[key] = sorted(str(v) for v in (getattr(stage, key) or ()))
    for key in ("stay_guard", "guard"):
        if hasattr(stage, key):
            v = getattr(stage, key)
            d[key] = None if v is None else formula_text(v)
    return d


def _plan_stages(plan) -> Any:
    if plan is None:
        return None
    try:
        d = plan.to_dict()
        if isinstance(d, dict) and "stages" in d:
            return d["stages"]
    except Exception:  # noqa: BLE001
        pass
    return [_stage_desc(s) for s in getattr(plan, "stages", ())]


def _monitored(result, seg) -> dict[str, Any]:
    """Whether the stage's avoid predicates stayed false and its inside predicates true, from the
    letters read during the segment (and the letter it started with)."""
    stage = seg.stage
    if stage is None or seg.phase != "stage":
        return {}
    before = [s for s in result.steps if s.segment < seg.index]
    letters = ([(seg.t0, before[-1].letter)] if before else []) + \
        [(s.t, s.letter) for s in result.steps if s.segment == seg.index]
    out: dict[str, Any] = {}
    for name in getattr(stage, "avoid", ()) or ():
        hit = next((t for t, L in letters if name in L), None)
        out[str(name)] = {"must": "stay false", "held": hit is None, "first_violated_at": hit}
    for name in getattr(stage, "inside", ()) or ():
        miss = next((t for t, L in letters if name not in L), None)
        out[str(name)] = {"must": "stay true", "held": miss is None, "first_violated_at": miss}
    return out


def report_dict(result) -> dict[str, Any]:
    """The content of ``report.json`` for a :class:`~ltlplan.execute.MissionResult`.

    Keys: ``complete``, ``reason``, ``satisfied``, ``accepted``, ``verdict``, ``mission``,
    ``settings``, ``input_bound``, ``plan``, ``stages`` (one entry per segment: the planned
    stage, its times, outcome and statistics), ``automaton_run`` (every letter read, with
    times and the automaton states), ``replans``, ``violation``, ``warnings``, ``totals``,
    ``wall_time``.
    """
    m = result.mission
    stages = []
    for seg in result.segments:
        entry = {"segment": seg.index, "phase": seg.phase, **_stage_desc(seg.stage),
                 "t_start": seg.t0, "t_end": seg.t_final, "time_limit": seg.duration_limit,
                 "learning": seg.learning, **dict(seg.stats)}
        entry["monitored"] = _monitored(result, seg)
        if seg.result is not None:
            entry["stop_reason"] = getattr(seg.result, "stop_reason", None)
            entry["controller_notes"] = list(getattr(seg.result, "notes", ()) or ())
            cw = getattr(seg.result, "critic_weights", None)
            if cw is not None:
                entry["critic_weights"] = cw
                entry["basis_labels"] = list(getattr(seg.result, "basis_labels", ()) or ())
            entry["learning_diagnostics"] = _learning_diagnostics(seg.result)
        stages.append(entry)
    run = [{"t": s.t, "letter": sorted(s.letter), "cosafe": [_state(s.cosafe[0]), _state(s.cosafe[1])],
            "safe": None if s.safe is None else [_state(s.safe[0]), _state(s.safe[1])],
            "kind": s.kind, "segment": s.segment, "x": list(s.x)} for s in result.steps]
    replans = [{"t": r.t, "x": list(r.x), "from": {"cosafe": _state(r.cosafe_state),
                                                    "safe": _state(r.safe_state)},
                "expected": _state(r.expected), "reason": r.reason,
                "cost": getattr(r.plan, "cost", None), "stages": _plan_stages(r.plan)}
               for r in result.replans]
    v = result.violation
    violation = None if v is None else {
        "t": v.t, "x": list(v.x), "letter": sorted(v.letter), "automaton": v.automaton,
        "from": _state(v.source), "to": _state(v.target), "became_true": list(v.became_true),
        "became_false": list(v.became_false), "guard": v.guard, "message": v.message}
    segs = [s for s in result.segments if len(s.t)]
    margins = [s.stats.get("min_safety_margin") for s in segs if s.stats.get("min_safety_margin") is not None]
    maxu = [s.stats.get("max_abs_u") for s in segs if s.stats.get("max_abs_u") is not None]
    events = sum(s.stats.get("events") or 0 for s in result.segments)
    steps = sum(s.stats.get("solver_steps") or 0 for s in result.segments)
    totals: dict[str, Any] = {
        "simulated_time": (result.segments[-1].t_final - result.segments[0].t0) if result.segments else 0.0,
        "events": events,
        "solver_steps": steps,
        "min_safety_margin": min(margins) if margins else None,
        "max_abs_u": max(maxu) if maxu else None,
        "replans": len(result.replans),
        # the simulated interval over which every predicate (so the safe part) was monitored
        "safe_checked_over": ([result.segments[0].t0, result.segments[-1].t_final]
                              if result.segments else None),
        "uncertified_time": sum((s.stats.get("monitor") or {}).get("uncertified_time") or 0.0
                                for s in result.segments),
    }
    if steps:
        totals["events_per_step"] = events / steps
    plan_d = None
    if result.plan is not None:
        try:
            plan_d = result.plan.to_dict()
        except Exception as exc:  # noqa: BLE001
            plan_d = {"error": f"{type(exc).__name__}: {exc}"}
    rep = {
        "complete": result.complete,
        "reason": result.reason,
        "satisfied": bool(result.satisfied),
        "accepted": bool(result.accepted),
        "verdict": result.verdict,
        "mission": {"name": m.name, "path": m.path,
                    "cosafe": m.specification.cosafe_text, "safe": m.specification.safe_text,
                    "states": list(m.system.state_names), "inputs": list(m.system.input_names),
                    "initial_state": m.initial_state},
        "settings": {"simulation": {k: getattr(m.simulation, k) for k in m.simulation.__dataclass_fields__},
                     "controller": {"name": m.controller.name, "params": dict(m.controller.params)}},
        "input_bound": result.input_bound,
        "sampling": ("a letter is read at t0 and whenever a predicate's truth value changes: "
                     "every predicate's margin is checked on the whole of each accepted solver "
                     "step (the controller's dense output, else the chord between its samples) "
                     "and its sign changes are located in time (see docs/cli.md, 'Verdicts you "
                     "can trust')"),
        "plan": plan_d,
        "stages": stages,
        "automaton_run": run,
        "replans": replans,
        "violation": violation,
        "warnings": list(result.warnings),
        "totals": totals,
        "wall_time": result.wall_time,
        "ltlplan_version": __version__,
    }
    return to_jsonable(rep)


def _fmt(v: Any, spec: str = ".3g") -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        if not math.isfinite(v):
            return "inf" if v > 0 else ("-inf" if v < 0 else "-")
        return format(v, spec)
    return str(v)


def stage_row(seg) -> list[str]:
    """One row of the summary table for a segment."""
    st = seg.stats
    stage = seg.stage
    if seg.phase == "hold":
        edge = "hold"
    elif stage is not None:
        edge = f"{stage.source}->{stage.target}"
    else:
        edge = "-"
    goal = getattr(stage, "goal", None) if seg.phase == "stage" else None
    d = st.get("final_goal_distance")
    err = _fmt(d if d is not None else st.get("final_tracking_error"))
    if st.get("epsilon") is not None:
        err += f" ({_fmt(st.get('epsilon'))})"
    return [str(seg.index), edge, _fmt(goal), seg.outcome, _fmt(seg.t0, ".2f"), _fmt(st.get("duration"), ".2f"),
            _fmt(st.get("events")), _fmt(st.get("solver_steps")), _fmt(st.get("events_per_step"), ".2f"),
            _fmt(st.get("min_inter_event_time")), _fmt(st.get("min_safety_margin")),
            _fmt(st.get("max_abs_u")), err]


HEADER = ["#", "edge", "goal", "outcome", "t0 [s]", "dur [s]", "events", "steps", "ev/step",
          "min iet [s]", "min margin", "max|u|", "goal dist (eps)"]


def format_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Plain-text table, columns padded to their widest cell."""
    widths = [max(len(str(h)), *(len(str(r[j])) for r in rows)) if rows else len(str(h))
              for j, h in enumerate(header)]
    lines = ["  ".join(str(h).ljust(w) for h, w in zip(header, widths)).rstrip(),
             "  ".join("-" * w for w in widths).rstrip()]
    for r in rows:
        lines.append("  ".join(str(c).ljust(w) for c, w in zip(r, widths)).rstrip())
    return "\n".join(lines)


def summary_table(result) -> str:
    """The per-stage table printed at the end of ``ltlplan MISSION.yaml`` (one row per segment)."""
    return format_table(HEADER, [stage_row(s) for s in result.segments])


def _learning_diagnostics(res) -> dict | None:
    """The critic's convergence diagnostics of a controller result (None without a critic law)."""
    law = getattr(res, "critic_law", "")
    if not law:
        return None
    import math

    import numpy as np

    def last(name):
        a = np.asarray(getattr(res, name, ()), dtype=float)
        return float(a[-1]) if a.size and math.isfinite(a[-1]) else None

    rank = np.asarray(getattr(res, "rank_condition", ()), dtype=float)
    rank = rank[np.isfinite(rank)]
    return {"critic_law": law, "tracking": getattr(res, "tracking", ""),
            "converged": bool(getattr(res, "converged", False)),
            "convergence_rule": getattr(res, "convergence_rule", ""),
            "bellman_rms_final": last("bellman_rms"),
            "bellman_rms_relative_final": last("bellman_rms_relative"),
            "rank_condition_min": float(rank.min()) if rank.size else None,
            "extrapolation_points": int(getattr(res, "extrapolation_points", 0)),
            "extrapolation_radius": float(getattr(res, "extrapolation_radius", 0.0)),
            "backup_time": float(getattr(res, "backup_time", 0.0)),
            "simplex_switches": [{"time": float(t), "to": str(m_), "why": str(w)}
                                 for t, m_, w in getattr(res, "simplex_switches", ())]}
