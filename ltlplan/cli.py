"""Command line of ltlplan: ``main(argv=None) -> int`` with one error boundary.

Sub-commands are registered by the stage that owns them, each in a small
``_cli.py`` module with ``register(subparsers)``; the handler returns an exit
code.  ``ltlplan MISSION.yaml [options]`` (no sub-command) runs the main job.

Exit codes: 0 success / mission satisfied, 1 mission ran but not satisfied,
2 bad input, 130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import Sequence

from . import __version__
from .errors import LtlplanError

#: modules that add a sub-command, in the order they are listed in ``--help``
_COMMAND_MODULES = (
    "ltlplan.logic._cli",       # parse
    "ltlplan.automata._cli",    # translate
    "ltlplan.mission._cli",     # schema, check
    "ltlplan.planning._cli",    # plan
    "ltlplan._run_cli",         # run (also the default: ltlplan MISSION.yaml)
)

EXIT_OK, EXIT_UNSATISFIED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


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
        epilog="exit codes: 0 ok/satisfied, 1 ran but not satisfied, 2 bad input, 130 interrupted",
    )
    parser.add_argument("--version", action="version", version=f"ltlplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMAND_MODULES:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:  # a stage not built yet
            if exc.name != name:
                raise
            continue
        mod.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code.

    Examples
    --------
    >>> main(["--version"])  # doctest: +SKIP
    ltlplan 0.1.0
    """
    # ltlplan works on small matrices: BLAS threads only add overhead, and on a busy machine a
    # 4x4 expm took 14 ms instead of 0.03 ms (3x slower missions).  Only effective before numpy
    # is first imported; the user's own setting wins.
    import os

    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    known = set(parser._subparsers._group_actions[0].choices) if parser._subparsers else set()
    # `ltlplan MISSION.yaml ...` is `ltlplan run MISSION.yaml ...`
    if args_list and not args_list[0].startswith("-") and args_list[0] not in known and "run" in known:
        args_list.insert(0, "run")
    args = parser.parse_args(args_list)
    if not getattr(args, "handler", None):
        parser.print_help()
        return EXIT_OK if not args_list else EXIT_BAD_INPUT
    try:
        return int(args.handler(args))
    except KeyboardInterrupt:
        print("ltlplan: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except LtlplanError as exc:
        print(f"ltlplan: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:  # pragma: no cover - `ltlplan ... | head`
        return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
