"""Campaign throughput: ``ltlplan.sweep`` on a Dask LocalCluster vs ``ltlplan.run`` in a plain loop.

The 400-run grid of the paper example (``missions/campaigns/paper_example_sweep.yaml``) is run

1. in a plain loop in this process (``ltlplan.run`` on each run's mission), the peer;
2. with ``ltlplan.sweep`` on a local cluster of 1 worker process;
3. with ``ltlplan.sweep`` on a local cluster of 2 worker processes.

Every worker (and the loop) is warmed up first (imports, one run), and the clusters are started
before the clock starts: what is timed is the work per run, including Dask's scheduling, the
transfer of each row and the appending to runs.csv.  The table gives runs/s, the speed-up of 2
workers over 1, and the overhead per run of 1 worker against the plain loop.  The rows of the
three are compared (they must be identical but for the wall times).  Besides wall time, the CPU
time of everything involved is summed (this process, and for the sweeps also the worker
processes and the scheduler): on a machine shared with other work, the CPU time per run is the
fairer measure of the overhead, while the speed-up needs the wall time of an idle machine.

Usage (from the repository root)::

    python bench/sweep.py                # the 400 runs (about a minute and a half on 2 cores)
    python bench/sweep.py --grid 10      # a 10 x 10 grid (100 runs) over the same square
    python bench/sweep.py --grid 10 --rounds 4   # 4 x 100 runs, the four ways in turn (shared machine)

The load average is printed before and after: on a shared machine the numbers move with it.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CAMPAIGN = ROOT / "missions" / "campaigns" / "paper_example_sweep.yaml"


def _warm(text: str, name: str) -> bool:
    from ltlplan.campaign.task import run_row

    run_row(text, name, None, -1, {}, 0, {})
    return True


def _loop(campaign, specs) -> tuple[float, list[dict]]:
    from ltlplan.campaign.task import run_row

    _warm(campaign.mission_text, campaign.mission_path.stem)
    t0, c0 = time.perf_counter(), time.process_time()
    rows = [run_row(campaign.mission_text, campaign.mission_path.stem, str(campaign.mission_path),
                    s.run_id, s.values, s.seed, campaign.fixed) for s in specs]
    return time.perf_counter() - t0, time.process_time() - c0, rows


def _plain_run_loop(campaign, specs) -> float:
    """``ltlplan.run`` itself in a loop (no row extraction): the peer named by the issue."""
    import ltlplan
    from ltlplan.campaign.task import prepare

    mission = campaign.load_mission()
    ltlplan.run(mission)
    t0, c0 = time.perf_counter(), time.process_time()
    for s in specs:
        try:
            ltlplan.run(prepare(mission, s.overrides(campaign.fixed), s.seed))
        except ltlplan.LtlplanError:  # an initial state the planner refuses (as in the sweep)
            pass
    return time.perf_counter() - t0, time.process_time() - c0


def _sweep(campaign, n_workers: int, out: Path) -> tuple[float, float, list[dict], dict]:
    import ltlplan
    from ltlplan.campaign.engine import _local_cluster

    cluster, client = _local_cluster(n_workers)  # the local cluster of `ltlplan sweep`
    try:
        client.run(_warm, campaign.mission_text, campaign.mission_path.stem)
        cpu0 = _cpu(client)
        t0 = time.perf_counter()
        res = ltlplan.sweep(campaign, client=client, out=out, plots=False)
        dt = time.perf_counter() - t0
        cpu1 = _cpu(client)
    finally:
        client.close()
        cluster.close()
    parts = {k: cpu1[k] - cpu0[k] for k in cpu0}
    return dt, sum(parts.values()), res.rows, parts


def _cpu(client) -> dict[str, float]:
    """CPU seconds used so far by this process (the client and, in a LocalCluster, the
    scheduler), the worker processes and their nannies."""
    out = {"client+scheduler": time.process_time(),
           "workers": float(sum(client.run(time.process_time).values())), "nannies": 0.0}
    try:
        out["nannies"] = float(sum(client.run(time.process_time, nanny=True).values()))
    except Exception:  # noqa: BLE001 - workers without a nanny
        pass
    if client.run_on_scheduler(os.getpid) != os.getpid():  # a scheduler in another process
        out["client+scheduler"] += client.run_on_scheduler(time.process_time)
    return out


def _strip(rows):
    return sorted(({k: v for k, v in r.items() if k != "wall_s"} for r in rows), key=lambda r: r["run_id"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grid", type=int, default=None, metavar="K",
                    help="a K x K grid instead of the campaign's 20 x 20 (quicker)")
    ap.add_argument("--rounds", type=int, default=1, metavar="R",
                    help="run the four ways R times in turn and sum (fairer on a shared machine)")
    args = ap.parse_args()

    from ltlplan.campaign import load_campaign

    tmpdir = tempfile.TemporaryDirectory(prefix="ltlplan-bench-sweep-")
    path = CAMPAIGN
    if args.grid is not None:  # the same campaign on a coarser K x K grid
        text = CAMPAIGN.read_text().replace("[-2, 2, 20]", f"[-2, 2, {args.grid}]")
        text = text.replace("mission: ../paper_example.yaml", f"mission: {ROOT / 'missions' / 'paper_example.yaml'}")
        path = Path(tmpdir.name) / f"paper_example_sweep_{args.grid}.yaml"
        path.write_text(text)
    campaign = load_campaign(path)
    n = campaign.n_runs
    specs = list(campaign.runs())
    load0 = os.getloadavg()
    print(f"campaign {path.name}: {n} runs x {args.rounds} round(s); {os.cpu_count()} cores; "
          f"load average before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}")
    # --rounds R: the four ways R times in turn, summed (on a shared machine the load then falls
    # on all four alike; CPU times also move with the load, e.g. a busy sibling hyperthread)
    t_run = c_run = t_loop = c_loop = t1 = c1 = t2 = c2 = 0.0
    parts1: dict[str, float] = {}
    parts2: dict[str, float] = {}
    for r in range(args.rounds):
        dt, dc = _plain_run_loop(campaign, specs)
        t_run, c_run = t_run + dt, c_run + dc
        dt, dc, rows_loop = _loop(campaign, specs)
        t_loop, c_loop = t_loop + dt, c_loop + dc
        dt, dc, rows1, p1 = _sweep(campaign, 1, Path(tmpdir.name) / f"w1-{r}")
        t1, c1 = t1 + dt, c1 + dc
        dt, dc, rows2, p2 = _sweep(campaign, 2, Path(tmpdir.name) / f"w2-{r}")
        t2, c2 = t2 + dt, c2 + dc
        for acc, p in ((parts1, p1), (parts2, p2)):
            for k, v in p.items():
                acc[k] = acc.get(k, 0.0) + v
    n = n * args.rounds  # runs per way, all rounds
    tmpdir.cleanup()
    load1 = os.getloadavg()
    same = _strip(rows_loop) == _strip(rows1) == _strip(rows2)
    def mean_run(rows):  # the run's own wall time as measured inside run_row (the rows' wall_s)
        return f"{1000 * sum(r['wall_s'] or 0.0 for r in rows) / len(rows):9.2f}"

    print()
    print(f"| {'how':<38} | {'wall [s]':>8} | {'runs/s':>7} | {'ms/run':>7} | {'CPU ms/run':>10} "
          f"| {'run ms':>9} |")
    print(f"|{'-' * 40}|{'-' * 10}|{'-' * 9}|{'-' * 9}|{'-' * 12}|{'-' * 11}|")
    for name, t, c, rows in (("ltlplan.run in a plain loop", t_run, c_run, None),
                             ("run_row (run + row) in a plain loop", t_loop, c_loop, rows_loop),
                             ("ltlplan.sweep, LocalCluster 1 worker", t1, c1, rows1),
                             ("ltlplan.sweep, LocalCluster 2 workers", t2, c2, rows2)):
        print(f"| {name:<38} | {t:8.2f} | {n / t:7.2f} | {1000 * t / n:7.2f} | {1000 * c / n:10.2f} "
              f"| {mean_run(rows) if rows else '':>9} |")
    print()
    print("CPU ms/run: all processes (client and scheduler, workers, nannies); run ms: the runs' own")
    print("wall time measured inside each run (rows' wall_s).  CPU ms/run by process:")
    for label, parts in (("1 worker", parts1), ("2 workers", parts2)):
        print(f"  {label}: " + ", ".join(f"{k} {1000 * v / n:.2f}" for k, v in parts.items()))
    print()
    w1 = 100 * (t1 - t_run) / t_run
    su = t1 / t2
    print(f"overhead per run, 1 worker vs ltlplan.run in a plain loop (wall): {w1:+.1f} % "
          f"(target <= +15 %: {'met' if w1 <= 15 else 'NOT met'})")
    print(f"speed-up, 2 workers / 1 worker (wall): {su:.2f} "
          f"(target >= 1.7 on 2 cores: {'met' if su >= 1.7 else 'NOT met'})")
    print(f"overhead per run vs ltlplan.run in a plain loop, CPU: 1 worker {100 * (c1 - c_run) / c_run:+.1f} %, "
          f"2 workers {100 * (c2 - c_run) / c_run:+.1f} %")
    print(f"rows identical (loop, 1 worker, 2 workers): {same}")
    print(f"load average after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}"
          + ("\n(the machine was busy before the bench started: its wall-time figures say little; the CPU "
             "figures less affected)" if load0[0] > 1.0 else ""))


if __name__ == "__main__":
    main()
