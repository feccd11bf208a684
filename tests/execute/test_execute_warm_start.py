"""simulation.warm_start: weights pass to the next stage only under the same safety set."""

from __future__ import annotations

import pytest

import dataclasses

import numpy as np

from ltlplan.execute import run
from ltlplan.execute.controllers import same_safe_set as _same_safe_set
from ltlplan.systems import Polytope

from execute_fixtures import dfa_visit_both, fake_planner, make_mission


def order_p1_then_p2(q):
    return {0: [(0, 1, "p1"), (1, 3, "p2")], 1: [(1, 3, "p2")], 2: [(2, 3, "p1")]}[q]


def _run_with_second_set(fake_env, tmp_path, second):
    """Two stages; the second one's safe set replaced by ``second`` (None: unchanged)."""
    import ltlplan.execute.runner as ex

    m = make_mission([(1.0, 0.0), (1.0, 1.0)])
    base = fake_planner(order_p1_then_p2, dfa_visit_both(), None)

    def planner(mission, **kw):
        p = base(mission, **kw)
        st = list(p.stages)
        if second is not None and len(st) == 2:
            st[1] = dataclasses.replace(st[1], safe_set=second)
        return dataclasses.replace(p, stages=tuple(st))

    fake_env.use(m, dfa_visit_both(), None, order_p1_then_p2)
    ex._plan = planner  # monkeypatched back by the fixture's teardown of ex._plan
    res = run(m, out_dir=tmp_path)
    assert res.satisfied, res.verdict
    learners = [c for c in fake_env.controllers if c.learn_calls]
    return res, learners[1].learn_calls[0]


@pytest.mark.slow
def test_same_safe_set_passes_the_weights(fake_env, tmp_path):
    res, warm = _run_with_second_set(fake_env, tmp_path, Polytope.box([-5, -5], [5, 5]))
    assert warm is not None
    assert np.array_equal(warm[0], res.segments[0].result.critic_weights)
    assert np.array_equal(warm[1], res.segments[0].result.actor_weights)


@pytest.mark.slow
def test_other_bounds_same_row_count_start_fresh(fake_env, tmp_path):
    # a workspace's next cell: same A and number of rows, other bounds -> no warm start
    res, warm = _run_with_second_set(fake_env, tmp_path, Polytope.box([-5, -4], [5, 5]))
    assert warm is None


@pytest.mark.slow
def test_other_rows_start_fresh(fake_env, tmp_path):
    P = Polytope([[1, 0], [0, 1], [1, 1]], [-5, -5, -8], [5, 5, 8])
    res, warm = _run_with_second_set(fake_env, tmp_path, P)
    assert warm is None


def test_same_safe_set_rule():
    a = Polytope.box([-1, -2], [3, 4])
    assert _same_safe_set(a, Polytope.box([-1, -2], [3, 4]))
    assert _same_safe_set(a, Polytope.box([-1, -2], [3, 4 + 1e-15]))
    assert not _same_safe_set(a, Polytope.box([-1, -2], [3, 4.001]))
    assert not _same_safe_set(a, Polytope([[1, 0], [0, 2]], [-1, -4], [3, 8]))  # same set, other rows
    assert not _same_safe_set(a, None) and _same_safe_set(None, None)
