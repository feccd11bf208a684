"""SIGINT and SIGTERM at any point leave a consistent folder; a diverged stage keeps its record."""

from __future__ import annotations

import signal
import time

import numpy as np
import pytest

from ltlplan.report import read_trace_csv

from verdict_fixtures import ENDLESS, cli_process, read_report, run_cli, wait_for, write_mission


@pytest.mark.slow
@pytest.mark.parametrize("sig, code, reason", [(signal.SIGTERM, 143, "terminated"),
                                               (signal.SIGINT, 130, "interrupted")])
def test_signal_during_the_run(tmp_path, sig, code, reason):
    # main: SIGTERM left report.json at "running" and no trace.csv
    m = write_mission(tmp_path, ENDLESS)
    out = tmp_path / "out"
    p = cli_process("run", str(m), "--out", str(out), "--no-plots", "-q")
    try:
        assert wait_for(lambda: (read_report(out) or {}).get("reason") == "running")
        time.sleep(2.0)  # well into the hold phase's controller (also on a loaded machine)
        p.send_signal(sig)
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == code, err.decode()
    assert b"Traceback" not in err
    rep = read_report(out)
    assert rep["complete"] is False and rep["reason"] == reason and rep["exit_code"] == code
    tr = read_trace_csv(out / "trace.csv")
    assert len(tr["t"]) > 1 and tr["t"][-1] > 0  # the trace so far
    assert rep["stages"] and rep["stages"][-1]["outcome"] == reason
    assert sorted(e["name"] for e in rep["manifest"]) == sorted(
        q.name for q in out.iterdir() if q.name != "report.json")


#: ``python -m ltlplan ARGS`` that says "ready" once the package is imported: a signal before
#: that (during the interpreter's own start-up) is not ltlplan's to handle
READY = ("import sys, runpy, ltlplan; sys.stderr.write('ready\\n'); sys.stderr.flush(); "
         "sys.argv = ['ltlplan', *sys.argv[1:]]; "
         "runpy.run_module('ltlplan', run_name='__main__', alter_sys=True)")


@pytest.mark.parametrize("delay", [0.02, 0.2, 0.6])
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_early_signal_exits_cleanly(tmp_path, sig, code, delay):
    # main: a very early SIGINT printed a traceback
    import os
    import subprocess
    import sys

    from verdict_fixtures import ROOT

    m = write_mission(tmp_path, ENDLESS)
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-c", READY, "run", str(m), "--out", str(out),
                          "--no-plots", "-q"], cwd=ROOT, env=dict(os.environ, PYTHONPATH=str(ROOT)),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert p.stderr.readline() == b"ready\n"
        time.sleep(delay)
        p.send_signal(sig)
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    # ltlplan was imported before the signal ("ready"): from there on it is ltlplan's to handle.
    # On a loaded machine the signal can still land in the few instructions between this
    # script's "ready" and `python -m ltlplan` installing its handler (this test's harness, not
    # ltlplan): the process then dies of the signal itself, which a shell reports as the same
    # 128 + signum, with nothing printed
    assert p.returncode in (code, -int(sig)), err.decode()
    assert b"Traceback" not in err and (p.returncode == code or err == b"")
    rep = read_report(out)
    if rep is not None:  # the run had started: the folder says how it ended
        assert rep["complete"] is False and rep["reason"] != "running"
        assert rep["exit_code"] == code


#: the run's command line, where the SIGTERM's exception is lost on its way: caught by a library
#: (as a Cython extension's module set-up does with a KeyboardInterrupt raised while it is
#: imported), or raised in a weakref callback, where Python can only print it as "Exception
#: ignored in ..." (as in the import system's module locks)
SWALLOW = ("import os, signal, sys, weakref, ltlplan.cli.run as rc; load = rc.load_with_overrides\n"
           "def kill(*_):\n"
           "    os.kill(os.getpid(), signal.SIGTERM); [0 for _ in range(10**5)]\n"
           "class O: pass\n"
           "def swallowing(args):\n"
           "    if sys.argv[1] == 'caught':\n"
           "        try:\n"
           "            kill()\n"
           "        except BaseException:\n"
           "            pass\n"
           "    else:\n"
           "        o = O(); r = weakref.ref(o, kill); del o\n"
           "    return load(args)\n"
           "rc.load_with_overrides = swallowing\n"
           "from ltlplan.cli import main; sys.exit(main(sys.argv[2:]))")


@pytest.mark.slow
@pytest.mark.parametrize("how", ["caught", "unraisable"])
def test_a_signal_whose_exception_was_lost_still_ends_the_run(tmp_path, how):
    # main: the SIGTERM was recorded but its exception lost on its way, and the endless mission
    # then ran on: the command never ended (seen about once in 150 signals); or it ended with
    # "Exception ignored in ... Traceback" on stderr
    import os
    import subprocess
    import sys

    from verdict_fixtures import ROOT

    m = write_mission(tmp_path, ENDLESS)
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-c", SWALLOW, how, "run", str(m), "--out", str(out),
                        "--no-plots", "-q"], cwd=ROOT, env=dict(os.environ, PYTHONPATH=str(ROOT)),
                       capture_output=True, timeout=120)
    assert p.returncode == 143, p.stderr.decode()
    assert b"Traceback" not in p.stderr and b"Exception ignored" not in p.stderr, p.stderr.decode()
    rep = read_report(out)
    assert rep is not None and rep["complete"] is False and rep["reason"] == "terminated"


DIVERGE = """\
name: diverge
system:
  states: [x1, x2]
  inputs: [u]
  f: ["x1**3", "-x2"]
  g: [["0"], ["1"]]
initial_state: [1.0, 0.0]
trajectories:
  z1: {type: constant, point: [0.0, 0.0]}
predicates:
  p: {track: z1, epsilon: 0.1}
specification:
  cosafe: F p
controller:
  name: barrier-actor-critic
  params: {Q: 10, trigger: lipschitz}
simulation: {stage_time: 5, total_time: 10, hold_time: 1, horizon: 10}
"""
# (the static rule samples several times before x1' = x1^3 escapes at t = 0.5; the model rule,
# which samples only when holding costs more than the policy, holds its first sample: x1 is not
# actuated, so the policy's input hardly changes)


@pytest.mark.slow
def test_diverged_stage_keeps_inputs_events_and_statistics(tmp_path):
    # main: 0 events, no max |u|, and trace rows without inputs
    code, rep = run_cli(write_mission(tmp_path, DIVERGE), tmp_path / "out")
    assert code == 1 == rep["exit_code"] and rep["reason"] == "diverged"
    st = rep["stages"][0]
    assert st["outcome"] == "diverged"
    assert st["events"] > 1 and st["solver_steps"] > 10
    assert st["max_abs_u"] is not None and 0 < st["max_abs_u"] <= rep["input_bound"]
    tr = read_trace_csv(tmp_path / "out" / "trace.csv")
    assert np.all(np.isfinite(tr["u_u"])) and tr["event"].sum() == st["events"]


@pytest.mark.slow
def test_a_library_run_ignores_a_signal_handled_before_it_started():
    # raise_pending must only re-raise this run's signals: an interruption an earlier call in the
    # same process handled (a notebook's Ctrl-C) does not end the next ltlplan.run at once
    import ltlplan
    import ltlplan._startup as st

    from verdict_fixtures import ROOT

    st.note_signal(signal.SIGTERM)
    try:
        res = ltlplan.run(ltlplan.load_mission(ROOT / "missions" / "paper_example.yaml"))
    except KeyboardInterrupt as exc:  # MissionInterrupted is one: keep pytest's session going
        pytest.fail(f"the stale signal ended the run: {exc!r}")
    finally:
        st.forget_signals()
    assert res.satisfied and res.complete
