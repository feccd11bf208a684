"""``python -m ltlplan``: the command line (:func:`ltlplan.cli.main`).

SIGINT and SIGTERM before the command line is running (while it is imported) exit with 130 /
143 and no traceback; once it runs, :mod:`ltlplan.execute.signals` takes over.
"""

import signal
import sys


def _terminated(signum, frame):  # pragma: no cover - only before main() installs its own
    sys.exit(128 + signum)


if __name__ == "__main__":  # pragma: no cover
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _terminated)
    try:
        from .cli import main

        code = main()
    except KeyboardInterrupt:
        code = 130
    from ._startup import received_signal

    if code == 130 or received_signal() == signal.SIGINT:
        # A Ctrl-C that interrupted C code running Python source (PyRun_String, as in the module
        # set-up of Cython extensions) leaves CPython's "unhandled KeyboardInterrupt" flag set
        # even though it was handled; under `python -m` the interpreter then ends by killing
        # itself with SIGINT (exit status -2, whatever the code).  A console script is run as
        # a file, whose SystemExit exits with the code directly (tests/test_console_script.py).
        import os

        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)
    sys.exit(code)
