"""What a run produces, read by the report: the result types and the per-segment statistics.

Both :mod:`ltlplan.execute` (which makes results) and :mod:`ltlplan.report` (which only reads
them) import this package; it imports neither (the one exception is
:meth:`MissionResult.to_dict`, a shortcut to :func:`ltlplan.report.summary.report_dict`).

* :mod:`ltlplan.results.records` -- :class:`MissionResult`, :class:`Segment`,
  :class:`AutomatonStep`, :class:`Violation`, :class:`Replan`, :class:`Progress`,
  :class:`MissionInterrupted`, :func:`verdict_line`;
* :mod:`ltlplan.results.stats` -- :func:`goal_distance`, :func:`goal_predicate`,
  :func:`segment_stats`.

Examples
--------
>>> from ltlplan.results import verdict_line
>>> verdict_line(False, "stopped by the user (Ctrl-C)", complete=False)
'INTERRUPTED: stopped by the user (Ctrl-C)'
"""

from __future__ import annotations

from .records import (AutomatonStep, MissionInterrupted, MissionResult, Progress, Replan, Segment,
                      Violation, verdict_line)
from .stats import goal_distance, goal_predicate, segment_stats, stage_epsilon, stage_goal

__all__ = ["MissionResult", "Segment", "AutomatonStep", "Violation", "Replan", "Progress",
           "MissionInterrupted", "verdict_line", "goal_distance", "goal_predicate",
           "segment_stats", "stage_goal", "stage_epsilon"]
