"""Reference points of the stages: the centre of a goal region, a point at rest in a polytope.

Examples
--------
>>> from ltlplan.systems import Polytope
>>> centre(Polytope.box([0, 0], [2, 4])).tolist()
[1.0, 2.0]
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from ..errors import ControllerError
from ..systems import Polytope

__all__ = ["rest_point", "centre", "goal_centre", "region_intersection"]


def rest_point(P, fixed: dict[int, float], rest: np.ndarray | None = None) -> np.ndarray:
    """A point of the polytope ``P`` with the states in ``fixed`` at the given values and the
    others as close as possible to their rest values (default 0), strictly inside.

    The states ``fixed`` does not name take their rest value when that is strictly inside ``P``;
    otherwise the L1-closest point with at least half the largest achievable margin (a linear
    programme).  This replaces the degenerate Chebyshev centre, which puts unbounded states at
    an arbitrary vertex of the LP (a velocity of 4 m/s, a heading of -2.7 rad).

    Examples
    --------
    >>> from ltlplan.systems import Polytope
    >>> P = Polytope.box([-10, -10, -5, -5], [10, 10, 5, 5])
    >>> rest_point(P, {0: 3.0, 1: -2.0}).tolist()
    [3.0, -2.0, 0.0, 0.0]
    >>> Q = Polytope.box([-10, -10, 1, -5], [10, 10, 5, 5])  # vx must be in (1, 5)
    >>> [round(v, 6) + 0.0 for v in rest_point(Q, {0: 3.0, 1: -2.0}).tolist()]
    [3.0, -2.0, 2.0, 0.0]
    """
    n = P.n
    r = np.zeros(n) if rest is None else np.asarray(rest, float).copy()
    x = r.copy()
    for i, v in fixed.items():
        x[i] = v
    if P.contains(x):
        return x
    free = [i for i in range(n) if i not in fixed]
    if not free:
        return x
    nrm = P.row_norms
    base = P.A[:, list(fixed)] @ np.array([fixed[i] for i in fixed]) if fixed else np.zeros(P.k)
    Af = P.A[:, free]
    # 1) the largest margin m* with the fixed states fixed
    A1 = np.block([[Af, nrm[:, None]], [-Af, nrm[:, None]]])
    b1 = np.r_[P.upper - base, -(P.lower - base)]
    res = linprog(np.r_[np.zeros(len(free)), -1.0], A_ub=A1, b_ub=b1,
                  bounds=[(None, None)] * len(free) + [(None, None)], method="highs")
    if res.status != 0 or res.x[-1] <= 0:
        return x  # the fixed part leaves no interior: the caller's checks report it
    m = 0.5 * float(res.x[-1])
    # 2) L1-closest to rest with margin m: variables (x_free, t), t >= |x_free - r_free|
    k = len(free)
    I = np.eye(k)
    A2 = np.block([[Af, np.zeros((P.k, k))], [-Af, np.zeros((P.k, k))], [I, -I], [-I, -I]])
    b2 = np.r_[P.upper - base - m * nrm, -(P.lower - base) - m * nrm, r[free], -r[free]]
    res2 = linprog(np.r_[np.zeros(k), np.ones(k)], A_ub=A2, b_ub=b2,
                   bounds=[(None, None)] * (2 * k), method="highs")
    if res2.status == 0:
        x[free] = res2.x[:k]
    else:  # pragma: no cover - step 1 found a feasible point
        x[free] = res.x[:k]
    return x


def centre(poly) -> np.ndarray:
    """Centre of a polytope; states that no row constrains are set to 0."""
    cols = np.any(poly.A != 0, axis=0)
    if np.all(cols):
        return np.asarray(poly.interior_point(), dtype=float)
    sub = Polytope(poly.A[:, cols], poly.lower, poly.upper, names=poly.names)
    x = np.zeros(poly.n)
    x[cols] = sub.interior_point()
    return x


def goal_centre(mission, goal_names, group) -> np.ndarray:
    """Reference point of a region goal: the centre of the goal regions in the states they
    bound, the other states at rest.

    The states the goal regions bound (their rows' columns) get the centre of the rows of the
    intersection over those states only (a box: its midpoint; else the Chebyshev centre); every
    other state gets its rest value 0, or the closest value strictly inside the intersection
    (:func:`rest_point`).  The Chebyshev centre of the whole
    intersection is degenerate in those states (any velocity the arena allows, any heading)."""
    P = region_intersection(mission, group)
    goal_rows = [mission.regions[mission.predicates[nm].region] for nm in sorted(goal_names)]
    cols = np.zeros(P.n, dtype=bool)
    for R in goal_rows:
        cols |= np.any(np.asarray(R.A) != 0, axis=0)
    if not cols.any() or cols.all():
        return centre(P)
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
        return centre(P)
    idx = np.flatnonzero(cols)
    return rest_point(P, {int(i): float(v) for i, v in zip(idx, c)})


def region_intersection(mission, names):
    """The intersection of the regions of the inside predicates ``names`` (None for none);
    raises :class:`~ltlplan.errors.ControllerError` when they have no common interior."""
    polys = [mission.regions[mission.predicates[n].region] for n in sorted(names)]
    if not polys:
        return None
    out = polys[0]
    for p in polys[1:]:
        out = out.intersect(p)
    return out
