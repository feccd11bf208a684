"""The validated, frozen in-memory form of a mission file.

:func:`ltlplan.load_mission` builds a :class:`Mission` from YAML; everything in it has been
checked (names resolved, dimensions matched, formulas parsed and classified), so later stages
(planning, control, execution) can rely on it.  A mission can also be built by hand in Python.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from ..control import get
from ..logic.syntax import Formula
from .predicates import Predicate, evaluate, letter_at

__all__ = ["Mission", "Specification", "ControllerSpec", "SimulationSpec"]


@dataclass(frozen=True)
class Specification:
    """The temporal-logic part of a mission.

    Attributes
    ----------
    cosafe : Formula
        What must eventually happen (syntactically co-safe; as parsed).
    safe : Formula or None
        What must always hold (syntactically safe; as parsed), or None.
    cosafe_text, safe_text : str
        The formulas as written in the file.
    exclusive : tuple of frozenset of str, or None
        Groups of predicates of which at most one is true in any letter the workspace can
        produce.  ``None`` (the default) means one group with all tracking predicates (the
        paper's assumption); ``()`` means no exclusions at all.
    constraints : tuple of Formula
        Further propositional formulas over predicate names that every producible letter
        satisfies (e.g. ``!(p1 & p4)``).
    """

    cosafe: Formula
    safe: Formula | None
    cosafe_text: str
    safe_text: str | None
    exclusive: tuple[frozenset[str], ...] | None = None
    constraints: tuple[Formula, ...] = ()
    #: the co-safe part as an automaton (``specification.cosafe_hoa``); ``cosafe`` is then a
    #: tautology over its atoms, for the analyses of the letters
    cosafe_automaton: Any = field(default=None, compare=False)
    #: the file ``specification.cosafe_hoa`` names (an input of the run: never overwritten)
    cosafe_hoa_path: str | None = field(default=None, compare=False)

    def __repr__(self) -> str:
        return f"Specification(cosafe={self.cosafe_text!r}, safe={self.safe_text!r})"


@dataclass(frozen=True)
class ControllerSpec:
    """Which registered controller solves the sub-problems, and its keyword parameters.

    Attributes
    ----------
    name : str
        Registry name (``ltlplan.control.get(name)``).
    params : mapping
        Keyword arguments for the controller's constructor.
    """

    name: str = "barrier-actor-critic"
    params: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))

    def build(self):
        """A fresh controller instance ``get(name)(**params)``."""
        return get(self.name)(**dict(self.params))


@dataclass(frozen=True)
class SimulationSpec:
    """Time limits and solver settings of a run.

    Attributes
    ----------
    stage_time : float
        Longest simulated time a stage may take before it times out [s].
    total_time : float
        Longest simulated time of the whole mission [s].
    hold_time : float
        Time to keep running after the co-safe part is satisfied, to show that the safe part
        still holds [s].
    horizon : float
        Horizon over which references are checked to stay inside the safety set [s].
    rtol, atol : float
        Integrator tolerances.
    max_step : float or None
        Largest integrator step [s].
    seed : int or None
        Seed of the controller's random numbers (exploration, random init).
    warm_start : bool
        Reuse the learned weights of the previous stage where dimensions match.
    free_state_bound : float or None
        ``None`` (default): states that no region constrains stay in their own coordinates in
        the controller (identity rows of the barrier transform, no artificial bound).  A number
        ``M``: the planner adds the constraint ``|x_i| <= M`` for them to the stage's safe set
        (a real constraint, enforced by the barrier and monitored like any other row).
    wall_time : float or None
        Wall-clock budget of the whole run [s] (planning, stages, hold; not the plots).  When it
        runs out the run ends, not satisfied (exit 1, reason ``wall-time``).  None: no limit.
    max_steps : int or None
        Solver-step budget of one stage (and of the hold): the predicate monitor counts the
        controller's accepted steps; past it the run ends, not satisfied (exit 1, reason
        ``step-budget``).  None: no limit.
    """

    stage_time: float = 60.0
    total_time: float = 300.0
    hold_time: float = 5.0
    horizon: float = 100.0
    rtol: float = 1e-6
    atol: float = 1e-8
    max_step: float | None = None
    seed: int | None = 0
    warm_start: bool = True
    free_state_bound: float | None = None
    wall_time: float | None = 600.0
    max_steps: int | None = 200_000


@dataclass(frozen=True)
class Mission:
    """A validated mission.

    Attributes
    ----------
    name : str
        Mission name (used for the output folder).
    system : ControlAffine
        The plant ``xdot = f(x) + g(x) u``.
    initial_state : ndarray of shape (n,)
        Read-only.
    trajectories : mapping str -> Reference
        Named reference trajectories (exosystems), in global mission time.
    regions : mapping str -> Polytope
        Named polytopes in the full state space (a region written over a subset of the states
        has zero columns for the others).
    predicates : mapping str -> TrackPredicate | InsidePredicate
    specification : Specification
    controller : ControllerSpec
    simulation : SimulationSpec
    path : str or None
        The file it was loaded from.
    locations : mapping str -> (line, column)
        Where each key path (``predicates.p1.epsilon``) stands in the file (1-based), so that
        later stages can point at the source of a problem.
    description : str or None
        Free text from the file's ``description`` key.
    source : Document or None
        The parsed file it was built from (plain data and positions), so that overrides can be
        validated like the file (:func:`ltlplan.execute.apply_overrides`); None when built in code.
    notes : tuple of str
        Things to tell the user about how the mission was read (parameters dropped by a change
        of ``controller.name``...).
    workspace : Workspace or None
        The planar map (:class:`ltlplan.workspace.Workspace`): from the file's ``workspace``
        section, or from implicit obstacles (``G !p`` over a region in two states).  With a
        workspace the planner routes through its convex cells.
    """

    name: str
    system: Any
    initial_state: np.ndarray
    trajectories: Mapping[str, Any]
    regions: Mapping[str, Any]
    predicates: Mapping[str, Predicate]
    specification: Specification
    controller: ControllerSpec = field(default_factory=ControllerSpec)
    simulation: SimulationSpec = field(default_factory=SimulationSpec)
    path: str | None = None
    locations: Mapping[str, tuple[int, int]] = field(default_factory=lambda: MappingProxyType({}))
    description: str | None = None
    source: Any = field(default=None, compare=False, repr=False)
    notes: tuple[str, ...] = field(default=(), compare=False, repr=False)
    workspace: Any = None

    def __post_init__(self) -> None:
        x0 = np.array(self.initial_state, dtype=float)
        x0.setflags(write=False)
        object.__setattr__(self, "initial_state", x0)
        for name in ("trajectories", "regions", "predicates", "locations"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    @property
    def input_files(self) -> tuple[str, ...]:
        """The files this mission was read from (the mission file, a ``cosafe_hoa`` file): a run
        never writes over them."""
        return tuple(p for p in (self.path, self.specification.cosafe_hoa_path) if p is not None)

    def __repr__(self) -> str:
        spec = self.specification
        safe = f", safe={spec.safe_text!r}" if spec.safe_text else ""
        return (f"Mission(name={self.name!r}, system={getattr(self.system, 'name', '?')!r}, "
                f"n={len(self.initial_state)}, cosafe={spec.cosafe_text!r}{safe}, "
                f"controller={self.controller.name!r})")

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state components."""
        return tuple(self.system.state_names)

    def where(self, key: str) -> tuple[int | None, int | None]:
        """(line, column) of a key path in the source file, or (None, None)."""
        return self.locations.get(key, (None, None))

    def evaluate(self, t: np.ndarray, x: np.ndarray) -> dict[str, np.ndarray]:
        """Truth values of every predicate along ``(t (T,), x (T, n))``: name -> (T,) bool."""
        return evaluate(self.predicates, self.trajectories, self.regions, t, x)

    def letter(self, t: float, x: np.ndarray) -> frozenset[str]:
        """The letter (set of true predicates) at time ``t`` and state ``x`` (n,)."""
        return letter_at(self.predicates, self.trajectories, self.regions, t, x)
