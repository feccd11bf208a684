"""Benchmark of the controller backend on the paper's example (Section V), 100 s of simulated time.

Rows, all measured in the same run:

1. ``ltlplan learn``: ``BarrierActorCritic`` learning for 100 s (adaptive Dormand-Prince,
   located events) with the paper-example defaults and the paper's gradient critic law; the
   next row learns with the default critic law (extrapolation) instead.
2. ``plain loop``: what a user would write: the same equations (barrier coordinates, critic
   ODE at ``u_hat``, event trigger, actor jumps, exploration), explicit Euler with a fixed step
   of 1e-3 in a Python loop, the trigger checked at every step.
3. ``ltlplan run``: the learned policy deployed continuously (no learning), and
4. ``python-control``: the same closed loop (learned policy fixed, evaluated continuously) as
   a ``control.nlsys`` simulated with ``control.input_output_response`` (RK45, output every 10 ms).
   Needs python-control; install it only in a separate venv::

       python3 -m venv /work/bench-ctrl-venv
       /work/bench-ctrl-venv/bin/pip install control -e /work/main
       /work/bench-ctrl-venv/bin/python bench/controller.py

   Without python-control the row is skipped.

Usage: ``python bench/controller.py [--duration 100] [--repeat 3]`` (best of ``repeat``);
``python bench/controller.py --events`` prints the trigger-vs-periodic tables of ``bench/events.py``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))     # run from a checkout: ltlplan is not installed

from ltlplan.control import TrackingProblem  # noqa: E402
from ltlplan.control.actor_critic import BarrierActorCritic, Exploration  # noqa: E402
from ltlplan.systems import Polytope, Reference, get_model  # noqa: E402

# the paper's set-up: its normalised-gradient critic law (the equations the plain loop writes out;
# the controller's default law is the extrapolation law, timed in a row of its own), everything
# else the controller's defaults (the paper-example values)
PAPER = dict(Q=800.0, critic_law="gradient")
X0 = np.array([1.0, -1.0])


def problem() -> TrackingProblem:
    return TrackingProblem(get_model("paper"), Reference.linear([[0, 0.5], [-0.5, 0]], [0, 0.5]),
                           Polytope.box([-30, -30], [30, 30]))


def best_of(fn, repeat: int):
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def plain_loop(ctrl: BarrierActorCritic, duration: float, dt: float = 1e-3):
    """Fixed-step explicit Euler in a Python loop: the same learner, written plainly."""
    c, C = -30.0, 30.0
    lam, g1, gam, beta = ctrl.input_bound, ctrl.gamma1, ctrl.discount, ctrl.beta
    alpha, alpha_u = ctrl.critic_rate, ctrl.actor_rate
    Qm = 800.0 * np.eye(2)
    ex = Exploration.from_spec(ctrl.exploration)
    noise = ex.compile(1, 0.0)
    basis_I, basis_J = np.triu_indices(4)
    # start from the same (LQR) weights and the same L as the adaptive run
    th_c = ctrl._S.initial_weights(None, X0, 0.0)[0]
    th_u = th_c.copy()
    L = ctrl.lipschitz_

    def b(q):
        return np.log1p(-q / c) - np.log1p(-q / C)

    def binv(y):
        E = np.exp(y)
        return c * C * (1 - E) / (C - c * E)

    def dbdq(q):
        return (C - c) / ((q - c) * (C - q))

    def fg(x):
        cc = math.cos(2 * x[0]) + 2
        return np.array([-x[0] + x[1], -0.5 * x[0] - 0.5 * x[1] * (1 - cc * cc)]), np.array([0.0, cc])

    def feats(X, G):  # -G_aug^T dphi^T / (2 gamma1)
        Ga = np.r_[G, 0.0, 0.0]
        return -(Ga[basis_I] * X[basis_J] + Ga[basis_J] * X[basis_I]) / (2 * g1)

    def R(v):
        a = v / lam
        return 2 * g1 * lam * lam * (a * math.tanh(a) - (abs(a) + math.log1p(math.exp(-2 * abs(a))) - math.log(2)))

    s = b(X0)
    z = np.array([0.0, 0.5])
    H = np.array([[0, 0.5], [-0.5, 0]])
    n_steps = int(round(duration / dt))
    Xh = None
    v = 0.0
    events = 0
    thr_c = (0.5 - beta ** 2) * 800.0
    for i in range(n_steps):
        t = i * dt
        x = binv(s)
        zs = b(z)
        X = np.r_[s - zs, zs]
        Ds = dbdq(x)
        fx, gx = fg(x)
        F, G = Ds * fx, Ds * gx
        if Xh is None or np.sum((Xh - X) ** 2) > max((thr_c * np.sum((s - zs) ** 2) + R(v)) / (L * L * lam * g1), ctrl.trigger_floor):
            Psi = feats(X, G)
            th_u = th_u - alpha_u * Psi * (Psi @ th_u - Psi @ th_c) / (1 + Psi @ Psi)
            v = float(feats(X, G) @ th_u)
            Xh = X
            events += 1
        u_hat = lam * math.tanh(v / lam)
        u = lam * math.tanh((v + noise(t)[0]) / lam)
        zd = H @ z
        zsd = dbdq(z) * zd
        Xd = np.r_[F + G * u_hat - zsd, zsd]
        om = X[basis_I] * Xd[basis_J] + X[basis_J] * Xd[basis_I] - gam * X[basis_I] * X[basis_J]
        ec = th_c @ om + (s - zs) @ Qm @ (s - zs) + R(v)
        th_c = th_c - dt * alpha * om * ec / (om @ om + 1) ** 2
        s = s + dt * (F + G * u)
        z = z + dt * zd
    x = binv(s)
    return n_steps, events, float(np.linalg.norm(x - z)), th_c


def fast_closed_loop(ctrl: BarrierActorCritic, t0: float):
    """The learned continuous closed loop ``xdot = f(x) + g(x) u(t, x)`` written directly in numpy
    for the paper example (box +-30, r = 0, circle reference in closed form): the right-hand
    side handed to python-control, so that the peer is not slowed down by ltlplan's generic
    ``policy()``."""
    c, C = -30.0, 30.0
    lam, g1 = ctrl.input_bound, ctrl.gamma1
    th = ctrl.actor_weights_
    bI, bJ = np.triu_indices(4)

    def b(q):
        return np.log1p(-q / c) - np.log1p(-q / C)

    def dbdq(q):
        return (C - c) / ((q - c) * (C - q))

    def rhs(t, x):
        tt = t0 + t
        z = np.array([0.5 * math.sin(0.5 * tt), 0.5 * math.cos(0.5 * tt)])
        s, zs = b(x), b(z)
        X = np.r_[s - zs, zs]
        cc = math.cos(2 * x[0]) + 2
        G = dbdq(x) * np.array([0.0, cc])
        Ga = np.r_[G, 0.0, 0.0]
        v = -float((Ga[bI] * X[bJ] + Ga[bJ] * X[bI]) @ th) / (2 * g1)
        u = lam * math.tanh(v / lam)
        return np.array([-x[0] + x[1], -0.5 * x[0] - 0.5 * x[1] * (1 - cc * cc) + cc * u])

    return rhs


def python_control_row(ctrl: BarrierActorCritic, prob: TrackingProblem, x0, t0: float, duration: float):
    try:
        import control as ct
    except ImportError:
        return None
    rhs = fast_closed_loop(ctrl, t0)
    # same closed loop as ltlplan's policy (checked at x0)
    u_ref = ctrl.policy(t0, x0)[0]
    f, g = prob.system.raw
    assert np.allclose(rhs(0.0, x0), f(x0) + g(x0)[:, 0] * u_ref, rtol=1e-9, atol=1e-12)

    sysc = ct.nlsys(lambda t, x, u, params: rhs(t, x), None, states=2, inputs=0, outputs=2,
                    name="paper closed loop")
    T = np.linspace(0.0, duration, int(duration / 0.01) + 1)
    resp = ct.input_output_response(sysc, T, 0, x0, solve_ivp_method="RK45",
                                    solve_ivp_kwargs=dict(rtol=ctrl.rtol, atol=ctrl.atol))
    xf = resp.states[:, -1]
    err = float(np.linalg.norm(xf - prob.reference.sample(t0 + duration)))
    return err, ct.__version__


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--events", action="store_true",
                    help="instead: events of the trigger vs the best periodic sampling at equal cost "
                         "per sub-problem, and events/steps per mission (bench/events.py)")
    args, rest = ap.parse_known_args(argv)
    if args.events:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import events

        return events.main(rest)
    D = args.duration
    prob = problem()
    ctrl = BarrierActorCritic(**PAPER)
    w_learn, res = best_of(lambda: ctrl.learn(prob, X0, D), args.repeat)
    rows = [("ltlplan learn (DOPRI5, located events)", res.n_steps, res.n_events, w_learn,
             res.tracking_error[-1], f"mean IET {res.mean_inter_event_time:.3f} s")]
    ctrl_x = BarrierActorCritic(**{**PAPER, "critic_law": "extrapolation"})
    w_x, res_x = best_of(lambda: ctrl_x.learn(prob, X0, D), args.repeat)
    rows.append(("ltlplan learn, default critic law (extrapolation)", res_x.n_steps, res_x.n_events, w_x,
                 res_x.tracking_error[-1], f"relative Bellman RMS {res_x.bellman_rms_relative[-1]:.3g}, "
                 f"LQR backup applied {res_x.backup_time:.3g} s"))
    w_plain, (n_plain, ev_plain, err_plain, th_plain) = best_of(lambda: plain_loop(ctrl, D), 1)
    rows.append(("plain loop (Euler 1e-3, Python)", n_plain, ev_plain, w_plain, err_plain,
                 f"critic rel. diff {np.linalg.norm(th_plain - res.critic_weights) / np.linalg.norm(res.critic_weights):.1e}"))
    x1, t1 = res.x_final, res.t_final
    w_run, run = best_of(lambda: ctrl.run(prob, x1, D, t0=t1, sampling="continuous"), args.repeat)
    rows.append(("ltlplan run (learned policy, continuous)", run.n_steps, run.n_steps, w_run,
                 run.tracking_error[-1], ""))
    w_ev, runev = best_of(lambda: ctrl.run(prob, x1, D, t0=t1), args.repeat)
    rows.append(("ltlplan run (learned policy, event-triggered)", runev.n_steps, runev.n_events, w_ev,
                 runev.tracking_error[-1], f"cost {runev.cost:.3f} vs continuous {run.cost:.3f}"))
    pc = None
    try:
        w_pc, pc = best_of(lambda: python_control_row(ctrl, prob, x1, t1, D), 1)
    except Exception as exc:  # report, do not crash the table
        print(f"python-control row failed: {type(exc).__name__}: {exc}")
    if pc is not None:
        rows.append((f"python-control {pc[1]} nlsys + input_output_response", "-", "-", w_pc, pc[0],
                     "same closed loop as 'ltlplan run (continuous)'"))
    else:
        print("python-control not installed: row skipped (see the module docstring)")

    print(f"\nPaper example, {D:g} s simulated; wall time best of {args.repeat} "
          f"(plain loop and python-control: 1 run)\n")
    hdr = f"{'implementation':50s} {'steps':>8s} {'events':>8s} {'wall s':>8s} {'x learn':>8s} {'|e(T)|':>7s}  notes"
    print(hdr)
    print("-" * len(hdr))
    for name, st, ev, w, err, note in rows:
        ratio = w / w_learn
        print(f"{name:50s} {st!s:>8s} {ev!s:>8s} {w:8.3f} {ratio:8.2f} {err:7.3f}  {note}")
    print(f"\nspeed-up of 'ltlplan learn' over the plain loop: {w_plain / w_learn:.1f}x")
    if pc is not None:
        print(f"speed-up of 'ltlplan run' over python-control: {w_pc / w_run:.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
