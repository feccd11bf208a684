"""Command line of ltlplan: ``main(argv=None) -> int`` with one error boundary.

Each sub-command is a module of this package with ``register(subparsers)``
(:mod:`~ltlplan.cli.parse`, :mod:`~ltlplan.cli.translate`, :mod:`~ltlplan.cli.mission`,
:mod:`~ltlplan.cli.plan`, :mod:`~ltlplan.cli.run`, :mod:`~ltlplan.cli.sweep`); the options they
share are in :mod:`ltlplan.cli.options`.  A handler returns an exit code.  Nothing in the
stages below imports this package.  ``ltlplan MISSION.yaml [options]`` (no sub-command) runs the main job.

Exit codes: 0 success / mission satisfied, 1 mission ran but not satisfied,
2 bad input (``ltlplan: error: ...``), 3 internal error (``ltlplan: internal error: ...``, a bug;
the traceback with ``--debug`` or ``LTLPLAN_DEBUG=1``), 130 interrupted.

:func:`main` is the one error boundary: whatever a handler raises becomes one of these codes
and a message on stderr, never a traceback (unless asked for), and numpy's floating-point
``RuntimeWarning`` lines do not reach stderr (they are shown with ``--debug``).
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback
import warnings
from typing import Sequence

from .. import __version__
from .._startup import end_early_signals, forget_signals, received_signal, set_command_running
from ..errors import LtlplanError
from . import mission, parse, plan, run, sweep, translate
from .options import describe_os_error

__all__ = ["main", "build_parser", "describe_os_error", "EXIT_OK", "EXIT_UNSATISFIED",
           "EXIT_BAD_INPUT", "EXIT_INTERNAL", "EXIT_INTERRUPTED"]

#: the modules that add a sub-command (``register(subparsers)``), in ``--help``'s order:
#: parse, translate, schema and check, plan, run (also the default: ltlplan MISSION.yaml), sweep
_COMMANDS = (parse, translate, mission, plan, run, sweep)

EXIT_OK, EXIT_UNSATISFIED, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


class _Parser(argparse.ArgumentParser):
    """argparse parser whose usage errors exit with code 2 and no traceback (argparse's default)."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered sub-command.

    Examples
    --------
    >>> p = build_parser()
    >>> p.prog
    'ltlplan'
    """
    parser = _Parser(
        prog="ltlplan",
        description=(
            "Turn a temporal-logic mission into a plan and run it with a safe, "
            "intermittent, learning controller.  Run a mission with "
            "'ltlplan MISSION.yaml' (same as 'ltlplan run MISSION.yaml')."
        ),
        epilog=("exit codes: 0 ok/satisfied, 1 ran but not satisfied, 2 bad input, 3 internal error "
                "(a bug), 130 interrupted"),
    )
    parser.add_argument("--version", action="version", version=f"ltlplan {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of an internal error and numpy's warnings "
                             "(also LTLPLAN_DEBUG=1; may be given anywhere on the line)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in _COMMANDS:
        command.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code (never raises, except on ``--debug``).

    Examples
    --------
    >>> main(["--version"])  # doctest: +SKIP
    ltlplan 0.1.0
    >>> main(["parse", "F ("])  # doctest: +SKIP
    2
    """
    # ltlplan works on small matrices: BLAS threads only add overhead, and on a busy machine a
    # 4x4 expm took 14 ms instead of 0.03 ms (3x slower missions).  Only effective before numpy
    # is first imported; the user's own setting wins.
    if argv is not None:  # an in-process caller: a new command (a fresh process forgets nothing:
        forget_signals()  # a signal during its start-up is this command's)
    end_early_signals()
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    args_list = [str(a) for a in (sys.argv[1:] if argv is None else argv)]
    debug = os.environ.get("LTLPLAN_DEBUG", "").strip().lower() not in ("", "0", "false", "no")
    cut = args_list.index("--") if "--" in args_list else len(args_list)
    if "--debug" in args_list[:cut]:
        debug = True
        args_list = [a for a in args_list[:cut] if a != "--debug"] + args_list[cut:]
    with warnings.catch_warnings():
        if not debug:  # overflow/invalid values are handled where they matter (finite checks)
            warnings.simplefilter("ignore", RuntimeWarning)
        set_command_running(True)
        try:
            return _guarded(args_list, debug)
        finally:
            set_command_running(False)


def _guarded(args_list: list[str], debug: bool) -> int:
    """Parse and run with every exception mapped to an exit code and a one-line message; a
    SIGINT / SIGTERM that arrived is the exit code (130 / 143) even when something on its way
    swallowed the KeyboardInterrupt (the module set-up of Cython extensions, such as scipy's,
    drops exceptions raised in it) and the command went on to finish."""
    code = _boundary(args_list, debug)
    signum = received_signal()
    if signum is not None and code not in (EXIT_INTERRUPTED, 143):  # 143: SIGTERM
        _say("ltlplan: interrupted" if signum == 2 else f"ltlplan: terminated by signal {signum}")
        return 128 + signum
    return code


#: options of ``ltlplan`` itself (before any command)
_TOP_OPTIONS = ("-h", "--help", "--version")


def _runs_by_default(args: list[str], known: set[str]) -> bool:
    """Whether the command line names no command and so means ``ltlplan run ...``: its first
    word is a mission (not an option, not a command), or it starts with options of ``run``
    (``ltlplan -q M.yaml``) and no word is a command."""
    if "run" not in known:
        return False
    if not args[0].startswith("-"):
        return args[0] not in known
    return args[0] not in _TOP_OPTIONS and not any(a in known for a in args)


def _boundary(args_list: list[str], debug: bool) -> int:
    """:func:`_guarded` without the check of swallowed signals."""
    try:
        parser = build_parser()
        known = {name for action in parser._actions if isinstance(action, argparse._SubParsersAction)
                 for name in action.choices}
        if not args_list:  # a bare `ltlplan`: how to use it, and a usage error's code
            parser.print_usage(sys.stderr)
            print("ltlplan: error: no mission or command given: try 'ltlplan MISSION.yaml' or "
                  "'ltlplan --help'", file=sys.stderr)
            return EXIT_BAD_INPUT
        if _runs_by_default(args_list, known):
            # `ltlplan MISSION.yaml ...` and `ltlplan -q MISSION.yaml ...` are `ltlplan run ...`
            args_list.insert(0, "run")
        try:
            args = parser.parse_args(args_list)
        except SystemExit as exc:  # usage error (argparse printed it) or --help / --version
            return exc.code if isinstance(exc.code, int) else (EXIT_OK if exc.code is None else EXIT_BAD_INPUT)
        if not getattr(args, "handler", None):
            parser.print_help()
            return EXIT_BAD_INPUT
        return int(args.handler(args))
    except KeyboardInterrupt:
        print("ltlplan: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BaseException as exc:
        code = _after_signal(exc)
        return code if code is not None else _report(exc, debug)


def _after_signal(exc: BaseException) -> int | None:
    """The exit code of an error that a signal caused: 130 / 143, said as an interruption, or
    None when no SIGINT / SIGTERM arrived (or its handler's own exit is what ended the command).

    A signal raises KeyboardInterrupt (or SystemExit) wherever the interpreter is, and a library
    may turn it into another error: numpy reports a Ctrl-C during its import as ``ImportError:
    Importing the numpy C-extensions failed``, which would otherwise read as a bug (exit 3)."""
    signum = received_signal()
    if signum is None or isinstance(exc, SystemExit) and exc.code == 128 + signum:
        return None
    _say("ltlplan: interrupted" if signum == 2 else f"ltlplan: terminated by signal {signum}")
    return 128 + signum


def _report(exc: BaseException, debug: bool) -> int:
    """The exit code of an exception that reached the boundary, said in one line."""
    if isinstance(exc, LtlplanError):
        _say(f"ltlplan: error: {exc}")
        if debug:
            _traceback()
        return int(getattr(exc, "exit_code", EXIT_BAD_INPUT))
    if isinstance(exc, BrokenPipeError):  # pragma: no cover - `ltlplan ... | head`
        return EXIT_OK
    if isinstance(exc, OSError):  # the file system refused (permissions, full disk, not a folder...)
        _say(f"ltlplan: error: {describe_os_error(exc)}")
        if debug:
            _traceback()
        return EXIT_BAD_INPUT
    if isinstance(exc, RecursionError):
        _say("ltlplan: error: the input is nested too deeply for this command (recursion limit)")
        if debug:
            _traceback()
        return EXIT_BAD_INPUT
    if isinstance(exc, MemoryError):
        _say("ltlplan: error: out of memory (the problem is too large for this machine; "
             "try smaller limits)")
        return EXIT_BAD_INPUT
    if isinstance(exc, SystemExit):  # a handler asked to exit
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
    if not isinstance(exc, Exception):  # pragma: no cover - GeneratorExit and the like
        raise exc
    # the boundary: a bug, said in one line
    if debug:
        _traceback()
    text = str(exc).strip().splitlines()
    first = text[0] if text else ""
    _say(f"ltlplan: internal error: {type(exc).__name__}{': ' + first[:300] if first else ''} "
         "(this is a bug; rerun with --debug or LTLPLAN_DEBUG=1 for the traceback and report it)")
    return EXIT_INTERNAL


def _say(text: str) -> None:
    try:
        print(text, file=sys.stderr)
        sys.stderr.flush()
    except (OSError, ValueError):  # pragma: no cover - stderr closed
        pass


def _traceback() -> None:
    try:
        traceback.print_exc(file=sys.stderr)
    except (OSError, ValueError):  # pragma: no cover
        pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
