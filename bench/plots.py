"""Time to draw the plots of a long run: thinned (min/max envelope, the default) against all
samples drawn, on the same synthetic long run (a real short run stretched to N samples per
segment).  Prints a table; no assertions (the test suite checks that thinning keeps extremes).

The stretched run keeps each segment's controller result (``LearningResult``) stretched the
same way: every per-sample array (critic and actor histories, ``u_hat``, the Bellman errors)
to N samples, every per-event array (held inputs, Lipschitz estimates...) to the run's
events; so the control and critic plots draw what a real long run gives them.

    python bench/plots.py [N] [MISSION]   # default N = 300000 samples per segment
    python bench/plots.py 12000 missions/warehouse.yaml   # 26 segments, 312,000 samples
"""

from __future__ import annotations

import dataclasses
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import ltlplan  # noqa: E402
from ltlplan.report import plots  # noqa: E402

MISSION = Path(__file__).resolve().parents[1] / "tests" / "execute" / "missions" / "replan_start_satisfies_second.yaml"


def _resample(t_old, a, t_new, rng, noise: float = 1e-3):
    """``a`` (first axis along ``t_old``) interpolated at ``t_new``, with a little noise."""
    a = np.asarray(a, float)
    flat = a.reshape(len(t_old), -1)
    out = np.stack([np.interp(t_new, t_old, flat[:, j]) for j in range(flat.shape[1])], axis=1)
    if noise:
        out = out + noise * rng.standard_normal(out.shape)
    return out.reshape((len(t_new),) + a.shape[1:])


def _stretch_result(r, src, n_samples, ev_src, ev_new, t_map, rng):
    """A controller result with its per-sample arrays at ``src`` (n_samples) and its
    per-event arrays at ``ev_src``; times mapped by ``t_map``."""
    if r is None or not dataclasses.is_dataclass(r):
        return r
    rt = np.asarray(r.t, float)
    et = np.asarray(r.event_times, float)
    changes = {}
    for f in dataclasses.fields(r):
        v = getattr(r, f.name)
        if f.name in ("t", "event_times") or not isinstance(v, np.ndarray) or v.dtype.kind not in "fiub":
            continue
        if rt.size > 1 and v.shape[:1] == rt.shape:
            changes[f.name] = _resample(rt, v.astype(float), src, rng, noise=0.0)
        elif et.size > 1 and v.shape[:1] == et.shape and f.name not in ("x_final",):
            changes[f.name] = _resample(et, v.astype(float), ev_src, rng, noise=0.0)
    changes["t"] = t_map(src)
    changes["event_times"] = ev_new
    try:
        return dataclasses.replace(r, **changes)
    except (TypeError, ValueError):  # a result type that checks its own shapes differently
        return r


def stretch(result, n: int, n_events: int = 5000):
    """Each segment of ``result`` stretched to ``n`` samples over 1000 s and ``n_events``
    events, its controller result with it."""
    rng = np.random.default_rng(0)
    segs = []
    for s in result.segments:
        if len(s.t) < 2:
            segs.append(s)
            continue
        t0, t1 = float(s.t[0]), float(s.t[-1])
        t = np.linspace(t0, t0 + 1000.0, n)
        src = np.linspace(t0, t1, n)

        def t_map(x, t0=t0, t1=t1):
            return t0 + (np.asarray(x, float) - t0) * 1000.0 / (t1 - t0)

        ev_src = np.sort(rng.uniform(t0, t1, n_events))
        ev = t_map(ev_src)
        changes = dict(t=t, x=_resample(s.t, s.x, src, rng), z=_resample(s.t, s.z, src, rng),
                       u=_resample(s.t, s.u, src, rng),
                       tracking_error=_resample(s.t, s.tracking_error, src, rng),
                       event_times=ev, t_final=float(t[-1]),
                       result=_stretch_result(s.result, src, n, ev_src, ev, t_map, rng))
        if s.critic_history is not None and s.critic_t is not None and len(s.critic_t) > 1:
            ct = np.asarray(s.critic_t, float)
            c_src = src if len(ct) == len(s.t) else ev_src
            changes["critic_history"] = _resample(ct, s.critic_history, c_src, rng, noise=0.0)
            changes["critic_t"] = t_map(c_src)
        segs.append(dataclasses.replace(s, **changes))
    return dataclasses.replace(result, segments=tuple(segs))


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 300_000
    mission = sys.argv[2] if len(sys.argv) > 2 else str(MISSION)
    res = stretch(ltlplan.run(mission), n)
    total = sum(len(s.t) for s in res.segments)
    rows = []
    default = plots.MAX_PLOT_POINTS
    for label, cap in (("thinned (default)", default), ("all samples", 10 ** 12)):
        plots.MAX_PLOT_POINTS = cap
        out = Path(tempfile.mkdtemp())
        t0 = time.monotonic()
        written = plots.write_plots(res, out, [])
        total_s = time.monotonic() - t0
        each = {}
        for name in ("states", "tracking_error", "control", "critic"):  # one figure at a time
            plots._THINNED.clear()
            t1 = time.monotonic()
            fig = getattr(plots, f"plot_{name}")(res)
            plots.save_figure(fig, out / f"{name}-again.png")
            each[name] = time.monotonic() - t1
        rows.append((label, total_s, len(written), each))
    plots.MAX_PLOT_POINTS = default
    with_results = sum(s.result is not None for s in res.segments)
    print(f"plots of a run of {len(res.segments)} segments ({with_results} with controller results), "
          f"{total:,} samples")
    names = list(rows[0][3])
    print(f"{'drawing':<20} {'write_plots s':>13} {'files':>6} " + " ".join(f"{n + ' s':>16}" for n in names))
    for label, dt, k, each in rows:
        print(f"{label:<20} {dt:13.1f} {k:6d} " + " ".join(f"{each[n]:16.1f}" for n in names))
    print(f"max RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
