"""PNG figures of a run (matplotlib's Agg canvas; no pyplot, no Graphviz).

=====================  =====================================================================
file                   what it shows
=====================  =====================================================================
``states.png``         the 2-D state-space view (first two states) with the references and
                       the safety set drawn, and each state against its reference over time
``tracking_error.png`` the tracking error per stage, components and norm, with each stage's
                       ``eps`` marked (the paper's Fig. 2)
``control.png``        the intermittent control: applied input and the held actor output
                       with the event instants, ``+-lambda``, a zoom after the exploration
                       has decayed, and the inter-event times (the paper's Fig. 3)
``critic.png``         the critic weights over time
``automaton.png``      the co-safe (and safe) automaton, with the path taken highlighted
``map.png``            missions with a workspace: bounds, obstacles and their clearance, the
                       convex cells, the regions, the planned route (waypoints) and the
                       executed trajectory
=====================  =====================================================================

Examples
--------
>>> polygon_2d([[1, 0], [0, 1]], [-1, -1], [1, 1]).shape
(4, 2)
"""

from __future__ import annotations

import logging
import math
import warnings
from pathlib import Path
from typing import Mapping

import numpy as np

from ..results.stats import goal_distance, goal_predicate
from .automaton_plot import plot_automaton
from .figures import COLORS, SAFE_COLOR, figure, polygon_2d, save_figure, section_2d
from .map_plot import draw_workspace

_log = logging.getLogger("ltlplan.report")

__all__ = ["write_plots", "plot_states", "plot_tracking_error", "plot_control", "plot_critic",
           "plot_automaton", "plot_map", "draw_workspace", "polygon_2d", "PLOT_FILES"]

PLOT_FILES = {
    "states.png": "states against the references, with the safety set",
    "tracking_error.png": "tracking error per stage with eps (paper Fig. 2)",
    "control.png": "intermittent control with event instants (paper Fig. 3)",
    "critic.png": "critic weights over time",
    "automaton.png": "automaton with the path taken",
    "map.png": "workspace map: obstacles, cells, regions, planned route, trajectory",
}

_COLORS, _SAFE = COLORS, SAFE_COLOR


#: most samples of a run drawn (min/max per bucket of every column kept, so peaks stay
#: visible), shared by its segments in proportion to their samples: a run of many stages is
#: drawn with as many points as one long stage (a few per pixel of a panel's width)
MAX_PLOT_POINTS = 12000
#: fewest samples a segment is thinned to (a short stage among long ones keeps its shape)
MIN_SEGMENT_POINTS = 400
#: most event instants drawn in the zoom of the control plot
MAX_ZOOM_EVENTS = 60


def thin_indices(t: np.ndarray, columns, max_points: int = MAX_PLOT_POINTS) -> np.ndarray:
    """Indices of at most ``max_points + 2`` samples that draw like all of them: the first and
    last, and in each of ``max_points // (2 * columns)`` buckets of consecutive samples the
    minimum and the maximum of every column (a min/max envelope, so spikes and steps are not
    lost; the bucket count is shared by the columns, which all keep their own extremes).

    Examples
    --------
    >>> t = np.linspace(0, 1, 100_001); y = np.sin(40 * t); y[5000] = 9.0
    >>> idx = thin_indices(t, [y], 1000)
    >>> len(idx) <= 1002, bool(y[idx].max() == 9.0), int(idx[0]), int(idx[-1])
    (True, True, 0, 100000)
    """
    n = len(t)
    if n <= max_points:
        return np.arange(n)
    cols = [np.asarray(col, dtype=float).reshape(n, -1) for col in columns]
    width = max(1, sum(c.shape[1] for c in cols))
    buckets = max(1, max_points // (2 * width))
    edges = np.linspace(0, n, buckets + 1).astype(int)
    keep = [np.array([0, n - 1])]
    for c in cols:
        for j in range(c.shape[1]):
            v = np.where(np.isfinite(c[:, j]), c[:, j], 0.0)
            starts = edges[:-1]
            keep.append(starts + _reduce_arg(v, edges, np.argmin))
            keep.append(starts + _reduce_arg(v, edges, np.argmax))
    return np.unique(np.concatenate(keep))


def _reduce_arg(v: np.ndarray, edges: np.ndarray, arg) -> np.ndarray:
    """``arg`` (argmin/argmax) of ``v`` within each bucket ``[edges[i], edges[i+1])``, relative to
    the bucket's start (buckets of equal size but the last are reshaped at once)."""
    sizes = np.diff(edges)
    out = np.empty(len(sizes), dtype=int)
    size = int(sizes.min())
    equal = sizes == size
    if size > 0 and np.all(equal):
        out[:] = arg(v[: size * len(sizes)].reshape(len(sizes), size), axis=1)
        return out
    for i, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        out[i] = arg(v[a:b]) if b > a else 0
    return out


class _ThinResult:
    """A controller result seen through the kept sample indices: its per-sample arrays (``t``,
    ``u_hat``, the Bellman errors...) at the kept samples, everything else as it is."""

    def __init__(self, result, idx: np.ndarray, n: int) -> None:
        self._r, self._idx, self._n = result, idx, n

    #: the per-sample arrays of a LearningResult (told apart from per-event ones by name when
    #: a run happens to have as many events as samples)
    PER_SAMPLE = frozenset({"t", "x", "z", "u", "u_hat", "tracking_error", "critic_history",
                            "actor_history", "critic_error", "bellman_rms", "bellman_rms_relative",
                            "rank_condition"})

    def __getattr__(self, name):
        value = getattr(self._r, name)
        if isinstance(value, np.ndarray) and value.shape[:1] == (self._n,) and name != "event_times":
            events = getattr(self._r, "event_times", None)
            if name in self.PER_SAMPLE or events is None or len(events) != self._n:
                return value[self._idx]
        return value


def _thin(seg, max_points: int | None = None):
    """The segment with at most about ``max_points`` samples (see :func:`thin_indices`)."""
    max_points = MAX_PLOT_POINTS if max_points is None else max_points
    n = len(seg.t)
    if n <= max_points:
        return seg
    import dataclasses

    err = np.asarray(seg.tracking_error, float)
    cols = [seg.x, seg.z, seg.u] + ([err] if err.shape[:1] == (n,) else [])
    idx = thin_indices(seg.t, cols, max_points)
    changes = {"t": seg.t[idx], "x": seg.x[idx], "z": seg.z[idx], "u": seg.u[idx]}
    if err.shape[:1] == (n,):
        changes["tracking_error"] = err[idx]
    if seg.result is not None:
        r_t = getattr(seg.result, "t", None)
        r_n = len(r_t) if r_t is not None and np.ndim(r_t) == 1 else 0
        if r_n == n:
            changes["result"] = _ThinResult(seg.result, idx, n)
        elif r_n > max_points:  # its own samples: thinned by its own times
            changes["result"] = _ThinResult(seg.result, np.unique(np.linspace(0, r_n - 1, max_points)
                                                                   .astype(int)), r_n)
    ct, W = seg.critic_t, seg.critic_history
    if ct is not None and W is not None and len(ct) > max_points and len(ct) == len(W):
        cidx = thin_indices(np.asarray(ct, float), [W], max_points)
        changes["critic_t"], changes["critic_history"] = np.asarray(ct)[cidx], np.asarray(W)[cidx]
    try:
        return dataclasses.replace(seg, **changes)
    except (TypeError, ValueError):  # pragma: no cover - a segment type we do not know
        return seg


_THINNED: list = []  # (segments, max points, thinned): the last result's, reused by every plot


def _segments(result):
    """The segments to draw, thinned to :data:`MAX_PLOT_POINTS` samples in all (shared in
    proportion to their samples, at least :data:`MIN_SEGMENT_POINTS` each), so that a long or
    many-stage run plots in a few seconds."""
    segs = result.segments
    if _THINNED and _THINNED[0][0] is segs and _THINNED[0][1] == MAX_PLOT_POINTS:
        return list(_THINNED[0][2])
    total = sum(len(s.t) for s in segs)
    out = [_thin(s, len(s.t) if total <= MAX_PLOT_POINTS else
                 max(MIN_SEGMENT_POINTS, MAX_PLOT_POINTS * len(s.t) // total))
           for s in segs if len(s.t)]
    _THINNED[:] = [(segs, MAX_PLOT_POINTS, tuple(out))]
    return out


def _seg_label(seg) -> str:
    if seg.phase == "hold":
        return f"{seg.index}: hold"
    goal = getattr(seg.stage, "goal", None)
    return f"{seg.index}: {seg.stage.source}->{seg.stage.target}" + (f" ({goal})" if goal else "")


def _boundaries(ax, result) -> None:
    for seg in _segments(result)[1:]:
        ax.axvline(seg.t0, color="0.6", lw=0.8, ls=":")


def _safe_set(result):
    """The safety set to draw: the first stage's (the intersection the planner built)."""
    for seg in result.segments:
        if seg.stage is not None and getattr(seg.stage, "safe_set", None) is not None:
            return seg.stage.safe_set
    return None


def plot_states(result):
    """The state-space view and the time series of the states against the references."""
    m = result.mission
    names = list(m.system.state_names)
    n = len(names)
    segs = _segments(result)
    rows = max(n, 1)
    fig = figure(12, max(4.5, 1.9 * rows))
    gs = fig.add_gridspec(rows, 2, width_ratios=[1.05, 1.4])
    if n >= 2:
        ax = fig.add_subplot(gs[:, 0])
        allx = np.concatenate([np.vstack([s.x[:, :2], s.z[:, :2]]) for s in segs]) if segs else np.zeros((1, 2))
        lo, hi = allx.min(axis=0), allx.max(axis=0)
        span = np.maximum(hi - lo, 1e-3)
        view_lo, view_hi = lo - 0.15 * span, hi + 0.15 * span
        S = _safe_set(result)
        poly = section_2d(S) if S is not None else None
        note = ""
        if poly is not None:
            ax.fill(poly[:, 0], poly[:, 1], color="tab:green", alpha=0.07, zorder=0)
            ax.plot(*np.vstack([poly, poly[:1]]).T, color="tab:green", lw=1.5, label="safety set")
            plo, phi = poly.min(axis=0), poly.max(axis=0)
            if np.all(phi - plo <= 4 * span):  # small enough to show whole
                view_lo, view_hi = np.minimum(view_lo, plo - 0.05 * (phi - plo)), \
                    np.maximum(view_hi, phi + 0.05 * (phi - plo))
            else:
                note = ("safety set box [" + ", ".join(f"{a:g}..{b:g}" for a, b in zip(plo, phi))
                        + "] extends beyond the view")
        for name, reg in m.regions.items():
            if S is not None and reg is S:
                continue
            pg = section_2d(reg)
            if pg is not None:
                ax.plot(*np.vstack([pg, pg[:1]]).T, color="0.4", lw=0.8, ls="--")
                ax.annotate(name, pg.mean(axis=0), color="0.3", fontsize=8, ha="center")
        import matplotlib.patches as mpatches

        for k, s in enumerate(segs):
            c = _COLORS[k % len(_COLORS)]
            ax.plot(s.x[:, 0], s.x[:, 1], color=c, lw=1.2, label=f"x, {_seg_label(s)}")
            ax.plot(s.z[:, 0], s.z[:, 1], color=c, lw=1.0, ls="--", alpha=0.7)
            ax.plot(s.z[-1, 0], s.z[-1, 1], "x", color=c, ms=7, mew=1.5)
            eps = s.stats.get("epsilon")
            goal = getattr(s.stage, "goal", None)
            p = m.predicates.get(goal) if isinstance(goal, str) else None
            if s.phase == "stage" and eps is not None and p is not None and \
                    tuple(getattr(p, "states", ())) == (0, 1):
                ax.add_patch(mpatches.Circle((s.z[-1, 0], s.z[-1, 1]), eps, fill=False, color=c,
                                             ls=":", lw=1.0))
                view_lo = np.minimum(view_lo, s.z[-1, :2] - 1.05 * eps)
                view_hi = np.maximum(view_hi, s.z[-1, :2] + 1.05 * eps)
        if segs:
            ax.plot(*segs[0].x[0, :2], "ko", ms=5, label="start")
            ax.plot(*segs[-1].x[-1, :2], "k*", ms=9, label="end")
        for st in result.steps:
            if st.kind in ("planned", "accept", "unplanned", "violation"):
                mk = {"planned": "s", "accept": "D", "unplanned": "^", "violation": "X"}[st.kind]
                ax.plot(st.x[0], st.x[1], mk, color="k", mfc="none", ms=8)
                ax.annotate(f"{st.cosafe[1]}", (st.x[0], st.x[1]), textcoords="offset points",
                            xytext=(5, 5), fontsize=8)
        ax.set_xlim(view_lo[0], view_hi[0])
        ax.set_ylim(view_lo[1], view_hi[1])
        ax.set_xlabel(names[0])
        ax.set_ylabel(names[1])
        ax.set_title("state space (dashed: references, x: reference at the segment's end, dotted "
                     "circle: its eps)", fontsize=8)
        if note:
            ax.text(0.02, 0.02, note, transform=ax.transAxes, fontsize=7, color="tab:green")
        ax.legend(fontsize=7, loc="best", framealpha=0.8)
        ax.grid(alpha=0.3)
    for i in range(n):
        ax = fig.add_subplot(gs[i, 1] if n >= 2 else gs[:, :])
        for k, s in enumerate(segs):
            c = _COLORS[k % len(_COLORS)]
            ax.plot(s.t, s.x[:, i], color=c, lw=1.1)
            ax.plot(s.t, s.z[:, i], color=c, lw=1.0, ls="--", alpha=0.7)
        S = _safe_set(result)
        if S is not None:
            A = np.asarray(S.A)
            for r in range(A.shape[0]):
                if np.count_nonzero(A[r]) == 1 and A[r, i] != 0:
                    for bnd in (S.lower[r] / A[r, i], S.upper[r] / A[r, i]):
                        lo_, hi_ = ax.get_ylim()
                        if abs(bnd) < 4 * max(abs(lo_), abs(hi_), 1e-9):
                            ax.axhline(bnd, color="tab:green", lw=1.0)
        _boundaries(ax, result)
        ax.set_ylabel(names[i])
        ax.grid(alpha=0.3)
        if i == 0:
            ax.set_title("states (solid) and references (dashed) over time", fontsize=9)
        if i == n - 1:
            ax.set_xlabel("t [s]")
    fig.suptitle(f"{m.name}: {result.verdict}", fontsize=9, y=0.995)
    return fig


def plot_tracking_error(result):
    """Tracking error per stage: components ``x_i - z_i`` and norm against ``eps`` (Fig. 2)."""
    m = result.mission
    names = list(m.system.state_names)
    segs = _segments(result)
    fig = figure(10, 6)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    last_eps = None
    partial = False
    for k, s in enumerate(segs):
        e = s.x - s.z
        for i in range(e.shape[1]):
            ax1.plot(s.t, e[:, i], color=_COLORS[i % len(_COLORS)], lw=1.0,
                     label=f"{names[i]} - z_{names[i]}" if k == 0 else None)
        c = _COLORS[k % len(_COLORS)]
        d = goal_distance(s, m)
        if d is None:
            d, partial = np.linalg.norm(e, axis=1), partial
        else:
            p = _goal_pred(s, m)
            partial = partial or len(p.states) != e.shape[1]
        ax2.plot(s.t, d, color=c, lw=1.2, label=_seg_label(s))
        eps = s.stats.get("epsilon")
        if eps is not None:
            ax2.hlines(eps, s.t[0], s.t[-1], colors=c, linestyles="--", lw=1.2)
        if eps is not None and eps != last_eps:
            last_eps = eps
            ax2.annotate(f"eps = {eps:g}", (s.t[0], eps), textcoords="offset points", xytext=(3, 3),
                         fontsize=8, color=c)
    for st in result.steps:
        if st.kind in ("planned", "accept"):
            ax2.axvline(st.t, color="k", lw=0.8, alpha=0.5)
            ax2.annotate(f"-> {st.cosafe[1]}", (st.t, ax2.get_ylim()[1]), textcoords="offset points",
                         xytext=(2, -12), fontsize=8)
    _boundaries(ax1, result)
    ax1.axhline(0, color="0.5", lw=0.6)
    ax1.set_ylabel("x_i - z_i")
    ax1.set_title("tracking error of the states", fontsize=9)
    ax1.legend(fontsize=8, loc="upper right")
    ax1.grid(alpha=0.3)
    ax2.set_ylabel("||x_S - z_S||" if partial else "||x - z||")
    ax2.set_xlabel("t [s]")
    ax2.set_title("distance to the goal predicate per stage, over the states S it compares "
                  "(dashed: its eps)" if partial else
                  "tracking error norm per stage (dashed: the goal predicate's eps)", fontsize=9)
    ax2.set_ylim(bottom=0)
    ax2.legend(fontsize=8, loc="upper right")
    ax2.grid(alpha=0.3)
    return fig


def _goal_pred(seg, mission):
    return goal_predicate(seg.stage, mission) if seg.stage is not None else None


def _u_hat(seg) -> np.ndarray | None:
    r = seg.result
    if r is None or getattr(r, "u_hat", None) is None:
        return None
    uh = np.asarray(r.u_hat, float)
    return uh.reshape(len(seg.t), -1) if uh.size == len(seg.t) * seg.u.shape[1] else None


def plot_control(result):
    """Intermittent control with event instants, ``+-lambda`` and inter-event times (Fig. 3)."""
    m = result.mission
    inputs = list(m.system.input_names)
    segs = _segments(result)
    lam = result.input_bound
    fig = figure(10, 8)
    ax1, ax2, ax3 = fig.subplots(3, 1)
    for k, s in enumerate(segs):
        for j in range(s.u.shape[1]):
            c = _COLORS[j % len(_COLORS)]
            ax1.step(s.t, s.u[:, j], where="post", color=c, lw=0.8, alpha=0.6,
                     label=f"applied {inputs[j]}" if k == 0 else None)
            uh = _u_hat(s)
            if uh is not None:
                ax1.step(s.t, uh[:, j], where="post", color="k", lw=1.0,
                         label=f"actor {inputs[j]} (held)" if k == 0 and j == 0 else None)
    if lam is not None:
        for a in (ax1,):
            a.axhline(lam, color="tab:red", ls="--", lw=1.0, label="+-lambda")
            a.axhline(-lam, color="tab:red", ls="--", lw=1.0)
    ev = np.concatenate([s.event_times for s in segs]) if segs else np.zeros(0)
    if len(ev):
        lo, hi = ax1.get_ylim()
        ax1.plot(ev, np.full(len(ev), lo + 0.02 * (hi - lo)), "|", color="tab:purple", ms=6,
                 label=f"events ({len(ev)})")
    _boundaries(ax1, result)
    ax1.set_title("control input over the whole run (ticks at the bottom: event instants)", fontsize=9)
    ax1.set_ylabel("u")
    ax1.legend(fontsize=7, loc="upper right", ncol=2)
    ax1.grid(alpha=0.3)
    # zoom: the last part of the first stage that learned (exploration decayed), else the last
    # zoom: the deployed policy of the hold phase (no exploration: the paper's Fig. 3 shows the
    # input "after the exploration noise has been sufficiently decreased"), else the end of the
    # longest learning stage
    hold = [s for s in segs if s.phase == "hold" and len(s.event_times) >= 3]
    learn = [s for s in segs if s.phase == "stage" and len(s.t) > 2]
    if hold:
        zs, frac, what = hold[0], 0.0, "the hold phase (policy deployed, no learning)"
    elif learn:
        zs = max(learn, key=lambda s: s.t[-1] - s.t[0])
        frac, what = 0.6, None
    else:
        zs, frac, what = (segs[-1] if segs else None), 0.6, None
    if zs is not None:
        zs = next((s for s in result.segments if s.index == zs.index and s.phase == zs.phase), zs)
        t0 = zs.t[0] + frac * (zs.t[-1] - zs.t[0])
        ev_after = zs.event_times[zs.event_times >= t0]
        if len(ev_after) > MAX_ZOOM_EVENTS:  # a readable zoom: the last events only
            t0 = float(ev_after[-MAX_ZOOM_EVENTS])
            what = f"the last {MAX_ZOOM_EVENTS} events of {what or 'segment ' + _seg_label(zs)}"
        if what is None:
            what = f"the last 40% of segment {_seg_label(zs)}"
        sel = zs.t >= t0
        steps = int(np.count_nonzero(sel))
        if steps > MAX_PLOT_POINTS:
            import dataclasses

            zs = _thin(dataclasses.replace(zs, t=zs.t[sel], x=zs.x[sel], z=zs.z[sel], u=zs.u[sel],
                                           tracking_error=np.zeros(0),
                                           result=_ThinResult(zs.result, np.flatnonzero(sel), len(sel))
                                           if zs.result is not None else None))
            sel = np.ones(len(zs.t), dtype=bool)
        uh = _u_hat(zs)
        for j in range(zs.u.shape[1]):
            c = _COLORS[j % len(_COLORS)]
            ax2.step(zs.t[sel], zs.u[sel, j], where="post", color=c, lw=0.9, alpha=0.7,
                     label=f"applied {inputs[j]}")
            if uh is not None:
                ax2.step(zs.t[sel], uh[sel, j], where="post", color="k", lw=1.2,
                         label=f"actor {inputs[j]} (held between events)")
        e_sel = zs.event_times[(zs.event_times >= t0) & (zs.event_times <= zs.t[-1])]
        if len(e_sel):
            ax2.vlines(e_sel, 0, 1, transform=ax2.get_xaxis_transform(), color="tab:purple", lw=0.5,
                       alpha=0.5)
        ax2.set_title(f"zoom on {what}: {len(e_sel)} events (purple lines) for {steps} solver "
                      f"samples in {zs.t[-1] - t0:.2f} s", fontsize=9)
        ax2.set_ylabel("u")
        ax2.legend(fontsize=7, loc="upper right")
        ax2.grid(alpha=0.3)
    for k, s in enumerate(segs):
        if len(s.event_times) > 1:
            ax3.plot(s.event_times[1:], np.diff(s.event_times), ".", ms=3,
                     color=_COLORS[k % len(_COLORS)], label=_seg_label(s))
    _boundaries(ax3, result)
    dts = np.concatenate([np.diff(s.event_times) for s in segs if len(s.event_times) > 1] or [np.zeros(0)])
    dts = dts[dts > 0]
    if len(dts) and dts.max() > 20 * dts.min():
        ax3.set_yscale("log")
    else:
        ax3.set_ylim(bottom=0)
    ax3.set_xlim(ax1.get_xlim())
    ax3.set_xlabel("t [s]")
    ax3.set_ylabel("inter-event time [s]")
    ax3.set_title("time between consecutive events", fontsize=9)
    if segs and any(len(s.event_times) > 1 for s in segs):
        ax3.legend(fontsize=7, loc="upper right")
    ax3.grid(alpha=0.3, which="both")
    return fig


def _known_lines(known, segs) -> list[tuple[int, float, float, float]]:
    """``(weight index, value, t0, t1)`` of the known answer on each segment: a mapping is matched
    by basis label, a list by size (the whole time axis when no segment has that size)."""
    out: list[tuple[int, float, float, float]] = []
    if isinstance(known, Mapping):
        for s in segs:
            t = np.asarray(s.critic_t, dtype=float)
            for i, lab in enumerate(s.basis_labels):
                if lab in known:
                    out.append((i, float(known[lab]), float(t[0]), float(t[-1])))
        return out
    w = np.asarray(known, dtype=float).ravel()
    for s in segs:
        if s.critic_history.shape[1] == w.size:
            t = np.asarray(s.critic_t, dtype=float)
            out.extend((i, float(v), float(t[0]), float(t[-1])) for i, v in enumerate(w))
    if not out:
        out = [(i, float(v), math.nan, math.nan) for i, v in enumerate(w)]
    return out


def plot_critic(result, known_weights=None):
    """Critic weights over time (top; a known answer, when given, drawn dashed), their change
    since each segment's start (middle), and the relative Bellman-error RMS over the
    extrapolation points with each segment's ``converged`` flag (bottom).

    ``known_weights``: a list in the basis order or a mapping basis label -> value; by default
    the mission's ``controller.params.known_weights`` (when it has one)."""
    import matplotlib

    segs = [s for s in _segments(result) if s.critic_history is not None and s.critic_t is not None]
    fig = figure(10, 8.5)
    ax, ax2, ax3 = fig.subplots(3, 1, sharex=True)
    if known_weights is None:
        ctrl = getattr(getattr(result, "mission", None), "controller", None)
        known_weights = (getattr(ctrl, "params", None) or {}).get("known_weights")
    if known_weights is not None:
        cm = matplotlib.colormaps["tab20"]
        for j, (i, w, a, b) in enumerate(_known_lines(known_weights, segs)):
            lab = "known answer" if j == 0 else None
            if math.isnan(a):
                ax.axhline(w, color=cm(i % 20), ls="--", lw=0.8, label=lab)
            else:
                ax.plot([a, b], [w, w], color=cm(i % 20), ls="--", lw=1.2, label=lab)
    for s in segs:
        r = s.result
        br = np.asarray(getattr(r, "bellman_rms_relative", ()), dtype=float) if r is not None else np.zeros(0)
        if br.size and br.size == np.asarray(r.t).size:
            ok = np.isfinite(br) & (br > 0)
            ax3.semilogy(np.asarray(r.t)[ok], br[ok], lw=1.0,
                         color="tab:green" if getattr(r, "converged", False) else "tab:red")
    ax3.set_ylabel("Bellman RMS / cost RMS")
    ax3.set_title("relative Bellman-error RMS over the extrapolation points (green: segment "
                  "converged, red: not)", fontsize=9)
    ax3.grid(alpha=0.3, which="both")
    cmap = matplotlib.colormaps["tab20"]
    shown = False
    for k, s in enumerate(segs):
        W = s.critic_history
        labels = list(s.basis_labels) if len(s.basis_labels) == W.shape[1] else \
            [f"w{i}" for i in range(W.shape[1])]
        for i in range(W.shape[1]):
            c = cmap(i % 20)
            lab = labels[i] if not shown and W.shape[1] <= 20 else None
            ax.plot(s.critic_t, W[:, i], color=c, lw=1.0, label=lab)
            ax2.plot(s.critic_t, W[:, i] - W[0, i], color=c, lw=1.0)
        shown = True
    for a in (ax, ax2):
        _boundaries(a, result)
        a.grid(alpha=0.3)
    ax.set_ylabel("theta_c")
    ax.set_title("critic weights over time (dotted lines: segment boundaries; the hold phase does "
                 "not learn)", fontsize=9)
    ax2.set_ylabel("theta_c - theta_c(segment start)")
    ax3.set_xlabel("t [s]")
    ax2.set_title("change of each weight since the start of its segment (what was learned)",
                  fontsize=9)
    if segs and segs[0].critic_history.shape[1] <= 20:
        ax.legend(fontsize=6, loc="upper right", ncol=3)
    if not segs:
        ax.text(0.5, 0.5, "no critic history", transform=ax.transAxes, ha="center")
    return fig


def plot_map(result):
    """The workspace map of a run (``map.png``); needs ``result.plan.workspace``."""
    plan = result.plan
    ws = plan.workspace
    fig = figure(8.0, 7.0)
    ax = fig.add_subplot(1, 1, 1)
    xmin, xmax, ymin, ymax = ws.bounds
    draw_workspace(ax, ws)
    wps = np.array([st.waypoint for st in plan.stages if st.waypoint is not None])
    if len(wps):
        route = wps if plan.x0 is None else np.vstack(
            [np.asarray(plan.x0, float)[list(ws.states)][None], wps])
        ax.plot(route[:, 0], route[:, 1], color="tab:blue", linewidth=0.8, linestyle=":",
                label="planned route")
        ax.plot(wps[:, 0], wps[:, 1], "o", color="tab:blue", markersize=3,
                label="stage waypoints")
    segs = _segments(result)
    pos = list(ws.states)
    if segs:
        xy = np.vstack([s.x[:, pos] for s in segs if len(s.x)])
        ax.plot(xy[:, 0], xy[:, 1], color="tab:red", linewidth=1.2, label="executed trajectory")
        ax.plot(xy[0, 0], xy[0, 1], "s", color="tab:red", markersize=5, label="start")
    ax.set_xlim(xmin - 0.03 * (xmax - xmin), xmax + 0.03 * (xmax - xmin))
    ax.set_ylim(ymin - 0.03 * (ymax - ymin), ymax + 0.03 * (ymax - ymin))
    ax.set_aspect("equal")
    ax.set_xlabel(ws.state_names[0])
    ax.set_ylabel(ws.state_names[1])
    ax.set_title(f"{result.mission.name}: {len(ws.cells)} convex cells, obstacles (dark) with "
                 f"clearance {ws.clearance:g} (light)", fontsize=9)
    fig.subplots_adjust(bottom=0.14)
    fig.legend(*ax.get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=7)
    return fig


def write_plots(result, out: Path, problems: list[str] | None = None) -> dict[str, str]:
    """Draw every figure into ``out``; a figure that fails is reported in ``problems``."""
    out = Path(out)
    problems = problems if problems is not None else []
    written = {}
    makers = {"states.png": plot_states, "tracking_error.png": plot_tracking_error,
              "control.png": plot_control, "critic.png": plot_critic,
              "automaton.png": plot_automaton, "map.png": plot_map}
    for name, fn in makers.items():
        if name == "automaton.png" and result.cosafe is None:
            continue
        if name == "map.png" and getattr(result.plan, "workspace", None) is None:
            continue
        if not _segments(result) and name != "automaton.png":
            continue
        if name == "critic.png" and not _has_critic(result):
            continue  # a controller without a critic: no empty figure
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                fig = fn(result)
                save_figure(fig, out / name)
            for w in caught:  # matplotlib's remarks go to the log, not raw to stderr
                _log.debug("%s: %s: %s", name, w.category.__name__, w.message)
            written[name] = PLOT_FILES[name]
        except Exception as exc:  # noqa: BLE001 - one bad figure must not lose the others
            problems.append(f"{name} not drawn: {type(exc).__name__}: {exc}")
    return written


def _has_critic(result) -> bool:
    """Whether some segment has critic weights to draw."""
    for s in _segments(result):
        W = getattr(s, "critic_history", None)
        if W is not None and getattr(s, "critic_t", None) is not None and np.ndim(W) == 2 \
                and np.shape(W)[1] > 0 and np.shape(W)[0] > 0:
            return True
    return False
