"""Edge weights: an estimate of the cost to make a letter true from where the run is.

The planner weights an edge of the product automaton by how far the system has to move to make
the edge's *needed* predicates true (those of the edge's letter that are not already kept true
while staying in the source state), starting from the *position* where the previous stage
ends:

* at the start, the state ``x0`` (held constant);
* after a stage that tracked a reference ``z``, the reference ``z`` itself (the system is on
  ``z`` and can switch to the next goal when it suits), or a point (see below).

Both are sampled on one time grid ``t0 + linspace(0, horizon, N)`` (``simulation.horizon``).
The distance of a position ``P(t)`` to a predicate is

* track ``||x_S - z(t)_S|| <= eps``:  ``max(0, ||P(t)_S - z(t)_S|| - eps)``;
* inside a region ``lower <= A x <= upper``: the largest row violation divided by the row
  norm, ``max_i max(0, lower_i - a_i P, a_i P - upper_i) / ||a_i||`` (a lower bound of the
  Euclidean distance, exact when one row is violated).

The weight of an edge whose needed set is

* one tracking predicate ``p``: ``min_t d_p(P(t))``; the next stage starts *on* ``z_p`` (free
  to switch at any time);
* a tracking predicate ``p`` (the goal) and more (e.g. ``p`` while inside a region): the run
  arrives near ``z_p(t)``, so the others must hold within ``eps_p`` of ``z_p(t)``; the weight is
  ``min d_p(P(t))`` over the grid times where they do, and the next stage starts at the point
  ``z_p(t*)``.  If they hold at no grid time the letter is not producible on the horizon and the
  edge is dropped;
* only inside predicates: ``min_t max_r d_r(P(t))`` over those that do not already hold all
  along ``P``; the next stage starts at the centre of the intersection of their regions and of
  the regions kept during the stage (Chebyshev centre, unconstrained states 0); an empty
  intersection drops the edge;
* empty, or only regions that already hold all along ``P`` (the edge is taken by making
  something false, or just by reading the next letter): 0, and the position does not change.

The minimising grid time is recorded as the stage's estimated switching time.  The edge weight
is that distance plus :data:`STAGE_COST` for an edge that changes the co-safe state (so that,
at equal distance, fewer stages win), or :data:`STAY_COST` for an edge that only moves the
safety automaton or changes the letter without a new goal (staying costs nothing but a
tie-breaking epsilon; all weights are positive, so shortest paths are simple).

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
           "region_distance"]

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
