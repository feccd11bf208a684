"""ltlplan/report/plots.py: plots of long runs are drawn from thinned samples (min/max envelope):
bounded work, same picture (on copies of the shared ``quick_run``, never changed)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ltlplan.report import plots


def _long(result, n):
    segs = []
    for s in result.segments:
        t = np.linspace(s.t[0], s.t[0] + 500.0, n)
        x = np.stack([np.sin(t), np.cos(3 * t)], axis=1)
        x[n // 3, 0] = 7.0  # a spike that must survive thinning
        u = np.sign(np.sin(0.5 * t))[:, None]
        segs.append(dataclasses.replace(s, t=t, x=x, z=x * 0.9, u=u, tracking_error=np.abs(x[:, 0]),
                                        event_times=np.linspace(t[0], t[-1], 3000), result=None,
                                        t_final=float(t[-1])))
    return dataclasses.replace(result, segments=tuple(segs))


@pytest.mark.slow
def test_long_segments_are_thinned_with_their_extremes(tmp_path, quick_run):
    res = _long(quick_run, 120_000)
    thin = plots._segments(res)
    for full, s in zip(res.segments, thin):
        assert len(s.t) <= 2 * plots.MAX_PLOT_POINTS + 2  # min and max per bucket, per column
        assert s.x[:, 0].max() == full.x[:, 0].max() == 7.0 and s.x[:, 1].min() == full.x[:, 1].min()
        assert s.t[0] == full.t[0] and s.t[-1] == full.t[-1] and np.all(np.diff(s.t) > 0)
        assert set(np.unique(s.u)) == set(np.unique(full.u))
    written = plots.write_plots(res, tmp_path, [])
    assert {"states.png", "control.png", "tracking_error.png"} <= set(written)


def test_short_segments_are_drawn_as_they_are(quick_run):
    res = quick_run
    for full, s in zip([s for s in res.segments if len(s.t)], plots._segments(res)):
        assert s is full


def test_a_many_stage_run_shares_one_budget_and_keeps_each_segments_extremes(quick_run):
    res = _long(quick_run, 20_000)
    many = dataclasses.replace(res, segments=tuple(
        dataclasses.replace(s, index=k, critic_t=s.t, critic_history=np.stack([s.x[:, 0]] * 3, axis=1))
        for k, s in enumerate(res.segments * 6)))
    thin = plots._segments(many)
    budget = max(plots.MAX_PLOT_POINTS * 20_000 // sum(len(s.t) for s in many.segments),
                 plots.MIN_SEGMENT_POINTS)
    assert sum(len(s.t) for s in thin) <= len(thin) * (budget + 2) < sum(len(s.t) for s in many.segments) / 10
    for full, s in zip(many.segments, thin):
        assert s.x[:, 0].max() == full.x[:, 0].max() == 7.0  # the spike of every segment
        assert len(s.critic_t) <= budget + 2 and s.critic_history[:, 0].max() == 7.0
