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

from .._terminal import StatusLine, isatty
from ..errors import LtlplanError
from ..results.records import MissionInterrupted
from ..execute.signals import Terminated, exit_code_of, handle_signals
from ..mission.overrides import parse_override
from ..pipeline import run, write_plan
from ..report.files import default_out_dir, to_jsonable
from ..report.summary import summary_table
from .options import (Out, add_output_command, check_output_folder, load_with_overrides,
                      record_failure)
from .plan import format_plan

__all__ = ["register", "handle", "parse_override", "ProgressLine"]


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
                f"{_stage_words(p)}: {p.stage.source}->{p.stage.target}"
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
            what = f"{_stage_words(p)}: {p.stage.source}->{p.stage.target}" + (f" ({goal})" if goal else "")
        letter = "{" + ",".join(sorted(p.letter)) + "}"
        line = (f"  {what}  t = {p.t:8.2f} s  [{p.t_segment:6.2f}/{p.duration:g} s]  "
                f"events {p.events if p.events is not None else '?':>5}  steps {p.checks:6d}  "
                f"letter {letter}  q = {p.cosafe_state}")
        self.show(line)


def _stage_words(p) -> str:
    """``stage k/N`` (the k-th stage run, of N run and planned), or ``stage SEGMENT``."""
    if getattr(p, "stage_of", None):
        k, n = p.stage_of
        return f"stage {k}/{n}"
    return f"stage {p.segment}"


def handle(args: argparse.Namespace) -> int:
    """Run the mission named on the command line; return the exit code.

    SIGINT and SIGTERM at any point end it with 130 / 143 (the output folder, once the run has
    started, says ``"complete": false``); a closed stdout keeps the run's exit code.
    """
    say = Out()
    try:
        with handle_signals():
            return _handle(args, say)
    except Terminated as exc:
        say(f"ltlplan: {exc}", "stderr")
        return exit_code_of(exc)


def _handle(args: argparse.Namespace, say: Out) -> int:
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
        plan, written = write_plan(mission, out, inputs=[args.mission, *mission.input_files])
        if args.json:
            say(json.dumps(to_jsonable(plan.to_dict()), indent=2))
        elif not args.quiet:
            say(format_plan(plan))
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
