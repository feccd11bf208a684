"""ltlplan/report/trace.py: trace.csv, written from a run and read back."""

from __future__ import annotations

import io

import numpy as np
import pytest

from ltlplan.report.trace import STRING_COLUMNS, read_trace_csv, trace_columns, write_trace_csv


def test_columns_name_every_state_reference_and_input(quick_run):
    assert trace_columns(quick_run.mission) == [
        "t", "x_x1", "x_x2", "z_x1", "z_x2", "u_u", "stage", "phase", "cosafe_state", "safe_state", "event"]


def test_written_trace_reads_back_as_the_run_s_trace(quick_run, tmp_path):
    path = tmp_path / "trace.csv"
    write_trace_csv(quick_run, path)
    tr = quick_run.trace()
    rows = read_trace_csv(path)
    assert list(rows) == trace_columns(quick_run.mission)
    n = len(tr["t"])
    assert n == 38 and all(len(v) == n for v in rows.values())
    # numbers to the 12 significant digits written
    np.testing.assert_allclose(rows["t"], tr["t"], rtol=1e-11, atol=1e-300)
    for j, s in enumerate(("x1", "x2")):
        np.testing.assert_allclose(rows[f"x_{s}"], tr["x"][:, j], rtol=1e-11)
        np.testing.assert_allclose(rows[f"z_{s}"], tr["z"][:, j], rtol=1e-11)
    np.testing.assert_allclose(rows["u_u"], tr["u"][:, 0], rtol=1e-11)
    assert rows["stage"].dtype.kind == "i" and rows["event"].dtype.kind == "i"
    assert rows["stage"].tolist() == tr["segment"].tolist() == [1] * 30 + [2] * 8
    assert rows["phase"].tolist() == ["stage"] * 30 + ["hold"] * 8
    assert rows["event"].tolist() == tr["event"].astype(int).tolist() and rows["event"].sum() == 11
    assert rows["cosafe_state"].tolist() == [str(q) for q in tr["cosafe_state"]]
    assert rows["safe_state"].tolist() == [str(q) for q in tr["safe_state"]]
    # the segment boundary appears twice: last row of the stage, first row of the hold
    assert rows["t"][29] == rows["t"][30] == pytest.approx(quick_run.segments[0].t_final)
    np.testing.assert_array_equal(rows["x_x1"][29], rows["x_x1"][30])


def test_a_path_and_an_open_stream_read_the_same(quick_run, tmp_path):
    path = tmp_path / "trace.csv"
    write_trace_csv(quick_run, path)
    a = read_trace_csv(path)
    b = read_trace_csv(io.StringIO(path.read_text(encoding="utf-8")))
    assert list(a) == list(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])


def test_empty_cells_read_as_nan_and_text_columns_as_text():
    text = ("t,x_a,u_b,stage,phase,cosafe_state,safe_state,event\n"
            "0,1.5,,1,stage,0,,1\n"
            "0.25,-2e-3,0.5,2,hold,3,1,0\n")
    rows = read_trace_csv(io.StringIO(text))
    assert rows["t"].tolist() == [0.0, 0.25] and rows["x_a"].tolist() == [1.5, -0.002]
    assert np.isnan(rows["u_b"][0]) and rows["u_b"][1] == 0.5
    assert rows["stage"].tolist() == [1, 2] and rows["event"].tolist() == [1, 0]
    assert set(STRING_COLUMNS) == {"phase", "cosafe_state", "safe_state"}
    assert rows["phase"].tolist() == ["stage", "hold"]
    assert rows["cosafe_state"].tolist() == ["0", "3"] and rows["safe_state"].tolist() == ["", "1"]


def test_an_unknown_input_is_written_as_an_empty_cell(quick_run, tmp_path, monkeypatch):
    tr = quick_run.trace()
    u = tr["u"].copy()
    u[3:5] = np.nan              # as a stage cut short by Ctrl-C leaves it
    monkeypatch.setattr(type(quick_run), "trace", lambda self: {**tr, "u": u})
    path = tmp_path / "trace.csv"
    write_trace_csv(quick_run, path)
    lines = path.read_text(encoding="utf-8").splitlines()
    col = lines[0].split(",").index("u_u")
    assert [line.split(",")[col] for line in lines[4:6]] == ["", ""]
    rows = read_trace_csv(path)
    assert np.isnan(rows["u_u"][3:5]).all() and np.isfinite(np.delete(rows["u_u"], [3, 4])).all()
