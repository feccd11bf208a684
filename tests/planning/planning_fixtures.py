"""Hand-built missions for the planner tests (no YAML, no loader)."""

from __future__ import annotations

import numpy as np
import pytest

import ltlplan
from ltlplan.mission.model import Mission, SimulationSpec, Specification
from ltlplan.planning.predicates import InsidePredicate, TrackPredicate
from ltlplan.systems import Polytope, Reference, get_model

PAPER_H = [[0.0, 0.5], [-0.5, 0.0]]


def make_mission(cosafe, safe=None, *, predicates, trajectories=None, regions=None, x0=(1.0, -1.0),
                 model="paper", exclusive=None, constraints=(), locations=None, horizon=100.0,
                 name="test"):
    spec = Specification(ltlplan.parse(cosafe), None if safe is None else ltlplan.parse(safe),
                         cosafe, safe, exclusive=(None if exclusive is None
                                            else tuple(frozenset(g) for g in exclusive)),
                         constraints=tuple(ltlplan.parse(c) for c in constraints))
    return Mission(name, get_model(model), np.array(x0, dtype=float),
                   trajectories=trajectories or {}, regions=regions or {},
                   predicates=predicates, specification=spec,
                   simulation=SimulationSpec(horizon=horizon), locations=locations or {})


def paper_tables(box=30.0, z2=(2.0, 2.0)):
    trajectories = {"z1": Reference.linear(PAPER_H, [0.0, 0.5]), "z2": Reference.constant(list(z2))}
    regions = {"box": Polytope.box([-box, -box], [box, box])}
    predicates = {"p1": TrackPredicate("p1", "z1", 0.6, (0, 1)),
                  "p2": TrackPredicate("p2", "z2", 0.6, (0, 1)),
                  "p3": InsidePredicate("p3", "box")}
    return predicates, trajectories, regions


def paper_mission(safe="G p3", cosafe="F p2 & (!p2 U p1)", **kw):
    predicates, trajectories, regions = paper_tables(**{k: kw.pop(k) for k in ("box", "z2") if k in kw})
    return make_mission(cosafe, safe, predicates=predicates, trajectories=trajectories,
                        regions=regions, **kw)


@pytest.fixture
def paper():
    return paper_mission()


def rescue_mission(safe="G work & G !obstacle", cosafe="F(search & F(charge & F base))", **kw):
    """A search-and-rescue mission on the 2-D double integrator (px, py, vx, vy)."""
    w = 0.2
    H = [[0, 0, 1, 0], [0, 0, 0, 1], [-w * w, 0, 0, 0], [0, -w * w, 0, 0]]
    trajectories = {"sweep": Reference.linear(H, [4.0, 0.0, 0.0, 4.0 * w])}
    pos = [[1, 0, 0, 0], [0, 1, 0, 0]]
    regions = {"work": Polytope(pos, [-10, -10], [10, 10]),
               "charger": Polytope(pos, [-8, 6], [-6, 8]),
               "home": Polytope(pos, [6, -8], [8, -6]),
               "rock": Polytope(pos, [-1, -1], [1, 1])}
    predicates = {"search": TrackPredicate("search", "sweep", 0.5, (0, 1)),
                  "charge": InsidePredicate("charge", "charger"),
                  "base": InsidePredicate("base", "home"),
                  "work": InsidePredicate("work", "work"),
                  "obstacle": InsidePredicate("obstacle", "rock")}
    kw.setdefault("x0", (0.0, -5.0, 0.0, 0.0))
    return make_mission(cosafe, safe, predicates=predicates, trajectories=trajectories,
                        regions=regions, model="double_integrator_2d", **kw)
