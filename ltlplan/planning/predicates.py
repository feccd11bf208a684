"""The mission's atomic predicates, as the planner uses them: :mod:`ltlplan.mission.predicates`
(the types live with the mission, below the planner, so that loading a mission does not import
the planning stage).

Examples
--------
>>> from ltlplan.planning.predicates import TrackPredicate
>>> TrackPredicate.__module__
'ltlplan.mission.predicates'
"""

from __future__ import annotations

from ..mission.predicates import InsidePredicate, Predicate, TrackPredicate, evaluate, letter_at

__all__ = ["TrackPredicate", "InsidePredicate", "Predicate", "evaluate", "letter_at"]
