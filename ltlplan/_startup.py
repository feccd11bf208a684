"""Quiet exits for a signal while ``ltlplan`` the command is still being imported."""

from __future__ import annotations

import os
import signal
import sys
from typing import Any

__all__ = ["quiet_early_signals", "end_early_signals", "note_signal", "received_signal", "quiet_unraisable_signals",
           "forget_signals", "pending_signal", "clear_pending", "command_running",
           "set_command_running"]

#: SIGINT / SIGTERM received since the command line started (see :func:`received_signal`)
_received: list[int] = []
#: signals noted and not yet seen to end the run (:func:`ltlplan.execute.signals.raise_pending`)
_pending: list[int] = []
#: True while :func:`ltlplan.cli.main` runs (a signal from the start of the command is the run's)
_command = [False]


def note_signal(signum: int) -> None:
    """Record that ``signum`` arrived (the handlers of the command line and of a run call it)."""
    if not _received:  # the first one is what ends the command
        _received.append(int(signum))
    _pending.append(int(signum))


def received_signal() -> int | None:
    """The first SIGINT / SIGTERM received since :func:`forget_signals`, or None.

    A signal raises ``KeyboardInterrupt`` (or ``SystemExit``) wherever the interpreter is, and
    some libraries turn it into another error: numpy, for one, reports a Ctrl-C during its
    import as ``ImportError: Importing the numpy C-extensions failed``.  The command line's
    error boundary asks this first, so such an error is an interruption (130 / 143), not an
    internal error or bad input.
    """
    return _received[0] if _received else None


def pending_signal() -> int | None:
    """The first signal noted and not yet seen to end the run (:func:`clear_pending`), or None."""
    return _pending[0] if _pending else None


def clear_pending() -> None:
    """The pending signals are being handled (:func:`ltlplan.execute.signals.acknowledge`)."""
    _pending.clear()


def command_running() -> bool:
    """Whether :func:`ltlplan.cli.main` is running (a signal since it started is the run's)."""
    return _command[0]


def set_command_running(running: bool) -> None:
    """:func:`ltlplan.cli.main` starts (``True``) or ends (``False``) a command."""
    _command[0] = bool(running)


def forget_signals() -> None:
    """Start a new command (in-process callers of :func:`ltlplan.cli.main`)."""
    _received.clear()
    _pending.clear()


def _exit_now(signum: int, frame: object) -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(128 + signum)


def quiet_early_signals() -> None:
    """Exit with ``128 + signum`` and print nothing on SIGINT / SIGTERM (not if ignored).

    Only the command line calls this, before anything is written; :func:`ltlplan.cli.main` and
    :mod:`ltlplan.execute.signals` replace the handlers once they run.
    """
    for sig in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(sig) is not signal.SIG_IGN:
            signal.signal(sig, _exit_now)


def terminated(signum: int, frame: object) -> None:
    """SIGTERM: recorded, then ``SystemExit(143)`` (so ``finally`` blocks run)."""
    note_signal(signum)
    sys.exit(128 + signum)


def interrupt(signum: int, frame: object) -> None:
    """SIGINT: recorded, then ``KeyboardInterrupt`` (as Python's default handler)."""
    note_signal(signum)
    raise KeyboardInterrupt


def _quiet_unraisable(unraisable: Any) -> None:
    """``sys.unraisablehook`` that drops the exception of a recorded signal.

    A signal handler that raises inside a callback Python cannot raise from (a weakref callback of
    the import system, a ``__del__``) gets its ``KeyboardInterrupt`` / ``SystemExit`` printed as
    "Exception ignored in ..." with a traceback.  The signal is recorded, and the run or the
    command line ends on it (:func:`ltlplan.execute.signals.raise_pending`), so it is not printed.
    """
    exc = getattr(unraisable, "exc_value", None)
    if isinstance(exc, (KeyboardInterrupt, SystemExit)) and _received:
        return
    _previous_hook(unraisable)


_previous_hook = sys.unraisablehook


def quiet_unraisable_signals() -> None:
    """Install :func:`_quiet_unraisable` (once; other hooks are called for everything else)."""
    global _previous_hook
    if sys.unraisablehook is not _quiet_unraisable:
        _previous_hook = sys.unraisablehook
        sys.unraisablehook = _quiet_unraisable


def end_early_signals() -> None:
    """Hand the signals back once the command line runs: SIGINT raises KeyboardInterrupt, SIGTERM
    raises ``SystemExit(143)`` (so ``finally`` blocks run), until a run installs its own; both
    are recorded (:func:`received_signal`)."""
    if signal.getsignal(signal.SIGINT) in (_exit_now, signal.default_int_handler):
        signal.signal(signal.SIGINT, interrupt)
    if signal.getsignal(signal.SIGTERM) is _exit_now:
        signal.signal(signal.SIGTERM, terminated)
    quiet_unraisable_signals()
