"""What the sub-commands share: the output-folder options, ``--set`` / ``--seed``, the mission
they name loaded with its overrides, the output folder's checks, printing that survives a closed
pipe, and the text of an operating-system error.

Examples
--------
>>> import argparse
>>> p = argparse.ArgumentParser(prog="ltlplan"); sub = p.add_subparsers()
>>> q = sub.add_parser("check"); add_override_options(q)
>>> p.parse_args(["check", "--seed", "2", "--set", "a.b=1"]).overrides
['a.b=1']
"""

from __future__ import annotations

import argparse
import errno
import os
import sys
from pathlib import Path
from types import SimpleNamespace

from ..errors import OutputError
from ..mission.loader import load_mission
from ..mission.model import Mission
from ..mission.overrides import parse_override
from ..report.files import OutputWriter

__all__ = ["add_output_command", "add_override_options", "load_with_overrides",
           "check_output_folder", "record_failure", "describe_os_error", "Out"]


def add_output_command(subparsers, name: str, *, help: str, description: str, exit_codes: str,
                       input_name: str, input_metavar: str, input_help: str,
                       out_default: str) -> argparse.ArgumentParser:
    """A sub-command that reads one input file and writes an output folder (``run``, ``sweep``):
    the input, ``--out DIR`` and ``--no-plots``; ``exit_codes`` ends the help text.

    Examples
    --------
    >>> p = argparse.ArgumentParser(prog="ltlplan"); sub = p.add_subparsers()
    >>> q = add_output_command(sub, "go", help="h", description="d", exit_codes="0 ok",
    ...                        input_name="thing", input_metavar="T.yaml", input_help="t",
    ...                        out_default="thing")
    >>> a = p.parse_args(["go", "x.yaml", "--out", "o", "--no-plots"])
    >>> a.thing, a.out, a.no_plots, q.epilog
    ('x.yaml', 'o', True, 'exit codes: 0 ok')
    """
    p = subparsers.add_parser(name, help=help, description=description, epilog=f"exit codes: {exit_codes}")
    p.add_argument(input_name, metavar=input_metavar, help=input_help)
    p.add_argument("--out", metavar="DIR", default=None,
                   help=f"output folder (default: ltlplan-out/<{out_default} name>/)")
    p.add_argument("--no-plots", action="store_true", help="do not draw the PNG plots")
    return p


def load_with_overrides(args: argparse.Namespace) -> Mission:
    """The mission named on the command line with its ``--set`` and ``--seed`` applied (through
    the loader's checks); notes (dropped parameters) are printed to stderr."""
    overrides = [parse_override(s) for s in getattr(args, "overrides", None) or []]
    mission = load_mission(args.mission, overrides=overrides, seed=getattr(args, "seed", None))
    for note in getattr(mission, "notes", ()):
        print(f"ltlplan: note: {note}", file=sys.stderr)
    return mission


def add_override_options(p) -> None:
    """``--seed`` and ``--set`` for commands other than ``run`` (``check``, ``plan``)."""
    p.add_argument("--seed", type=int, default=None,
                   help="seed of the controller's random numbers (an integer >= 0)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a setting as for `run` (checked like the file)")


def check_output_folder(out: Path, flag: str = "--out") -> None:
    """Refuse an output folder that cannot be used, before anything runs (exit 2).

    It is created if missing; a file in its place or on its path, a folder that cannot be
    created or written to (permissions, read-only file system) is an :class:`OutputError`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "a-file"; _ = f.write_text("x")
    >>> check_output_folder(f)
    Traceback (most recent call last):
    ...
    ltlplan.errors.OutputError: --out ...a-file: this is an existing file, not a folder; give the name of a folder
    """
    shown = f"{flag} {out}"
    if out.exists() and not out.is_dir():
        raise OutputError(f"{shown}: this is an existing file, not a folder; give the name of a folder",
                          path=str(out))
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise OutputError(f"{shown}: {parent} is a file, so no folder can be made under it",
                                  path=str(out))
            break
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{shown}: cannot create the folder: {describe_os_error(exc)}", path=str(out)) from None
    probe = out / f".ltlplan-write-test-{os.getpid()}"
    try:
        with open(probe, "wb") as fh:
            fh.write(b"x")
    except OSError as exc:
        why = describe_os_error(exc)
        if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
            why = f"the folder is not writable ({exc.strerror})"
        raise OutputError(f"{shown}: cannot write there: {why}", path=str(out)) from None
    finally:
        try:
            probe.unlink()
        except OSError:
            pass


def record_failure(out: Path, mission_path: str, exc: BaseException) -> None:
    """When the mission is refused before it runs and the output folder already exists, its
    ``report.json`` says so (``complete: false``, ``reason: error``) instead of describing an
    earlier run.  Nothing is created otherwise."""
    if not out.is_dir():
        return
    stem = Path(str(mission_path)).stem
    try:
        OutputWriter(out, inputs=[mission_path]).fail(SimpleNamespace(name=stem, path=str(mission_path)),
                               f"{type(exc).__name__}: {exc}", reason="error")
    except Exception:  # noqa: BLE001 - the error itself is what the user must see
        pass




class Out:
    """Printing that survives a closed pipe: after ``BrokenPipeError`` the stream is dropped
    (redirected to /dev/null) and the run goes on, so its exit code is kept
    (``ltlplan run M -q | true`` exits with the run's code, as report.json says)."""

    def __init__(self) -> None:
        self.broken: set[str] = set()

    def __call__(self, text: str, stream_name: str = "stdout", end: str = "\n") -> None:
        if stream_name in self.broken:
            return
        stream = getattr(sys, stream_name)
        try:
            stream.write(text + end)
            stream.flush()
        except BrokenPipeError:
            self.broken.add(stream_name)
            _drop(stream_name)
        except (OSError, ValueError):  # a closed stream: the report is in the folder anyway
            self.broken.add(stream_name)


def _drop(stream_name: str) -> None:
    """Point ``sys.<stream_name>``'s file descriptor at /dev/null (no error at exit)."""
    try:
        fd = getattr(sys, stream_name).fileno()
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, fd)
        os.close(null)
    except (OSError, ValueError, AttributeError):
        pass


def describe_os_error(exc: OSError) -> str:
    """``[Errno 13] Permission denied: 'x'`` -> ``cannot write 'x': permission denied``-style text.

    Examples
    --------
    >>> import errno
    >>> describe_os_error(OSError(errno.ENOSPC, "No space left on device", "out/report.json"))
    'out/report.json: No space left on device (the file system is full)'
    """
    what = exc.strerror or type(exc).__name__
    where = exc.filename
    extra = {errno.ENOSPC: " (the file system is full)", errno.EROFS: " (the file system is read-only)",
             errno.EACCES: " (check the folder's permissions)", errno.EDQUOT: " (disk quota exceeded)"
             }.get(exc.errno or -1, "")
    if where is None:
        return f"{what}{extra}"
    return f"{where}: {what}{extra}"
