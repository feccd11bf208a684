"""Campaign inputs that must be refused (exit 2, with the file and the reason) before anything
large is built or read, and ``--resume`` only on rows that are this campaign's own (no Dask: every
case is refused, or finds nothing left to run, before a cluster would start)."""

from __future__ import annotations

import json
import os
import re
import resource
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan.campaign import load_campaign
from ltlplan.campaign.engine import max_local_workers, sweep
from ltlplan.campaign.results import RowWriter, columns, validate_rows
from ltlplan.campaign import spec as spec_module
from ltlplan.campaign.spec import grid_value
from ltlplan.cli import main
from ltlplan.errors import MissionError
from ltlplan.mission.yamlsafe import read_text_file
from tiers import examples

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "missions" / "paper_example.yaml"


def _campaign_file(tmp_path: Path, vary: str, mission: str | os.PathLike = PAPER, name: str = "c.yaml") -> Path:
    p = tmp_path / name
    p.write_text(f"name: trust\nmission: {mission}\nseed: 0\nsamples: 1\nvary:\n{vary}")
    return p


def _refused(capsys, argv: list[str]) -> str:
    assert main(argv) == 2
    return capsys.readouterr().err


# ------------------------------------------------------------------------- bounded inputs
@pytest.mark.parametrize("special", ["/dev/zero", "fifo", "directory"])
def test_a_mission_that_is_not_a_regular_file_is_refused_without_reading_it(special, tmp_path, capsys):
    if special == "fifo":
        target = tmp_path / "pipe"
        os.mkfifo(target)  # opening it would block until a writer comes
    elif special == "directory":
        target = tmp_path / "folder"
        target.mkdir()
    else:
        target = Path(special)
    kind = {"/dev/zero": "a character device", "fifo": "a FIFO", "directory": "a directory"}[special]
    camp = _campaign_file(tmp_path, "  initial_state.x1: {grid: [0, 1, 2]}\n", mission=target)
    t0 = time.monotonic()
    err = _refused(capsys, ["sweep", str(camp), "-q"])
    assert time.monotonic() - t0 < 30
    assert f"not a regular file ({kind})" in err and "c.yaml:2:" in err
    # the mission command refuses it the same way
    err = _refused(capsys, ["check", str(target)])
    assert f"not a regular file ({kind})" in err


def test_read_text_file_reads_at_most_the_limit(tmp_path):
    p = tmp_path / "big.yaml"
    p.write_bytes(b"a" * 101)
    with pytest.raises(MissionError, match="too large .*101 bytes; the limit is 100"):
        read_text_file(p, max_bytes=100)
    assert read_text_file(p, max_bytes=101) == "a" * 101
    p.write_bytes(b"ok\n\xff\n")
    with pytest.raises(MissionError) as exc:
        read_text_file(p)
    assert (exc.value.line, exc.value.column) == (2, 1)


def test_a_huge_grid_is_refused_from_its_counts_before_anything_is_built(tmp_path, capsys):
    camp = _campaign_file(tmp_path, "  initial_state.x1: {grid: [-2, 2, 1000000000]}\n"
                                    "  initial_state.x2: {grid: [-2, 2, 1000000000]}\n")
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.monotonic()
    err = _refused(capsys, ["sweep", str(camp), "-q"])
    assert time.monotonic() - t0 < 30
    # the axes (8 GB each) were never built: the peak memory grew by less than 200 MB
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 200_000
    assert "1000000000000000000 runs; the limit is 10000000" in err and "c.yaml:6:3" in err


def test_a_large_grid_is_checked_at_a_bounded_number_of_points(tmp_path, monkeypatch):
    # 20,000 points: the loader builds the mission for the grid's ends and 3 points between
    # (MAX_GRID_CHECKS), not once per point (it was still validating after 60 s)
    built = []
    real = spec_module.build_mission

    def counting(*args, **kwargs):
        built.append(kwargs.get("overrides"))
        return real(*args, **kwargs)

    monkeypatch.setattr(spec_module, "build_mission", counting)
    camp = load_campaign(_campaign_file(tmp_path, "  initial_state.x1: {grid: [-2, 2, 20000]}\n"))
    assert camp.n_runs == 20000
    checked = sorted(o["initial_state.x1"] for o in built)
    assert len(built) == spec_module.MAX_GRID_CHECKS == 5
    assert checked[0] == -2.0 and checked[-1] == 2.0
    axis = np.linspace(-2, 2, 20000)
    for j in (0, 1, 7777, 19998, 19999):
        assert camp.run(j).values["initial_state.x1"] == float(axis[j])


@pytest.mark.parametrize("dist, words", [
    ("{integers: [0, 100000000000000000000000000000]}", "integers bound 100000000000000000000000000000 is out of range"),
    ("{integers: [-100000000000000000000000000000, 0]}", "is out of range"),
    ("{uniform: [-1.0e+308, 1.0e+308]}", "the width high - low overflows"),
    ("{grid: [-1.0e+308, 1.0e+308, 3]}", "the width stop - start overflows"),
])
def test_ranges_that_overflow_are_refused_not_a_crash(dist, words, tmp_path, capsys):
    camp = _campaign_file(tmp_path, f"  simulation.seed: {dist}\n" if "integers" in dist
                          else f"  initial_state.x1: {dist}\n")
    err = _refused(capsys, ["sweep", str(camp), "-q"])
    assert words in err and "c.yaml:6:" in err


@settings(max_examples=examples(200), deadline=None)
@given(start=st.floats(-1e300, 1e300), width=st.floats(0, 1e300), count=st.integers(1, 400),
       data=st.data())
def test_grid_value_is_numpys_linspace_bit_for_bit(start, width, count, data):
    stop = start + width
    j = data.draw(st.integers(0, count - 1))
    assert grid_value(start, stop, count, j) == float(np.linspace(start, stop, count)[j])


def test_workers_are_bounded(tmp_path, capsys):
    camp = _campaign_file(tmp_path, "  initial_state.x1: {grid: [0, 1, 2]}\n")
    limit = max_local_workers()
    for n in (0, limit + 1, 100000):
        err = _refused(capsys, ["sweep", str(camp), "--workers", str(n), "-q"])
        assert f"--workers must be a whole number from 1 to {limit}" in err


# --------------------------------------------------------------------------------- resume
@pytest.fixture(scope="module")
def trust(tmp_path_factory):
    """A 4-run campaign and the runs.csv a finished sweep would have written (made by hand)."""
    tmp = tmp_path_factory.mktemp("trust")
    camp = load_campaign(_campaign_file(tmp, "  initial_state.x1: {grid: [-1, 1, 2]}\n"
                                             "  initial_state.x2: {grid: [-1, 1, 2]}\n"))
    rows = []
    for spec in camp.runs():
        rows.append({"run_id": spec.run_id, **spec.values, "seed": spec.seed, "exit_code": 0,
                     "satisfied": True, "verdict": "SATISFIED: made by hand", "reason": "satisfied",
                     "t_accept": 2.0, "min_margin": 1.5, "max_abs_u": 1.0, "events": 3,
                     "solver_steps": 10, "wall_s": 0.1})
    return camp, rows


def _write(out: Path, camp, rows, meta: bool = True) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    w = RowWriter(out / "runs.csv", columns(camp.keys), append=False)
    for r in rows:
        w.write(r)
    w.close()
    if meta:
        (out / "campaign.json").write_text(json.dumps({"campaign": camp.name, "digest": camp.digest}))
    return out / "runs.csv"


def test_resume_of_a_whole_valid_campaign_runs_nothing_and_agrees_with_summary(trust, tmp_path):
    camp, rows = trust
    _write(tmp_path / "o", camp, rows)
    res = sweep(camp, out=tmp_path / "o", resume=True, plots=False)
    assert res.new_runs == 0 and res.complete and res.exit_code == 0
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert (summary["complete"], summary["runs"], summary["runs_planned"], summary["satisfied"]) == (True, 4, 4, 4)
    assert len(validate_rows(tmp_path / "o" / "runs.csv", camp)) == 4


@pytest.mark.parametrize("case, words", [
    ("no-meta", "campaign.json is missing or unreadable"),
    ("garbage-meta", "campaign.json is missing or unreadable"),
    ("duplicate", "run 1 is there twice (first on line 3)"),
    ("id-99", "run id 99 is not a run of this campaign (0..3)"),
    ("id-minus-1", "run id -1 is not a run of this campaign (0..3)"),
    ("forged-value", "has initial_state.x1 = '0.5'; the campaign gives it '-1.0'"),
    ("forged-seed", "has seed = '7'"),
    ("forged-verdict", "exit code 1 and satisfied = true disagree"),
    ("bad-number", "a value does not parse"),
    ("short-row", "cells, the header has"),
    ("huge-field", "a value does not parse"),
])
def test_resume_refuses_rows_that_are_not_this_campaigns(case, words, trust, tmp_path, capsys):
    camp, rows = trust
    rows = [dict(r) for r in rows]
    out = tmp_path / "o"
    if case == "duplicate":
        rows.insert(2, dict(rows[1]))
    elif case == "id-99":
        rows[3]["run_id"] = 99
    elif case == "id-minus-1":
        rows[0]["run_id"] = -1
    elif case == "forged-value":
        rows[0]["initial_state.x1"] = 0.5
    elif case == "forged-seed":
        rows[2]["seed"] = 7
    elif case == "forged-verdict":
        rows[1]["exit_code"] = 1
    elif case == "bad-number":
        rows[1]["events"] = "many"
    elif case == "huge-field":
        rows[1]["events"] = "9" * 200_000 + "x"  # over csv's default field limit (131,072)
    csv_path = _write(out, camp, rows, meta=case not in ("no-meta", "garbage-meta"))
    if case == "garbage-meta":
        (out / "campaign.json").write_text("{not json")
    if case == "short-row":
        with csv_path.open("a") as fh:
            fh.write("4,1.0\n")
    before = csv_path.read_bytes()
    with pytest.raises(MissionError, match=re.escape(words)):
        sweep(camp, out=out, resume=True, plots=False)
    assert csv_path.read_bytes() == before  # nothing appended, nothing rewritten
    assert not (out / "summary.json").exists()


def test_resume_refusal_is_exit_2_with_the_file_and_line(trust, tmp_path, capsys):
    camp, rows = trust
    rows = [dict(r) for r in rows] + [dict(rows[0])]
    csv_path = _write(tmp_path / "o", camp, rows)
    err = _refused(capsys, ["sweep", str(camp.path), "--out", str(tmp_path / "o"), "--resume", "-q"])
    assert f"{csv_path}:6" in err and "run 0 is there twice (first on line 2)" in err


def test_resume_names_the_line_of_the_first_bad_row(trust, tmp_path):
    camp, rows = trust
    rows = [dict(r) for r in rows]
    rows[2]["run_id"] = 42
    csv_path = _write(tmp_path / "o", camp, rows)
    with pytest.raises(MissionError) as exc:
        validate_rows(csv_path, camp)
    assert exc.value.line == 4 and exc.value.path == str(csv_path)


def test_a_sweep_into_a_folder_with_the_users_runs_csv_is_refused(trust, tmp_path, capsys):
    camp, _ = trust
    out = tmp_path / "mine"
    out.mkdir()
    (out / "runs.csv").write_text("my table\n")
    err = _refused(capsys, ["sweep", str(camp.path), "--out", str(out), "-q"])
    assert "holds runs.csv, which no sweep of ltlplan wrote" in err
    assert (out / "runs.csv").read_text() == "my table\n"


@pytest.mark.parametrize("greeting, words", [
    (None, "it sent nothing within 1 s"),  # a web server waits for a request
    (b"SSH-2.0-OpenSSH_9.2\r\n", "are no Dask handshake"),  # read as a length: petabytes
])
def test_a_scheduler_address_that_is_not_dask_is_refused_not_a_hang(greeting, words):
    import socket
    import threading

    from ltlplan.campaign.engine import probe_scheduler

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    port = srv.getsockname()[1]
    stop = threading.Event()

    def serve() -> None:
        conn, _ = srv.accept()
        if greeting is not None:
            conn.sendall(greeting)
        stop.wait(5)
        conn.close()

    th = threading.Thread(target=serve, daemon=True)
    th.start()
    t0 = time.monotonic()
    try:
        with pytest.raises(MissionError, match=re.escape(words)):
            probe_scheduler(f"tcp://127.0.0.1:{port}", timeout=1.0)
    finally:
        stop.set()
        th.join(5)
        srv.close()
    assert time.monotonic() - t0 < 10
