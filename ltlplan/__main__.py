"""``python -m ltlplan``: the command line (:func:`ltlplan.cli.main`).

SIGINT and SIGTERM before the command line is running (while it is imported) exit with 130 /
143 and no traceback; once it runs, :mod:`ltlplan.execute.signals` takes over.
"""

import signal
import sys


if __name__ == "__main__":  # pragma: no cover
    # ltlplan imported by someone else first (argv[0] was not the command's): no quiet handler
    # yet.  SIGTERM from here raises SystemExit(143) and SIGINT KeyboardInterrupt, both recorded,
    # so that an error a library makes of them (numpy's ImportError), or an exception lost in a
    # callback, is still exit 143 / 130 (ltlplan.cli's error boundary and the run's monitor ask).
    from ._startup import interrupt, quiet_unraisable_signals, received_signal, terminated

    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, terminated)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, interrupt)
    quiet_unraisable_signals()
    try:
        from .cli import main

        code = main()
    except KeyboardInterrupt:
        code = 130
    except BaseException:
        # a signal that arrived while the command line was imported can come out as another
        # error: raised inside a class body it is "RuntimeError: Error calling __set_name__",
        # inside numpy's import an ImportError; it was recorded, so it is the exit code
        signum = received_signal()
        if signum is None:
            raise
        code = 128 + signum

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
