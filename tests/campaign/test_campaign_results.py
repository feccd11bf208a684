"""ltlplan/campaign/results.py: runs.csv written and read back, the Wilson interval, summary.json."""

from __future__ import annotations

from pathlib import Path

import pytest

from ltlplan.campaign import load_campaign_text
from ltlplan.campaign.results import RowWriter, columns, read_rows, summarize, wilson_interval
from ltlplan.campaign.task import ROW_COLUMNS

ROOT = Path(__file__).resolve().parents[2]

CAMPAIGN = """
mission: missions/paper_example.yaml
seed: 3
samples: 2
worst: 3
set:
  controller.params.rtol: 1.0e-4
vary:
  initial_state.x1: {grid: [-1, 1, 3]}
"""


def _row(run_id, **kw):
    row = {"run_id": run_id, "initial_state.x1": -1.0 + (run_id // 2), "seed": 10 + run_id,
           "exit_code": 0, "satisfied": True, "verdict": "SATISFIED: ...", "reason": "accepted",
           "t_accept": 1.25, "min_margin": 0.5, "max_abs_u": 2.0, "events": 10, "solver_steps": 40,
           "wall_s": 0.1}
    row.update(kw)
    return row


def test_columns_run_id_keys_seed_then_the_row_columns():
    assert columns(["a.b", "c"]) == ["run_id", "a.b", "c", "seed", *ROW_COLUMNS]
    assert ROW_COLUMNS[:4] == ("exit_code", "satisfied", "verdict", "reason")


def test_rows_read_back_exactly_with_their_types(tmp_path):
    path = tmp_path / "runs.csv"
    keys = ["initial_state.x1", "controller.params.init"]
    w = RowWriter(path, columns(keys), append=False)
    a = _row(0, **{"controller.params.init": "lqr", "t_accept": 0.1 + 0.2, "min_margin": 1 / 3})
    b = _row(1, **{"controller.params.init": "zero", "satisfied": False, "exit_code": 1,
                   "reason": "violation", "verdict": 'VIOLATED: "p3", at t = 1', "t_accept": None,
                   "min_margin": float("nan")})
    w.write(a)
    w.write(b)
    w.close()
    rows = read_rows(path, keys)
    assert [r["run_id"] for r in rows] == [0, 1]
    assert rows[0]["t_accept"] == 0.1 + 0.2 and rows[0]["min_margin"] == 1 / 3   # repr: bit for bit
    assert rows[0]["satisfied"] is True and rows[1]["satisfied"] is False
    assert rows[0]["initial_state.x1"] == -1.0 and rows[0]["controller.params.init"] == "lqr"
    assert rows[1]["t_accept"] is None and rows[1]["min_margin"] is None   # none / not finite: empty
    assert rows[1]["verdict"] == 'VIOLATED: "p3", at t = 1'                # csv quoting
    assert isinstance(rows[0]["events"], int) and isinstance(rows[0]["seed"], int)


def test_a_torn_last_line_is_dropped_on_reading_and_before_appending(tmp_path):
    path = tmp_path / "runs.csv"
    header = columns(["initial_state.x1"])
    w = RowWriter(path, header, append=False)
    w.write(_row(0))
    w.close()
    with open(path, "a", encoding="utf-8") as fh:
        fh.write("1,0.0,11,0,tr")                   # the machine died mid-row
    assert [r["run_id"] for r in read_rows(path)] == [0]
    w = RowWriter(path, header, append=True)     # --resume: the torn line goes, no second header
    w.write(_row(2))
    w.close()
    text = path.read_text(encoding="utf-8")
    assert text.count("run_id") == 1 and text.endswith("\n") and "tr\n" not in text
    assert [r["run_id"] for r in read_rows(path)] == [0, 2]


def test_no_file_or_an_empty_one_has_no_rows(tmp_path):
    assert read_rows(tmp_path / "missing.csv") == []
    (tmp_path / "empty.csv").write_text("")
    assert read_rows(tmp_path / "empty.csv") == []


@pytest.mark.parametrize("k, n", [(1, 10), (5, 10), (8, 10), (30, 40), (3, 7)])
def test_wilson_bounds_solve_the_score_equation(k, n):
    # the Wilson interval is {p : (k/n - p)^2 <= z^2 p (1 - p) / n}: both ends are roots
    z = 1.959963984540054
    lo, hi = wilson_interval(k, n)
    for p in (lo, hi):
        assert (k / n - p) ** 2 == pytest.approx(z * z * p * (1 - p) / n, rel=1e-9, abs=1e-15)
    assert 0.0 < lo < k / n < hi < 1.0


def test_wilson_reference_values_and_edges():
    lo, hi = wilson_interval(5, 10)
    assert (round(lo, 4), round(hi, 4)) == (0.2366, 0.7634)      # the textbook 95 % interval
    assert wilson_interval(0, 0) == (0.0, 1.0)                   # no runs: no information
    lo, hi = wilson_interval(0, 20)
    assert lo == 0.0 and hi == pytest.approx(0.1611, abs=1e-4)
    lo, hi = wilson_interval(20, 20)
    assert hi == 1.0 and lo == pytest.approx(0.8389, abs=1e-4)
    lo99, hi99 = wilson_interval(5, 10, z=2.5758293035489)
    assert lo99 < wilson_interval(5, 10)[0] and hi99 > wilson_interval(5, 10)[1]   # wider at 99 %


def test_summary_counts_rates_failures_and_the_worst_runs_first():
    camp = load_campaign_text(CAMPAIGN, base=ROOT)
    assert camp.n_runs == 6
    rows = [_row(0), _row(1, satisfied=False, exit_code=1, reason="timeout", min_margin=0.3),
            _row(2, satisfied=False, exit_code=1, reason="violation", min_margin=-0.0),
            _row(3, min_margin=0.01), _row(4, satisfied=False, exit_code=1, reason="timeout",
                                           min_margin=0.2)]
    s = summarize(camp, rows, complete=True, wall_time=12.5, workers=2)
    assert s["runs_planned"] == 6 and s["runs"] == 5 and s["complete"] is False   # one run missing
    assert s["satisfied"] == 2 and s["rate"] == pytest.approx(0.4)
    assert s["rate_wilson95"] == list(wilson_interval(2, 5))
    assert s["failures"] == {"timeout": 2, "violation": 1} and list(s["failures"]) == ["timeout", "violation"]
    # worst: failures first, the violation before the timeouts, then by the smallest margin
    assert [w["run_id"] for w in s["worst"]] == [2, 4, 1]
    w = s["worst"][0]
    assert w["values"] == {"initial_state.x1": 0.0} and w["seed"] == 12
    assert w["reproduce"].endswith("--set initial_state.x1=0.0 --seed 12")
    assert "--set controller.params.rtol=0.0001" in w["reproduce"]
    st = s["statistics"]["events"]
    assert st == {"n": 5, "min": 10.0, "median": 10.0, "mean": 10.0, "max": 10.0}
    assert s["statistics"]["t_accept"]["n"] == 5
    assert s["wall_time"] == 12.5 and s["workers"] == 2 and s["seed"] == 3 and s["samples"] == 2
    assert summarize(camp, [_row(i) for i in range(6)], complete=True)["complete"] is True
