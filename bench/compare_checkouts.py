"""Run every mission in two checkouts of ltlplan and compare the runs.

A refactoring must leave behaviour unchanged: the same verdict, the same number of events and
solver steps in every stage, and the same trace. This script runs each mission with
``python -m ltlplan run MISSION --no-plots --json`` in each checkout (a subprocess whose working
directory is the checkout, so each imports its own ``ltlplan``), then prints one row per mission:

- the verdict (exit code) of both runs,
- the events and solver steps, totalled and per stage (``=`` when every stage agrees),
- the largest absolute difference between the two ``trace.csv`` files over every numeric column
  (``inf`` when the traces have a different number of rows or columns),
- ``ok`` when the verdicts, events and steps agree and the trace difference is at most ``--tol``.

It exits 1 when any row is not ``ok``, 0 otherwise.

Usage (from anywhere)::

    python bench/compare_checkouts.py OLD_DIR NEW_DIR                # missions/ and test missions
    python bench/compare_checkouts.py OLD NEW --missions missions/paper_example.yaml
    python bench/compare_checkouts.py OLD NEW --jobs 2 --tol 1e-9

A baseline checkout of a commit: ``git worktree add /tmp/base <commit>``. The mission paths are
relative to the checkouts (both must contain them); by default the missions are every
``missions/*.yaml`` and ``tests/execute/missions/*.yaml`` of OLD_DIR.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class RunResult:
    """What one run of a mission in one checkout produced."""

    exit_code: int
    events: list[int] = field(default_factory=list)
    steps: list[int] = field(default_factory=list)
    header: list[str] = field(default_factory=list)
    rows: list[list[str]] = field(default_factory=list)
    error: str = ""


def run_mission(checkout: Path, mission: str, python: str, timeout: float) -> RunResult:
    """Run ``mission`` (a path relative to ``checkout``) in ``checkout`` and read its outputs."""
    with tempfile.TemporaryDirectory(prefix="ltlplan-compare-") as out:
        env = dict(os.environ)
        env["PYTHONPATH"] = str(checkout)
        cmd = [python, "-m", "ltlplan", "run", mission, "--no-plots", "--quiet", "--out", out]
        try:
            proc = subprocess.run(cmd, cwd=checkout, env=env, capture_output=True, text=True,
                                  timeout=timeout)
        except subprocess.TimeoutExpired:
            return RunResult(exit_code=-1, error=f"timed out after {timeout:g} s")
        res = RunResult(exit_code=proc.returncode)
        report = Path(out) / "report.json"
        if report.is_file():
            data = json.loads(report.read_text(encoding="utf-8"))
            for st in data.get("stages", []):
                res.events.append(int(st.get("events") or 0))
                res.steps.append(int(st.get("solver_steps") or 0))
        else:
            res.error = (proc.stderr.strip().splitlines() or ["no report.json"])[-1]
        trace = Path(out) / "trace.csv"
        if trace.is_file():
            with trace.open(newline="", encoding="utf-8") as fh:
                table = list(csv.reader(fh))
            if table:
                res.header, res.rows = table[0], table[1:]
        return res


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def trace_difference(a: RunResult, b: RunResult) -> float:
    """Largest absolute difference over the numeric cells of two traces (inf if shapes differ).

    Non-numeric cells (phase names) must be equal, or the difference is inf.
    """
    if a.header != b.header or len(a.rows) != len(b.rows):
        return math.inf
    worst = 0.0
    for ra, rb in zip(a.rows, b.rows):
        if len(ra) != len(rb):
            return math.inf
        for ca, cb in zip(ra, rb):
            if ca == cb:
                continue
            fa, fb = _number(ca), _number(cb)
            if fa is None or fb is None:
                return math.inf
            if math.isnan(fa) and math.isnan(fb):
                continue
            worst = max(worst, abs(fa - fb))
    return worst


def _default_missions(old: Path) -> list[str]:
    found = sorted(old.glob("missions/*.yaml")) + sorted(old.glob("tests/execute/missions/*.yaml"))
    return [str(p.relative_to(old)) for p in found]


def _per_stage(a: list[int], b: list[int]) -> str:
    if a == b:
        return f"{sum(a)} ="
    return f"{sum(a)} -> {sum(b)} ({a} -> {b})"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path, help="the checkout before the change")
    ap.add_argument("new", type=Path, help="the checkout after the change")
    ap.add_argument("--missions", nargs="+", help="mission paths relative to the checkouts")
    ap.add_argument("--tol", type=float, default=1e-9,
                    help="largest trace difference still 'ok' (default 1e-9)")
    ap.add_argument("--jobs", type=int, default=2, help="runs at once (default 2)")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per run (default 600)")
    ap.add_argument("--python", default=sys.executable,
                    help="the interpreter that has ltlplan's dependencies (default: this one)")
    args = ap.parse_args(argv)
    old, new = args.old.resolve(), args.new.resolve()
    missions = args.missions or _default_missions(old)
    if not missions:
        ap.error(f"no missions found under {old}")

    jobs = [(m, side) for m in missions for side in (old, new)]
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = {job: pool.submit(run_mission, job[1], job[0], args.python, args.timeout)
                   for job in jobs}
        results = {job: f.result() for job, f in futures.items()}

    width = max(len(m) for m in missions)
    print(f"{'mission':<{width}}  exit      events           steps            max |dtrace|  ok")
    bad = 0
    for m in missions:
        a, b = results[(m, old)], results[(m, new)]
        diff = trace_difference(a, b)
        ok = (a.exit_code == b.exit_code and a.events == b.events and a.steps == b.steps
              and diff <= args.tol and a.error == b.error)
        bad += not ok
        exits = f"{a.exit_code}/{b.exit_code}"
        print(f"{m:<{width}}  {exits:<8}  {_per_stage(a.events, b.events):<15}  "
              f"{_per_stage(a.steps, b.steps):<15}  {diff:<12.3g}  {'ok' if ok else 'DIFFERS'}")
        for side, r in (("old", a), ("new", b)):
            if r.error:
                print(f"    {side}: {r.error}")
    print(f"\n{len(missions) - bad} of {len(missions)} missions unchanged (tolerance {args.tol:g})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
