"""ltlplan/campaign/task.py: one campaign run as a pure function, its row, and the command line
that reruns it."""

from __future__ import annotations

import pytest

from ltlplan.campaign.task import ROW_COLUMNS, _yaml_value, reproduce_args, row_of, run_row
from ltlplan.mission.overrides import parse_override

#: the paper's plant to within 0.5 of (1, 0): from x1 = 0.9 accepted at t0 (then a 0.2 s hold)
TEXT = ("system: {model: paper}\ninitial_state: [0, 0]\n"
        "trajectories: {z: {type: constant, point: [1, 0]}}\n"
        "predicates: {p: {track: z, epsilon: 0.5}}\nspecification: {cosafe: F p}\n"
        "simulation: {hold_time: 0.2}\n")


@pytest.mark.parametrize("value", [0.1 + 0.2, -0.5, 1e-300, 3, True, False, None, "lqr",
                                   "a: b", "# not a comment", " padded", "1.5", "yes", "", [1, 2.5],
                                   {"amplitude": 2.0}])
def test_a_value_is_written_as_set_reads_it_back_exactly(value):
    text = _yaml_value(value)
    _, back = parse_override(f"controller.params.x={text}")
    assert back == value and type(back) is type(value), (value, text)


def test_reproduce_args_puts_the_run_s_values_over_the_fixed_ones():
    args = reproduce_args("m.yaml", {"initial_state.x1": -0.5, "simulation.seed": 9},
                          {"controller.params.rtol": 1e-4, "initial_state.x1": 0.0, "simulation.seed": 1}, 7)
    assert args == ["ltlplan", "m.yaml", "--set", "controller.params.rtol=0.0001",
                    "--set", "initial_state.x1=-0.5", "--seed", "7"]   # the seed only as --seed


def test_a_run_s_row_has_its_values_seed_and_every_result_column():
    row = run_row(TEXT, "m", None, 4, {"initial_state.x1": 0.9}, 11, {"simulation.stage_time": 5})
    assert list(row)[:3] == ["run_id", "initial_state.x1", "seed"]
    assert set(ROW_COLUMNS) <= set(row)
    assert row["run_id"] == 4 and row["seed"] == 11 and row["initial_state.x1"] == 0.9
    assert row["exit_code"] == 0 and row["satisfied"] is True and row["reason"] == "satisfied"
    assert row["verdict"].startswith("SATISFIED") and row["t_accept"] == 0.0
    assert row["events"] >= 1 and row["solver_steps"] > row["events"] and row["wall_s"] > 0
    # from further away within a 0.5 s stage: a timeout, exit code 1, still a whole row
    late = run_row(TEXT, "m", None, 5, {"initial_state.x1": 0.0}, 12, {"simulation.stage_time": 0.5})
    assert late["exit_code"] == 1 and late["satisfied"] is False and late["reason"] == "timeout"
    assert late["verdict"].startswith("NOT SATISFIED") and late["t_accept"] is None


def test_a_bad_setting_or_start_is_a_row_not_an_exception():
    bad = run_row(TEXT, "m", None, 0, {"initial_state.x1": "?"}, 1, {})
    assert bad["exit_code"] == 2 and bad["reason"] == "bad-input" and bad["satisfied"] is False
    assert bad["verdict"].startswith("ERROR: ") and "initial_state" in bad["verdict"]
    assert bad["events"] is None and bad["t_accept"] is None
    unknown = run_row(TEXT, "m", None, 1, {"controller.params.nosuch": 1}, 1, {})
    assert unknown["exit_code"] == 2 and "nosuch" in unknown["verdict"]


def test_row_of_sums_the_segments_statistics(quick_run):
    row = row_of(quick_run)
    segs = quick_run.segments
    assert set(row) == set(ROW_COLUMNS)
    assert row["events"] == sum(s.stats["events"] for s in segs)
    assert row["solver_steps"] == sum(s.stats["solver_steps"] for s in segs)
    assert row["min_margin"] == min(s.stats["min_safety_margin"] for s in segs)
    assert row["max_abs_u"] == max(s.stats["max_abs_u"] for s in segs)
    accept = [s.t for s in quick_run.steps if s.kind == "accept"]
    assert row["t_accept"] == accept[0] and row["exit_code"] == 0 and row["satisfied"] is True
