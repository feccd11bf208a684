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
