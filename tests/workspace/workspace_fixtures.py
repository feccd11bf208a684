"""Mission texts with a workspace for the tests (a uniquely named module)."""

from __future__ import annotations

import json


def _box(b) -> str:
    return "{box: {px: [%g, %g], py: [%g, %g]}}" % tuple(b)


def mission_text(*, obstacles: dict, regions: dict, cosafe: str, x0=(-6.0, 0.0),
                 bounds=(-10, 10, -10, 10), clearance: float = 0.3, velocity: float = 5.0,
                 extra: str = "", section: bool = True, safe: str = "G on_floor") -> str:
    """A double integrator on a map: box obstacles (name -> (x0, x1, y0, y1)), box regions."""
    lines = ["system: {model: double_integrator_2d}",
             "initial_state: {px: %g, py: %g, vx: 0, vy: 0}" % tuple(x0)]
    if section:
        lines += ["workspace:", "  states: [px, py]",
                  "  bounds: {px: [%g, %g], py: [%g, %g]}" % tuple(bounds),
                  f"  clearance: {clearance}", "  obstacles:" + ("" if obstacles else " {}")]
        lines += [f"    {k}: {_box(b)}" for k, b in obstacles.items()]
    lines += ["regions:",
              "  floor: {type: box, bounds: {px: [%g, %g], py: [%g, %g], vx: [%g, %g], vy: [%g, %g]}}"
              % (*bounds, -velocity, velocity, -velocity, velocity)]
    lines += ["  %s: {type: box, bounds: {px: [%g, %g], py: [%g, %g]}}" % (k, *b)
              for k, b in regions.items()]
    lines += ["predicates:", "  on_floor: {inside: floor}"]
    lines += [f"  {k}: {{inside: {k}}}" for k in regions]
    lines += ["specification:", f"  cosafe: {json.dumps(cosafe)}", f"  safe: {json.dumps(safe)}",
              "simulation: {stage_time: 40, total_time: 600, hold_time: 1, seed: 0}"]
    return "\n".join(lines) + "\n" + extra


def maze() -> tuple[dict, dict]:
    """A serpentine maze: four walls with alternating gaps and 18 pillars (22 obstacles)."""
    obstacles = {}
    for i, x in enumerate((4, 8, 12, 16)):
        obstacles[f"wall{i}"] = (x - 0.2, x + 0.2, 0, 9) if i % 2 == 0 else (x - 0.2, x + 0.2, 3, 12)
    k = 0
    for cx in (2, 6, 10, 14, 18):
        for cy in (1.2, 6.0, 10.8):
            if k >= 18:
                break
            if (cx, cy) in ((2, 10.8), (10, 1.2), (18, 10.8)):
                continue  # the goal regions
            obstacles[f"pillar{k}"] = (cx - 0.25, cx + 0.25, cy - 0.25, cy + 0.25)
            k += 1
    for cx, cy in ((6, 3.5), (14, 8.5), (10, 8.5), (2, 3.5)):
        obstacles[f"pillar{k}"] = (cx - 0.25, cx + 0.25, cy - 0.25, cy + 0.25)
        k += 1
    regions = {"a": (1, 3, 10, 11.5), "b": (9, 11, 0.5, 2), "c": (17, 19, 10, 11.5)}
    return obstacles, regions


def polygon_mission_text(*, obstacles: dict, regions: dict, cosafe: str, x0, bounds,
                         clearance: float = 0.25, velocity: float = 4.0, seed: int = 0) -> str:
    """A double integrator on a map of polygon obstacles and polygon regions (name -> vertices)."""
    def pts(v) -> str:
        return json.dumps([[round(float(x), 6), round(float(y), 6)] for x, y in v])

    lines = ["system: {model: double_integrator_2d}",
             "initial_state: {px: %g, py: %g, vx: 0, vy: 0}" % tuple(x0),
             "workspace:", "  states: [px, py]",
             "  bounds: {px: [%g, %g], py: [%g, %g]}" % tuple(bounds),
             f"  clearance: {clearance}", "  obstacles:"]
    lines += [f"    {k}: {{polygon: {pts(v)}}}" for k, v in obstacles.items()]
    lines += ["regions:",
              "  floor: {type: box, bounds: {px: [%g, %g], py: [%g, %g], vx: [%g, %g], vy: [%g, %g]}}"
              % (*bounds, -velocity, velocity, -velocity, velocity)]
    lines += [f"  {k}: {{type: polygon, vertices: {pts(v)}}}" for k, v in regions.items()]
    lines += ["predicates:", "  on_floor: {inside: floor}"] + [f"  {k}: {{inside: {k}}}" for k in regions]
    lines += ["specification:", f"  cosafe: {json.dumps(cosafe)}", '  safe: "G on_floor"',
              f"simulation: {{stage_time: 40, total_time: 400, hold_time: 1, seed: {seed}}}"]
    return "\n".join(lines) + "\n"


def rotated_rect(cx: float, cy: float, w: float, h: float, angle: float) -> list:
    """The corners of a w x h rectangle centred at (cx, cy), turned by ``angle`` rad."""
    import math

    c, s = math.cos(angle), math.sin(angle)
    return [(cx + c * x - s * y, cy + s * x + c * y)
            for x, y in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2))]


def random_convex_obstacles(seed: int, k: int, bounds, keep_free, gap: float = 1.0) -> dict:
    """``k`` random convex polygons (3 to 6 vertices, turned at random) inside ``bounds``, at
    least ``gap`` apart and off the discs ``keep_free`` ((centre, radius) pairs)."""
    import numpy as np
    from shapely.geometry import MultiPoint, Point

    rng = np.random.default_rng(seed)
    out: dict = {}
    polys: list = []
    x0, x1, y0, y1 = bounds
    for _ in range(2000):
        if len(out) >= k:
            break
        c = rng.uniform([x0 + 1.5, y0 + 1.5], [x1 - 1.5, y1 - 1.5])
        r = rng.uniform(0.6, 1.6)
        ang = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 7)))
        P = MultiPoint([(c[0] + r * np.cos(a) * rng.uniform(0.6, 1), c[1] + r * np.sin(a)
                         * rng.uniform(0.6, 1)) for a in ang]).convex_hull
        if P.geom_type != "Polygon" or P.area < 0.3:
            continue
        if any(P.buffer(gap).intersects(Q) for Q in polys) or any(
                P.buffer(gap).intersects(Point(*p).buffer(rad)) for p, rad in keep_free):
            continue
        polys.append(P)
        out[f"o{len(out)}"] = list(P.exterior.coords)[:-1]
    return out
