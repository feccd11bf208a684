"""ltlplan/_startup.py: the signals recorded while the command starts, and their quiet exits."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

import ltlplan._startup as st

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _fresh():
    st.forget_signals()
    yield
    st.forget_signals()


def test_the_first_signal_ends_the_command_and_every_one_is_pending():
    assert st.received_signal() is None and st.pending_signal() is None
    st.note_signal(signal.SIGTERM)
    st.note_signal(signal.SIGINT)
    assert st.received_signal() == signal.SIGTERM      # the first one decides the exit code
    assert st.pending_signal() == signal.SIGTERM
    st.clear_pending()
    assert st.pending_signal() is None and st.received_signal() == signal.SIGTERM
    st.note_signal(signal.SIGINT)
    assert st.pending_signal() == signal.SIGINT and st.received_signal() == signal.SIGTERM
    st.forget_signals()                                  # a new in-process command
    assert st.received_signal() is None and st.pending_signal() is None


def test_the_handlers_record_then_raise_as_python_does():
    with pytest.raises(KeyboardInterrupt):
        st.interrupt(signal.SIGINT, None)
    assert st.received_signal() == signal.SIGINT
    with pytest.raises(SystemExit) as info:
        st.terminated(signal.SIGTERM, None)
    assert info.value.code == 143 and st.received_signal() == signal.SIGINT   # still the first


def test_command_running_flag():
    before = st.command_running()
    try:
        st.set_command_running(True)
        assert st.command_running() is True
        st.set_command_running(False)
        assert st.command_running() is False
    finally:
        st.set_command_running(before)


def test_the_unraisable_interrupt_of_a_recorded_signal_is_not_printed(monkeypatch):
    seen = []
    monkeypatch.setattr(st, "_previous_hook", seen.append)
    ki = SimpleNamespace(exc_value=KeyboardInterrupt())
    other = SimpleNamespace(exc_value=ValueError("real"))
    st._quiet_unraisable(ki)
    assert seen == [ki]                    # no signal recorded: printed as usual
    st.note_signal(signal.SIGINT)
    st._quiet_unraisable(ki)
    st._quiet_unraisable(SimpleNamespace(exc_value=SystemExit(130)))
    st._quiet_unraisable(other)
    assert seen == [ki, other]             # the signal's own exceptions are dropped, others not


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_an_early_signal_exits_with_128_plus_its_number_and_prints_nothing(signum):
    code = ("import os, signal, sys, time\n"
            "import ltlplan._startup as st\n"
            "st.quiet_early_signals()\n"
            "print('ready', flush=True)\n"
            "time.sleep(60)\n")
    p = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline() == "ready\n"
        p.send_signal(signum)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 128 + signum and out == "" and err == ""


def test_an_ignored_signal_stays_ignored():
    old = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    try:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        st.quiet_early_signals()
        assert signal.getsignal(signal.SIGTERM) is signal.SIG_IGN   # nohup'd: not taken over
        assert signal.getsignal(signal.SIGINT) is st._exit_now
    finally:
        signal.signal(signal.SIGTERM, old[0])
        signal.signal(signal.SIGINT, old[1])


def test_once_the_command_runs_the_signals_raise_instead_of_exiting():
    old = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    try:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        st.quiet_early_signals()
        st.end_early_signals()
        assert signal.getsignal(signal.SIGINT) is st.interrupt
        assert signal.getsignal(signal.SIGTERM) is st.terminated
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)
        assert st.received_signal() == signal.SIGINT
    finally:
        signal.signal(signal.SIGTERM, old[0])
        signal.signal(signal.SIGINT, old[1])
