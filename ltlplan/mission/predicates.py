"""Atomic predicates of a mission and their evaluation on states.

Two kinds, as in the paper:

* :class:`TrackPredicate` ``p = (||x_S - z_S(t)|| <= eps)``: the state, restricted to the
  state indices ``S`` (all states by default), is within ``eps`` of a reference trajectory.
* :class:`InsidePredicate` ``p = (x in region)``: the state lies in a polytope (closed set:
  the boundary counts as inside).

Predicates refer to trajectories and regions by name; :func:`evaluate` resolves the names
against the mission's tables.

Examples
--------
>>> import numpy as np
>>> from ltlplan.mission.predicates import TrackPredicate
>>> p = TrackPredicate("p1", trajectory="z1", epsilon=0.5, states=(0, 1))
>>> bool(p.holds(np.array([0.1, 0.0]), np.array([0.0, 0.0])))
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Union

import numpy as np

__all__ = ["TrackPredicate", "InsidePredicate", "Predicate", "evaluate", "letter_at"]


@dataclass(frozen=True)
class TrackPredicate:
    """``||x[states] - z(t)[states]|| <= epsilon`` for the trajectory named ``trajectory``.

    Attributes
    ----------
    name : str
        Predicate name (an atom of the formulas).
    trajectory : str
        Name of the reference trajectory in ``Mission.trajectories``.
    epsilon : float
        Tracking tolerance, > 0.
    states : tuple of int
        Indices of the state components compared (all states when the mission omits it).
    """

    name: str
    trajectory: str
    epsilon: float
    states: tuple[int, ...]

    kind = "track"

    def distance(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Distance ``||x_S - z_S||``; ``x``, ``z`` of shape (n,) or (T, n)."""
        idx = list(self.states)
        return np.linalg.norm(np.asarray(x)[..., idx] - np.asarray(z)[..., idx], axis=-1)

    def holds(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Truth value(s) for state(s) ``x`` against reference sample(s) ``z``."""
        return self.distance(x, z) <= self.epsilon


@dataclass(frozen=True)
class InsidePredicate:
    """``x in region`` for the polytope named ``region`` (boundary included).

    Attributes
    ----------
    name : str
        Predicate name.
    region : str
        Name of the region in ``Mission.regions``.
    """

    name: str
    region: str

    kind = "inside"

    def holds(self, x: np.ndarray, polytope) -> np.ndarray:
        """Truth value(s) for state(s) ``x`` of shape (n,) or (T, n)."""
        return polytope.contains(x, strict=False)


Predicate = Union[TrackPredicate, InsidePredicate]


def evaluate(predicates: Mapping[str, Predicate], trajectories: Mapping, regions: Mapping,
             t: np.ndarray, x: np.ndarray) -> dict[str, np.ndarray]:
    """Truth values of every predicate along a trajectory.

    Parameters
    ----------
    predicates, trajectories, regions : mapping
        The mission's tables (name -> object); trajectories are
        :class:`ltlplan.systems.Reference`, regions :class:`ltlplan.systems.Polytope`.
    t : array of shape (T,)
        Times (global mission time).
    x : array of shape (T, n)
        States.

    Returns
    -------
    dict
        name -> boolean array of shape (T,).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    x = np.atleast_2d(np.asarray(x, dtype=float))
    out: dict[str, np.ndarray] = {}
    samples: dict[str, np.ndarray] = {}
    for name, p in predicates.items():
        if isinstance(p, TrackPredicate):
            if p.trajectory not in samples:
                samples[p.trajectory] = np.atleast_2d(trajectories[p.trajectory].sample(t))
            out[name] = np.asarray(p.holds(x, samples[p.trajectory]), dtype=np.bool_).reshape(-1)
        else:
            out[name] = np.asarray(p.holds(x, regions[p.region]), dtype=np.bool_).reshape(-1)
    return out


def letter_at(predicates: Mapping[str, Predicate], trajectories: Mapping, regions: Mapping,
              t: float, x: np.ndarray) -> frozenset[str]:
    """The letter (set of true predicate names) at one time and state."""
    values = evaluate(predicates, trajectories, regions, np.array([t]), np.asarray(x)[None, :])
    return frozenset(name for name, v in values.items() if v[0])
