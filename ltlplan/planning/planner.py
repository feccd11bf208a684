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

import math
import os
from typing import Any

import numpy as np

from ..errors import ControllerError, InvalidArgumentError, MissionError, NoAcceptingPathError
from ..systems import Reference
from ..workspace.model import (WorkspaceError, build_workspace, implicit_obstacles, kept_false,
                               kept_true, moving_tracks, region_columns)
from .geometric import plan_on_workspace
from .letters import (DEFAULT_MAX_LETTERS, default_exclusive, format_letter, formula_atoms,
                      letter_key, producible_letters, uses_next)
from .model import Plan, Stage
from .product import SINK, Product, cheapest_walk, common_true, explore, guard, where
from .references import goal_centre, region_intersection
from .weights import (GRID_POINTS, STAGE_COST, STAY_COST, region_distance, time_grid,
                      track_distance)

__all__ = ["Stage", "Plan", "plan"]

def _skey(q: Any) -> tuple:
    if q is None:
        return (0, 0, "")
    if isinstance(q, (int, np.integer)):
        return (1, int(q), "")
    return (2, 0, str(q))


def _ctx_key(ctx: tuple) -> tuple:
    return tuple(tuple(sorted(c)) if isinstance(c, frozenset) else (c,) for c in ctx)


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
        raise MissionError(exc.message, **where(mission, exc.key or "specification.safe"),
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
    names = formula_atoms(spec.cosafe) | formula_atoms(spec.safe)
    for key, f in (("specification.cosafe", spec.cosafe), ("specification.safe", spec.safe)):
        unknown = sorted(formula_atoms(f) - set(mission.predicates))
        if unknown:
            raise MissionError(f"atom(s) {', '.join(unknown)} of the formula are not predicates of "
                               f"the mission (known: {', '.join(sorted(mission.predicates))})",
                               **where(mission, key))
    ws = workspace_of(mission)
    if ws is not None:
        return plan_on_workspace(mission, ws, start=start, x0=x0, t0=t0, letter=letter,
                                 stage_cost=stage_cost, names=names)
    warnings: list[str] = []
    letters, obstacles = _abstract_letters(mission, names, max_letters, warnings)
    P = Product.of(spec, letters)
    stutter_free = uses_next(spec.cosafe, spec.safe)
    if stutter_free:
        warnings.append("formula uses X: letters are sampled on every change of the predicates' "
                        "truth values (stutter-free), so X means the next change, not the next "
                        "time step")
    q_init, s_init = _start_states(P, start)
    x_start = np.array(mission.initial_state if x0 is None else x0, dtype=float).reshape(-1)
    n = mission.initial_state.size
    if x_start.size != n:
        raise MissionError(f"x0 has {x_start.size} components; the system has {n}")
    if s_init in P.bad:
        raise NoAcceptingPathError(
            f"the safety automaton is already in a bad state ({s_init!r}): the safe formula "
            f"{spec.safe_text} is violated", allowed_letters=letters)

    # -- the product search graph from the start, its cheapest accepting path
    T = time_grid(t0, mission.simulation.horizon, grid_points)
    K = _Contexts(mission, P, names, T, x_start, stage_cost)
    last = frozenset(letter) & names if (letter is not None and stutter_free) else None
    start_node: tuple = (q_init, s_init, ("start",), last)
    not_producible: set = set()  # letters dropped: their predicates never hold together
    G = explore(start_node, lambda u: K.expand(u, stutter_free, not_producible))
    walk = cheapest_walk(G, start_node, lambda e, v: (letter_key(e["letter"]), _skey(v[0]),
                                                       _skey(v[1]), _ctx_key(v[2])))
    if walk is None:
        raise _no_path(mission, P, q_init, not_producible)

    stages, path, last_letter = _stages_of(K, walk, q_init, s_init, warnings)
    qf, sf = path[-1]
    holds_ = K.hold_letters(qf, sf)
    try:
        first = mission.letter(t0, x_start) & names
    except Exception:  # noqa: BLE001 - evaluation problems surface when the run starts
        first = None
    # hold: the last planned letter if it can be held, else the letter true now, else the first
    hold = next((a for a in (last_letter, first) if a is not None and a in holds_), holds_[0])

    state_text = "the initial state" if x0 is None else f"the state x0 at t0 = {t0:g}"
    _check_stages(mission, stages, K, x_start, state_text, x0 is None, warnings)
    if start is None and first is not None:
        _check_first_letter(mission, P, stages, first, q_init, s_init, x_start, t0, state_text,
                            x0 is None, warnings)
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
    return Plan(mission=mission, cosafe=P.C, safe=P.S, stages=tuple(stages), path=tuple(path),
                cost=cost, allowed_letters=letters, hold_letter=hold, warnings=tuple(warnings),
                start=(q_init, s_init), x0=x_start, t0=float(t0))


# ---------------------------------------------------------------------------- parts of plan

def _abstract_letters(mission, names, max_letters, warnings):
    """The producible letters over ``names`` (exclusive groups, constraints) and the implicit
    obstacles (only monitored without a workspace: a warning says so)."""
    spec = mission.specification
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
    return letters, obstacles


def _start_states(P: Product, start) -> tuple[Any, Any]:
    """The product state to plan from: the initial one, or ``start`` checked."""
    if start is None:
        return P.initial
    q_init, s_init = start
    if q_init not in set(P.C.states):
        raise MissionError(f"start state {q_init!r} is not a state of the co-safe automaton "
                           f"(states: {list(P.C.states)})")
    if P.S is None:
        s_init = None
    elif s_init not in set(P.S.states):
        raise MissionError(f"start state {s_init!r} is not a state of the safety automaton "
                           f"(states: {list(P.S.states)})")
    return q_init, s_init


def _allowed_text(letters) -> str:
    shown = ", ".join(format_letter(a) for a in letters[:32])
    more = f", ... ({len(letters)} in all)" if len(letters) > 32 else ""
    return f"allowed letters: {shown}{more}"


def _no_path(mission, P: Product, q_init, not_producible) -> NoAcceptingPathError:
    """The error of a product without an accepting path, with its likely causes."""
    spec = mission.specification
    causes = []
    if q_init in P.live:  # the co-safe automaton alone could accept over these letters
        if not_producible:
            shown = ", ".join(format_letter(a) for a in sorted(not_producible, key=letter_key)[:8])
            causes.append(f"the letters {shown} were dropped because their predicates do not "
                          f"hold together anywhere on the horizon ({mission.simulation.horizon:g} s)")
        if P.S is not None:
            causes.append(f"the safe formula {spec.safe_text} blocks the other paths (or "
                          "leaves no letter to hold after acceptance)")
    hint = ("; " + " and ".join(causes)) if causes else ""
    return NoAcceptingPathError(
        f"no accepting path: the co-safe formula {spec.cosafe_text} cannot be satisfied from "
        f"state {q_init!r} with the letters the workspace can produce{hint}; "
        f"{_allowed_text(P.letters)}", allowed_letters=P.letters)


class _Contexts:
    """The nodes of the planner without a workspace: where each stage ends (its *context*), the
    weights of the edges from there, and the letters that keep or hold a product state.

    A context is ``("start",)``, ``("track", p)`` (on the trajectory of ``p``), ``("at", p, i)``
    (on it, pinned at the grid time ``T[i]``) or ``("point", goal regions, kept regions)`` (the
    centre of the goal regions inside the kept ones)."""

    def __init__(self, mission, P: Product, names, T, x_start, stage_cost: float) -> None:
        self.mission = mission
        self.P = P
        self.letters = P.letters
        self.names = names
        self.T = T
        self.stage_cost = stage_cost
        n = mission.initial_state.size
        self.samples: dict[str, np.ndarray] = {}
        for p in mission.predicates.values():
            if p.kind == "track" and p.name in names and p.trajectory not in self.samples:
                self.samples[p.trajectory] = np.atleast_2d(
                    mission.trajectories[p.trajectory].sample(T))
        x0_ref = Reference.constant(x_start, name="x0")
        self.positions: dict[tuple, dict[str, Any] | None] = {
            ("start",): {"P": np.broadcast_to(x_start, (T.size, n)), "reference": x0_ref,
                         "trajectory": None}}
        self.inside_names = frozenset(nm for nm in names
                                      if mission.predicates[nm].kind == "inside")
        self._overlap: dict = {}
        self._stay: dict = {}
        self._kept: dict = {}
        self._hold: dict = {}
        self._goal: dict = {}
        self._along: dict = {}

    def overlap(self, a: str, b: str) -> bool:
        """Whether the regions of inside predicates a and b have a common interior (cached)."""
        if (a, b) not in self._overlap:
            try:
                region_intersection(self.mission, (a, b))
                self._overlap[(a, b)] = True
            except ControllerError:
                self._overlap[(a, b)] = False
        return self._overlap[(a, b)]

    def position(self, ctx: tuple) -> dict | None:
        """Where a stage ends: samples P (T, n), the reference tracked, its trajectory name.

        None for a region goal whose regions have no common interior."""
        if ctx in self.positions:
            return self.positions[ctx]
        mission, T = self.mission, self.T
        n = mission.initial_state.size
        if ctx[0] in ("track", "at"):
            pred = mission.predicates[ctx[1]]
            P = self.samples[pred.trajectory]
            if ctx[0] == "at":  # pinned at the switching time (the letter needs more than p)
                P = np.broadcast_to(P[ctx[2]], P.shape)
            entry: dict[str, Any] | None = {"P": P, "reference": mission.trajectories[pred.trajectory],
                                            "trajectory": pred.trajectory}
        else:  # ("point", goal regions, regions kept during the stage)
            group = sorted(ctx[1] | ctx[2])
            try:
                if not all(self.overlap(a, b) for i, a in enumerate(group) for b in group[i + 1:]):
                    raise ControllerError("two of the regions do not overlap")
                point = goal_centre(mission, ctx[1], group)
            except ControllerError:
                entry = None
            else:
                label = " & ".join(sorted(ctx[1]))
                entry = {"P": np.broadcast_to(point, (T.size, n)),
                         "reference": Reference.constant(point, name=f"centre of {label}"),
                         "trajectory": None}
        self.positions[ctx] = entry
        return entry

    def reached(self, ctx: tuple) -> dict[str, Any]:
        """The position of a context the search reached (those always exist)."""
        entry = self.position(ctx)
        if entry is None:  # pragma: no cover - the search keeps only contexts with a position
            raise RuntimeError(f"internal: the planner reached a context without a position: {ctx!r}")
        return entry

    def stay_letters(self, q, s) -> tuple:
        """The letters that keep ``q`` and do not make ``s`` bad."""
        key = (q, s)
        if key not in self._stay:
            P = self.P
            self._stay[key] = tuple(a for a in self.letters if P.stepC(q, a) == q
                                    and (P.stepS is None or P.stepS(s, a) not in P.bad))
        return self._stay[key]

    def kept(self, q, s) -> tuple:
        """(predicates true in every stay letter of (q, s), the inside ones or None if no stay
        letter)."""
        if (q, s) not in self._kept:
            stay = self.stay_letters(q, s)
            kept = common_true(stay) if stay else frozenset()
            self._kept[(q, s)] = (kept, (kept & self.inside_names) if stay else None)
        return self._kept[(q, s)]

    def hold_letters(self, q, s) -> tuple:
        """The letters that take ``q`` to an accepting state and keep ``s``."""
        if (q, s) not in self._hold:
            P = self.P
            self._hold[(q, s)] = tuple(a for a in self.letters if P.stepC(q, a) in P.accepting
                                       and (P.stepS is None or P.stepS(s, a) == s))
        return self._hold[(q, s)]

    def possible(self, a) -> bool:
        """Whether the regions of the letter's inside predicates overlap pairwise (a letter
        with two disjoint regions never happens, whatever the automata allow)."""
        ins = sorted(nm for nm in a if self.mission.predicates[nm].kind == "inside")
        return all(self.overlap(x, y) for i, x in enumerate(ins) for y in ins[i + 1:])

    def fatal(self, q, s, name: str) -> bool:
        """Whether every producible letter with ``name`` true leads off every accepting path."""
        P = self.P
        with_it = [a for a in self.letters if name in a and self.possible(a)]
        return bool(with_it) and all(
            P.stepC(q, a) not in P.live or (P.stepS is not None and P.stepS(s, a) in P.bad)
            for a in with_it)

    def distance_along(self, ctx: tuple, name: str) -> np.ndarray:
        """Distance (T,) of the position ``ctx`` to the set where predicate ``name`` holds."""
        key = (ctx, name)
        if key not in self._along:
            P = self.reached(ctx)["P"]
            p = self.mission.predicates[name]
            self._along[key] = (track_distance(p, P, self.samples[p.trajectory])
                                if p.kind == "track"
                                else region_distance(self.mission.regions[p.region], P))
        return self._along[key]

    def goal_cost(self, ctx: tuple, needed: frozenset, inside_stage: frozenset):
        """(distance, grid index, goal, next position) for making ``needed`` true from ``ctx``;
        None when the needed predicates cannot hold together on the horizon."""
        key = (ctx, needed, inside_stage)
        if key in self._goal:
            return self._goal[key]
        preds = self.mission.predicates
        tracks = sorted(nm for nm in needed if preds[nm].kind == "track")
        insides = sorted(nm for nm in needed if preds[nm].kind == "inside")
        result: tuple[float, int, str | None, tuple] | None
        if tracks:
            result = self._track_goal(ctx, needed, tracks[0])
        elif insides:
            result = self._region_goal(ctx, insides, inside_stage)
        else:
            result = (0.0, 0, None, ctx)
        self._goal[key] = result
        return result

    def _track_goal(self, ctx, needed, goal):
        """goal_cost for a needed tracking predicate ``goal`` (the first one)."""
        P = self.reached(ctx)["P"]
        g = self.mission.predicates[goal]
        cost = track_distance(g, P, self.samples[g.trajectory])
        # the run arrives near z(t): the others must hold within eps of it at that time
        # (those that hold all along z anyway constrain nothing)
        ctx_goal = ("track", goal)
        resid = np.zeros(self.T.size)
        for nm in sorted(needed - {goal}):
            r = self.distance_along(ctx_goal, nm)
            if r.max() > 0:
                resid = np.maximum(resid, r)
        if resid.max() == 0:
            i = int(np.argmin(cost))
            return (float(cost[i]), i, goal, ctx_goal)
        ok = resid <= float(g.epsilon) * (1 + 1e-12)
        if ok.any():
            cost = np.where(ok, cost, np.inf)
            i = int(np.argmin(cost))
            return (float(cost[i]), i, goal, ("at", goal, i))
        return None

    def _region_goal(self, ctx, insides, inside_stage):
        """goal_cost for needed inside predicates only."""
        # a region that already holds all along the position is no goal (e.g. the region
        # kept by the previous reference, when the source state has no self-loop)
        todo = [nm for nm in insides if self.distance_along(ctx, nm).max() > 0]
        if not todo:
            return (0.0, 0, None, ctx)
        ctx2 = ("point", frozenset(insides), inside_stage)
        if self.position(ctx2) is None:
            return None
        cost = np.zeros(self.T.size)
        for nm in todo:
            cost = np.maximum(cost, self.distance_along(ctx, nm))
        i = int(np.argmin(cost))
        return (float(cost[i]), i, todo[0], ctx2)

    def stage_edge(self, q, s, ctx, a):
        """(weight, goal, next position, switch index) of the stage edge reading ``a`` at
        (q, s), or None if its letter is not producible on the horizon."""
        kept, kept_inside = self.kept(q, s)
        needed = a - kept
        # inside predicates true in every stay letter and in a (all of a's without stay letters)
        inside_stage = (kept_inside & a) if kept_inside is not None else (a & self.inside_names)
        r = self.goal_cost(ctx, needed, inside_stage)
        if r is None:
            return None
        d, i, goal, ctx2 = r
        return self.stage_cost + d, goal, ctx2, i

    def expand(self, u, stutter_free: bool, not_producible: set) -> list[tuple[Any, dict]]:
        """The edges out of the product node ``u = (q, s, ctx, last letter)``: to the sink when
        ``q`` accepts and can be held, and per target node the cheapest letter (ties: the
        letter's key), sorted by target."""
        if u == SINK:
            return []
        P = self.P
        q, s, ctx, prev = u
        out: list[tuple[Any, dict]] = []
        if q in P.accepting and self.hold_letters(q, s):
            out.append((SINK, {"weight": 0.0, "kind": "sink", "letter": None}))
        best: dict = {}
        for a in self.letters:
            if stutter_free and a == prev:
                continue
            r = P.step(q, s, a)
            if r is None:
                continue
            q2, s2 = r
            nxt = a if stutter_free else None
            if q2 == q:
                if s2 == s and not stutter_free:
                    continue  # a pure self-loop: reading it changes nothing
                w, kind, goal, ctx2, i = STAY_COST, "stay", None, ctx, 0
            else:
                e = self.stage_edge(q, s, ctx, a)
                if e is None:
                    not_producible.add(a)
                    continue
                w, goal, ctx2, i = e
                kind = "stage"
            v = (q2, s2, ctx2, nxt)
            cand = (w, letter_key(a))
            if v not in best or cand < best[v][0]:
                best[v] = (cand, {"weight": w, "kind": kind, "letter": a, "goal": goal,
                                  "switch": i})
        for v in sorted(best, key=lambda v: (_skey(v[0]), _skey(v[1]), _ctx_key(v[2]))):
            out.append((v, best[v][1]))
        return out


def _stages_of(K: _Contexts, walk, q_init, s_init, warnings):
    """The stages of the cheapest walk: every edge that changes ``q`` ends one; returns
    ``(stages, product path, last letter read)`` (and warns about added free-state bounds)."""
    mission, C = K.mission, K.P.C
    sim = mission.simulation
    stages: list[Stage] = []
    free_bounds: dict[tuple, list[int]] = {}
    path = [(q_init, s_init)]
    stage_steps: list[frozenset] = []
    stage_weight = 0.0
    stage_safe_states = [s_init]
    prev_ref = K.reached(("start",))
    last_letter = None
    for u, v, e in walk:
        if v == SINK:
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
        stay = tuple(dict.fromkeys(b for ss in stage_safe_states for b in K.stay_letters(q, ss)))
        inside = tuple(sorted(nm for nm in common_true(stay + (a,))
                              if mission.predicates[nm].kind == "inside"))
        avoid = tuple(sorted(nm for nm in K.names
                             if nm not in a and all(nm not in b for b in stay)
                             and all(K.fatal(q, ss, nm) for ss in stage_safe_states)))
        if e["goal"] is None:
            ref, traj = prev_ref["reference"], prev_ref["trajectory"]
        else:
            end = K.reached(ctx2)
            ref, traj = end["reference"], end["trajectory"]
            prev_ref = end
        safe_set = _stage_safe_set(mission, inside, len(stages) + 1, free_bounds)
        stages.append(Stage(
            index=len(stages) + 1, source=q, target=q2, safe_source=stage_safe_states[0],
            safe_target=s2, letter=a, goal=e["goal"], trajectory=traj, reference=ref,
            safe_set=safe_set, inside=inside, avoid=avoid, stay_guard=guard(C, q, q),
            guard=C.guard(q, q2), weight=stage_weight, steps=tuple(stage_steps),
            switch_time=float(K.T[e["switch"]])))
        stage_steps, stage_weight, stage_safe_states = [], 0.0, [s2]
    for added, at in free_bounds.items():
        which = "stage" + ("s " if len(at) > 1 else " ") + ", ".join(map(str, at))
        warnings.append(f"{which}: added |x_i| <= {sim.free_state_bound:g} to the safety set for "
                        f"the states no region constrains ({', '.join(added)}), so that its "
                        "matrix has full column rank")
    return stages, path, last_letter


def _stage_safe_set(mission, inside, index: int, free_bounds: dict):
    """The intersection of the regions kept in a stage (None for none), with
    ``simulation.free_state_bound`` rows for the states it leaves free (noted in
    ``free_bounds``: added names -> stage indices)."""
    if not inside:
        return None
    sim = mission.simulation
    try:
        safe_set = region_intersection(mission, inside)
    except ControllerError as exc:
        raise MissionError(f"stage {index}: the regions of {', '.join(inside)} "
                           f"must hold together but {exc}",
                           **where(mission, f"predicates.{inside[0]}")) from None
    if not safe_set.is_full_rank and sim.free_state_bound is not None:
        full = safe_set.with_bounds_for_free_states(sim.free_state_bound,
                                                    state_names=mission.state_names)
        added = tuple(nm[len("free bound on "):] for nm in full.names[safe_set.k:])
        free_bounds.setdefault(added, []).append(index)
        safe_set = full
    return safe_set


def _check_stages(mission, stages, K: _Contexts, x_start, state_text: str, initial: bool,
                  warnings) -> None:
    """``x_start`` strictly inside the first safety set, each reference inside its safety set
    over the horizon (MissionError otherwise)."""
    sim, T, n = mission.simulation, K.T, mission.initial_state.size
    if stages and stages[0].safe_set is not None and not stages[0].safe_set.contains(x_start):
        P = stages[0].safe_set
        row = P.violated_row(x_start)
        what = f"{P.names[row[0]]} (signed distance {row[2]:.6g})" if row else "a row"
        at = where(mission, "initial_state") if initial else {"path": mission.path}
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
        Z = K.samples[st.trajectory] if st.trajectory in K.samples else \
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
                f"{val:.6g} (a = {a_i.tolist()})", **where(mission, key),
                hint="the reference must stay strictly inside the safety set over "
                     f"simulation.horizon = {sim.horizon:g} s")


def _check_first_letter(mission, P: Product, stages, first, q_init, s_init, x_start, t0,
                        state_text: str, initial: bool, warnings) -> None:
    """The first letter of the run (a replan starts from states that have read it): it must not
    violate the safe formula nor make the co-safe formula unsatisfiable; a warning when it
    already takes an edge."""
    spec = mission.specification
    q1 = P.stepC(q_init, first)
    here = where(mission, "initial_state") if initial else {"path": mission.path}
    true_now = format_letter(first)
    if P.stepS is not None and P.stepS(s_init, first) in P.bad:
        raise MissionError(
            f"{state_text} {x_start.tolist()} already violates the safe formula "
            f"{spec.safe_text}: the letter at t0 = {t0:g} is {true_now}", **here,
            hint="move the initial state (or the regions) so that the safe formula holds at t0")
    if q1 not in P.live:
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
