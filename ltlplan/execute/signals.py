"""SIGINT and SIGTERM during a run: both end it cleanly, with the outputs written.

Inside :func:`handle_signals` (installed by :func:`ltlplan.run` and ``ltlplan run``), SIGINT
raises ``KeyboardInterrupt`` and SIGTERM raises :class:`Terminated` (a ``KeyboardInterrupt``
too), so the same clean-up runs for both; the exit codes are 130 and 143 (128 + the signal
number).  Inside :func:`deferred` (while the output folder is finalised) a signal is held and
re-raised when the block ends, so the folder is never left half-finalised.  Handlers are only
installed in the main thread, and a signal the parent process set to be ignored stays ignored.

Some libraries swallow the exception a handler raises (a Cython extension's module set-up, for
one, discards a ``KeyboardInterrupt`` raised while it is being imported), and a run that goes on
after that would never end.  Every handler records the signal, and :func:`raise_pending`
(called by the run's monitor at every step and between the stages) raises it again.

Examples
--------
>>> with handle_signals():
...     pass
>>> Terminated(15).exit_code
143
"""

from __future__ import annotations

import contextlib
import signal
import threading
from typing import Iterator

from .._startup import clear_pending, command_running, interrupt, note_signal, pending_signal

__all__ = ["Terminated", "handle_signals", "deferred", "exit_code_of", "raise_pending", "acknowledge",
           "stopped_by"]


class Terminated(KeyboardInterrupt):
    """SIGTERM (or another terminating signal) during a run."""

    def __init__(self, signum: int = signal.SIGTERM) -> None:
        super().__init__(f"terminated by signal {signum}")
        self.signum = int(signum)

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def stopped_by(exc: BaseException) -> tuple[str, str]:
    """(reason, what) for an interruption: Ctrl-C or a terminating signal.

    Examples
    --------
    >>> stopped_by(Terminated(15))
    ('terminated', 'terminated by SIGTERM')
    >>> stopped_by(KeyboardInterrupt())
    ('interrupted', 'stopped by the user (Ctrl-C)')
    """
    if isinstance(exc, Terminated):
        try:
            name = signal.Signals(exc.signum).name
        except ValueError:
            name = f"signal {exc.signum}"
        return "terminated", f"terminated by {name}"
    return "interrupted", "stopped by the user (Ctrl-C)"


def exit_code_of(exc: BaseException) -> int:
    """130 for Ctrl-C, ``128 + signum`` for :class:`Terminated`."""
    return exc.exit_code if isinstance(exc, Terminated) else 130


def _raise_terminated(signum, frame):
    note_signal(signum)
    raise Terminated(signum)


def raise_pending() -> None:
    """Raise again a SIGINT / SIGTERM of this run whose exception was swallowed on its way.

    Long loops inside :func:`handle_signals` call it (the run's monitor at every step); it costs
    a list test.  A signal is this run's when it arrived inside the outermost
    :func:`handle_signals` block, or, under the command line, since the command started.  Code
    that handles the interruption calls :func:`acknowledge` first, so that it ends the run once.
    Only the main thread raises (where the handlers run).

    Examples
    --------
    >>> with handle_signals():
    ...     raise_pending()  # no signal arrived: nothing happens
    """
    signum = pending_signal()
    if signum is not None and _main_thread():
        clear_pending()
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Terminated(signum)


def acknowledge() -> None:
    """The interruption is being handled: :func:`raise_pending` does not raise it again."""
    clear_pending()


_depth = [0]  # how deep handle_signals blocks are nested


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def handle_signals() -> Iterator[None]:
    """SIGINT -> ``KeyboardInterrupt``, SIGTERM -> :class:`Terminated` inside the block."""
    if not _main_thread():
        yield
        return
    old_int = signal.getsignal(signal.SIGINT)
    old_term = signal.getsignal(signal.SIGTERM)
    if _depth[0] == 0 and not command_running():
        acknowledge()  # a library caller's earlier signals are not this run's
    _depth[0] += 1
    if old_int is not signal.SIG_IGN:
        signal.signal(signal.SIGINT, interrupt)  # KeyboardInterrupt, and recorded
    if old_term is not signal.SIG_IGN:
        signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old_int if old_int is not None else signal.SIG_DFL)
        signal.signal(signal.SIGTERM, old_term if old_term is not None else signal.SIG_DFL)
        _depth[0] -= 1


@contextlib.contextmanager
def deferred(reraise: bool = True) -> Iterator[list[int]]:
    """Hold SIGINT/SIGTERM inside the block; re-raise the first one after it (``reraise``).

    Yields the list of the signals received (so a caller that is already ending can tell).
    """
    pending: list[int] = []
    if not _main_thread():
        yield pending
        return
    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}

    def hold(signum, frame):
        note_signal(signum)
        pending.append(signum)

    for s, h in old.items():
        if h is not signal.SIG_IGN:
            signal.signal(s, hold)
    try:
        yield pending
    finally:
        for s, h in old.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)
        if reraise and pending:
            if pending[0] == signal.SIGINT:
                raise KeyboardInterrupt
            raise Terminated(pending[0])
