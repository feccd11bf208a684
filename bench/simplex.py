"""Learning from random or zero weights on ``missions/paper_example.yaml``: with and without the
Simplex backup (``backup: lqr`` vs ``none``), seeds 0-9.

Per seed and configuration: the outcome of the mission, the seconds the LQR backup was applied
(summed over the learning stages and the hold), whether the learned actor was ever certified,
and the wall time.  A second table learns the paper plant's regulation to 0 (box +-30,
Q = 800, no exploration) for 30 s from ``init: random`` and compares the learned critic with
the LQR warm start's weights (the learned weights are the critic's own; the LQR weights are
only the yardstick).

``--vl2010``: instead, the Vamvoudakis-Lewis problem from zero and random weights, with the
time per 100 s of simulated learning.

Usage: ``python bench/simplex.py [--seeds 10] [--init random] [--vl2010]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import ltlplan  # noqa: E402
from ltlplan.control import TrackingProblem  # noqa: E402
from ltlplan.control.actor_critic import BarrierActorCritic  # noqa: E402
from ltlplan.systems import Polytope, Reference, get_model  # noqa: E402

MISSION = Path(__file__).resolve().parents[1] / "missions" / "paper_example.yaml"


def mission_row(seed: int, init: str, backup: str) -> list[str]:
    w = time.perf_counter()
    res = ltlplan.run(str(MISSION), seed=seed, plots=False,
                      overrides={"controller.params.init": init, "controller.params.backup": backup})
    wall = time.perf_counter() - w
    segs = res.segments
    bt = sum(float(getattr(s.result, "backup_time", 0.0)) for s in segs if getattr(s, "result", None) is not None)
    cert = any(any(m == "learned" for _, m, _ in getattr(s.result, "simplex_switches", ()))
               for s in segs if getattr(s, "result", None) is not None)
    ok = "satisfied" if res.satisfied else "NOT: " + res.verdict.split(":")[1].strip()[:40]
    return [str(seed), backup, ok, f"{bt:.2f}", "yes" if cert else "no", f"{wall:.1f}"]


def vl2010_table() -> None:
    """Vamvoudakis-Lewis (docs/theory/known-answers.md) from zero and 5 random starts, 100 s each,
    no exploration: time per 100 s simulated (CPU and wall) and the value/policy error on [-1,
    1]^2."""
    prob = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]))
    G = np.linspace(-1, 1, 21)
    grid = np.array([[a, b] for a in G for b in G])
    V_star = 0.5 * grid[:, 0] ** 2 + grid[:, 1] ** 2
    u_star = -(np.cos(2 * grid[:, 0]) + 2) * grid[:, 1]
    print()
    print("VL2010 (Q = 1, unbounded input, no discount), 100 s of learning, no exploration")
    print("| init | seed | backup | CPU [s] | wall [s] | steps | value error | policy error | backup applied [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for init, seed in [("zero", 0)] + [("random", s) for s in range(5)]:
        for backup in ("auto", "none"):
            c = BarrierActorCritic(Q=1.0, input_bound=None, discount=0.0, basis="quadratic-error", init=init,
                                   seed=seed, exploration=None, critic_law="extrapolation", backup=backup)
            w, cpu = time.perf_counter(), time.process_time()
            r = c.learn(prob, np.array([0.5, -0.5]), 100.0)
            cpu, w = time.process_time() - cpu, time.perf_counter() - w
            eV = float(np.abs(c.value(0.0, grid) - V_star).max() / np.abs(V_star).max())
            eu = float(np.abs(c.policy(0.0, grid)[:, 0] - u_star).max() / np.abs(u_star).max())
            print(f"| {init} | {seed} | {backup} | {cpu:.2f} | {w:.2f} | {r.n_steps} | {eV:.1e} | {eu:.1e} | "
                  f"{r.backup_time:.2f} |", flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--init", default="random", choices=["random", "zero"])
    ap.add_argument("--vl2010", action="store_true", help="only the VL2010 timing table")
    a = ap.parse_args(argv)
    if a.vl2010:
        vl2010_table()
        return 0
    print(f"missions/paper_example.yaml, init: {a.init}, critic_law: extrapolation (default)")
    print("| seed | backup | outcome | backup applied [s] | learned actor certified | wall [s] |")
    print("|---|---|---|---|---|---|")
    for seed in range(a.seeds):
        for backup in ("lqr", "none"):
            print("| " + " | ".join(mission_row(seed, a.init, backup)) + " |", flush=True)

    prob = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]),
                           Polytope.box([-30, -30], [30, 30]))
    x0 = np.array([1.0, -1.0])
    lqr = BarrierActorCritic(Q=800, init="lqr", exploration=None)
    S = lqr._setup(prob)
    S.check_feedforward(0.0, 1.0)
    th_lqr, _ = S.initial_weights(None, x0, 0.0)
    print()
    print(f"paper plant regulated to 0 in the +-30 box, Q = 800, learn 30 s from init: {a.init}, "
          f"no exploration; LQR warm-start weights {np.round(th_lqr, 1).tolist()} ({', '.join(S.basis.labels)})")
    print("| seed | backup | stop | backup applied [s] | certified at [s] | start weights | learned weights "
          "| rel. diff to LQR | final error | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for seed in range(min(a.seeds, 5)):
        for backup in ("lqr", "none"):
            c = BarrierActorCritic(Q=800, init=a.init, seed=seed, exploration=None, backup=backup)
            w = time.perf_counter()
            r = c.learn(prob, x0, 30.0)
            wall = time.perf_counter() - w
            on = [t for t, m, _ in r.simplex_switches if m == "learned"]
            rel = float(np.linalg.norm(r.critic_weights - th_lqr) / np.linalg.norm(th_lqr))
            err = float(r.tracking_error[-1])
            print(f"| {seed} | {backup} | {r.stop_reason} at {r.t_final:.2f} s | {r.backup_time:.2f} | "
                  f"{on[0] if on else float('nan'):.2f} | {np.round(r.critic_history[0], 2).tolist()} | "
                  f"{np.round(r.critic_weights, 1).tolist()} | {rel:.3f} | {err:.3g} | {wall:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
