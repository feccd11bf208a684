"""The ``sweep`` sub-command: ``ltlplan sweep CAMPAIGN.yaml [options]``.

Examples
--------
>>> import argparse
>>> p = argparse.ArgumentParser(prog="ltlplan"); sub = p.add_subparsers()
>>> register(sub)
>>> a = p.parse_args(["sweep", "c.yaml", "--workers", "2", "--resume"])
>>> a.campaign, a.workers, a.resume, a.scheduler
('c.yaml', 2, True, None)
>>> ProgressBar.format(50, 200, 45, 12.5)
'  50/200 runs (25%)  satisfied 45 (90%)  12.5 runs/s  ETA 0:12'
"""

from __future__ import annotations

import argparse
import sys
import time

from .._terminal import StatusLine, isatty
from ..campaign.engine import SweepInterrupted, check_workers, sweep
from ..campaign.spec import load_campaign
from ..errors import MissionError
from ..execute.signals import Terminated, exit_code_of, handle_signals
from .options import add_output_command

__all__ = ["register", "handle", "ProgressBar", "summary_text"]


def register(subparsers) -> None:
    """Add the ``sweep`` sub-command."""
    p = add_output_command(
        subparsers, "sweep",
        help="run a campaign: one mission over many initial states, seeds and parameters (Dask)",
        description=("Run every run of a campaign file on Dask (by default a local cluster with "
                     "one worker process per core, started and stopped here), append a row per "
                     "run to runs.csv as runs finish, and write summary.json and the plots."),
        exit_codes=("0 every run satisfied, 1 some run not satisfied, 2 bad input "
                    "(campaign or mission file), 130 interrupted (runs.csv holds the finished runs; "
                    "--resume continues)"),
        input_name="campaign", input_metavar="CAMPAIGN.yaml", input_help="the campaign file",
        out_default="campaign")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the local cluster (default: the number of cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="use an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (left running)")
    p.add_argument("--resume", action="store_true",
                   help="keep the runs already in DIR/runs.csv and run only the others")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar and no summary table")
    p.set_defaults(handler=handle)


class ProgressBar(StatusLine):
    """One line on a terminal: runs done, satisfied so far, runs/s, ETA (rewritten with ``\\r``)."""

    def __init__(self, stream) -> None:
        super().__init__(stream)
        self._last = 0.0

    @staticmethod
    def format(done: int, total: int, satisfied: int, rate: float) -> str:
        pct = 100.0 * done / total if total else 100.0
        spct = 100.0 * satisfied / done if done else 0.0
        eta = (total - done) / rate if rate > 0 else None
        eta_s = "?" if eta is None else (f"{int(eta // 3600)}:{int(eta % 3600 // 60):02d}:{int(eta % 60):02d}"
                                         if eta >= 3600 else f"{int(eta // 60)}:{int(eta % 60):02d}")
        return (f"  {done}/{total} runs ({pct:.0f}%)  satisfied {satisfied} ({spct:.0f}%)  "
                f"{rate:.1f} runs/s  ETA {eta_s}")

    def __call__(self, done: int, total: int, satisfied: int, rate: float) -> None:
        now = time.monotonic()
        if now - self._last < 0.1 and done < total:
            return
        self._last = now
        self.show(self.format(done, total, satisfied, rate))


def handle(args: argparse.Namespace) -> int:
    """Run the campaign named on the command line; return the exit code (SIGINT 130, SIGTERM 143:
    runs.csv then holds the runs that finished)."""
    try:
        with handle_signals():
            return _handle(args)
    except Terminated as exc:  # before or after the sweep itself
        print(f"ltlplan: {exc}", file=sys.stderr)
        return exit_code_of(exc)


def _handle(args: argparse.Namespace) -> int:
    if args.workers is not None and args.scheduler is not None:
        raise MissionError("--workers and --scheduler cannot be used together",
                           hint="--workers sizes the local cluster; an existing cluster has its own workers")
    check_workers(args.workers)
    campaign = load_campaign(args.campaign)
    show = (not args.quiet) and isatty(sys.stderr)
    bar = ProgressBar(sys.stderr) if show else None
    if not args.quiet:
        where = args.scheduler or f"a local cluster of {args.workers or 'one worker per core'}" + (
            " workers" if args.workers else "")
        print(f"campaign {campaign.name}: {campaign.n_runs} runs of {campaign.mission_path.name} "
              f"on {where}", file=sys.stderr)
    try:
        result = sweep(campaign, out=args.out, workers=args.workers, scheduler=args.scheduler,
                       resume=args.resume, progress=bar, plots=not args.no_plots)
    except SweepInterrupted as exc:
        if bar is not None:
            bar.clear()
        s = exc.result.summary
        what = "interrupted" if exc.exit_code == 130 else "terminated"
        print(f"ltlplan: {what} after {s['runs']} of {s['runs_planned']} runs; "
              f"{exc.result.out_dir}/runs.csv holds them (--resume continues)", file=sys.stderr)
        return exc.exit_code
    finally:
        if bar is not None:
            bar.clear()
    s = result.summary
    if not args.quiet:
        print(summary_text(s), file=sys.stdout)
        print(f"outputs: {result.out_dir}/", file=sys.stdout)
    else:
        print(f"{s['satisfied']}/{s['runs']} satisfied", file=sys.stdout)
    return result.exit_code


def summary_text(s: dict) -> str:
    """A few lines about a finished campaign (from ``summary.json``).

    Examples
    --------
    >>> print(summary_text({"runs": 10, "runs_planned": 10, "satisfied": 9, "rate": 0.9,
    ...     "rate_wilson95": [0.6, 0.98], "failures": {"timeout": 1}, "worst": [
    ...     {"run_id": 3, "reason": "timeout", "reproduce": "ltlplan m.yaml --seed 1"}],
    ...     "wall_time": 2.0}))
    10/10 runs: 9 satisfied (90.0%, Wilson 95% interval 60.0-98.0%) in 2.0 s
      failures: timeout 1
      worst run 3 (timeout): ltlplan m.yaml --seed 1
    """
    rate = s.get("rate")
    lo, hi = s.get("rate_wilson95") or (0.0, 1.0)
    wall = s.get("wall_time")
    lines = [f"{s['runs']}/{s['runs_planned']} runs: {s['satisfied']} satisfied"
             + (f" ({100 * rate:.1f}%, Wilson 95% interval {100 * lo:.1f}-{100 * hi:.1f}%)" if rate is not None else "")
             + (f" in {wall:.1f} s" if wall is not None else "")]
    if s.get("failures"):
        lines.append("  failures: " + ", ".join(f"{k} {v}" for k, v in s["failures"].items()))
    for w in s.get("worst", [])[:3]:
        if w.get("reason") != "satisfied":
            lines.append(f"  worst run {w['run_id']} ({w['reason']}): {w['reproduce']}")
    return "\n".join(lines)
