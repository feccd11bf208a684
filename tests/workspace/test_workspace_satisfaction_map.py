"""The campaign's satisfaction map draws the mission's workspace (bounds, obstacles with their
clearance) under the squares; the shared drawing is report.plots.draw_workspace."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ltlplan.campaign import load_campaign
from ltlplan.campaign.results import plot_satisfaction_map

ROOT = Path(__file__).resolve().parents[2]
OBSTACLE_RGB = np.array([0x50, 0x50, 0x50]) / 255.0  # draw_workspace's obstacle face colour


def _dark_pixels(png: Path) -> int:
    import matplotlib.image as mpimg

    img = mpimg.imread(png)[..., :3]
    return int(np.sum(np.all(np.abs(img - OBSTACLE_RGB) < 0.02, axis=-1)))


def _rows(c):
    rows = []
    for spec in c.runs():
        ok = spec.run_id % 3 != 0
        rows.append({"run_id": spec.run_id, **spec.values, "seed": spec.seed,
                     "exit_code": 0 if ok else 1, "satisfied": ok,
                     "reason": "satisfied" if ok else "timeout"})
    return rows


@pytest.mark.parametrize("keys", [("px", "py"), ("py", "px")])
def test_satisfaction_map_draws_the_obstacles(tmp_path, keys):
    text = (f"mission: {ROOT / 'missions' / 'warehouse.yaml'}\nvary:\n"
            f"  initial_state.{keys[0]}: {{grid: [-9, 9, 6]}}\n"
            f"  initial_state.{keys[1]}: {{grid: [-7, 7, 6]}}\n")
    p = tmp_path / "c.yaml"
    p.write_text(text)
    c = load_campaign(p, validate=False)
    assert plot_satisfaction_map(c, _rows(c), tmp_path / "map.png")
    # the three shelves (2 x 10 m each) and the pillar, dark, between the squares
    assert _dark_pixels(tmp_path / "map.png") > 10_000  # about 50,000; text alone about 200


def test_satisfaction_map_without_a_workspace_draws_none(tmp_path):
    text = (f"mission: {ROOT / 'missions' / 'paper_example.yaml'}\nvary:\n"
            "  initial_state.x1: {grid: [-2, 2, 5]}\n  initial_state.x2: {grid: [-2, 2, 5]}\n")
    p = tmp_path / "c.yaml"
    p.write_text(text)
    c = load_campaign(p, validate=False)
    assert plot_satisfaction_map(c, _rows(c), tmp_path / "map.png")
    assert _dark_pixels(tmp_path / "map.png") < 2_000  # the labels' anti-aliased text only
