"""What the planners return: a :class:`Plan`, a sequence of :class:`Stage` sub-problems.

Made by :func:`ltlplan.plan` (see :mod:`ltlplan.planning.planner` for the planner without a
workspace and :mod:`ltlplan.planning.geometric` for the one on a workspace); read by the
executor, which runs one controller per stage.

Examples
--------
>>> import ltlplan
>>> from ltlplan.mission.loader import load_mission_text
>>> m = load_mission_text('''
... system: {model: double_integrator_2d}
... initial_state: {px: 0, py: 0, vx: 0, vy: 0}
... regions: {goal: {type: box, bounds: {px: [4, 6], py: [-1, 1]}}}
... predicates: {at_goal: {inside: goal}}
... specification: {cosafe: F at_goal}
... ''')
>>> p = ltlplan.plan(m)
>>> [(st.index, st.goal, st.reference.z0[:2].tolist()) for st in p.stages]
[(1, 'at_goal', [5.0, 0.0])]
>>> p.to_dict()["stages"][0]["goal"]
'at_goal'
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..logic.printing import to_string
from ..logic.syntax import Formula

__all__ = ["Stage", "Plan"]


def _fmt(formula: Formula | None) -> str | None:
    if formula is None:
        return None
    return to_string(formula)


def _jsonable_state(q: Any) -> Any:
    if q is None or isinstance(q, (bool, str)):
        return q
    if isinstance(q, (int, np.integer)):
        return int(q)
    return str(q)



def _polytope_dict(P) -> dict | None:
    if P is None:
        return None
    return {"A": P.A.tolist(), "lower": P.lower.tolist(), "upper": P.upper.tolist(),
            "names": list(P.names)}


@dataclass(frozen=True)
class Stage:
    """One sub-problem: go from co-safe state ``source`` to ``target`` by making ``goal`` true.

    Attributes
    ----------
    index : int
        1-based position in the plan.
    source, target : state of the co-safe automaton
    safe_source, safe_target : state of the safety automaton (None without a safe formula)
        At the start and at the end of the stage.
    letter : frozenset of str
        The planned letter that takes the edge ``source -> target``.
    goal : str or None
        The predicate the edge makes true (a tracking predicate if there is one among the
        needed ones, else an inside predicate); None when the edge makes nothing new true (it is
        taken by making something false), in which case the stage keeps the previous reference.
    trajectory : str or None
        Name of the tracked trajectory (the goal's for a track predicate; None for a region
        goal's constant reference).
    reference : Reference
        What the controller tracks: the goal's trajectory, or for an inside predicate a constant
        reference at the centre of the goal region in the states it bounds (intersected with the
        stage's safe regions when they overlap), the other states at rest (0, or the nearest
        value strictly inside the safe regions: see
        :func:`ltlplan.planning.references.goal_centre`).
    safe_set : Polytope or None
        Intersection of the regions in ``inside``; None if no region must hold.  States no region
        constrains are left free (the controller keeps them in their own coordinates), unless
        ``simulation.free_state_bound`` is set: then ``|x_i| <= free_state_bound`` is added for them.
    inside : tuple of str
        Inside predicates true in every letter that keeps the run in ``source`` and in ``letter``.
    avoid : tuple of str
        Predicates that must stay false during the stage: false in every producible letter that
        keeps the run in ``source``, not in ``letter``, and fatal (every producible letter that
        makes it true leads to the co-safe rejecting sink, or a state from which acceptance is
        impossible, or a bad state of the safety automaton).  To be monitored: the barrier
        cannot enforce them.  (Without the "fatal" condition, ``F p1 | F p2`` would list ``p2``
        while tracking ``p1``, although reaching ``p2`` satisfies the mission too.)
    stay_guard : Formula
        Guard of the self-loop of ``source`` in the co-safe automaton.
    guard : Formula
        Guard of the edge ``source -> target``.
    weight : float
        Sum of the weights of the product edges in the stage.
    steps : tuple of frozenset
        The letters the plan reads in the stage, the last one being ``letter``.
    switch_time : float
        Estimated time (on the planning grid) at which the goal is closest to the position the
        stage starts from.
    """

    index: int
    source: Any
    target: Any
    safe_source: Any
    safe_target: Any
    letter: frozenset
    goal: str | None
    trajectory: str | None
    reference: Any
    safe_set: Any
    inside: tuple[str, ...]
    avoid: tuple[str, ...]
    stay_guard: Formula
    guard: Formula
    weight: float
    steps: tuple[frozenset, ...] = ()
    switch_time: float = 0.0
    waypoint: Any = None
    arrival_radius: float | None = None
    cells: tuple[int, ...] = ()
    position_states: tuple[int, ...] = ()
    speed_states: tuple[int, ...] = ()

    def arrived(self, x) -> bool:
        """Whether the state ``x`` completes a workspace move: its position within
        ``arrival_radius`` of ``waypoint`` and its speed states (those that move the position,
        such as velocities) within ``arrival_radius`` per second of their rest values, so that
        it can stop inside the next safe set (False for stages without a waypoint)."""
        if self.arrival_radius is None or self.waypoint is None:
            return False
        x = np.asarray(x, dtype=float)
        p = x[list(self.position_states)]
        if np.hypot(*(p - self.waypoint)) > self.arrival_radius:
            return False
        if self.speed_states:
            z = np.asarray(self.reference.z0, dtype=float)
            idx = list(self.speed_states)
            return bool(np.linalg.norm(x[idx] - z[idx]) <= self.arrival_radius)
        return True

    def __repr__(self) -> str:
        return (f"Stage(index={self.index}, {self.source}->{self.target}, goal={self.goal!r}, "
                f"trajectory={self.trajectory!r}, weight={self.weight:.6g})")

    def to_dict(self) -> dict:
        """JSON-ready description (formulas printed, polytope as lists)."""
        ref = self.reference
        refd = None
        if ref is not None:
            refd = {"name": getattr(ref, "name", None), "trajectory": self.trajectory}
            H = getattr(ref, "H", None)
            if H is not None and not np.any(H):
                refd["point"] = np.asarray(ref.z0).tolist()
        return {
            "index": self.index, "source": _jsonable_state(self.source),
            "target": _jsonable_state(self.target),
            "safe_source": _jsonable_state(self.safe_source),
            "safe_target": _jsonable_state(self.safe_target),
            "letter": sorted(self.letter), "goal": self.goal, "trajectory": self.trajectory,
            "reference": refd, "safe_set": _polytope_dict(self.safe_set),
            "inside": list(self.inside), "avoid": list(self.avoid),
            "stay_guard": _fmt(self.stay_guard), "guard": _fmt(self.guard),
            "weight": self.weight, "steps": [sorted(s) for s in self.steps],
            "switch_time": self.switch_time,
            **({} if self.waypoint is None else {
                "waypoint": np.asarray(self.waypoint).tolist(),
                "arrival_radius": self.arrival_radius, "cells": list(self.cells)}),
        }


@dataclass(frozen=True)
class Plan:
    """The result of :func:`plan`.

    Attributes
    ----------
    mission : Mission
    cosafe : Automaton
        Good-prefix DFA of the co-safe formula.
    safe : Automaton or None
        Bad-prefix DFA of the safe formula.
    stages : tuple of Stage
    path : tuple of (cosafe state, safe state)
        Product states along the chosen path, from the start to the accepting state.
    cost : float
        Total weight.
    allowed_letters : tuple of frozenset
        The producible letters the search used.
    hold_letter : frozenset
        A letter that keeps the final product state (co-safe accepting, safety not bad) forever.
    warnings : tuple of str
    start : (cosafe state, safe state)
    x0 : ndarray (n,)
    t0 : float
    workspace : Workspace or None
        The map the plan was made on (missions with a workspace, see
        :mod:`ltlplan.planning.geometric`).
    cell_path : tuple of int
        The cells the planned path goes through (indices into ``workspace.cells``).
    search : dict or None
        Statistics of the lazy product search (nodes explored, cells, adjacencies).
    """

    mission: Any
    cosafe: Any
    safe: Any
    stages: tuple[Stage, ...]
    path: tuple[tuple[Any, Any], ...]
    cost: float
    allowed_letters: tuple[frozenset, ...]
    hold_letter: frozenset
    warnings: tuple[str, ...] = ()
    start: tuple[Any, Any] = (None, None)
    x0: Any = None
    t0: float = 0.0
    workspace: Any = None
    cell_path: tuple[int, ...] = ()
    search: Any = None

    def __repr__(self) -> str:
        goals = ", ".join(str(st.goal) for st in self.stages)
        return (f"Plan(mission={getattr(self.mission, 'name', None)!r}, "
                f"stages={len(self.stages)} [{goals}], cost={self.cost:.6g}, "
                f"cosafe={getattr(self.cosafe, 'num_states', '?')} states)")

    @property
    def final(self) -> tuple[Any, Any]:
        """The product state the plan ends in."""
        return self.path[-1]

    def to_dict(self) -> dict:
        """JSON-ready description of the plan."""
        spec = self.mission.specification
        return {
            "mission": self.mission.name,
            "cosafe": spec.cosafe_text if spec.cosafe_text else _fmt(spec.cosafe),
            "safe": spec.safe_text if spec.safe is not None else None,
            "automata": {"cosafe_states": self.cosafe.num_states,
                         "safe_states": None if self.safe is None else self.safe.num_states},
            "start": [_jsonable_state(q) for q in self.start],
            "x0": None if self.x0 is None else np.asarray(self.x0).tolist(), "t0": self.t0,
            "stages": [s.to_dict() for s in self.stages],
            "path": [[_jsonable_state(q), _jsonable_state(s)] for q, s in self.path],
            "cost": self.cost,
            "allowed_letters": [sorted(a) for a in self.allowed_letters],
            "hold_letter": sorted(self.hold_letter),
            "warnings": list(self.warnings),
            **({} if self.workspace is None else {
                "cell_path": [int(c) for c in self.cell_path],
                "workspace": self.workspace.to_dict(), "search": self.search}),
        }

    def to_json(self, indent: int | None = 2) -> str:
        """:meth:`to_dict` as a JSON string."""
        return json.dumps(self.to_dict(), indent=indent)
