"""The predicate monitor handed to the controller: records samples, reads letters, stops a segment.

Continuous-time monitoring
--------------------------
Every predicate has a *margin*, a function of ``(t, x)`` that is ``>= 0`` exactly where the
predicate holds and is 1-Lipschitz in ``x``:

* an inside predicate ``x in P``: the polytope's signed distance to its faces
  (:meth:`~ltlplan.systems.Polytope.margin`, ``min_i min(a_i x - l_i, u_i - a_i x) / ||a_i||``);
* a tracking predicate ``||x_S - z_S(t)|| <= eps``: ``eps - ||x_S - z_S(t)||``.

The controller calls the monitor after every accepted solver step with the state at its end
and, when it can, the step's *dense output* ``dense(ts) -> (len(ts), n)`` (the built-in
controllers pass the Dormand-Prince interpolant; see :class:`DenseOutput`).  A controller that
passes none gets the chord between its consecutive samples (linear interpolation): then only
what the chord crosses is found.  On ``[t_prev, t]`` the margins are evaluated at
``SUBSAMPLES + 1`` points and the interval is split in halves until on each piece
``[a, b]`` every margin is *certified* to keep its sign, ``|m(a)| + |m(b)| > V (b - a)`` with
the same sign at both ends, where ``V`` bounds how fast a margin can change (twice the largest
chord speed of ``x`` seen in the step plus that of the references).  A sign change is located
by bisection to :data:`TIME_RESOLUTION` and the letter is read just after it, in time order, so a
region entered and left within one solver step is still seen, with its time.

What can still be missed (documented in docs/cli.md, "Verdicts you can trust"):

* an excursion shallower than ``V * TIME_RESOLUTION`` (a graze of the boundary);
* a step whose state moves faster than twice its fastest chord between the sub-samples
  (the certificate's speed estimate is then too small);
* pieces left uncertified when a step needs more than :data:`MAX_EVALUATIONS` margin
  evaluations (the path runs along a boundary): they are checked at their ends only, and their
  total length is reported as ``uncertified_time`` in report.json;
* regions without a ``margin`` method are checked at the sub-samples only.
"""

from __future__ import annotations

import time
from typing import Any, Callable

import numpy as np
import shapely

from ..budget import remaining, wall_message
from .signals import raise_pending

__all__ = ["PredicateMonitor", "DenseOutput", "Margins", "SUBSAMPLES", "TIME_RESOLUTION",
           "MAX_EVALUATIONS"]

#: points per solver step at which the margins are evaluated before refining
SUBSAMPLES = 4
#: crossings are located to this many seconds (relative to ``max(1, |t|)``)
TIME_RESOLUTION = 1e-9
#: margin evaluations per solver step before the rest of the step is only checked at its ends
MAX_EVALUATIONS = 400


class DenseOutput:
    """The state between two monitor calls, ``x(t)`` for ``t`` in ``[t_start, t_end]``.

    Parameters
    ----------
    t_start, t_end : float
    fn : callable
        ``fn(ts) -> ndarray (len(ts), n)`` for an array of times in the interval.

    Examples
    --------
    >>> import numpy as np
    >>> d = DenseOutput.linear(0.0, np.array([0.0, 0.0]), 1.0, np.array([2.0, 4.0]))
    >>> d(np.array([0.5])).tolist()
    [[1.0, 2.0]]
    """

    __slots__ = ("t_start", "t_end", "fn", "kind")

    def __init__(self, t_start: float, t_end: float, fn: Callable[[np.ndarray], np.ndarray],
                 kind: str = "dense") -> None:
        self.t_start, self.t_end, self.fn, self.kind = float(t_start), float(t_end), fn, kind

    def __call__(self, ts: np.ndarray) -> np.ndarray:
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        return np.asarray(self.fn(ts), dtype=float).reshape(len(ts), -1)

    @classmethod
    def linear(cls, t0: float, x0: np.ndarray, t1: float, x1: np.ndarray) -> "DenseOutput":
        """The chord from ``(t0, x0)`` to ``(t1, x1)`` (for controllers without dense output)."""
        x0 = np.asarray(x0, float).reshape(-1)
        x1 = np.asarray(x1, float).reshape(-1)
        span = float(t1 - t0)

        def fn(ts: np.ndarray) -> np.ndarray:
            w = ((ts - t0) / span)[:, None] if span > 0 else np.ones((len(ts), 1))
            return x0[None, :] * (1.0 - w) + x1[None, :] * w

        return cls(t0, t1, fn, kind="chord")


_MarginFn = Callable[[np.ndarray, np.ndarray, dict], np.ndarray]


def _track_margin(trajectory: str, idx: list[int], eps: float) -> _MarginFn:
    """``eps - ||x_S - z_S||`` of a tracking predicate."""
    def fn(ts: np.ndarray, X: np.ndarray, zs: dict) -> np.ndarray:
        Z = zs[trajectory]
        return eps - np.linalg.norm(X[:, idx] - Z[:, idx], axis=1)

    return fn


def _region_margin(region) -> _MarginFn:
    """The signed distance to a region's faces (its ``margin``)."""
    def fn(ts: np.ndarray, X: np.ndarray, zs: dict) -> np.ndarray:
        return np.asarray(region.margin(X), float).reshape(-1)

    return fn


def _region_sign(predicate, region) -> _MarginFn:
    """+1 inside and -1 outside, for a region that only answers membership."""
    def fn(ts: np.ndarray, X: np.ndarray, zs: dict) -> np.ndarray:
        return np.where(np.asarray(predicate.holds(X, region), bool).reshape(-1), 1.0, -1.0)

    return fn


def _obstacle_margin(polygon, states: tuple[int, int]) -> _MarginFn:
    """Signed distance of the position to an (inflated) obstacle: positive outside, 1-Lipschitz."""
    boundary = polygon.boundary

    def fn(ts: np.ndarray, X: np.ndarray, zs: dict) -> np.ndarray:
        pts = X[:, list(states)]
        d = shapely.distance(shapely.points(pts), boundary)
        inside = shapely.contains_xy(polygon, pts[:, 0], pts[:, 1])
        return np.where(inside, -d, d)
    return fn


class Margins:
    """The margins of a mission's predicates, evaluated on many ``(t, x)`` at once.

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> from ltlplan.planning.predicates import TrackPredicate
    >>> from ltlplan.systems.dynamics import Reference
    >>> m = SimpleNamespace(predicates={"p": TrackPredicate("p", "z", 0.5, (0,))},
    ...                     trajectories={"z": Reference.constant([0.0])}, regions={})
    >>> Margins(m)(np.array([0.0, 1.0]), np.array([[0.2], [1.0]])).round(3).tolist()
    [[0.3], [-0.5]]
    """

    def __init__(self, mission) -> None:
        self.names: list[str] = []
        self._fns: list[_MarginFn] = []
        #: whether each margin is a 1-Lipschitz function of x (else only its sign is meaningful)
        self.lipschitz: list[bool] = []
        self.track_refs: list[str] = []
        trajectories, regions = mission.trajectories, mission.regions
        for name, p in mission.predicates.items():
            self.names.append(name)
            if p.kind == "track":
                self.track_refs.append(p.trajectory)
                self._fns.append(_track_margin(p.trajectory, list(p.states), float(p.epsilon)))
                self.lipschitz.append(True)
            else:
                region = regions[p.region]
                if callable(getattr(region, "margin", None)):
                    self._fns.append(_region_margin(region))
                    self.lipschitz.append(True)
                else:  # only the sign is known: +1 inside, -1 outside
                    self._fns.append(_region_sign(p, region))
                    self.lipschitz.append(False)
        self.track_refs = sorted(set(self.track_refs))
        #: columns of the workspace's obstacles (after the predicates'), by obstacle name
        self.obstacles: dict[str, int] = {}
        ws = getattr(mission, "workspace", None)
        if ws is not None:
            implicit = set(getattr(ws, "implicit", ()))
            for oname, poly in getattr(ws, "inflated", {}).items():
                if oname in implicit:  # an implicit obstacle is a predicate: monitored above
                    continue
                self.obstacles[oname] = len(self.names)
                self.names.append(f"obstacle {oname}")
                self._fns.append(_obstacle_margin(poly, tuple(ws.states)))
                self.lipschitz.append(True)
        self._trajectories = trajectories
        self.all_lipschitz = all(self.lipschitz)

    def references(self, ts: np.ndarray) -> dict[str, np.ndarray]:
        """Samples ``(len(ts), n)`` of every tracked reference."""
        return {name: np.atleast_2d(self._trajectories[name].sample(ts)).reshape(len(ts), -1)
                for name in self.track_refs}

    def __call__(self, ts: np.ndarray, X: np.ndarray, zs: dict | None = None) -> np.ndarray:
        """Margins ``(len(ts), P)`` in the order of :attr:`names`."""
        ts = np.atleast_1d(np.asarray(ts, float))
        X = np.atleast_2d(np.asarray(X, float))
        if zs is None:
            zs = self.references(ts)
        if not self._fns:
            return np.zeros((len(ts), 0))
        return np.stack([fn(ts, X, zs) for fn in self._fns], axis=1)


def find_crossings(margins: Margins, dense: DenseOutput, *, subsamples: int = SUBSAMPLES,
                   resolution: float = TIME_RESOLUTION, budget: int = MAX_EVALUATIONS
                   ) -> tuple[list[float], float]:
    """Times in ``(t_start, t_end]`` just after a margin changes sign, and the uncertified time.

    Returns
    -------
    times : list of float
        Increasing; at each the letter differs (or may differ) from the one before it.
    uncertified : float
        Total length of the pieces that could not be certified within the budget.

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> from ltlplan.systems.polytope import Polytope
    >>> from ltlplan.planning.predicates import InsidePredicate
    >>> band = Polytope([[0.0, 1.0]], [-0.505], [-0.495])
    >>> m = SimpleNamespace(predicates={"obs": InsidePredicate("obs", "band")},
    ...                     trajectories={}, regions={"band": band})
    >>> d = DenseOutput.linear(0.0, np.array([0.0, -0.87]), 1.0, np.array([0.0, -0.44]))
    >>> times, _ = find_crossings(Margins(m), d)
    >>> [round(t, 4) for t in times]
    [0.8488, 0.8721]
    """
    a0, b0 = dense.t_start, dense.t_end
    if not b0 > a0 or not margins.names:
        return [], 0.0
    tmin = resolution * max(1.0, abs(b0))
    ts = np.linspace(a0, b0, subsamples + 1)
    X = dense(ts)
    zs = margins.references(ts)
    M = margins(ts, X, zs)
    evals = len(ts)
    dt = np.diff(ts)
    speed = float(np.max(np.linalg.norm(np.diff(X, axis=0), axis=1) / dt))
    for Z in zs.values():
        speed += float(np.max(np.linalg.norm(np.diff(Z, axis=0), axis=1) / dt))
    V = [2.0 * speed + 1e-12]
    lip = np.array(margins.lipschitz, bool)
    out: list[float] = []
    uncertified = 0.0

    def certified(ta, tb, Ma, Mb) -> bool:
        same = (Ma >= 0) == (Mb >= 0)
        if not same.all():
            return False
        ok = (np.abs(Ma) + np.abs(Mb)) > V[0] * (tb - ta)
        return bool(np.all(ok | ~lip))

    # depth-first over the pieces, left to right, so the crossings come out in time order
    stack = [(ts[i], ts[i + 1], X[i], X[i + 1], M[i], M[i + 1]) for i in range(len(ts) - 2, -1, -1)]
    while stack:
        ta, tb, Xa, Xb, Ma, Mb = stack.pop()
        if certified(ta, tb, Ma, Mb):
            continue
        if tb - ta <= tmin or evals >= budget:
            if evals >= budget and tb - ta > tmin:
                uncertified += tb - ta
            if not np.array_equal(Ma >= 0, Mb >= 0):
                out.append(float(tb))
            continue
        tm = 0.5 * (ta + tb)
        Xm = dense(np.array([tm]))
        Mm = margins(np.array([tm]), Xm)[0]
        Xm = Xm[0]
        evals += 1
        if tm - ta > 0:
            V[0] = max(V[0], 2.0 * float(np.linalg.norm(Xm - Xa)) / (tm - ta))
        stack.append((tm, tb, Xm, Xb, Mm, Mb))
        stack.append((ta, tm, Xa, Xm, Ma, Mm))
    return out, uncertified


class PredicateMonitor:
    """The callable handed to the controller: records samples, reads letters, decides to stop.

    Called as ``monitor(t, x, event=False, dense=None)`` (see :mod:`ltlplan.execute.monitor`).
    Every letter change in ``(t_prev, t]`` is read in time order; the first outcome that ends
    the segment is kept (a violation later in the same step replaces it).
    """

    def __init__(self, runner: Any, segment: int, phase: str, stage, t0: float,
                 duration: float) -> None:
        self.runner = runner
        self.segment = segment
        self.phase = phase
        self.stage = stage
        self.t0 = t0
        self.duration = duration
        self.samples_t: list[float] = []
        self.samples_x: list[np.ndarray] = []
        self.outcome: str | None = None
        self.budget_message: str | None = None  # why a budget stopped the segment
        self.checks = 0
        self.events = 0  # event instants reported by the controller (monitor(..., event=True))
        self.dense_steps = 0  # steps checked with the controller's dense output
        self.chord_steps = 0  # steps checked along the chord (no dense output given)
        self.uncertified = 0.0
        self._last_report = 0.0
        self._margins: Margins | None = None
        #: ``(t, x)`` of a violation found inside a solver step (the trace is cut there)
        self.cut: tuple[float, np.ndarray] | None = None

    def _read(self, t: float, x: np.ndarray) -> None:
        r = self.runner
        letter = r.mission.letter(t, x)
        if letter == r.letter:
            return
        outcome = r.read(t, x, letter, self.segment, self.stage, self.phase)
        if outcome is not None and (self.outcome is None or outcome == "violation"):
            self.outcome = outcome

    def __call__(self, t: float, x: np.ndarray, event: bool = False, dense=None) -> bool:
        raise_pending()  # a signal whose KeyboardInterrupt a library swallowed still ends the run
        if self.outcome is not None:  # already decided; the controller should have stopped
            return True
        t = float(t)
        x = np.array(x, dtype=float).reshape(-1)
        self.checks += 1
        self.events += bool(event)
        prev = (self.samples_t[-1], self.samples_x[-1]) if self.samples_t else None
        self.samples_t.append(t)
        self.samples_x.append(x)
        r = self.runner
        now = time.monotonic()
        if r.progress is not None and now - self._last_report > 0.1:
            self._last_report = now
            r.report_progress(self, t)
        if prev is not None and t > prev[0]:
            if dense is not None and not isinstance(dense, DenseOutput):
                dense = DenseOutput(prev[0], t, dense)
            if dense is None:
                dense = DenseOutput.linear(prev[0], prev[1], t, x)
                self.chord_steps += 1
            else:
                dense = DenseOutput(max(prev[0], dense.t_start), t, dense.fn, dense.kind)
                self.dense_steps += 1
            if self._margins is None:
                self._margins = Margins(r.mission)
            times, unc = find_crossings(self._margins, dense)
            self.uncertified += unc
            for tc in times:
                if tc >= t:
                    break
                xc = dense(np.array([tc]))[0]
                if self._hit_obstacle(tc, xc):
                    self.cut = (tc, xc)
                    return True
                self._read(tc, xc)
                if self.outcome == "violation":
                    self.cut = (tc, xc)  # the segment's trace ends at the violation
                    return True
        if self._hit_obstacle(t, x):
            return True
        self._read(t, x)
        if self.outcome is None:
            self._arrived(x)
        if self.outcome is None:
            self._check_budgets(t)
        return self.outcome is not None

    def _hit_obstacle(self, t: float, x: np.ndarray) -> bool:
        """A workspace obstacle (inflated by the clearance) holds the position: a violation.

        The planner keeps every stage's safe set out of the inflated obstacles; the monitor
        checks it on the run, so that a planning mistake is a reported violation, never a
        satisfied verdict."""
        r = self.runner
        if self._margins is None:
            self._margins = Margins(r.mission)
        if not self._margins.obstacles:
            return False
        M = self._margins(np.array([t]), x[None, :])[0]
        for oname, col in self._margins.obstacles.items():
            if M[col] < 0:
                r.obstacle_violation(t, x, oname, float(-M[col]))
                self.outcome = "violation"
                return True
        return False

    def _arrived(self, x: np.ndarray) -> bool:
        """A workspace move (a stage with a waypoint) is complete when the automata are in its
        target states and the position is within its arrival radius of the waypoint."""
        st, r = self.stage, self.runner
        if self.phase != "stage" or st is None or getattr(st, "arrival_radius", None) is None:
            return False
        if r.q != st.target or (r.safe is not None and r.qs != st.safe_target):
            return False
        if st.arrived(x):
            self.outcome = "reached"
            return True
        return False

    def _check_budgets(self, t: float) -> None:
        """Stop the segment (outcome ``step-budget`` / ``wall-time``) when a budget is used up;
        ``budget_message`` names the budget and what to change (the runner reads it)."""
        r = self.runner
        sim = getattr(r, "sim", None)
        max_steps = getattr(sim, "max_steps", None)
        what = "the hold phase" if self.phase == "hold" else f"stage {self.segment}"
        if max_steps is not None and self.checks > max_steps:
            self.outcome = "step-budget"
            self.budget_message = (
                f"the solver-step budget of {max_steps:,} steps per stage (simulation.max_steps) was "
                f"used up after {t - self.t0:.6g} s of the {self.duration:g} s of {what}; the solver "
                "needs tiny steps here (a stiff plant, a fast reference, a tiny max_step or period?): "
                "raise simulation.max_steps, or change the mission so that larger steps suffice")
            return
        if self.checks % 16 == 0:
            left = remaining()
            if left is not None and left < 0:
                self.outcome = "wall-time"
                wall = getattr(sim, "wall_time", None)
                self.budget_message = wall_message(float(wall) if wall is not None else 0.0,
                                                   f"{what} (after {t - self.t0:.6g} s of simulated time)")
