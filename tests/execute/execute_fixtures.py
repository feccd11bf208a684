"""Small fakes of the planner, automata and controller, to test the executor's logic alone.

The end-to-end tests (tests/test_missions_end_to_end.py, test_execute_runner.py) use the real
modules; these fakes only let the monitoring rules be checked exactly and quickly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import networkx as nx
import numpy as np
import pytest

from ltlplan.control.base import LearningResult
from ltlplan.logic.syntax import Atom
from ltlplan.mission.model import ControllerSpec, Mission, SimulationSpec, Specification
from ltlplan.planning.predicates import InsidePredicate, TrackPredicate
from ltlplan.systems import ControlAffine, Polytope, Reference


class FakeDFA:
    """A DFA given by a transition function ``delta(q, letter) -> q2`` over a few states."""

    def __init__(self, states, initial, accepting, delta, atoms):
        self.states = tuple(states)
        self.initial = initial
        self.accepting = frozenset(accepting)
        self._delta = delta
        self.atoms = tuple(atoms)

    def step(self, q, letter):
        return self._delta(q, frozenset(letter))

    def _letters(self):
        from itertools import combinations
        a = list(self.atoms)
        for k in range(len(a) + 1):
            for c in combinations(a, k):
                yield frozenset(c)

    def is_sink(self, q):
        return all(self.step(q, L) == q for L in self._letters())

    def guard(self, q, q2):
        ls = [L for L in self._letters() if self.step(q, L) == q2]
        return " | ".join("{" + ",".join(sorted(L)) + "}" for L in ls) if ls else None

    def to_networkx(self):
        G = nx.DiGraph()
        for q in self.states:
            G.add_node(q, accepting=q in self.accepting)
        for q in self.states:
            for q2 in self.states:
                g = self.guard(q, q2)
                if g is not None:
                    G.add_edge(q, q2, guard=g, label=g)
        return G

    def to_hoa(self):
        return f"HOA: v1\nStates: {len(self.states)}\n--BODY--\n--END--\n"

    def to_dot(self):
        return "digraph { }\n"


def dfa_visit_both():
    """F p1 & F p2 over {p1, p2}: states 0 (none), 1 (p1 seen), 2 (p2 seen), 3 (accept)."""
    def delta(q, L):
        s1 = q in (1, 3) or "p1" in L
        s2 = q in (2, 3) or "p2" in L
        return {(False, False): 0, (True, False): 1, (False, True): 2, (True, True): 3}[(s1, s2)]
    return FakeDFA([0, 1, 2, 3], 0, {3}, delta, ["p1", "p2"])


def dfa_paper():
    """F p2 & (!p2 U p1): 0 initial, 1 (p1 seen), 2 accept, 3 rejecting sink."""
    def delta(q, L):
        if q == 0:
            if "p1" in L and "p2" in L:
                return 2
            if "p1" in L:
                return 1
            if "p2" in L:
                return 3
            return 0
        if q == 1:
            return 2 if "p2" in L else 1
        return q
    return FakeDFA([0, 1, 2, 3], 0, {2}, delta, ["p1", "p2"])


def dfa_always_not(atom):
    """Bad prefixes of G !atom: 0 ok, 1 violated (accepting)."""
    return FakeDFA([0, 1], 0, {1}, lambda q, L: 1 if (q == 1 or atom in L) else 0, [atom])


@dataclass(frozen=True)
class FakeStage:
    index: int
    source: object
    target: object
    safe_source: object
    safe_target: object
    letter: frozenset
    goal: str
    trajectory: str
    reference: Reference
    safe_set: object
    inside: tuple = ()
    avoid: tuple = ()
    stay_guard: object = None
    guard: object = None
    weight: float = 1.0


@dataclass(frozen=True)
class FakePlan:
    cosafe: object
    safe: object
    stages: tuple
    path: tuple = ()
    cost: float = 0.0
    hold_letter: frozenset = frozenset()
    warnings: tuple = ()

    def to_dict(self):
        return {"cost": self.cost, "stages": [
            {"index": s.index, "source": s.source, "target": s.target, "goal": s.goal}
            for s in self.stages]}


def single_integrator():
    f = lambda x: np.zeros_like(x)  # noqa: E731
    g = lambda x: np.broadcast_to(np.eye(2), x.shape[:-1] + (2, 2)).copy()  # noqa: E731
    return ControlAffine(f, g, ["x1", "x2"], ["u1", "u2"], name="integrator")


def make_mission(points, *, x0=(0.0, 0.0), eps=0.2, avoid_box=None, stage_time=10.0,
                 total_time=60.0, hold_time=1.0, safe_text=None, cosafe_text="F p1 & F p2"):
    """A 2-D single integrator with constant references named z<i> and predicates p<i>."""
    trajs = {f"z{i + 1}": Reference.constant(p, name=f"z{i + 1}") for i, p in enumerate(points)}
    preds = {f"p{i + 1}": TrackPredicate(f"p{i + 1}", f"z{i + 1}", eps, (0, 1)) for i in range(len(points))}
    regions = {"box": Polytope.box([-5, -5], [5, 5])}
    if avoid_box is not None:
        regions["obstacle"] = Polytope.box(*avoid_box)
        preds["obs"] = InsidePredicate("obs", "obstacle")
    spec = Specification(cosafe=Atom("p1"), safe=Atom("obs") if safe_text else None,
                         cosafe_text=cosafe_text, safe_text=safe_text)
    return Mission(name="fake", system=single_integrator(), initial_state=np.array(x0, float),
                   trajectories=trajs, regions=regions, predicates=preds, specification=spec,
                   controller=ControllerSpec("fake-p", {"gain": 2.0, "input_bound": 1.0}),
                   simulation=SimulationSpec(stage_time=stage_time, total_time=total_time,
                                             hold_time=hold_time))


class FakeController:
    """u = sat(-gain (x - z)), Euler steps of 0.01 s, an event every 5 steps."""

    def __init__(self, *, gain=2.0, input_bound=1.0, interrupt_at=None):
        self.gain = gain
        self.input_bound = input_bound
        self.interrupt_at = interrupt_at
        self.learn_calls = []

    def learn(self, problem, x0, duration, t0=0.0, *, monitor=None, initial_weights=None):
        self.learn_calls.append(initial_weights)
        return self._sim(problem, x0, duration, t0, monitor)

    def run(self, problem, x0, duration, t0=0.0, *, monitor=None):
        return self._sim(problem, x0, duration, t0, monitor)

    def _sim(self, problem, x0, duration, t0, monitor):
        dt = 0.01
        x = np.array(x0, float)
        ts, xs, us, ev = [t0], [x.copy()], [], [t0]
        t = t0
        stop = "duration"
        k = 0
        while t < t0 + duration - 1e-12:
            z = problem.reference.sample(t)
            u = np.clip(-self.gain * (x - z), -self.input_bound, self.input_bound)
            us.append(u)
            x = x + dt * problem.system.xdot(x, u)
            t = t + dt
            k += 1
            if k % 5 == 0:
                ev.append(t)
            ts.append(t)
            xs.append(x.copy())
            if self.interrupt_at is not None and t >= self.interrupt_at:
                raise KeyboardInterrupt
            if monitor is not None and monitor(t, x):
                stop = "monitor"
                break
        us.append(us[-1] if us else np.zeros(2))
        T = np.array(ts)
        X = np.array(xs)
        Z = np.atleast_2d(problem.reference.sample(T))
        U = np.array(us)
        E = np.array(ev)
        margin = float(np.min(problem.safe_set.margin(X))) if problem.safe_set is not None else np.inf
        hist = np.tile(np.array([1.0, 0.0, 1.0]), (len(T), 1)) * (1 + 0.1 * np.arange(len(T)))[:, None]
        return LearningResult(
            t=T, x=X, z=Z, u=U, u_hat=U, tracking_error=np.linalg.norm(X - Z, axis=1),
            event_times=E, n_steps=len(T) - 1, n_events=len(E),
            min_inter_event_time=float(np.diff(E).min()) if len(E) > 1 else np.nan,
            mean_inter_event_time=float(np.diff(E).mean()) if len(E) > 1 else np.nan,
            critic_history=hist, actor_history=hist, critic_error=np.zeros(len(T)),
            min_safety_margin=margin, max_abs_u=float(np.abs(U).max()), cost=0.0,
            stop_reason=stop, t_final=float(T[-1]), x_final=X[-1], critic_weights=hist[-1],
            actor_weights=hist[-1], basis_labels=("a", "b", "c"), controller="fake-p")


def fake_planner(order_fn, cos, safe):
    """A planner that visits the targets in ``order_fn(start)`` order (list of (q, q2, goal))."""
    calls = []

    def plan(mission, *, start=None, x0=None, t0=0.0, letter=None):
        calls.append({"start": start, "x0": None if x0 is None else np.array(x0), "t0": t0})
        q = cos.initial if start is None else start[0]
        qs = (safe.initial if safe is not None else None) if start is None else start[1]
        stages = []
        for i, (a, b, goal) in enumerate(order_fn(q)):
            stages.append(FakeStage(i, a, b, qs, qs, frozenset({goal}), goal,
                                    mission.predicates[goal].trajectory,
                                    mission.trajectories[mission.predicates[goal].trajectory],
                                    mission.regions["box"]))
        return FakePlan(cos, safe, tuple(stages))

    plan.calls = calls
    return plan


@pytest.fixture
def fake_env(monkeypatch):
    """Patch the planner and the controller registry; return a helper namespace."""
    import ltlplan.execute.runner as ex
    import ltlplan.mission.model as model

    state = SimpleNamespace(controllers=[], interrupt_at=None)

    def build(self):
        c = FakeController(**dict(self.params), interrupt_at=state.interrupt_at)
        state.controllers.append(c)
        return c

    monkeypatch.setattr(model.ControllerSpec, "build", build)
    import ltlplan.control.base as base

    monkeypatch.setitem(base._REGISTRY, "fake-p", FakeController)

    def use(mission, cosafe, safe, order_fn):
        planner = fake_planner(order_fn, cosafe, safe)
        monkeypatch.setattr(ex, "_plan", planner)
        return planner

    state.use = use
    return state
