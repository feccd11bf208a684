"""Reproduce Fig. 2 and Fig. 3 of the paper (Section V) with ltlplan's controller.

* ``fig2_tracking_error.png`` -- the tracking error of the states, ``x_i - z1_i``, while
  learning (100 s, exploration switched off at 50 s), with ``||x - z1||`` and ``eps = 0.6``.
* ``fig3_intermittent_control.png`` -- the intermittent (event-triggered, held) control input
  after the exploration is off, with the event instants, and the inter-event times.
* ``fig_phase_plane.png`` -- the state against the reference in the plane (not in the paper).

Settings: the paper's plant, ``z1 = 0.5 [sin 0.5t, cos 0.5t]``, box ``|x_i| <= 30``,
``Q = 800 I``; everything else is the controller's default (our choice, see
``BarrierActorCritic``), ``x0 = (1, -1)``.

Usage: ``python examples/paper_figures.py [OUTDIR]`` (default ``examples/out/``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ltlplan.control import TrackingProblem  # noqa: E402
from ltlplan.control.actor_critic import BarrierActorCritic  # noqa: E402
from ltlplan.systems import Polytope, Reference, get_model  # noqa: E402

EPS = 0.6


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else Path(__file__).resolve().parent / "out"
    out.mkdir(parents=True, exist_ok=True)
    prob = TrackingProblem(get_model("paper"), Reference.linear([[0, 0.5], [-0.5, 0]], [0, 0.5]),
                           Polytope.box([-30, -30], [30, 30]))
    ctrl = BarrierActorCritic(Q=800.0)
    res = ctrl.learn(prob, np.array([1.0, -1.0]), 100.0)
    until = ctrl.exploration.until

    # ---- Fig. 2: tracking error of the states
    fig, ax = plt.subplots(2, 1, figsize=(7.5, 5.2), sharex=True)
    e = res.x - res.z
    ax[0].plot(res.t, e[:, 0], label=r"$x_1 - z_{1,1}$", lw=1.2)
    ax[0].plot(res.t, e[:, 1], label=r"$x_2 - z_{1,2}$", lw=1.2)
    ax[0].axhline(0, color="k", lw=0.5)
    ax[0].set_ylabel("tracking error")
    ax[0].legend(loc="upper right")
    ax[0].set_title("Tracking error of the states (learning, exploration off at "
                    f"t = {until:g} s)")
    ax[1].plot(res.t, res.tracking_error, color="C2", lw=1.2, label=r"$\|x - z_1\|$")
    ax[1].axhline(EPS, color="C3", ls="--", lw=1, label=r"$\epsilon = 0.6$")
    ax[1].axvline(until, color="0.5", ls=":", lw=1)
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("norm")
    ax[1].set_ylim(0, max(2.0, float(res.tracking_error.max()) * 1.05))
    ax[1].legend(loc="upper right")
    fig.tight_layout()
    f2 = out / "fig2_tracking_error.png"
    fig.savefig(f2, dpi=130)
    plt.close(fig)

    # ---- Fig. 3: intermittent control after the exploration is off
    lo, hi = until + 10.0, until + 30.0
    sel = (res.t >= lo) & (res.t <= hi)
    ev = res.event_times[(res.event_times >= lo) & (res.event_times <= hi)]
    fig, ax = plt.subplots(2, 1, figsize=(7.5, 5.2), gridspec_kw=dict(height_ratios=[2.2, 1]))
    ax[0].step(res.t[sel], res.u[sel, 0], where="post", lw=1.2, label=r"applied $u$ (held)")
    # the continuously sampled policy along the same trajectory, for comparison
    uc = np.array([ctrl.policy(t, x)[0] for t, x in zip(res.t[sel], res.x[sel])])
    ax[0].plot(res.t[sel], uc, color="C1", lw=0.8, alpha=0.8, label=r"$\hat u(X(t))$ if sampled continuously")
    ymin, ymax = ax[0].get_ylim()
    ax[0].vlines(ev, ymin, ymin + 0.06 * (ymax - ymin), color="k", lw=0.6, label="events")
    ax[0].set_ylim(ymin, ymax)
    ax[0].set_ylabel("u")
    ax[0].set_title(f"Intermittent control policy ({len(ev)} events in {hi - lo:g} s; "
                    f"|u| <= lambda = {ctrl.input_bound:g})")
    ax[0].legend(loc="upper right", fontsize=8)
    iet = np.diff(res.event_times)
    ax[1].plot(res.event_times[1:], iet, ".", ms=3)
    ax[1].axvline(until, color="0.5", ls=":", lw=1)
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("inter-event time [s]")
    ax[1].set_title(f"mean {res.mean_inter_event_time:.3f} s, min {res.min_inter_event_time:.4f} s, "
                    f"{res.n_events} events / {res.n_steps} solver steps in 100 s", fontsize=9)
    fig.tight_layout()
    f3 = out / "fig3_intermittent_control.png"
    fig.savefig(f3, dpi=130)
    plt.close(fig)

    # ---- phase plane
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot(res.z[:, 0], res.z[:, 1], "k--", lw=1, label=r"$z_1$")
    ax.plot(res.x[:, 0], res.x[:, 1], lw=1, label="x")
    ax.plot(*res.x[0], "o", color="C0")
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x_1$")
    ax.set_ylabel(r"$x_2$")
    ax.legend()
    ax.set_title("state and reference (box |x_i| <= 30 not reached)")
    fig.tight_layout()
    f4 = out / "fig_phase_plane.png"
    fig.savefig(f4, dpi=130)
    plt.close(fig)
    for f in (f2, f3, f4):
        print(f)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
