"""Run a mission: plan, then execute stage after stage while the automata read the observed letters.

:func:`run` is the main job of ltlplan (``ltlplan MISSION.yaml``).  It

1. plans a path through the co-safe automaton (:func:`ltlplan.plan`);
2. executes the stages one after the other from the current state, each with a fresh
   controller of the mission's registered type (``mission.controller.build()``) that learns
   and tracks the stage's reference inside the stage's safety set;
3. monitors the run: the trajectory is sampled into letters and both automata (co-safe and
   safe) are stepped on them; it reacts to what they do (see *Monitoring* below);
4. after the co-safe automaton accepts, keeps the last stage's policy running (deployed, no
   more learning) for ``simulation.hold_time`` to show that the safe part still holds.

Sampling rule
-------------
The first letter is read at the mission's start ``t0`` (so a predicate true at the initial state
counts).  After that, a new letter is read whenever the truth values of the predicates change,
at the time they change: the controller calls the monitor after every accepted solver step
(and at every event) with the step's dense output, and every predicate's *margin* (signed
distance to its region, ``eps - ||x_S - z_S(t)||`` for a tracking predicate) is checked on the
whole step; a sign change is located by bisection, so a region entered and left within one
step is seen, with its time (:mod:`ltlplan.execute.monitor` says what can still be missed).
Formulas with ``X`` therefore mean "at the next change of the letter", not "at the next time
step".

Monitoring
----------
On each new letter both automata take one step:

* the **safe automaton** (bad prefixes) reaching an accepting state is a *violation*: stop;
* the **co-safe automaton** (good prefixes) staying in its state: continue;
  taking the planned edge of the stage: the stage is done, the next one starts from here;
  reaching an accepting state (planned or not): the co-safe part is satisfied, go to the hold
  phase; reaching a non-accepting sink (the rejecting sink): *violation*: stop;
  any other edge (*unplanned*): plan again from the state reached (``plan(mission,
  start=(q, q_safe), x0=x, t0=t)``) and continue with the new stages.

A stage's avoid predicates (``Stage.avoid``) are monitored through the automata: an avoid
predicate becoming true is exactly what the automata see as a violation or an unplanned edge.

A stage that does not reach its edge within ``simulation.stage_time`` (or before the mission's
``simulation.total_time`` runs out) times out: the mission stops, not satisfied.

Continuity and hold
-------------------
Each stage starts from the state and time where the previous one stopped.  With
``simulation.warm_start`` the previous stage's learned ``(critic, actor)`` weights are passed as
``initial_weights`` when the two stages have the same safety set (same ``A``, ``lower`` and
``upper``: the learned functions live in that set's barrier coordinates; the references may
differ); otherwise the controller initialises itself (weights learned under one cell's barrier
are a poor start in the next cell's).  ``simulation.seed``,
``rtol``, ``atol`` and ``max_step`` are passed to a controller that takes parameters of those
names, unless the mission's controller parameters set them.  The hold phase deploys the last
stage's learned policy (``ctrl.run``: no learning, no exploration) on that stage's reference
and safety set.  The hold always runs (``hold_time > 0``): if the co-safe part was already
accepted by the first letter (no stage ran), a fresh controller learns during the hold, on a
constant reference at the state reached, inside the regions of the plan's hold letter that
contain it.  ``total_time`` bounds the stages (the time until acceptance); the hold adds
``hold_time``, so at most ``total_time + hold_time`` is simulated.  The verdict and
``report.json`` (``totals.safe_checked_over``) state the simulated interval the safe part was
checked over.

Layout
------
* :mod:`ltlplan.results` (below this package and the report, which both import it) -- the
  result types (:class:`MissionResult`, :class:`Segment`, :class:`AutomatonStep`,
  :class:`Violation`, :class:`Replan`, :class:`Progress`), :func:`verdict_line`, and the goal
  distance and per-segment statistics; they are also importable from here;
* :mod:`ltlplan.execute.monitor` -- the predicate monitor the controller calls;
* :mod:`ltlplan.execute.controllers` -- each stage's controller, the warm start;
* :mod:`ltlplan.execute.diagnostics` -- warnings and hints about a run;
* :mod:`ltlplan.execute.runner` -- :class:`~ltlplan.execute.runner.Runner`, one mission's run;
* :func:`run` is :func:`ltlplan.pipeline.run` (load, overrides, plan, execute, report) and
  :func:`apply_overrides` is :func:`ltlplan.mission.settings.apply_overrides`.

The names are imported lazily, so importing the result types does not load the runner.

Examples
--------
>>> from ltlplan.execute import MissionResult, verdict_line
>>> verdict_line(True, "co-safe part accepted at t = 3.0 s")
'SATISFIED: co-safe part accepted at t = 3.0 s'
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_names

if TYPE_CHECKING:
    from ..mission.settings import apply_overrides
    from ..pipeline import run
    from .monitor import PredicateMonitor
    from ..results.records import (AutomatonStep, MissionInterrupted, MissionResult, Progress,
                                   Replan, Segment, Violation, verdict_line)
    from .runner import MAX_REPLANS, preflight
    from ..results.stats import goal_distance, segment_stats

_LAZY = {
    "run": "ltlplan.pipeline", "MAX_REPLANS": ".runner", "preflight": ".runner",
    "MissionResult": "ltlplan.results.records", "Segment": "ltlplan.results.records", "AutomatonStep": "ltlplan.results.records",
    "Replan": "ltlplan.results.records", "Violation": "ltlplan.results.records", "Progress": "ltlplan.results.records",
    "MissionInterrupted": "ltlplan.results.records", "verdict_line": "ltlplan.results.records",
    "apply_overrides": "ltlplan.mission.settings",
    "goal_distance": "ltlplan.results.stats", "segment_stats": "ltlplan.results.stats",
    "PredicateMonitor": ".monitor",
}

__all__ = [
    "run", "preflight", "MissionResult", "Segment", "AutomatonStep", "Replan", "Violation", "Progress",
    "MissionInterrupted", "apply_overrides", "verdict_line", "MAX_REPLANS",
    "goal_distance", "segment_stats",
]

__getattr__, __dir__ = lazy_names(__name__, _LAZY, [*__all__, "controllers", "diagnostics", "monitor", "runner", "signals"])
