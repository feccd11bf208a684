"""Quiet exits for a signal while ``ltlplan`` the command is still being imported."""

from __future__ import annotations

import os
import signal
import sys

__all__ = ["quiet_early_signals", "end_early_signals", "note_signal", "received_signal",
           "forget_signals"]

#: SIGINT / SIGTERM received since the command line started (see :func:`received_signal`)
_received: list[int] = []


def note_signal(signum: int) -> None:
    """Record that ``signum`` arrived (the handlers of the command line and of a run call it)."""
    if not _received:  # the first one is what ends the command
        _received.append(int(signum))


def received_signal() -> int | None:
    """The first SIGINT / SIGTERM received since :func:`forget_signals`, or None.

    A signal raises ``KeyboardInterrupt`` (or ``SystemExit``) wherever the interpreter is, and
    some libraries turn it into another error: numpy, for one, reports a Ctrl-C during its
    import as ``ImportError: Importing the numpy C-extensions failed``.  The command line's
    error boundary asks this first, so such an error is an interruption (130 / 143), not an
    internal error or bad input.
    """
    return _received[0] if _received else None


def forget_signals() -> None:
    """Start a new command (in-process callers of :func:`ltlplan.cli.main`)."""
    _received.clear()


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


def end_early_signals() -> None:
    """Hand the signals back once the command line runs: SIGINT raises KeyboardInterrupt, SIGTERM
    raises ``SystemExit(143)`` (so ``finally`` blocks run), until a run installs its own; both
    are recorded (:func:`received_signal`)."""
    if signal.getsignal(signal.SIGINT) in (_exit_now, signal.default_int_handler):
        signal.signal(signal.SIGINT, interrupt)
    if signal.getsignal(signal.SIGTERM) is _exit_now:
        signal.signal(signal.SIGTERM, terminated)
