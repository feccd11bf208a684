"""Plan a mission: a shortest accepting path on the product automaton, cut into stages.

:func:`plan` does, in order:

1. **Letters.**  The letters the workspace can produce over the predicates of the two formulas
   (:func:`ltlplan.planning.letters.producible_letters`): exclusive groups and constraints.
   ``Specification.exclusive is None`` means the default, the tracking predicates pairwise
   exclusive (the paper's assumption); ``()`` (``exclusive: []`` in a mission file) declares
   that nothing is exclusive.
2. **Automata.**  The co-safe formula's good-prefix DFA ``C`` and, if there is a safe formula, its
   bad-prefix DFA ``S`` (:func:`ltlplan.translate`).
3. **Product search graph.**  Nodes ``(q, s, position, last letter)``: ``q`` in ``C``, ``s`` in
   ``S`` (None without a safe formula), *position* the goal the previous stage ended on (the
   start, a predicate's trajectory, or a region's centre: it determines the weights), *last
   letter* only when a formula uses ``X`` (see below), else None.  An edge reads one producible
   letter; it is dropped when it enters a bad (accepting) state of ``S`` or a state of ``C``
   from which no accepting state can be reached (the rejecting sink).  Each node steps the two
   automata on the producible letters (``|letters|`` steps, cached per automaton state, never
   ``2^|AP|``); letters with the same target node are grouped and only the cheapest is kept.
   The graph has at most ``|C| |S| |positions|`` nodes (times ``|letters|`` with ``X``), and
   it is built only as far as it is reachable from the start.
4. **Weights** (:mod:`ltlplan.planning.weights`): distance from the position to the set where the
   edge's needed predicates hold, minimised over the horizon's time grid, plus a small constant
   per stage.
5. **Search.**  Dijkstra (networkx, run backwards from a virtual sink) to a sink joined to
   every node whose ``q`` accepts and whose product state has a *hold letter* (a letter that
   keeps ``q`` accepting and ``s`` unchanged, so the run can go on forever).  Ties are broken deterministically by (weight,
   number of stages, then edge by edge the letter's key (fewer true predicates, then sorted
   names), then the target's automaton states).
6. **Stages.**  Every edge of the path that changes ``q`` ends a :class:`Stage`; edges that
   keep ``q`` (the safety automaton moves, or a letter change without a new goal) belong to the
   stage they are in.  Each stage gets its reference, safety polytope and monitored predicates,
   and is checked: ``x0`` inside the first safety set, each reference inside its safety set
   over the horizon.

Sampling semantics (matters only for ``X``): a run is turned into letters *stutter-free*: a new
letter is read each time the set of true predicates changes, so ``X a`` means "``a`` at the
next change", not "at the next time step".  Formulas without ``X`` are stutter-invariant and
the two readings agree; with ``X`` the planner never reads the same letter twice in a row and
the plan carries a warning.

The plan starts *before* the first letter is read: the letter at ``(t0, x0)`` is the run's first
letter; if it already takes the first planned edge, that stage is complete at once (a warning
says so).

Examples
--------
>>> import numpy as np
>>> import ltlplan
>>> from ltlplan.mission.model import Mission, Specification
>>> from ltlplan.planning.predicates import TrackPredicate, InsidePredicate
>>> from ltlplan.systems import Polytope, Reference, get_model
>>> spec = Specification(ltlplan.parse("F p2 & (!p2 U p1)"), ltlplan.parse("G p3"),
...                      "F p2 & (!p2 U p1)", "G p3")
>>> m = Mission("paper", get_model("paper"), np.array([1.0, -1.0]),
...     trajectories={"z1": Reference.linear([[0, 0.5], [-0.5, 0]], [0, 0.5]),
...                   "z2": Reference.constant([2.0, 2.0])},
...     regions={"box": Polytope.box([-30, -30], [30, 30])},
...     predicates={"p1": TrackPredicate("p1", "z1", 0.6, (0, 1)),
...                 "p2": TrackPredicate("p2", "z2", 0.6, (0, 1)),
...                 "p3": InsidePredicate("p3", "box")},
...     specification=spec)
>>> p = ltlplan.plan(m)
>>> [(s.goal, s.avoid, s.inside) for s in p.stages]
[('p1', ('p2',), ('p3',)), ('p2', (), ('p3',))]
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from typing import Any

import networkx as nx
import numpy as np

from ..automata.translate import translate
from ..errors import ControllerError, InvalidArgumentError, MissionError, NoAcceptingPathError
from ..logic.printing import to_string
from ..logic.syntax import FALSE, Formula
from ..systems import Polytope, Reference
from ..workspace.model import (WorkspaceError, build_workspace, implicit_obstacles, kept_false,
                               kept_true, moving_tracks, region_columns)
from .geometric import plan_on_workspace, rest_point
from .letters import (DEFAULT_MAX_LETTERS, default_exclusive, format_letter, formula_atoms,
                      letter_key, producible_letters, uses_next)
from .weights import (GRID_POINTS, STAGE_COST, STAY_COST, region_distance, time_grid,
                      track_distance)

__all__ = ["Stage", "Plan", "plan"]

_SINK = ("__sink__",)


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


def _skey(q: Any) -> tuple:
    if q is None:
        return (0, 0, "")
    if isinstance(q, (int, np.integer)):
        return (1, int(q), "")
    return (2, 0, str(q))


def _ctx_key(ctx: tuple) -> tuple:
    return tuple(tuple(sorted(c)) if isinstance(c, frozenset) else (c,) for c in ctx)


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
        value strictly inside the safe regions: see ``_goal_centre``).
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


# ---------------------------------------------------------------------------- helpers

class _Stepper:
    """Cached ``step`` of an automaton on letters restricted to its atoms."""

    def __init__(self, aut) -> None:
        self.aut = aut
        self.atoms = frozenset(aut.atoms)
        self._cache: dict = {}

    def __call__(self, q, letter: frozenset):
        key = (q, letter)
        try:
            return self._cache[key]
        except KeyError:
            r = self.aut.step(q, letter & self.atoms)
            self._cache[key] = r
            return r


def _live_states(aut, step: _Stepper, letters) -> set:
    """States of ``aut`` from which an accepting state is reachable over ``letters``."""
    pred: dict = {q: set() for q in aut.states}
    for q in aut.states:
        for a in letters:
            pred.setdefault(step(q, a), set()).add(q)
    live = set(aut.accepting)
    stack = list(live)
    while stack:
        q = stack.pop()
        for p in pred.get(q, ()):
            if p not in live:
                live.add(p)
                stack.append(p)
    return live


def _common_true(letters) -> frozenset:
    letters = list(letters)
    if not letters:
        return frozenset()
    out = set(letters[0])
    for a in letters[1:]:
        out &= a
    return frozenset(out)


def _centre(poly) -> np.ndarray:
    """Centre of a polytope; states that no row constrains are set to 0."""
    cols = np.any(poly.A != 0, axis=0)
    if np.all(cols):
        return np.asarray(poly.interior_point(), dtype=float)
    sub = Polytope(poly.A[:, cols], poly.lower, poly.upper, names=poly.names)
    x = np.zeros(poly.n)
    x[cols] = sub.interior_point()
    return x


def _goal_centre(mission, goal_names, group) -> np.ndarray:
    """Reference point of a region goal: the centre of the goal regions in the states they
    bound, the other states at rest.

    The states the goal regions bound (their rows' columns) get the centre of the rows of the
    intersection over those states only (a box: its midpoint; else the Chebyshev centre); every
    other state gets its rest value 0, or the closest value strictly inside the intersection
    (:func:`ltlplan.planning.geometric.rest_point`).  The Chebyshev centre of the whole
    intersection is degenerate in those states (any velocity the arena allows, any heading)."""
    P = _intersection(mission, group)
    goal_rows = [mission.regions[mission.predicates[nm].region] for nm in sorted(goal_names)]
    cols = np.zeros(P.n, dtype=bool)
    for R in goal_rows:
        cols |= np.any(np.asarray(R.A) != 0, axis=0)
    if not cols.any() or cols.all():
        return _centre(P)
    sub = np.all(P.A[:, ~cols] == 0, axis=1)
    try:
        Q = Polytope(P.A[sub][:, cols], P.lower[sub], P.upper[sub])
        # the goal regions' own centre (a box: its midpoint) when the kept regions allow it
        G = goal_rows[0]
        for R in goal_rows[1:]:
            G = G.intersect(R)
        gsub = np.all(G.A[:, ~cols] == 0, axis=1)
        c = Polytope(G.A[gsub][:, cols], G.lower[gsub], G.upper[gsub]).interior_point() \
            if gsub.any() else Q.interior_point()
        if not Q.contains(c):
            c = Q.interior_point()
    except ControllerError:
        return _centre(P)
    idx = np.flatnonzero(cols)
    return rest_point(P, {int(i): float(v) for i, v in zip(idx, c)})


def _intersection(mission, names):
    polys = [mission.regions[mission.predicates[n].region] for n in sorted(names)]
    if not polys:
        return None
    out = polys[0]
    for p in polys[1:]:
        out = out.intersect(p)
    return out


def _where(mission, key: str) -> dict:
    line, col = mission.where(key)
    return {"path": mission.path, "key": key, "line": line, "column": col}


# ---------------------------------------------------------------------------- workspace

_WS_CACHE: dict = {}


def _planar_inside(mission, name: str) -> bool:
    """Whether ``name`` is an inside predicate whose region lies in exactly two states."""
    p = mission.predicates.get(name)
    if p is None or p.kind != "inside":
        return False
    region = mission.regions.get(p.region)
    return region is not None and len(region_columns(region)) == 2


def _monitored_only(mission) -> list[str]:
    """Inside predicates of planar regions that the safe formula mentions without keeping them
    true or false under ``G`` (``G !(a & b)``, ``G (a -> X !b)``): without a workspace the
    planner cannot keep the way between stage ends out of them; their names, sorted."""
    safe = mission.specification.safe
    if safe is None:
        return []
    plain = kept_true(safe) | kept_false(safe)
    out = []
    for nm in sorted(formula_atoms(safe) - plain):
        p = mission.predicates.get(nm)
        if p is None or p.kind != "inside":
            continue
        region = mission.regions.get(p.region)
        if region is not None and len(region_columns(region)) == 2:
            out.append(nm)
    return out


def workspace_of(mission):
    """The mission's workspace: ``mission.workspace``, or for a mission built in Python the one
    made from its implicit obstacles (``G !p``), cached; None without either."""
    ws = getattr(mission, "workspace", None)
    if ws is not None:
        return ws
    key = id(mission)
    hit = _WS_CACHE.get(key)
    if hit is not None and hit[0] is mission:
        return hit[1]
    spec = mission.specification
    try:
        ws = build_workspace(None, state_names=mission.state_names, regions=mission.regions,
                             predicates=mission.predicates, safe=spec.safe, cosafe=spec.cosafe,
                             x0=mission.initial_state, trajectories=mission.trajectories)
    except WorkspaceError as exc:
        raise MissionError(exc.message, **_where(mission, exc.key or "specification.safe"),
                           hint=exc.hint) from None
    if len(_WS_CACHE) > 64:
        _WS_CACHE.clear()
    _WS_CACHE[key] = (mission, ws)
    return ws


# ---------------------------------------------------------------------------- plan

def _check_plan_arguments(mission, start, t0, letter):
    """The arguments of :func:`plan` checked: a Mission (or a mission file, loaded), ``start`` a
    pair, ``t0`` a finite number, ``letter`` a set of predicate names; TypeError/ltlplan errors."""
    if isinstance(mission, (str, os.PathLike)):
        # mission/ sits above planning/ (its model imports the predicates): loading a file here
        # is a convenience, imported on use so that no module-level import goes back up
        from ..mission.loader import load_mission

        mission = load_mission(mission)
    if not hasattr(mission, "specification") or not hasattr(mission, "simulation"):
        raise TypeError(f"plan expects a Mission (or the path of a mission file), got {type(mission).__name__}")
    if start is not None and (isinstance(start, (str, bytes)) or not isinstance(start, (tuple, list))
                              or len(start) != 2):
        raise TypeError(f"start must be a pair (co-safe state, safe state), got {start!r}"[:200])
    if isinstance(t0, bool) or not isinstance(t0, (int, float, np.integer, np.floating)):
        raise TypeError(f"t0 must be a number (the time reached, in s), got {type(t0).__name__}")
    if not math.isfinite(float(t0)):
        raise InvalidArgumentError(f"t0 must be finite, got {t0!r}")
    if letter is not None:
        if isinstance(letter, (str, bytes)) or not isinstance(letter, (set, frozenset, list, tuple)) \
                or not all(isinstance(a, str) for a in letter):
            raise TypeError(f"letter must be a set of predicate names, got {letter!r}"[:200])
        letter = frozenset(letter)
    return mission, start, float(t0), letter


def plan(mission, *, start: tuple[Any, Any] | None = None, x0: Any = None, t0: float = 0.0,
         letter: frozenset | None = None, stage_cost: float = STAGE_COST, max_letters: int = DEFAULT_MAX_LETTERS,
         grid_points: int = GRID_POINTS) -> Plan:
    """Plan a mission: the cheapest accepting path of the product automaton, as stages.

    Parameters
    ----------
    mission : Mission
    start : (cosafe state, safe state), optional
        Replan from these automaton states (the safe state is ignored without a safe formula).
        Default: the initial states.
    x0 : array_like (n,), optional
        The physical state reached (default: ``mission.initial_state``).
    t0 : float
        The time reached (global mission time) [s].
    letter : frozenset of str, optional
        The last letter read before replanning.  Used only when a formula has ``X``
        (stutter-free reading: the next letter must differ from it).
    stage_cost : float
        Constant added per stage (fewer stages win at equal distance).
    max_letters : int
        Refuse missions whose predicates allow more producible letters than this.
    grid_points : int
        Points of the time grid over ``simulation.horizon`` used by the weights and checks.

    Returns
    -------
    Plan

    Raises
    ------
    NoAcceptingPathError
        No accepting path over the producible letters (the message lists them).
    MissionError
        An atom that is no predicate, too many letters, ``x0`` outside the first stage's safety
        set, or a stage reference that leaves its safety set within the horizon.

    Examples
    --------
    See the module docstring.
    """
    mission, start, t0, letter = _check_plan_arguments(mission, start, t0, letter)
    spec = mission.specification
    sim = mission.simulation
    warnings: list[str] = []

    # -- 1. letters ---------------------------------------------------------------------
    names = formula_atoms(spec.cosafe) | formula_atoms(spec.safe)
    for key, f in (("specification.cosafe", spec.cosafe), ("specification.safe", spec.safe)):
        unknown = sorted(formula_atoms(f) - set(mission.predicates))
        if unknown:
            raise MissionError(f"atom(s) {', '.join(unknown)} of the formula are not predicates of "
                               f"the mission (known: {', '.join(sorted(mission.predicates))})",
                               **_where(mission, key))
    ws = workspace_of(mission)
    if ws is not None:
        return plan_on_workspace(mission, ws, start=start, x0=x0, t0=t0, letter=letter,
                                 stage_cost=stage_cost, names=names)
    exclusive = (default_exclusive(mission.predicates) if spec.exclusive is None
                 else tuple(spec.exclusive))
    extra: set[str] = set()
    for c in spec.constraints:
        extra |= formula_atoms(c) & set(mission.predicates)
    obstacles = implicit_obstacles(spec.safe, mission.predicates, mission.regions)
    if obstacles:
        moving = moving_tracks(mission.predicates, mission.trajectories, spec.cosafe, spec.safe)
        warnings.append(f"the obstacles {', '.join(obstacles)} (G !p) are only monitored, not "
                        f"avoided: the references of {', '.join(moving)} move, and the workspace "
                        "cells hold only constant references")
    raw = producible_letters(names | extra, exclusive, spec.constraints, max_letters=max_letters)
    letters = tuple(sorted({a & names for a in raw}, key=letter_key))

    # -- 2. automata --------------------------------------------------------------------
    C = (spec.cosafe_automaton if getattr(spec, "cosafe_automaton", None) is not None
         else translate(spec.cosafe, prefixes="good"))
    S = translate(spec.safe, prefixes="bad") if spec.safe is not None else None
    stepC = _Stepper(C)
    stepS = _Stepper(S) if S is not None else None
    bad = frozenset(S.accepting) if S is not None else frozenset()
    accepting = frozenset(C.accepting)
    live = _live_states(C, stepC, letters)
    stutter_free = uses_next(spec.cosafe, spec.safe)
    if stutter_free:
        warnings.append("formula uses X: letters are sampled on every change of the predicates' "
                        "truth values (stutter-free), so X means the next change, not the next "
                        "time step")

    if start is None:
        q_init = C.initial
        s_init = S.initial if S is not None else None
    else:
        q_init, s_init = start
        if q_init not in set(C.states):
            raise MissionError(f"start state {q_init!r} is not a state of the co-safe automaton "
                               f"(states: {list(C.states)})")
        if S is None:
            s_init = None
        elif s_init not in set(S.states):
            raise MissionError(f"start state {s_init!r} is not a state of the safety automaton "
                               f"(states: {list(S.states)})")
    x_start = np.array(mission.initial_state if x0 is None else x0, dtype=float).reshape(-1)
    n = mission.initial_state.size
    if x_start.size != n:
        raise MissionError(f"x0 has {x_start.size} components; the system has {n}")

    def allowed_text() -> str:
        shown = ", ".join(format_letter(a) for a in letters[:32])
        more = f", ... ({len(letters)} in all)" if len(letters) > 32 else ""
        return f"allowed letters: {shown}{more}"

    if s_init in bad:
        raise NoAcceptingPathError(
            f"the safety automaton is already in a bad state ({s_init!r}): the safe formula "
            f"{spec.safe_text} is violated", allowed_letters=letters)

    # -- 3. positions (where a stage ends) and the time grid --------------------------------
    T = time_grid(t0, sim.horizon, grid_points)
    samples: dict[str, np.ndarray] = {}
    for p in mission.predicates.values():
        if p.kind == "track" and p.name in names and p.trajectory not in samples:
            samples[p.trajectory] = np.atleast_2d(mission.trajectories[p.trajectory].sample(T))
    x0_ref = Reference.constant(x_start, name="x0")
    positions: dict[tuple, dict[str, Any] | None] = {
        ("start",): {"P": np.broadcast_to(x_start, (T.size, n)), "reference": x0_ref,
                     "trajectory": None}}

    overlap_cache: dict = {}

    def overlap(a: str, b: str) -> bool:
        """Whether the regions of inside predicates a and b have a common interior (cached)."""
        if (a, b) not in overlap_cache:
            try:
                _intersection(mission, (a, b))
                overlap_cache[(a, b)] = True
            except ControllerError:
                overlap_cache[(a, b)] = False
        return overlap_cache[(a, b)]

    def position(ctx: tuple) -> dict | None:
        """Where a stage ends: samples P (T, n), the reference tracked, its trajectory name.

        None for a region goal whose regions have no common interior."""
        if ctx in positions:
            return positions[ctx]
        if ctx[0] in ("track", "at"):
            pred = mission.predicates[ctx[1]]
            P = samples[pred.trajectory]
            if ctx[0] == "at":  # pinned at the switching time (the letter needs more than p)
                P = np.broadcast_to(P[ctx[2]], P.shape)
            entry: dict[str, Any] | None = {"P": P, "reference": mission.trajectories[pred.trajectory],
                     "trajectory": pred.trajectory}
        else:  # ("point", goal regions, regions kept during the stage)
            group = sorted(ctx[1] | ctx[2])
            try:
                if not all(overlap(a, b) for i, a in enumerate(group) for b in group[i + 1:]):
                    raise ControllerError("two of the regions do not overlap")
                point = _goal_centre(mission, ctx[1], group)
            except ControllerError:
                entry = None
            else:
                label = " & ".join(sorted(ctx[1]))
                entry = {"P": np.broadcast_to(point, (T.size, n)),
                         "reference": Reference.constant(point, name=f"centre of {label}"),
                         "trajectory": None}
        positions[ctx] = entry
        return entry

    def reached(ctx: tuple) -> dict[str, Any]:
        """The position of a context the search reached (those always exist)."""
        entry = position(ctx)
        if entry is None:  # pragma: no cover - the search keeps only contexts with a position
            raise RuntimeError(f"internal: the planner reached a context without a position: {ctx!r}")
        return entry

    stay_cache: dict = {}

    def stay_letters(q, s) -> tuple:
        key = (q, s)
        if key not in stay_cache:
            stay_cache[key] = tuple(a for a in letters if stepC(q, a) == q
                                    and (stepS is None or stepS(s, a) not in bad))
        return stay_cache[key]

    inside_names = frozenset(nm for nm in names if mission.predicates[nm].kind == "inside")
    kept_cache: dict = {}

    def kept_true(q, s) -> tuple:
        """(predicates true in every stay letter of (q, s), the inside ones or None if no stay
        letter)."""
        if (q, s) not in kept_cache:
            stay = stay_letters(q, s)
            kept = _common_true(stay) if stay else frozenset()
            kept_cache[(q, s)] = (kept, (kept & inside_names) if stay else None)
        return kept_cache[(q, s)]

    hold_cache: dict = {}

    def hold_letters(q, s) -> tuple:
        if (q, s) not in hold_cache:
            hold_cache[(q, s)] = tuple(a for a in letters if stepC(q, a) in accepting
                                       and (stepS is None or stepS(s, a) == s))
        return hold_cache[(q, s)]

    def possible(a) -> bool:
        """Whether the regions of the letter's inside predicates overlap pairwise (a letter
        with two disjoint regions never happens, whatever the automata allow)."""
        ins = sorted(nm for nm in a if mission.predicates[nm].kind == "inside")
        return all(overlap(x, y) for i, x in enumerate(ins) for y in ins[i + 1:])

    def fatal(q, s, name: str) -> bool:
        """Whether every producible letter with ``name`` true leads off every accepting path."""
        with_it = [a for a in letters if name in a and possible(a)]
        return bool(with_it) and all(
            stepC(q, a) not in live or (stepS is not None and stepS(s, a) in bad) for a in with_it)

    goal_cache: dict = {}
    along_cache: dict = {}

    def distance_along(ctx: tuple, name: str) -> np.ndarray:
        """Distance (T,) of the position ``ctx`` to the set where predicate ``name`` holds."""
        key = (ctx, name)
        if key not in along_cache:
            P = reached(ctx)["P"]
            p = mission.predicates[name]
            along_cache[key] = (track_distance(p, P, samples[p.trajectory]) if p.kind == "track"
                                else region_distance(mission.regions[p.region], P))
        return along_cache[key]

    def goal_cost(ctx: tuple, needed: frozenset, inside_stage: frozenset):
        """(distance, grid index, goal, next position) for making ``needed`` true from ``ctx``;
        None when the needed predicates cannot hold together on the horizon."""
        key = (ctx, needed, inside_stage)
        if key in goal_cache:
            return goal_cache[key]
        P = reached(ctx)["P"]
        tracks = sorted(nm for nm in needed if mission.predicates[nm].kind == "track")
        insides = sorted(nm for nm in needed if mission.predicates[nm].kind == "inside")
        result: tuple[float, int, str | None, tuple] | None = None
        if tracks:
            goal = tracks[0]
            g = mission.predicates[goal]
            Z = samples[g.trajectory]
            cost = track_distance(g, P, Z)
            # the run arrives near z(t): the others must hold within eps of it at that time
            # (those that hold all along z anyway constrain nothing)
            ctx_goal = ("track", goal)
            resid = np.zeros(T.size)
            for nm in sorted(needed - {goal}):
                r = distance_along(ctx_goal, nm)
                if r.max() > 0:
                    resid = np.maximum(resid, r)
            if resid.max() == 0:
                i = int(np.argmin(cost))
                result = (float(cost[i]), i, goal, ctx_goal)
            else:
                ok = resid <= float(g.epsilon) * (1 + 1e-12)
                if ok.any():
                    cost = np.where(ok, cost, np.inf)
                    i = int(np.argmin(cost))
                    result = (float(cost[i]), i, goal, ("at", goal, i))
        elif insides:
            # a region that already holds all along the position is no goal (e.g. the region
            # kept by the previous reference, when the source state has no self-loop)
            todo = [nm for nm in insides if distance_along(ctx, nm).max() > 0]
            if not todo:
                result = (0.0, 0, None, ctx)
            else:
                ctx2 = ("point", frozenset(insides), inside_stage)
                if position(ctx2) is not None:
                    cost = np.zeros(T.size)
                    for nm in todo:
                        cost = np.maximum(cost, distance_along(ctx, nm))
                    i = int(np.argmin(cost))
                    result = (float(cost[i]), i, todo[0], ctx2)
        else:
            result = (0.0, 0, None, ctx)
        goal_cache[key] = result
        return result

    def stage_edge(q, s, ctx, a):
        """(weight, goal, next position, switch index) of the stage edge reading ``a`` at
        (q, s), or None if its letter is not producible on the horizon."""
        kept, kept_inside = kept_true(q, s)
        needed = a - kept
        # inside predicates true in every stay letter and in a (all of a's without stay letters)
        inside_stage = (kept_inside & a) if kept_inside is not None else (a & inside_names)
        r = goal_cost(ctx, needed, inside_stage)
        if r is None:
            return None
        d, i, goal, ctx2 = r
        return stage_cost + d, goal, ctx2, i

    # -- 4. build the product search graph from the start -------------------------------
    G = nx.DiGraph()
    last = frozenset(letter) & names if (letter is not None and stutter_free) else None
    start_node: tuple = (q_init, s_init, ("start",), last)
    G.add_node(start_node)
    frontier = [start_node]
    seen = {start_node}
    not_producible: set = set()  # letters dropped: their predicates never hold together
    while frontier:
        u = frontier.pop()
        q, s, ctx, prev = u
        if q in accepting and hold_letters(q, s):
            G.add_edge(u, _SINK, weight=0.0, kind="sink", letter=None)
        best: dict = {}
        for a in letters:
            if stutter_free and a == prev:
                continue
            q2 = stepC(q, a)
            if q2 not in live:
                continue
            s2 = stepS(s, a) if stepS is not None else None
            if s2 in bad:
                continue
            nxt = a if stutter_free else None
            if q2 == q:
                if s2 == s and not stutter_free:
                    continue  # a pure self-loop: reading it changes nothing
                w, kind, goal, ctx2, i = STAY_COST, "stay", None, ctx, 0
            else:
                r = stage_edge(q, s, ctx, a)
                if r is None:
                    not_producible.add(a)
                    continue
                w, goal, ctx2, i = r
                kind = "stage"
            v = (q2, s2, ctx2, nxt)
            cand = (w, letter_key(a))
            if v not in best or cand < best[v][0]:
                best[v] = (cand, {"weight": w, "kind": kind, "letter": a, "goal": goal,
                                  "switch": i})
        for v in sorted(best, key=lambda v: (_skey(v[0]), _skey(v[1]), _ctx_key(v[2]))):
            G.add_edge(u, v, **best[v][1])
            if v not in seen:
                seen.add(v)
                frontier.append(v)

    # -- 5. shortest accepting path, ties broken deterministically -----------------------
    dist = nx.single_source_dijkstra_path_length(G.reverse(copy=False), _SINK, weight="weight") \
        if _SINK in G else {}
    if start_node not in dist:
        causes = []
        if q_init in live:  # the co-safe automaton alone could accept over these letters
            if not_producible:
                shown = ", ".join(format_letter(a) for a in sorted(not_producible, key=letter_key)[:8])
                causes.append(f"the letters {shown} were dropped because their predicates do not "
                              f"hold together anywhere on the horizon ({sim.horizon:g} s)")
            if S is not None:
                causes.append(f"the safe formula {spec.safe_text} blocks the other paths (or "
                              "leaves no letter to hold after acceptance)")
        hint = ("; " + " and ".join(causes)) if causes else ""
        raise NoAcceptingPathError(
            f"no accepting path: the co-safe formula {spec.cosafe_text} cannot be satisfied from "
            f"state {q_init!r} with the letters the workspace can produce{hint}; {allowed_text()}",
            allowed_letters=letters)

    def tol(d: float) -> float:  # far below STAY_COST relative to any path length
        return 1e-11 * max(1.0, abs(d))

    hops: dict = {_SINK: 0}
    for u in sorted(dist, key=lambda v: dist[v]):
        if u == _SINK:
            continue
        options = [(1 if G.edges[u, v]["kind"] == "stage" else 0) + hops[v]
                   for v in G.successors(u)
                   if v in hops and abs(G.edges[u, v]["weight"] + dist[v] - dist[u]) <= tol(dist[u])]
        if options:
            hops[u] = min(options)

    walk: list[tuple] = []
    u = start_node
    while u != _SINK:
        cands = []
        for v in G.successors(u):
            e = G.edges[u, v]
            if v in hops and abs(e["weight"] + dist[v] - dist[u]) <= tol(dist[u]):
                stg = 1 if e["kind"] == "stage" else 0
                if v == _SINK:
                    rank: tuple = (stg + hops[v], ())
                else:
                    rank = (stg + hops[v], letter_key(e["letter"]), _skey(v[0]), _skey(v[1]),
                            _ctx_key(v[2]))
                cands.append((rank, v))
        if cands:
            cands.sort(key=lambda c: c[0])
            v = cands[0][1]
        else:  # pragma: no cover - rounding left no tight edge: take the best one
            v = min((x for x in G.successors(u) if x in dist),
                    key=lambda x: G.edges[u, x]["weight"] + dist[x])
        walk.append((u, v, G.edges[u, v]))
        u = v

    # -- 6. stages --------------------------------------------------------------------
    stages: list[Stage] = []
    free_bounds: dict[tuple, list[int]] = {}
    path = [(q_init, s_init)]
    stage_steps: list[frozenset] = []
    stage_weight = 0.0
    stage_safe_states = [s_init]
    prev_ref = reached(("start",))
    last_letter = None
    for u, v, e in walk:
        if v == _SINK:
            break
        (q, s, ctx, _), (q2, s2, ctx2, _) = u, v
        a = e["letter"]
        last_letter = a
        stage_steps.append(a)
        stage_weight += e["weight"]
        if (q2, s2) != path[-1]:
            path.append((q2, s2))
        if e["kind"] != "stage":
            stage_safe_states.append(s2)
            continue
        stay = tuple(dict.fromkeys(b for ss in stage_safe_states for b in stay_letters(q, ss)))
        inside = tuple(sorted(nm for nm in _common_true(stay + (a,))
                              if mission.predicates[nm].kind == "inside"))
        avoid = tuple(sorted(nm for nm in names
                             if nm not in a and all(nm not in b for b in stay)
                             and all(fatal(q, ss, nm) for ss in stage_safe_states)))
        goal = e["goal"]
        if goal is None:
            ref, traj = prev_ref["reference"], prev_ref["trajectory"]
        else:
            end = reached(ctx2)
            ref, traj = end["reference"], end["trajectory"]
            prev_ref = end
        safe_set = None
        if inside:
            try:
                safe_set = _intersection(mission, inside)
            except ControllerError as exc:
                raise MissionError(f"stage {len(stages) + 1}: the regions of {', '.join(inside)} "
                                   f"must hold together but {exc}",
                                   **_where(mission, f"predicates.{inside[0]}")) from None
            if not safe_set.is_full_rank and sim.free_state_bound is not None:
                full = safe_set.with_bounds_for_free_states(sim.free_state_bound,
                                                            state_names=mission.state_names)
                added = tuple(nm[len("free bound on "):] for nm in full.names[safe_set.k:])
                free_bounds.setdefault(added, []).append(len(stages) + 1)
                safe_set = full
        try:
            stay_guard = C.guard(q, q)
        except Exception:  # noqa: BLE001 - an automaton without that edge
            stay_guard = FALSE
        stages.append(Stage(
            index=len(stages) + 1, source=q, target=q2, safe_source=stage_safe_states[0],
            safe_target=s2, letter=a, goal=goal, trajectory=traj, reference=ref,
            safe_set=safe_set, inside=inside, avoid=avoid, stay_guard=stay_guard,
            guard=C.guard(q, q2), weight=stage_weight, steps=tuple(stage_steps),
            switch_time=float(T[e["switch"]])))
        stage_steps, stage_weight, stage_safe_states = [], 0.0, [s2]

    for added, where in free_bounds.items():
        which = "stage" + ("s " if len(where) > 1 else " ") + ", ".join(map(str, where))
        warnings.append(f"{which}: added |x_i| <= {sim.free_state_bound:g} to the safety set for "
                        f"the states no region constrains ({', '.join(added)}), so that its "
                        "matrix has full column rank")
    qf, sf = path[-1]
    holds_ = hold_letters(qf, sf)
    try:
        first = mission.letter(t0, x_start) & names
    except Exception:  # noqa: BLE001 - evaluation problems surface when the run starts
        first = None
    # hold: the last planned letter if it can be held, else the letter true now, else the first
    hold = next((a for a in (last_letter, first) if a is not None and a in holds_), holds_[0])

    state_text = "the initial state" if x0 is None else f"the state x0 at t0 = {t0:g}"
    # -- 7. checks ------------------------------------------------------------------------
    if stages and stages[0].safe_set is not None and not stages[0].safe_set.contains(x_start):
        P = stages[0].safe_set
        row = P.violated_row(x_start)
        what = f"{P.names[row[0]]} (signed distance {row[2]:.6g})" if row else "a row"
        at = _where(mission, "initial_state") if x0 is None else {"path": mission.path}
        raise MissionError(
            f"{state_text} {x_start.tolist()} is not strictly inside the safety set of stage 1 "
            f"({' & '.join(stages[0].inside)}): {what} is violated", **at,
            hint="the barrier needs the state strictly inside the safe set")
    for st in stages:
        if st.safe_set is None or st.reference is None:
            continue
        if st.reference.dim != n:
            warnings.append(f"stage {st.index}: reference of dimension {st.reference.dim} not "
                            f"checked against the {n}-dimensional safety set")
            continue
        Z = samples[st.trajectory] if st.trajectory in samples else \
            np.atleast_2d(st.reference.sample(T))
        ok = np.asarray(st.safe_set.contains(Z, strict=True), dtype=bool).reshape(-1)
        if not ok.all():
            i = int(np.argmin(ok))
            idx, rname, sd = st.safe_set.violated_row(Z[i])
            a_i = st.safe_set.A[idx]
            val = float(a_i @ Z[i])
            if st.trajectory is not None:
                key, what = f"trajectories.{st.trajectory}", f"trajectory {st.trajectory}"
            elif st.goal is not None:
                key, what = f"predicates.{st.goal}", f"the centre of the region of {st.goal}"
            else:
                key, what = "initial_state", "the start state"
            raise MissionError(
                f"stage {st.index} ({st.source} -> {st.target}): {what} leaves its safety set "
                f"({' & '.join(st.inside)}) at t = {T[i]:.6g} s: {rname} requires "
                f"{st.safe_set.lower[idx]:.6g} < a.x < {st.safe_set.upper[idx]:.6g} but a.x = "
                f"{val:.6g} (a = {a_i.tolist()})", **_where(mission, key),
                hint="the reference must stay strictly inside the safety set over "
                     f"simulation.horizon = {sim.horizon:g} s")

    # -- 8. the first letter of the run (a replan starts from states that have read it) ----
    if start is None and first is not None:
        q1 = stepC(q_init, first)
        here = _where(mission, "initial_state") if x0 is None else {"path": mission.path}
        true_now = format_letter(first)
        if stepS is not None and stepS(s_init, first) in bad:
            raise MissionError(
                f"{state_text} {x_start.tolist()} already violates the safe formula "
                f"{spec.safe_text}: the letter at t0 = {t0:g} is {true_now}", **here,
                hint="move the initial state (or the regions) so that the safe formula holds at t0")
        if q1 not in live:
            raise MissionError(
                f"{state_text} {x_start.tolist()} already makes the co-safe formula "
                f"{spec.cosafe_text} unsatisfiable: the letter at t0 = {t0:g} is {true_now}, which "
                f"leads the co-safe automaton from {q_init} to its rejecting sink {q1}", **here,
                hint="move the initial state, or the trajectories/regions of the predicates true "
                     "in that letter, so that the run does not start inside them")
        if q1 != q_init:
            planned = bool(stages) and stages[0].target == q1
            warnings.append(f"the letter {true_now} at t0 = {t0:g} already moves the co-safe "
                            f"automaton {q_init} -> {q1}"
                            + (": stage 1 is complete at once" if planned else
                               ": not the planned edge, the run replans from the state reached"))

    if not obstacles:
        unplanned = sorted(set(_monitored_only(mission)) | {
            nm for st in stages for nm in st.avoid if _planar_inside(mission, nm)})
        if unplanned:
            warnings.append(
                f"{', '.join(unplanned)} (regions in the plane of two states) must be avoided or "
                "kept false in some order, and without a workspace the planner does not route the "
                "way between stage ends around them (only `G !p` makes an obstacle): the run only "
                "monitors them and may cross them; add a `workspace:` section in their plane to "
                "plan around them")

    cost = float(sum(e["weight"] for _, _, e in walk))
    return Plan(mission=mission, cosafe=C, safe=S, stages=tuple(stages), path=tuple(path),
                cost=cost, allowed_letters=letters, hold_letter=hold, warnings=tuple(warnings),
                start=(q_init, s_init), x0=x_start, t0=float(t0))
