"""The ``run`` sub-command: ``ltlplan [run] MISSION.yaml [options]``.

Examples
--------
>>> import argparse
>>> p = argparse.ArgumentParser(prog="ltlplan"); sub = p.add_subparsers()
>>> register(sub)
>>> a = p.parse_args(["run", "m.yaml", "--seed", "3", "--set", "simulation.stage_time=5"])
>>> a.seed, a.overrides
(3, ['simulation.stage_time=5'])
>>> parse_override("controller.params.rtol=1e-4")
('controller.params.rtol', 0.0001)
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from ._terminal import StatusLine, isatty
from .errors import LtlplanError, OutputError
from .mission.overrides import parse_override

__all__ = ["register", "handle", "parse_override", "ProgressLine", "check_output_folder",
           "load_with_overrides", "add_output_command"]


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


def register(subparsers) -> None:
    """Add the ``run`` sub-command."""
    p = add_output_command(
        subparsers, "run", help="run a mission: plan, learn and track stage by stage, monitor, report",
        description=("Plan the mission, run it stage by stage with its controller while both "
                     "automata read the observed letters, keep it running for the hold time "
                     "after the co-safe part is satisfied, and write the report and plots."),
        exit_codes=("0 satisfied, 1 ran but not satisfied (violation, time-out), "
                    "2 bad input, 130 interrupted (the output folder then has a report with "
                    "\"complete\": false)"),
        input_name="mission", input_metavar="MISSION.yaml", input_help="the mission file",
        out_default="mission")
    p.add_argument("--seed", type=int, default=None,
                   help="seed of the controller's random numbers (an integer >= 0)")
    p.add_argument("--plan-only", action="store_true",
                   help="plan and write plan.json and the automata, do not run")
    p.add_argument("--quiet", "-q", action="store_true",
                   help="no progress display and no table: print the verdict only")
    p.add_argument("--json", action="store_true",
                   help="print report.json (or, with --plan-only, the plan) on stdout")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help=("override a setting, e.g. --set simulation.stage_time=20 "
                         "--set controller.params.exploration.seed=3 (repeatable; KEY is a dotted key "
                         "of the mission file, VALUE is read as YAML and checked like the file)"))
    p.set_defaults(handler=handle)


def load_with_overrides(args: argparse.Namespace):
    """The mission named on the command line with its ``--set`` and ``--seed`` applied (through
    the loader's checks); notes (dropped parameters) are printed to stderr."""
    from .mission.loader import load_mission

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
    import errno
    import os

    from .cli import describe_os_error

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
    from types import SimpleNamespace

    from .report.files import OutputWriter

    if not out.is_dir():
        return
    stem = Path(str(mission_path)).stem
    try:
        OutputWriter(out).fail(SimpleNamespace(name=stem, path=str(mission_path)),
                               f"{type(exc).__name__}: {exc}", reason="error")
    except Exception:  # noqa: BLE001 - the error itself is what the user must see
        pass


class ProgressLine(StatusLine):
    """A one-line progress display on a terminal stream (rewritten in place with ``\\r``)."""

    def __init__(self, stream, n_stages: int | None = None) -> None:
        super().__init__(stream)
        self.n_stages = n_stages
        self._last = 0.0

    def __call__(self, p) -> None:
        now = time.monotonic()
        if p.phase == "done":  # a segment ended: leave one line for it
            what = "hold" if p.segment_phase == "hold" or p.stage is None else \
                f"stage {p.segment}: {p.stage.source}->{p.stage.target}"
            line = (f"  {what}: {p.outcome} at t = {p.t:.2f} s after {p.t_segment:.2f} s, "
                    f"{p.events if p.events is not None else '?'} events / {p.checks} steps")
            self.show(line, keep=True)
            self._last = 0.0
            return
        if now - self._last < 0.1:
            return
        self._last = now
        if p.phase == "hold":
            what = "hold"
        else:
            goal = getattr(p.stage, "goal", None)
            what = f"stage {p.segment}: {p.stage.source}->{p.stage.target}" + (f" ({goal})" if goal else "")
        letter = "{" + ",".join(sorted(p.letter)) + "}"
        line = (f"  {what}  t = {p.t:8.2f} s  [{p.t_segment:6.2f}/{p.duration:g} s]  "
                f"events {p.events if p.events is not None else '?':>5}  steps {p.checks:6d}  "
                f"letter {letter}  q = {p.cosafe_state}")
        self.show(line)


class _Out:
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
    import os

    try:
        fd = getattr(sys, stream_name).fileno()
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, fd)
        os.close(null)
    except (OSError, ValueError, AttributeError):
        pass


def handle(args: argparse.Namespace) -> int:
    """Run the mission named on the command line; return the exit code.

    SIGINT and SIGTERM at any point end it with 130 / 143 (the output folder, once the run has
    started, says ``"complete": false``); a closed stdout keeps the run's exit code.
    """
    from .execute.signals import Terminated, exit_code_of, handle_signals

    say = _Out()
    try:
        with handle_signals():
            return _handle(args, say)
    except Terminated as exc:
        say(f"ltlplan: {exc}", "stderr")
        return exit_code_of(exc)


def _handle(args: argparse.Namespace, say: _Out) -> int:
    from .execute import MissionInterrupted, run
    from .report.files import default_out_dir, to_jsonable, write_plan_outputs
    from .report.summary import summary_table

    out_arg = Path(args.out) if args.out else None
    try:
        mission = load_with_overrides(args)
    except LtlplanError as exc:
        if out_arg is not None:
            record_failure(out_arg, args.mission, exc)
        raise
    out = out_arg if out_arg is not None else default_out_dir(mission)
    check_output_folder(out, "--out" if out_arg is not None else "the default output folder")
    info = "stderr" if args.json else "stdout"

    if args.plan_only:
        from .execute.runner import _plan

        plan = _plan(mission)
        written = write_plan_outputs(plan, out, inputs=[args.mission])
        if args.json:
            say(json.dumps(to_jsonable(plan.to_dict()), indent=2))
        elif not args.quiet:
            try:
                from .planning._cli import format_plan

                say(format_plan(plan))
            except ImportError:  # pragma: no cover - the planning CLI is part of the package
                say(json.dumps(to_jsonable(plan.to_dict()), indent=2))
            say(f"wrote {', '.join(sorted(written))} to {out}/")
        return 0

    show = (not args.quiet) and isatty(sys.stderr) and isatty(sys.stdout)
    line = ProgressLine(sys.stderr) if show else None
    try:
        result = run(mission, progress=line, out_dir=out, plots=not args.no_plots)
    except MissionInterrupted as exc:
        if line is not None:
            line.clear()
        say(exc.result.verdict, "stderr")
        say(f"partial outputs in {out}/ (report.json: \"complete\": false)", "stderr")
        return exc.result.exit_code
    finally:
        if line is not None:
            line.clear()
    if args.json:
        say((out / "report.json").read_text(encoding="utf-8"), end="")
    if not args.quiet:
        say(f"mission {mission.name}: {len(result.segments)} segment(s), "
            f"{len(result.replans)} replan(s), wall time {result.wall_time:.1f} s", info)
        say(summary_table(result), info)
        for w in result.warnings:
            say(f"warning: {w}", info)
        say(f"outputs: {out}/", info)
    say(result.verdict, info if not args.quiet else ("stderr" if args.json else "stdout"))
    return result.exit_code
