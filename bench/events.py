"""Events of the trigger vs the best periodic sampling at equal cost, per sub-problem, and the
event share of the solver steps in every mission of missions/.

Run: ``python bench/events.py`` (a few minutes; ``python bench/controller.py --events`` runs it
too).  For each sub-problem and each hold (``--holds``: ``reference``, the default, holds the
sampled error and follows the reference between samples; ``state`` is the paper's zero-order
hold of the whole sample) the controller learns for ``--learn`` seconds from ``x0`` (event
sampling, the defaults), then the learned policy is deployed from ``x0`` for ``--run`` seconds:

* event-triggered, for each trigger rule (``--rules``; ``auto``, the default, deploys with the
  model rule; ``lipschitz`` is the static rule): cost ``J_e``, events ``N_e``, minimum
  inter-event time, solver steps;
* periodic, with the same hold between its samples: the largest period whose cost is within
  1 % of ``J_e`` (geometric grid, then bisection), i.e. the periodic sampler with the fewest
  samples ``N_p`` at the same cost;
* continuous (a sample every solver step): the cost floor.

Costs are the undiscounted ``int (e_s^T Q e_s + R(u)) dt`` of the deployed run.

``--chatter``: the paper's ``Q = 800`` in a hexagon of half-width 2.5 (a nearly bang-bang
policy, docs/theory/holds.md "Events that chatter"), deployed from three starts with the sliding
hold off and on, against the continuous policy and the best periodic sampler within 1 % of the
sliding hold's cost; printed first.

``--hold-model-error 0,0.01,0.1,0.3,1`` (seconds): the model-based hold (``PredictedHold``) of
the paper example (its circle) and of regulation (its second point) with a wrong model in the
prediction only (its f, then its g, scaled by ``1 + err``; the plant stays exact; a patch of
``solve_ivp`` as in the tests, the library is unchanged): hold events / solver steps, the
shortest inter-event time, the smallest margin to the hold's set at the recorded steps (plain
x) and whether the set was kept.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ltlplan.control import TrackingProblem  # noqa: E402
from ltlplan.control.actor_critic import BarrierActorCritic  # noqa: E402
from ltlplan.systems import ControlAffine, Polytope, Reference, get_model  # noqa: E402


def van_der_pol(mu: float = 1.0) -> ControlAffine:
    return ControlAffine(
        lambda x: np.stack([x[..., 1], mu * (1 - x[..., 0] ** 2) * x[..., 1] - x[..., 0]], axis=-1),
        lambda x: np.broadcast_to(np.array([[0.0], [1.0]]), x.shape[:-1] + (2, 1)).copy(),
        ["x1", "x2"], ["u"])


def sub_problems():
    """name -> (problem, x0, controller parameters)."""
    circle = [[0.0, 0.5], [-0.5, 0.0]]
    return {
        "paper example (circle, box 30)": (
            TrackingProblem(get_model("paper"), Reference.linear(circle, [0.0, 0.5]),
                            Polytope.box([-30, -30], [30, 30])),
            np.array([1.0, -1.0]), dict(Q=800.0)),
        "Van der Pol, circle r=1 (box 3)": (
            TrackingProblem(van_der_pol(), Reference.linear(circle, [0.0, 1.0]),
                            Polytope.box([-3, -3], [3, 3])),
            np.array([0.5, 0.0]), dict(Q=50.0, input_bound=5.0)),
        # a reference at rest: "reach (5, 5) within 0.2", as a mission's goal stage states it (its
        # eps); the trigger's dead zone (practical_fraction of it) ends the exponential tail of
        # events, where the cost hardly changes; the periodic sampler samples on regardless
        "double integrator 2-D, |v| <= 2, to (5, 5) within 0.2": (
            TrackingProblem(get_model("double_integrator_2d"), Reference.constant([5.0, 5.0, 0.0, 0.0]),
                            Polytope.box([-10, -10, -2, -2], [10, 10, 2, 2]), tolerance=0.2),
            np.array([0.0, 0.0, 0.0, 0.0]), dict(Q=10.0, input_bound=2.0)),
    }


def best_period(ctrl, prob, x0, duration, target):
    """Largest period whose deployed cost is <= target; returns (period, result).

    A geometric grid from the largest period down (the first period that reaches the target
    is the grid's largest; long periods are cheap to simulate), then bisection between it and
    the next larger grid point."""
    def cost(P):
        ctrl.period = P
        r = ctrl.run(prob, x0, duration, sampling="periodic")
        c = r.cost if r.stop_reason == "duration" and math.isfinite(r.cost) else math.inf
        return c, r

    grid = np.geomspace(0.002, 2.0, 31)[::-1]
    ok = None
    bad = None
    for P in grid:
        c, r = cost(P)
        if c <= target:
            ok = (P, r)
            break
        bad = P
    if ok is None:
        return math.nan, None
    lo, hi = ok[0], bad if bad is not None else ok[0]
    best = ok
    for _ in range(12):
        if hi <= lo * 1.001:
            break
        mid = math.sqrt(lo * hi)
        c, r = cost(mid)
        if c <= target:
            lo, best = mid, (mid, r)
        else:
            hi = mid
    return best


def sub_problem_rows(learn: float, run: float, rules, holds=("reference", "state"), sigmas=(None,)):
    """Learn once per sub-problem and hold (with the default settings: ``auto`` learns with the
    model rule from the LQR warm start), then deploy the learned policy with each trigger rule
    (and each ``model_decrease`` in ``sigmas``; None: the default); the periodic peer holds the
    same way."""
    rows = []
    for name, (prob, x0, kw) in sub_problems().items():
        for hold in holds:
            ctrl = BarrierActorCritic(hold=hold, **kw)
            lr = ctrl.learn(prob, x0, learn)
            co = ctrl.run(prob, x0, run, sampling="continuous")
            sigma0 = ctrl.model_decrease
            for rule, sigma in [(r, sg) for r in rules for sg in sigmas]:
                t = time.perf_counter()
                ctrl.trigger = rule
                ctrl.model_decrease = sigma0 if sigma is None else sigma
                ev = ctrl.run(prob, x0, run)
                P, per = best_period(ctrl, prob, x0, run, 1.01 * ev.cost)
                ctrl.period = BarrierActorCritic().period
                rows.append(dict(name=name, hold=hold, rule=rule, sigma=ctrl.model_decrease,
                                 learn_events=lr.n_events,
                                 learn_steps=lr.n_steps, events=ev.n_events, steps=ev.n_steps,
                                 min_iet=ev.min_inter_event_time, cost_e=ev.cost, period=P,
                                 samples=per.n_events if per else None,
                                 cost_p=per.cost if per else math.nan, cost_c=co.cost,
                                 dwell=ctrl.min_dwell, secs=time.perf_counter() - t))
    return rows


def _hold_phase(res, mission):
    """(events, steps), events/s and the worst goal distance / eps of the hold phase (for a
    region goal: the smallest margin to the goal region, negative outside)."""
    from ltlplan.results.stats import goal_distance, goal_predicate

    for seg in res.segments:
        ne, ns = seg.stats.get("events"), getattr(seg.result, "n_steps", None)
        if seg.phase != "hold" or ne is None or not ns:
            continue
        p = goal_predicate(seg.stage, mission)
        if p is not None:
            worst = f"{float(np.max(goal_distance(seg, mission)) / p.epsilon):.2f} eps"
        else:
            pred = mission.predicates.get(seg.stage.goal) if isinstance(seg.stage.goal, str) else None
            region = mission.regions.get(getattr(pred, "region", None)) if pred is not None else None
            worst = "-" if region is None else f"margin {float(np.min(region.margin(seg.x))):.3f}"
        return (ne, ns), ne / max(seg.t_final - seg.t0, 1e-12), worst
    return None, float("nan"), "-"


def mission_rows(rules, practical_fraction=None, holds=("reference",), hold_peer=False):
    """Per mission, hold and rule: the largest stage share events/steps and the hold phase's
    (``hold_peer``: also the hold phase of the same run with ``hold_predict: false``, the
    trigger and the dead zone instead of the model-based hold)."""
    import dataclasses

    import ltlplan

    rows = []
    for path in sorted((ROOT / "missions").glob("*.yaml")):
        base = ltlplan.load_mission(path)
        for hold in holds:
            for rule in rules:
                params = dict(base.controller.params)
                params["trigger"] = rule
                params["hold"] = hold
                if practical_fraction is not None:
                    params["practical_fraction"] = practical_fraction
                m = dataclasses.replace(base, controller=dataclasses.replace(base.controller, params=params))
                res = ltlplan.run(m, plots=False)
                stages = []
                for seg in res.segments:
                    ne, ns = seg.stats.get("events"), getattr(seg.result, "n_steps", None)
                    if ne is not None and ns and seg.phase != "hold":
                        stages.append((ne, ns))
                hold_ph, hold_rate, hold_worst = _hold_phase(res, m)
                peer = None
                if hold_peer:
                    params["hold_predict"] = False
                    m2 = dataclasses.replace(base, controller=dataclasses.replace(base.controller, params=params))
                    r2 = ltlplan.run(m2, plots=False)
                    peer = _hold_phase(r2, m2)[::2] + (r2.satisfied,)
                worst = max(stages, key=lambda p: p[0] / p[1]) if stages else None
                tot = (sum(p[0] for p in stages), sum(p[1] for p in stages)) if stages else None
                rows.append(dict(mission=path.stem, hold_kind=hold, rule=rule, n_stages=len(stages),
                                 worst=worst, total=tot, hold=hold_ph, hold_rate=hold_rate,
                                 hold_worst=hold_worst, peer=peer, satisfied=res.satisfied))
    return rows


def _wrong_prediction(kind: str, err: float):
    """A ``scipy.integrate.solve_ivp`` whose model-based-hold predictions use a wrong model.

    Only the hold's prediction is changed (the controller's closed-loop right-hand side
    ``prhs``, recognised by name; the plant, the zone's certificate and everything else keep the
    exact model), as in tests/control/test_control_trigger.py: ``"drift"`` adds ``err * f(x)``
    to the prediction's dynamics (its f scaled by ``1 + err``), ``"gain"`` scales its g by
    ``1 + err``.  Both are linear in f resp. g in every coordinate system of the controller,
    so they are applied to its ``F, G`` (from the closure's ``plant_terms``)."""
    import scipy.integrate

    real = scipy.integrate.solve_ivp

    def solve_ivp(fun, span, y0, *args, **kw):
        if err == 0.0 or getattr(fun, "__name__", "") != "prhs":
            return real(fun, span, y0, *args, **kw)
        solve_ivp.patched += 1  # type: ignore[attr-defined]
        free = dict(zip(fun.__code__.co_freevars, (c.cell_contents for c in fun.__closure__)))
        k, plant_terms = free["k"], free["plant_terms"]

        def wrong(t, w):
            d = fun(t, w)
            F = plant_terms(w[:k], w[k:])[0]
            extra = F if kind == "drift" else d[:k] - F          # err f, or err g u
            return np.concatenate((d[:k] + err * extra, d[k:]))
        return real(wrong, span, y0, *args, **kw)
    solve_ivp.patched = 0  # type: ignore[attr-defined]
    return solve_ivp


def hold_situations():
    """name -> (problem with the hold's tolerance, controller parameters, learn from, approach
    from, approach time, hold tolerance): the paper example's hold on its circle (as the test
    does) and regulation's hold at its second point (missions/regulation.yaml: eps 0.2, box 5,
    Q 100; learned from the first point)."""
    circle = [[0.0, 0.5], [-0.5, 0.0]]
    box30, box5 = Polytope.box([-30, -30], [30, 30]), Polytope.box([-5, -5], [5, 5])
    return {
        "paper example (circle, eps 0.6)": (
            TrackingProblem(get_model("paper"), Reference.linear(circle, [0.0, 0.5]), box30, tolerance=0.6),
            dict(Q=800.0), np.array([1.0, -1.0]), 3.0, 0.6),
        "regulation (to (-1, -1), eps 0.2)": (
            TrackingProblem(get_model("paper"), Reference.constant([-1.0, -1.0]), box5, tolerance=0.2),
            dict(Q=100.0), np.array([1.0, 1.0]), 10.0, 0.2),
    }


def hold_model_error_rows(errors, learn: float = 10.0, hold: float = 5.0, kinds=("drift", "gain"),
                          situations=None):
    """The model-based hold (PredictedHold) with a wrong prediction model: per situation, kind
    and error, hold events / solver steps, the minimum inter-event time, the minimum margin to
    the hold's set over the recorded trajectory (plain x) and whether the set was kept."""
    import scipy.integrate

    from ltlplan.control import PredictedHold

    rows = []
    real = scipy.integrate.solve_ivp
    for name, (prob, kw, x0, approach, tol) in hold_situations().items():
        if situations is not None and name not in situations:
            continue
        ctrl = BarrierActorCritic(**kw)
        ctrl.learn(prob, x0, learn)
        run0 = ctrl.run(prob, x0, approach)
        spec = PredictedHold(tolerance=tol)
        for kind in kinds:
            for err in errors:
                if err == 0.0 and kind != kinds[0]:
                    continue
                wrong = _wrong_prediction(kind, err)
                scipy.integrate.solve_ivp = wrong
                try:
                    res = ctrl.run(prob, run0.x_final, hold, t0=run0.t_final, predict=spec)
                finally:
                    scipy.integrate.solve_ivp = real
                if err != 0.0 and not wrong.patched:  # type: ignore[attr-defined]
                    raise RuntimeError("bench/events.py: the hold's prediction (the controller's "
                                       "'prhs') was not found, so no model error was applied")
                m = np.minimum(tol - np.linalg.norm(res.x - res.z, axis=1),
                               np.asarray(prob.safe_set.margin(res.x), dtype=float).reshape(-1))
                rows.append(dict(name=name, kind="-" if err == 0.0 else kind, err=err,
                                 events=res.n_events, steps=res.n_steps,
                                 min_iet=res.min_inter_event_time, margin=float(m.min()), tol=tol,
                                 rules=sorted(set(res.event_rule)), kept=bool(m.min() > 0),
                                 stop=res.stop_reason))
    return rows


def chatter_rows(starts=((0.3, 0.2), (1.0, -1.0), (-0.5, 1.0)), Q=800.0, duration=3.0):
    """The paper plant towards (-1.0985, -1.0985) in a hexagon of half-width 2.5 with the paper's
    Q (docs/theory/holds.md "Events that chatter"): deployed from the LQR warm start, sliding hold
    off and on, against the continuous policy and the best periodic sampler at the sliding hold's
    cost."""
    hexagon = Polytope(np.array([[1.0, 0.0], [0.5, 0.866], [-0.5, 0.866]]), -2.5 * np.ones(3), 2.5 * np.ones(3))
    prob = TrackingProblem(get_model("paper"), Reference.constant([-1.0985, -1.0985]), hexagon, tolerance=0.6)
    rows = []
    for x0 in starts:
        x0 = np.asarray(x0, dtype=float)
        row = dict(x0=tuple(float(v) for v in x0))
        for slide in (False, True):
            ctrl = BarrierActorCritic(Q=Q, sliding_hold=slide)
            r = ctrl.run(prob, x0, duration, warm_start=True)
            row[slide] = (r.n_events, r.n_steps, r.cost, r.min_inter_event_time)
        co = ctrl.run(prob, x0, duration, sampling="continuous")
        row["continuous"] = (co.n_steps, co.cost)
        P, per = best_period(ctrl, prob, x0, duration, 1.01 * row[True][2])
        row["periodic"] = (per.n_events if per else None, P, per.cost if per else math.nan)
        rows.append(row)
    return rows


def _frac(p):
    return "-" if p is None else f"{p[0]}/{p[1]} = {p[0] / p[1]:.2f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--learn", type=float, default=30.0, help="learning time per sub-problem [s]")
    ap.add_argument("--run", type=float, default=30.0, help="deployed run from x0 [s]")
    ap.add_argument("--rules", default="auto,lipschitz",
                    help="comma-separated trigger rules to compare (auto, lipschitz, model)")
    ap.add_argument("--holds", default=None,
                    help="comma-separated holds to compare (reference, state); default: both for "
                         "the sub-problems, reference for the missions")
    ap.add_argument("--practical-fraction", type=float, default=None,
                    help="missions: override practical_fraction (0: no dead zone, the old behaviour)")
    ap.add_argument("--hold-peer", action="store_true",
                    help="missions: also run each with hold_predict: false (the hold's peer)")
    ap.add_argument("--model-decrease", default=None,
                    help="sub-problems: comma-separated model_decrease values to deploy with (the "
                         "policy learned with the default); default: the default")
    ap.add_argument("--hold-model-error", default=None,
                    help="comma-separated relative model errors (e.g. 0,0.01,0.03,0.1): the "
                         "model-based hold with its prediction's f, then g, scaled by 1 + err "
                         "(the paper example's and regulation's hold); printed first")
    ap.add_argument("--chatter", action="store_true",
                    help="first: the paper's Q = 800 in a small hexagon (a nearly bang-bang policy), "
                         "sliding hold off / on, continuous, best periodic (docs/theory/holds.md 'Events that chatter')")
    ap.add_argument("--no-missions", action="store_true")
    ap.add_argument("--no-sub-problems", action="store_true")
    a = ap.parse_args(argv)
    rules = [r.strip() for r in a.rules.split(",") if r.strip()]
    holds = [h.strip() for h in a.holds.split(",") if h.strip()] if a.holds else None
    if a.hold_model_error:
        errors = [float(v) for v in a.hold_model_error.split(",") if v.strip()]
        print("the model-based hold with a wrong model: its prediction's f (drift) or g (gain) "
              "scaled by 1 + err; the plant is exact (10 s learned, 5 s hold)\n")
        print("| hold | error | hold events/steps | min iet [s] | min margin (x) / eps | set kept | rules |")
        print("|---|---|---|---|---|---|---|")
        for r in hold_model_error_rows(errors):
            err = "0 (exact)" if r["err"] == 0.0 else f"{r['kind']} {r['err']:g}"
            iet = f"{r['min_iet']:.3g}" if math.isfinite(r["min_iet"]) else "-"
            print(f"| {r['name']} | {err} | {_frac((r['events'], r['steps']))} | {iet} | "
                  f"{r['margin']:.3f} / {r['tol']:g} | {r['kept']} | {','.join(r['rules'])} |", flush=True)
        print()
    if a.chatter:
        print("the paper plant towards (-1.1, -1.1) in a hexagon of half-width 2.5, Q = 800, 3 s "
              "deployed from the LQR warm start\n")
        print("| x0 | sliding hold off: events/steps, cost, min iet | on: events/steps, cost, min iet "
              "| continuous: steps, cost | best periodic within 1 % of 'on': samples (period), cost |")
        print("|---|---|---|---|---|")
        for r in chatter_rows():
            cells = [f"{_frac(v[:2])}, {v[2]:.5g}, {v[3]:.3g} s" for v in (r[False], r[True])]
            c, p = r["continuous"], r["periodic"]
            print(f"| {r['x0']} | {cells[0]} | {cells[1]} | {c[0]}, {c[1]:.5g} | "
                  f"{p[0]} ({p[1]:.3g} s), {p[2]:.5g} |", flush=True)
        print()
    if not a.no_sub_problems:
        print(f"events vs periodic sampling at equal cost (deployed {a.run:g} s from x0 after "
              f"{a.learn:g} s of learning)\n")
        print("| sub-problem | hold | rule (sigma) | trigger events | periodic samples (period) | ratio | min iet [s] (dwell) "
              "| cost trigger | cost periodic | cost continuous | events/steps |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        sigmas = [float(v) for v in a.model_decrease.split(",")] if a.model_decrease else [None]
        for r in sub_problem_rows(a.learn, a.run, rules, holds or ("reference", "state"), sigmas):
            ratio = r["events"] / r["samples"] if r["samples"] else math.nan
            rule = r["rule"] if r["rule"] == "lipschitz" else f"{r['rule']} ({r['sigma']:g})"
            print(f"| {r['name']} | {r['hold']} | {rule} | {r['events']} | {r['samples']} ({r['period']:.4g} s) | "
                  f"{ratio:.2f} | {r['min_iet']:.3g} ({r['dwell']:g}) | {r['cost_e']:.5g} | "
                  f"{r['cost_p']:.5g} | {r['cost_c']:.5g} | {r['events'] / r['steps']:.2f} |", flush=True)
    if a.no_missions:
        return 0
    print("\nevents / solver steps in every mission of missions/ (default settings but the rule)\n")
    peer_h = " hold, hold_predict false | its worst |" if a.hold_peer else ""
    print(f"| mission | hold | rule | stages | worst stage | all stages | hold phase | hold events/s "
          f"| hold's worst goal distance |{peer_h} satisfied |")
    print("|---|---|---|---|---|---|---|---|---|" + ("---|---|" if a.hold_peer else ""))
    for r in mission_rows(rules, a.practical_fraction, holds or ("reference",), a.hold_peer):
        peer = ""
        if r["peer"] is not None:
            peer = f" {_frac(r['peer'][0])} | {r['peer'][1]} |" + ("" if r["peer"][2] else " (not satisfied)")
        print(f"| {r['mission']} | {r['hold_kind']} | {r['rule']} | {r['n_stages']} | {_frac(r['worst'])} | "
              f"{_frac(r['total'])} | {_frac(r['hold'])} | {r['hold_rate']:.2f} | {r['hold_worst']} |{peer} "
              f"{r['satisfied']} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
