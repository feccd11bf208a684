"""Every verdict rests on simulated time, and a crossing between two solver steps is found."""

from __future__ import annotations

import numpy as np
import pytest

from ltlplan.report import read_trace_csv

from verdict_fixtures import LEAVING, THIN_BAND, run_cli, write_mission


@pytest.mark.slow
@pytest.mark.parametrize("cosafe", ["true", "!false", "true | F x"])
def test_hold_runs_when_the_cosafe_part_holds_at_t0(tmp_path, cosafe):
    # main said SATISFIED with stages [] and an empty trace: nothing had been simulated
    m = write_mission(tmp_path, LEAVING.format(cosafe=cosafe, hold=5.0))
    code, rep = run_cli(m, tmp_path / "out")
    assert code == 1 and rep["satisfied"] is False and rep["complete"] is True
    assert [s["phase"] for s in rep["stages"]] == ["hold"]
    hold = rep["stages"][0]
    # the plant leaves the box at ln(2.4) = 0.875 s: the hold was simulated up to there
    assert hold["t_end"] == pytest.approx(np.log(2.4), abs=0.02)
    assert rep["totals"]["simulated_time"] == pytest.approx(hold["t_end"])
    tr = read_trace_csv(tmp_path / "out" / "trace.csv")
    assert len(tr["t"]) > 2


def test_satisfied_verdict_states_the_simulated_time(tmp_path):
    # a plant that stays: x' = -x
    text = LEAVING.format(cosafe="true", hold=2.0).replace('f: ["x1", "x2"]', 'f: ["-x1", "-x2"]')
    m = write_mission(tmp_path, text)
    code, rep = run_cli(m, tmp_path / "out")
    assert code == 0 and rep["satisfied"] is True
    assert [s["phase"] for s in rep["stages"]] == ["hold"]
    assert rep["totals"]["simulated_time"] == pytest.approx(2.0)
    assert rep["totals"]["safe_checked_over"] == pytest.approx([0.0, 2.0])
    assert "held over the 2.000 s simulated (t = 0.000 to 2.000 s)" in rep["verdict"]


@pytest.mark.slow
def test_thin_band_crossed_between_solver_steps_is_a_violation(tmp_path):
    # main: SATISFIED, exit 0, consecutive trace rows jump from x2 = -0.87 to -0.44
    m = write_mission(tmp_path, THIN_BAND.format(params="", hold=1.0))
    code, rep = run_cli(m, tmp_path / "out")
    assert code == 1 and rep["reason"] == "violation"
    v = rep["violation"]
    assert v["automaton"] == "safe" and v["became_true"] == ["obs"]
    assert -0.505 - 1e-6 <= v["x"][1] <= -0.495 + 1e-6
    # the time agrees with a fine-step run of the same mission (the old workaround)
    m2 = write_mission(tmp_path, THIN_BAND.format(params=", max_step: 0.001", hold=1.0), "fine.yaml")
    code2, rep2 = run_cli(m2, tmp_path / "fine")
    assert code2 == 1 and rep2["violation"]["t"] == pytest.approx(v["t"], abs=2e-3)
    # the trace ends at the violation, inside the band
    tr = read_trace_csv(tmp_path / "out" / "trace.csv")
    assert tr["t"][-1] == pytest.approx(v["t"])
    assert -0.505 - 1e-6 <= tr["x_x2"][-1] <= -0.495 + 1e-6
    # and the solver did step over the band (else this test would not test anything)
    x2 = tr["x_x2"][:-1]
    assert not np.any((x2 >= -0.505) & (x2 <= -0.495))
    assert rep["stages"][0]["monitor"]["dense_steps"] > 0
