"""Bad workspaces: exit code 2 with file, line and column of the offending key."""

from __future__ import annotations

import pytest

from ltlplan.cli import main
from workspace_fixtures import mission_text

BASE = mission_text(obstacles={"wall": (-1, 1, -8, 6)}, regions={"goal": (5, 8, -2, 1)},
                    cosafe="F goal")


def _line_col(text: str, marker: str, shift: int = 0) -> tuple[int, int]:
    i = text.index(marker) + shift
    line = text.count("\n", 0, i) + 1
    col = i - (text.rfind("\n", 0, i) + 1) + 1
    return line, col


CASES = {
    # a bow tie: the edges (1,0)-(0,1) and (1,1)-(0,0) cross
    "self-intersecting obstacle": (
        ("    wall: {box: {px: [-1, 1], py: [-8, 6]}}",
         "    wall: {polygon: [[0, 0], [1, 0], [0, 1], [1, 1]]}"),
        "[[0, 0], [1, 0]", 0, "not a simple polygon"),
    "self-intersecting region": (
        ("  goal: {type: box, bounds: {px: [5, 8], py: [-2, 1]}}",
         "  goal: {type: polygon, vertices: [[5, -2], [8, 1], [8, -2], [5, 1]]}"),
        "[[5, -2], [8, 1]", 0, "not a simple polygon"),
    "start inside an obstacle": (
        ("initial_state: {px: -6, py: 0", "initial_state: {px: 0, py: 0"),
        "{px: 0, py: 0", 0, "inside obstacle `wall`"),
    "start within the clearance": (
        ("initial_state: {px: -6, py: 0", "initial_state: {px: -1.2, py: 0"),
        "{px: -1.2", 0, "within the clearance"),
    "goal covered by obstacles": (
        ("    wall: {box: {px: [-1, 1], py: [-8, 6]}}",
         "    wall: {box: {px: [-1, 1], py: [-8, 6]}}\n    cover: {box: {px: [4.8, 8.2], py: [-2.2, 1.2]}}"),
        "{type: box, bounds: {px: [5, 8]", 0, "covered by obstacles"),
    "obstacle outside the bounds": (
        ("    wall: {box: {px: [-1, 1], py: [-8, 6]}}", "    wall: {box: {px: [-1, 1], py: [-8, 16]}}"),
        "{box: {px: [-1, 1], py: [-8, 16]", 0, "not inside the workspace bounds"),
    "polygon region outside the bounds": (
        ("  goal: {type: box, bounds: {px: [5, 8], py: [-2, 1]}}",
         "  goal: {type: polygon, vertices: [[5, -2], [18, -2], [18, 1], [5, 1]]}"),
        "{type: polygon", 0, "not inside the workspace bounds"),
    "unknown workspace state": (
        ("  states: [px, py]", "  states: [px, pz]"), "pz]", 0, "unknown state `pz`"),
    "bounds on a state that is not a workspace state": (
        ("  bounds: {px: [-10, 10], py: [-10, 10]}", "  bounds: {px: [-10, 10], vx: [-10, 10]}"),
        "vx: [-10", 0, "not a workspace state"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_workspace_exit_2_with_position(name, tmp_path, capsys):
    (old, new), marker, shift, message = CASES[name]
    assert BASE.count(old) == 1, old
    text = BASE.replace(old, new)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert main(["plan", str(path)]) == 2
    err = capsys.readouterr().err
    line, col = _line_col(text, marker, shift)
    assert f"{path}:{line}:{col}:" in err, err
    assert message in err
    assert "Traceback" not in err


def test_a_polygon_with_too_many_vertices_is_refused_before_planning(tmp_path):
    # main: a 5,000-vertex obstacle planned past 120 s and 3.3 GB
    import math
    import time

    from ltlplan.errors import MissionError
    from ltlplan.mission.loader import load_mission_text
    from ltlplan.mission.schema import MAX_POLYGON_VERTICES

    from workspace_fixtures import polygon_mission_text

    ring = [[2 * math.cos(2 * math.pi * i / 5000), 2 * math.sin(2 * math.pi * i / 5000)] for i in range(5000)]
    text = polygon_mission_text(obstacles={"rock": ring}, regions={"goal": [[5, -1], [8, -1], [8, 1], [5, 1]]},
                                cosafe="F goal", x0=(-6, 0), bounds=(-10, 10, -10, 10))
    t0 = time.monotonic()
    with pytest.raises(MissionError, match=f"expected at most {MAX_POLYGON_VERTICES} entries, found 5000") as exc:
        load_mission_text(text, name="rock")
    assert exc.value.key == "workspace.obstacles.rock.polygon" and exc.value.line is not None
    assert time.monotonic() - t0 < 30
