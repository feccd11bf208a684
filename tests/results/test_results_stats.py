"""ltlplan/results/stats.py: goal distance and per-segment statistics, recomputed here from the
segment's own samples (the shared ``quick_run``: track z1 = (1, 1) within 0.2, then a hold)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ltlplan.results.stats import (goal_distance, goal_predicate, segment_stats, stage_epsilon,
                                   stage_goal)


def test_goal_of_the_stage_is_its_tracking_predicate(quick_run):
    m = quick_run.mission
    stage = quick_run.segments[0].stage
    assert stage_goal(stage) == "p1"
    p = goal_predicate(stage, m)
    assert p is m.predicates["p1"] and p.kind == "track" and p.trajectory == "z1"
    assert stage_epsilon(stage, m) == 0.2
    assert goal_predicate(object(), m) is None and stage_epsilon(object(), m) is None  # no goal


def test_goal_distance_is_the_euclidean_distance_to_the_goal_point(quick_run):
    seg = quick_run.segments[0]
    d = goal_distance(seg, quick_run.mission)
    np.testing.assert_allclose(d, np.hypot(seg.x[:, 0] - 1.0, seg.x[:, 1] - 1.0), rtol=1e-12)
    assert d[0] == pytest.approx(np.sqrt(2.0))      # from the origin
    assert d[-1] < 0.2                              # accepted: inside the tolerance
    empty = dataclasses.replace(seg, t=seg.t[:0], x=seg.x[:0])
    assert goal_distance(empty, quick_run.mission) is None


def test_statistics_of_a_stage_agree_with_its_samples(quick_run):
    m = quick_run.mission
    seg = quick_run.segments[0]
    s = segment_stats(seg, m)
    assert s["outcome"] == "accepted" and s["epsilon"] == 0.2
    assert s["duration"] == pytest.approx(seg.t_final - seg.t0)
    assert s["events"] == seg.result.n_events and s["solver_steps"] == seg.result.n_steps
    assert s["events_per_step"] == pytest.approx(s["events"] / s["solver_steps"])
    assert s["final_goal_distance"] == pytest.approx(np.hypot(*(seg.x[-1] - 1.0)))
    assert s["final_tracking_error"] == seg.tracking_error[-1]
    assert s == seg.stats or all(s[k] == pytest.approx(seg.stats[k]) for k in s if s[k] is not None)


def test_without_a_controller_result_the_statistics_come_from_the_samples(quick_run):
    m = quick_run.mission
    seg = quick_run.segments[0]
    u = seg.u.copy()
    u[2] = np.nan                                   # an unknown input is left out of max |u|
    bare = dataclasses.replace(seg, result=None, u=u)
    s = segment_stats(bare, m)
    ev = np.asarray(seg.event_times)
    assert s["events"] == len(ev) and s["solver_steps"] == len(seg.t) - 1
    assert s["min_inter_event_time"] == pytest.approx(np.diff(ev).min())
    assert s["mean_inter_event_time"] == pytest.approx(np.diff(ev).mean())
    assert s["max_abs_u"] == pytest.approx(np.nanmax(np.abs(u)))
    assert s["min_safety_margin"] == pytest.approx(float(seg.stage.safe_set.margin(seg.x).min()))
    # the box is |x_i| <= 5 and the run stays within |x_i| <= 1.2: the margin is positive
    assert s["min_safety_margin"] > 0
    one = dataclasses.replace(bare, event_times=ev[:1])
    assert segment_stats(one, m)["min_inter_event_time"] is None   # one event: no interval
