"""Monitors are told which calls are event instants (optional ``event`` keyword)."""

from __future__ import annotations

import numpy as np
import pytest

from ltlplan.control import TrackingProblem, get
from ltlplan.control.base import event_aware
from ltlplan.systems import Polytope, Reference, get_model


@pytest.fixture(scope="module")
def problem():
    return TrackingProblem(get_model("paper"), Reference.linear([[0, .5], [-.5, 0]], [0, .5]),
                           Polytope.box([-30, -30], [30, 30]))


def test_event_flags_match_the_event_times(problem):
    calls = []
    ctrl = get("barrier-actor-critic")(Q=800.0)
    res = ctrl.learn(problem, np.array([1.0, -1.0]), 5.0,
                     monitor=lambda t, x, event=False: calls.append((t, event)) or False)
    flagged = [t for t, e in calls if e]
    assert len(flagged) == res.n_events == len(res.event_times)
    np.testing.assert_allclose(flagged, res.event_times)
    assert len(calls) > len(flagged)  # steps between events are reported too, unflagged


def test_plain_two_argument_monitor_still_works(problem):
    seen = []
    ctrl = get("barrier-actor-critic")(Q=800.0)
    res = ctrl.learn(problem, np.array([1.0, -1.0]), 2.0, monitor=lambda t, x: seen.append(t) or False)
    assert len(seen) >= res.n_events > 0


def test_event_aware_dispatch():
    assert event_aware(None) is None
    assert event_aware(lambda t, x, **kw: kw.get("event"))(0.0, None, True) is True
    assert event_aware(lambda t, x: "plain")(0.0, None, True) == "plain"
