"""The CLI's one error boundary: bad input is exit 2 with ``ltlplan: error: ...`` naming what and
where; an internal error is exit 3 with one line and "this is a bug" (the traceback only with
--debug or LTLPLAN_DEBUG=1); report.json is finalised in every case; no numpy warnings."""

from __future__ import annotations

import errno
import os
import stat
import warnings

import numpy as np
import pytest

from ltlplan.cli import main

from .robust_fixtures import QUICK, QUICK_TEXT, cli, report, write_mission


# ---------------------------------------------------------------------------- output folders
def test_out_is_an_existing_file(tmp_path, capsys):
    f = tmp_path / "a-file"
    f.write_text("keep me")
    code, out, err = cli(capsys, QUICK, "--out", f, "-q", "--no-plots")
    assert code == 2 and f"--out {f}: this is an existing file, not a folder" in err
    assert f.read_text() == "keep me"


def test_out_under_a_file(tmp_path, capsys):
    f = tmp_path / "a-file"
    f.write_text("x")
    code, out, err = cli(capsys, QUICK, "--out", f / "sub" / "dir", "-q", "--no-plots")
    assert code == 2 and f"{f} is a file, so no folder can be made under it" in err


@pytest.mark.parametrize("err_no, words", [(errno.EROFS, "not writable"), (errno.EACCES, "not writable"),
                                           (errno.ENOSPC, "the file system is full")])
def test_out_not_writable(tmp_path, capsys, monkeypatch, err_no, words):
    # root ignores permission bits, so the file system's refusal is simulated at open()
    import builtins

    real_open = builtins.open

    def refusing(path, *a, **k):
        if ".ltlplan-write-test-" in str(path):
            raise OSError(err_no, os.strerror(err_no), str(path))
        return real_open(path, *a, **k)

    monkeypatch.setattr(builtins, "open", refusing)
    code, out, err = cli(capsys, QUICK, "--out", tmp_path / "out", "-q", "--no-plots")
    assert code == 2 and "cannot write there" in err and words in err, err


@pytest.mark.slow
def test_disk_full_while_writing_the_outputs(tmp_path, capsys, monkeypatch):
    import ltlplan.report.atomic as files  # every output file is written through it

    real = files.atomic_write_bytes
    calls = []

    def full(path, data):
        calls.append(str(path))
        if str(path).endswith("trace.csv"):
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(path, data)

    monkeypatch.setattr(files, "atomic_write_bytes", full)
    out = tmp_path / "out"
    code, o, err = cli(capsys, QUICK, "--out", out, "-q", "--no-plots")
    assert code == 2 and "No space left on device (the file system is full)" in err, err
    rep = report(out)  # report.json itself could still be written: it says why not complete
    assert rep["complete"] is False and rep["reason"] == "output-error"


def test_read_only_folder_for_real(tmp_path, capsys):
    if os.geteuid() == 0:
        pytest.skip("root writes into read-only folders")
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        code, out, err = cli(capsys, QUICK, "--out", d, "-q", "--no-plots")
        assert code == 2 and "not writable" in err
    finally:
        d.chmod(0o755)


# ---------------------------------------------------------------------------- internal errors
def _break_the_planner(monkeypatch):
    import ltlplan.execute.runner as runner

    def broken(mission, **kw):
        raise AttributeError("'NoneType' object has no attribute 'stages'")

    monkeypatch.setattr(runner, "_plan", broken)


def test_internal_error_is_exit_3_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("LTLPLAN_DEBUG", raising=False)
    _break_the_planner(monkeypatch)
    out = tmp_path / "out"
    code, o, err = cli(capsys, QUICK, "--out", out, "-q", "--no-plots")
    assert code == 3
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ltlplan: internal error: AttributeError")
    assert "this is a bug" in lines[0] and "--debug" in lines[0]
    rep = report(out)
    assert rep["complete"] is False and rep["reason"] == "internal-error" and "AttributeError" in rep["error"]


@pytest.mark.parametrize("how", ["flag", "flag-first", "env"])
def test_debug_shows_the_traceback(tmp_path, capsys, monkeypatch, how):
    _break_the_planner(monkeypatch)
    args = [QUICK, "--out", str(tmp_path / "out"), "-q", "--no-plots"]
    if how == "flag":
        args.append("--debug")
    elif how == "flag-first":
        args.insert(0, "--debug")
    else:
        monkeypatch.setenv("LTLPLAN_DEBUG", "1")
    code = main(args)
    err = capsys.readouterr().err
    assert code == 3 and "Traceback (most recent call last)" in err and "this is a bug" in err


def test_usage_errors_are_exit_2(capsys):
    for argv in (["run"], ["--nosuch"], ["run", QUICK, "--seed"], ["translate"], ["nosuch-command.yaml"]):
        code, out, err = cli(capsys, *argv)
        assert code == 2, (argv, err)


def test_missing_and_unreadable_mission(tmp_path, capsys):
    code, out, err = cli(capsys, tmp_path / "nope.yaml", "-q")
    assert code == 2 and "nope.yaml" in err and "No such file" in err
    code, out, err = cli(capsys, tmp_path, "-q")  # a folder
    assert code == 2 and str(tmp_path) in err


@pytest.mark.slow
def test_no_runtime_warnings_on_stderr(tmp_path, capsys):
    # a mission whose plant overflows numpy in the controller: whatever happens, no warning lines
    m = write_mission(tmp_path, QUICK_TEXT.replace("system: {model: paper}", """system:
  states: [x1, x2]
  inputs: [u]
  f: ["-x1 + x2 + exp(1000*x1*x1)*0", "-x2"]
  g: [["0"], ["1"]]"""))
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        code, out, err = cli(capsys, m, "--out", tmp_path / "o", "-q", "--no-plots",
                             "--set", "simulation.max_steps=200")
    assert code in (0, 1, 2)
    assert "Warning" not in err, err


def test_warning_filter_only_inside_main():
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        np.log(np.array([0.0]))
    assert any(issubclass(w.category, RuntimeWarning) for w in got)  # main did not change globals


# ---------------------------------------------------------------------------- files
@pytest.mark.slow
def test_modes_follow_the_umask(tmp_path, capsys):
    old = os.umask(0o027)
    try:
        code, out, err = cli(capsys, QUICK, "--out", tmp_path / "out", "-q", "--no-plots")
    finally:
        os.umask(old)
    assert code == 0
    for p in (tmp_path / "out").iterdir():
        if p.is_file() and not p.name.startswith("."):
            assert stat.S_IMODE(p.stat().st_mode) == 0o640, (p.name, oct(p.stat().st_mode))


@pytest.mark.slow
def test_guards_are_formula_text(tmp_path, capsys):
    code, out, err = cli(capsys, QUICK, "--out", tmp_path / "out", "-q", "--no-plots")
    text = (tmp_path / "out" / "report.json").read_text()
    assert code == 0 and "Atom(" not in text and "operand=" not in text
    rep = report(tmp_path / "out")
    guards = [s.get("guard") for s in rep.get("stages", []) if isinstance(s, dict)]
    guards = [g for g in guards if g]
    assert guards and all("(" not in g or "&" in g or "|" in g for g in guards), guards
