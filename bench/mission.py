"""Time full mission runs (plan + learn/track every stage + hold + outputs) and print a table.

Usage::

    python bench/mission.py                       # missions/paper_example.yaml, default settings
    python bench/mission.py missions/*.yaml --repeat 3 --peer barrier-lqr --plots

For each mission the learner (the mission's own controller) is timed; ``--peer NAME`` also runs
the same mission with another registered controller (e.g. the model-based ``barrier-lqr``
baseline) in the same process, as a reference point.  Times are wall-clock seconds: ``run`` (plan,
stages, hold, in-process) and ``outputs`` (report, trace, automata, plus the plots with
``--plots``) are the best of ``--repeat`` runs; ``cli`` is one cold ``python -m ltlplan MISSION
--quiet`` in a fresh process (imports and plots included), what a user waits for.  The
simulated-time, event and step columns are from the last run.
Nothing here is asserted: this is a benchmark, not a test.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _one(path: str, controller: str | None, repeat: int, plots: bool) -> dict:
    import ltlplan
    from ltlplan.execute import run

    mission = ltlplan.load_mission(path)
    if controller and controller != mission.controller.name:
        # a different controller does not take the learner's parameters: its defaults
        import dataclasses
        from types import MappingProxyType

        mission = dataclasses.replace(mission, controller=dataclasses.replace(
            mission.controller, name=controller, params=MappingProxyType({})))
    overrides = None
    best_run = best_out = float("inf")
    res = None
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            res = run(mission, overrides=overrides)
            t1 = time.perf_counter()
            from ltlplan.report import write_outputs

            write_outputs(res, d, plots=plots)
            t2 = time.perf_counter()
        best_run = min(best_run, t1 - t0)
        best_out = min(best_out, t2 - t1)
    assert res is not None
    # the user's view: a fresh process, imports included, plots drawn
    import subprocess

    cli = float("nan")
    if controller is None:
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "ltlplan", path, "--out", d, "--quiet"],
                           check=False, stdout=subprocess.DEVNULL)
            cli = time.perf_counter() - t0
    stages = [s for s in res.segments if s.phase == "stage"]
    events = sum(s.stats.get("events") or 0 for s in res.segments)
    steps = sum(s.stats.get("solver_steps") or 0 for s in res.segments)
    sim = (res.segments[-1].t_final - res.segments[0].t0) if res.segments else 0.0
    return {"mission": Path(path).stem, "controller": mission.controller.name,
            "satisfied": res.satisfied, "stages": len(stages), "replans": len(res.replans),
            "sim [s]": sim, "events": events, "steps": steps,
            "ev/step": events / steps if steps else float("nan"),
            "run [s]": best_run, "outputs [s]": best_out, "cli [s]": cli}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("missions", nargs="*", default=[str(ROOT / "missions" / "paper_example.yaml")])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--peer", default=None, help="another registered controller to run as well")
    ap.add_argument("--plots", action="store_true", help="include the PNG plots in the output time")
    args = ap.parse_args(argv)
    from ltlplan.report.summary import format_table

    rows = []
    for path in args.missions:
        for ctrl in [None] + ([args.peer] if args.peer else []):
            r = _one(path, ctrl, args.repeat, args.plots)
            rows.append([r["mission"], r["controller"], "yes" if r["satisfied"] else "NO",
                         str(r["stages"]), str(r["replans"]), f"{r['sim [s]']:.2f}", str(r["events"]),
                         str(r["steps"]), f"{r['ev/step']:.3f}", f"{r['run [s]']:.2f}",
                         f"{r['outputs [s]']:.2f}", f"{r['cli [s]']:.2f}"])
            print(f"done: {r['mission']} / {r['controller']}", file=sys.stderr)
    header = ["mission", "controller", "satisfied", "stages", "replans", "sim [s]", "events",
              "steps", "ev/step", "run [s]", "outputs [s]", "cli [s]"]
    print(format_table(header, rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
