"""End-to-end runs on workspaces that are not made of boxes: corridor stages against the chain
of cells (the previous stage construction), in the same run.

Usage::

    python bench/workspaces.py                       # every map, controller seed 0
    python bench/workspaces.py --maps tri corridor --seeds 0 1 2
    python bench/workspaces.py --modes corridors     # only the default

Maps (double integrator, clearance 0.25, velocities within 4 m/s, default controller and
simulation settings, ``warm_start`` default):

* ``tri``: a triangle and a bar turned by 50 degrees, "visit the L-shaped room, then the
  diamond";
* ``bars``: two long bars turned by +-29 degrees, two turned goal squares in order;
* ``corridor``: a slanted corridor 1.2 m wide (0.7 m after the clearance) to the goal;
* ``zig``: four long bars turned by +-20 degrees (a zig-zag with narrow passages);
* ``rand<k>``: six random convex polygons (seed ``k``), two goals in order; ``rand4..11``:
  eight polygons, three goals in order.

Columns: ``mode`` (``corridors``: the default, rectangles along a clearance-keeping path;
``cells``: the chain of convex cells and portals), ``ok`` (satisfied), ``stages``, ``sim s``
(simulated time until the end), ``wall s``, ``min dist`` (shapely: smallest distance of any
trace sample to any obstacle as written; at least the clearance when the barrier held), and
the verdict's reason when not satisfied.  Nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _pts(v) -> str:
    return json.dumps([[round(float(x), 4), round(float(y), 4)] for x, y in v])


def mission_text(obstacles: dict, regions: dict, cosafe: str, x0, seed: int,
                 bounds=(-10, 10, -10, 10), clearance: float = 0.25) -> str:
    L = ["system: {model: double_integrator_2d}",
         "initial_state: {px: %g, py: %g, vx: 0, vy: 0}" % tuple(x0),
         "workspace:", "  states: [px, py]", "  bounds: {px: [%g, %g], py: [%g, %g]}" % tuple(bounds),
         f"  clearance: {clearance}", "  obstacles:"]
    L += [f"    {k}: {{polygon: {_pts(v)}}}" for k, v in obstacles.items()]
    L += ["regions:", "  floor: {type: box, bounds: {px: [%g, %g], py: [%g, %g], vx: [-4, 4], "
          "vy: [-4, 4]}}" % tuple(bounds)]
    L += [f"  {k}: {{type: polygon, vertices: {_pts(v)}}}" for k, v in regions.items()]
    L += ["predicates:", "  on_floor: {inside: floor}"] + [f"  {k}: {{inside: {k}}}" for k in regions]
    L += ["specification:", f"  cosafe: {json.dumps(cosafe)}", '  safe: "G on_floor"',
          f"simulation: {{stage_time: 40, total_time: 400, hold_time: 1, seed: {seed}}}"]
    return "\n".join(L) + "\n"


def rect(cx, cy, w, h, ang):
    c, s = np.cos(ang), np.sin(ang)
    return [(cx + c * x - s * y, cy + s * x + c * y)
            for x, y in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2))]


def random_polys(seed: int, k: int, keep_free, bounds=(-10, 10, -10, 10)) -> dict:
    from shapely.geometry import MultiPoint, Point

    rng = np.random.default_rng(seed)
    out: dict = {}
    polys: list = []
    for _ in range(1000):
        if len(out) >= k:
            break
        c = rng.uniform([bounds[0] + 2, bounds[2] + 2], [bounds[1] - 2, bounds[3] - 2])
        r = rng.uniform(0.8, 2.2)
        ang = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 7)))
        P = MultiPoint([(c[0] + r * np.cos(a) * rng.uniform(0.6, 1),
                         c[1] + r * np.sin(a) * rng.uniform(0.6, 1)) for a in ang]).convex_hull
        if P.geom_type != "Polygon" or P.area < 0.5:
            continue
        if any(P.buffer(1.2).intersects(Q) for Q in polys) or any(
                P.buffer(1.0).intersects(Point(p).buffer(r0)) for p, r0 in keep_free):
            continue
        polys.append(P)
        out[f"o{len(out)}"] = list(P.exterior.coords)[:-1]
    return out


def maps() -> dict:
    M = {
        "tri": ({"tri": [(-3, -8), (2, -2), (-4, 3)], "bar": [(1, 2), (2, 1.5), (6, 7), (5, 7.5)]},
                {"goal": [(6, -3), (8, -1), (6, 1), (4, -1)],
                 "ell": [(-8, 5), (-4, 5), (-4, 6), (-7, 6), (-7, 9), (-8, 9)]},
                "F (ell & F goal)", (-7, -6)),
        "bars": ({"b1": rect(-3, 0, 1.0, 12, 0.5), "b2": rect(3, 0, 1.0, 12, -0.5)},
                 {"a": rect(7, -6, 2, 2, 0.8), "b": rect(0, 7, 2, 1.5, 0.3)}, "F (a & F b)", (-7, -5)),
        "corridor": ({"w1": [(-10, 1.0), (2, -3.0), (2, -10), (-10, -10)],
                      "w2": [(-10, 2.2), (3.2, -2.2), (10, -2.2), (10, 10), (-10, 10)]},
                     {"g": [(7, -6), (9, -6), (9, -4), (7, -4)]}, "F g", (-8, 1.0)),
        "zig": ({f"w{i}": rect(-6 + 4 * i, (-2.5 if i % 2 else 2.5), 0.6, 14, 0.35 * (-1) ** i)
                 for i in range(4)}, {"g": rect(8.5, 0, 1.5, 1.5, 0.5)}, "F g", (-9, 0)),
    }
    for seed in (1, 2, 3):
        free = [((-8, -8), 1.5), ((7, 7), 1.8), ((7, -7), 1.8)]
        M[f"rand{seed}"] = (random_polys(seed, 6, free),
                            {"g1": rect(7, 7, 1.6, 1.6, 0.4), "g2": rect(7, -7, 1.6, 1.6, -0.3)},
                            "F (g1 & F g2)", (-8, -8))
    for seed in range(4, 12):
        rng = np.random.default_rng(100 + seed)
        free = [((-8, -8), 1.5), ((7, 7), 1.8), ((7, -7), 1.8), ((-7, 7), 1.8)]
        M[f"rand{seed}"] = (random_polys(seed, 8, free),
                            {"g1": rect(7, 7, 1.6, 1.6, rng.uniform(0, 1)),
                             "g2": rect(7, -7, 1.6, 1.6, rng.uniform(0, 1)),
                             "g3": rect(-7, 7, 1.6, 1.6, rng.uniform(0, 1))},
                            "F (g1 & F (g2 & F g3))", (-8, -8))
    return M


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--maps", nargs="+", default=None)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--modes", nargs="+", default=["corridors", "cells"],
                    choices=["corridors", "cells"])
    args = ap.parse_args(argv)

    import shapely
    from shapely.geometry import Polygon
    from shapely.ops import unary_union

    import ltlplan
    import ltlplan.planning.geometric as geometric
    from ltlplan.mission.loader import load_mission_text

    all_maps = maps()
    names = args.maps or list(all_maps)
    head = (f"{'map':<9} {'seed':>4} {'mode':<9} {'ok':<3} {'stages':>6} {'sim s':>6} "
            f"{'wall s':>6} {'min dist':>8}  reason")
    print(head)
    print("-" * len(head))
    counts: dict = {}
    for name in names:
        obstacles, regions, cosafe, x0 = all_maps[name]
        written = unary_union([Polygon(v) for v in obstacles.values()])
        for seed in args.seeds:
            for mode in args.modes:
                geometric._CORRIDORS = mode == "corridors"
                m = load_mission_text(mission_text(obstacles, regions, cosafe, x0, seed), name=name)
                t = time.perf_counter()
                res = ltlplan.run(m)
                wall = time.perf_counter() - t
                segs = [s for s in res.segments if len(s.x)]
                xy = np.vstack([s.x[:, list(m.workspace.states)] for s in segs])
                dmin = float(np.min(shapely.distance(shapely.points(xy), written)))
                sim = float(segs[-1].t[-1]) if segs else 0.0
                n_st = len(res.plan.stages) if res.plan is not None else 0
                reason = "" if res.satisfied else res.verdict.split(":")[1].strip()[:60]
                ok, n = counts.get(mode, (0, 0))
                counts[mode] = (ok + bool(res.satisfied), n + 1)
                print(f"{name:<9} {seed:>4} {mode:<9} {'yes' if res.satisfied else 'NO':<3} "
                      f"{n_st:>6} {sim:>6.1f} {wall:>6.1f} {dmin:>8.3f}  {reason}", flush=True)
    geometric._CORRIDORS = True
    print()
    for mode, (ok, n) in counts.items():
        print(f"{mode}: {ok} of {n} runs satisfied")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
