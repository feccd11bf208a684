"""Edge weights: an estimate of the cost to make a letter true from where the run is.

The planner weights an edge of the product automaton by how far the system has to move to make
the edge's *needed* predicates true (those of the edge's letter that are not already kept true
while staying in the source state), starting from the *position* where the previous stage
ends:

* at the start, the state ``x0`` (held constant);
* after a stage that tracked a reference ``z``, the reference ``z`` itself: the system is on
  ``z``, and it can switch to the next goal at whatever time suits it best.

Both are sampled on one time grid ``t0 + linspace(0, horizon, N)`` (``simulation.horizon``).
The distance of a position ``P(t)`` to a predicate is

* track ``||x_S - z(t)_S|| <= eps``:  ``max(0, ||P(t)_S - z(t)_S|| - eps)``;
* inside a region ``lower <= A x <= upper``: the largest row violation divided by the row
  norm, ``max_i max(0, lower_i - a_i P, a_i P - upper_i) / ||a_i||`` (a lower bound of the
  Euclidean distance, exact when one row is violated);

and the distance of a letter is ``min_t max_p d_p(t)`` over the needed predicates ``p``
(they must hold at the same time).  The minimising grid time is the estimated switching time.
The edge weight is that distance plus :data:`STAGE_COST` for an edge that changes the co-safe
state (so that, at equal distance, fewer stages win), or :data:`STAY_COST` for an edge that
only moves the safety automaton or changes the letter without a new goal (staying costs
nothing but a tie-breaking epsilon; all weights are positive, so shortest paths are simple).

Examples
--------
>>> import numpy as np
>>> from ltlplan.planning.predicates import TrackPredicate
>>> p = TrackPredicate("p", "z", 0.5, (0, 1))
>>> P = np.zeros((3, 2)); Z = np.array([[3.0, 4.0], [1.0, 0.0], [0.0, 2.0]])
>>> track_distance(p, P, Z).tolist()
[4.5, 0.5, 1.5]
"""

from __future__ import annotations

import numpy as np

__all__ = ["STAGE_COST", "STAY_COST", "GRID_POINTS", "time_grid", "track_distance",
           "region_distance", "letter_distance"]

#: constant added to every edge that changes the co-safe state (fewer stages win ties)
STAGE_COST = 1e-2
#: weight of an edge that keeps the co-safe state (safety automaton moves, letter changes)
STAY_COST = 1e-5
#: number of points of the time grid over the horizon
GRID_POINTS = 201


def time_grid(t0: float, horizon: float, points: int = GRID_POINTS) -> np.ndarray:
    """``t0 + linspace(0, horizon, points)``, shape (points,).

    Examples
    --------
    >>> time_grid(1.0, 2.0, 3).tolist()
    [1.0, 2.0, 3.0]
    """
    return float(t0) + np.linspace(0.0, max(float(horizon), 0.0), int(points))


def track_distance(pred, P: np.ndarray, Z: np.ndarray) -> np.ndarray:
    """Distance of positions ``P (T, n)`` to the tracking set of ``pred`` around ``Z (T, n)``.

    Returns ``max(0, ||P_S - Z_S|| - eps)``, shape (T,).

    Examples
    --------
    >>> import numpy as np
    >>> from ltlplan.planning.predicates import TrackPredicate
    >>> track_distance(TrackPredicate("p", "z", 1.0, (0,)), np.zeros((1, 2)), np.ones((1, 2))).tolist()
    [0.0]
    """
    return np.maximum(0.0, pred.distance(P, Z) - float(pred.epsilon))


def region_distance(polytope, P: np.ndarray) -> np.ndarray:
    """Largest normalised row violation of positions ``P (T, n)``: 0 inside, shape (T,).

    Examples
    --------
    >>> import numpy as np
    >>> from ltlplan.systems import Polytope
    >>> region_distance(Polytope.box([0, 0], [1, 1]), np.array([[0.5, 0.5], [3.0, 0.5]])).tolist()
    [0.0, 2.0]
    """
    P = np.atleast_2d(np.asarray(P, dtype=float))
    q = P @ polytope.A.T
    viol = np.maximum(polytope.lower - q, q - polytope.upper) / polytope.row_norms
    return np.maximum(0.0, viol.max(axis=1))


def letter_distance(mission, needed, P: np.ndarray, samples: dict) -> tuple[float, int]:
    """``(min_t max_p d_p(t), argmin index)`` for the needed predicates from positions ``P``.

    Parameters
    ----------
    mission : Mission
    needed : iterable of str
        Predicate names that must become true together.
    P : array (T, n)
        The position on the time grid.
    samples : dict
        Trajectory name -> samples (T, n) on the same grid.

    Returns
    -------
    (float, int)
        The distance and the first grid index at which it is reached (0 when nothing is needed).

    Examples
    --------
    >>> letter_distance(None, (), None, {})
    (0.0, 0)
    """
    needed = sorted(needed)
    if not needed:
        return 0.0, 0
    d = None
    for name in needed:
        p = mission.predicates[name]
        if p.kind == "track":
            dp = track_distance(p, P, samples[p.trajectory])
        else:
            dp = region_distance(mission.regions[p.region], P)
        d = dp if d is None else np.maximum(d, dp)
    i = int(np.argmin(d))
    return float(d[i]), i
