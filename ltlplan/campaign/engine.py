"""Run a campaign on Dask: :func:`sweep` (``ltlplan sweep CAMPAIGN.yaml``).

* Without a client, a :class:`distributed.LocalCluster` with one single-threaded worker
  process per core is started and stopped; ``scheduler="tcp://HOST:PORT"`` or
  ``client=Client(...)`` uses an existing cluster instead (it is left running).
* Each run is one pure task (:func:`ltlplan.campaign.task.run_row`: mission text + settings +
  seed -> a row) with a deterministic key.  The mission text is scattered to the workers once.
  At most ``window`` tasks are in flight (``distributed.as_completed`` refilled as each one
  finishes), so a campaign of 100,000 runs never floods the scheduler or the client's memory.
* Rows are appended to ``runs.csv`` as runs finish (one write and flush per row, so Ctrl-C
  leaves whole rows); ``resume=True`` skips the run ids already in it.  A task whose worker
  dies is rerun by Dask on another worker; the row is written once, when its result arrives.
* At the end (also after Ctrl-C) ``summary.json`` and the plots are written from ``runs.csv``.

Worker processes use one BLAS thread (``OPENBLAS_NUM_THREADS`` and friends, set before they
start): the runs work on small matrices, where BLAS threads only cost time.
"""

from __future__ import annotations

import asyncio
import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

from ..errors import LtlplanError, MissionError
from .results import (RowWriter, columns, read_header, read_rows, summarize, write_plots,
                      write_summary)
from .spec import Campaign, load_campaign
from .task import run_row

__all__ = ["sweep", "SweepResult", "SweepInterrupted", "default_out_dir", "cpu_count", "BLAS_ENV"]

#: set for the worker processes (unless already set)
BLAS_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@dataclass(frozen=True)
class SweepResult:
    """What :func:`sweep` returns.

    Attributes
    ----------
    out_dir : Path
    rows : list of dict
        Every row of ``runs.csv`` (also those of earlier, resumed sessions).
    summary : dict
        The content of ``summary.json``.
    complete : bool
        Every run of the campaign has a row.
    new_runs : int
        Runs done in this call.
    """

    out_dir: Path
    rows: list
    summary: dict
    complete: bool
    new_runs: int

    @property
    def exit_code(self) -> int:
        """0 every run satisfied, 1 some run not satisfied (or the campaign incomplete)."""
        if not self.complete:
            return 1
        return 0 if all(r.get("satisfied") for r in self.rows) else 1


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) during :func:`sweep`; ``.result`` holds the partial
    :class:`SweepResult`, ``.cause`` the ``KeyboardInterrupt`` that stopped it."""

    def __init__(self, result: SweepResult, cause: BaseException | None = None) -> None:
        super().__init__("interrupted")
        self.result = result
        self.cause = cause

    @property
    def exit_code(self) -> int:
        """130 for Ctrl-C, 143 for SIGTERM."""
        from ..execute.signals import exit_code_of

        return exit_code_of(self.cause) if self.cause is not None else 130


LOCK_NAME = ".ltlplan-sweep.lock"


def default_out_dir(campaign: Campaign) -> Path:
    """``ltlplan-out/<campaign name>/`` in the current directory."""
    name = "".join(c if (c.isalnum() or c in "-_.") else "_" for c in campaign.name) or "campaign"
    return Path("ltlplan-out") / name


def cpu_count() -> int:
    """Cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


#: dask settings of the local cluster: less background work in every process (the event-loop
#: tick, the statistical profiler, work stealing: the window keeps the workers evenly fed), which
#: on a 2-core machine cost about 10 % of a core of CPU time while the runs take 35 ms each
LOCAL_DASK_CONFIG = {
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.profile.enabled": False,
    "distributed.scheduler.work-stealing": False,
    "distributed.admin.system-monitor.interval": "2s",
}


def _local_cluster(workers: int):
    """A LocalCluster of ``workers`` single-threaded processes on 127.0.0.1, and its client."""
    for var in BLAS_ENV:
        os.environ.setdefault(var, "1")
    import logging

    import dask
    from distributed import Client, LocalCluster

    with dask.config.set(LOCAL_DASK_CONFIG):
        # no dashboard; the scheduler's small HTTP server (health checks) on a free port
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address="127.0.0.1:0", scheduler_kwargs={"dashboard": False},
                               silence_logs=logging.ERROR, host="127.0.0.1")
        try:
            client = Client(cluster)
        except BaseException:
            cluster.close()
            raise
    return cluster, client


def sweep(campaign: Campaign | str | os.PathLike, client: Any = None, *, out: str | os.PathLike | None = None,
          workers: int | None = None, scheduler: str | None = None, resume: bool = False,
          progress: Callable[[int, int, int, float], None] | None = None, plots: bool = True,
          window: int | None = None) -> SweepResult:
    """Run every run of a campaign on Dask and write ``runs.csv``, ``summary.json`` and plots.

    Parameters
    ----------
    campaign : Campaign or path
        A campaign, or a campaign file (loaded and validated with :func:`load_campaign`).
    client : distributed.Client, optional
        Use this cluster (left running).  Default: ``scheduler`` if given, else a
        ``LocalCluster`` of ``workers`` single-threaded processes, started and stopped here.
    out : path, optional
        Output folder (default ``ltlplan-out/<campaign name>/``).
    workers : int, optional
        Worker processes of the local cluster (default: the cores this process may use).
    scheduler : str, optional
        Address of an existing Dask scheduler, e.g. ``"tcp://127.0.0.1:8786"``.
    resume : bool
        Keep the rows already in ``out/runs.csv`` (of the same campaign) and run only the others.
    progress : callable, optional
        ``progress(done, total, satisfied, runs_per_second)`` after each row.
    plots : bool
        Draw ``satisfaction_map.png`` and ``histograms.png``.
    window : int, optional
        Most tasks in flight (default: 4 per worker thread, at least 8).

    Returns
    -------
    SweepResult

    Raises
    ------
    MissionError
        Bad campaign or mission file, or ``resume`` with the rows of another campaign.
    SweepInterrupted
        On Ctrl-C, after the partial results are written (``.result``).

    Examples
    --------
    >>> import ltlplan
    >>> res = ltlplan.sweep("missions/campaigns/paper_example_sweep.yaml", workers=2)  # doctest: +SKIP
    >>> res.summary["rate"], res.summary["rate_wilson95"]  # doctest: +SKIP
    (0.8875, [0.853..., 0.915...])
    """
    if not isinstance(campaign, Campaign):
        campaign = load_campaign(campaign)
    out_dir = Path(out) if out is not None else default_out_dir(campaign)
    from ..report.files import FolderLock, refuse_inputs_as_outputs

    refuse_inputs_as_outputs([out_dir] + [out_dir / n for n in OUTPUT_NAMES],
                             [campaign.path, campaign.mission_path])
    out_dir.mkdir(parents=True, exist_ok=True)
    with FolderLock(out_dir / LOCK_NAME, "sweep"):  # one sweep per output folder
        return _sweep(campaign, client, out_dir, workers, scheduler, resume, progress, plots, window)


#: seconds to try to reach an existing scheduler
CONNECT_TIMEOUT = 10.0

#: seconds to wait for a first worker of an existing cluster before giving up (exit 2)
WAIT_FOR_WORKERS = 30.0

#: the files :func:`sweep` writes
OUTPUT_NAMES = ("runs.csv", "summary.json", "campaign.json", "satisfaction_map.png", "histograms.png")


def _sweep(campaign: Campaign, client, out_dir: Path, workers, scheduler, resume, progress, plots,
           window) -> SweepResult:
    csv_path = out_dir / "runs.csv"
    header = columns(campaign.keys)
    done_ids: set[int] = set()
    sat0 = 0
    meta_path = out_dir / "campaign.json"
    if resume and csv_path.exists():
        old = read_header(csv_path)
        meta = _read_meta(meta_path)
        if old is not None and (old != header or (meta and meta.get("digest") != campaign.digest)):
            raise MissionError(f"--resume: {csv_path} holds the runs of another campaign "
                               f"(or of an earlier version of this one)",
                               hint="use another --out folder, or run without --resume to start again")
        old_rows = read_rows(csv_path, campaign.keys)
        done_ids = {r["run_id"] for r in old_rows}
        sat0 = sum(1 for r in old_rows if r.get("satisfied"))
    _write_meta(meta_path, campaign)
    writer = RowWriter(csv_path, header, append=resume)
    todo = (r for r in campaign.runs(skip=done_ids))
    n_todo = campaign.n_runs - len([i for i in done_ids if 0 <= i < campaign.n_runs])

    own = None
    t0 = time.monotonic()
    new = 0
    interrupted: BaseException | None = None
    n_workers = None
    try:
        if n_todo > 0:
            if client is None and scheduler is not None:
                from distributed import Client

                try:
                    client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT:g}s")
                except (OSError, TimeoutError, asyncio.TimeoutError, ValueError, TypeError) as exc:
                    raise MissionError(f"cannot connect to the Dask scheduler at {scheduler}: {exc}",
                                       hint="start one with `dask scheduler` and `dask worker ADDRESS`, "
                                            "or leave out --scheduler to use this machine") from None
                own = ("client", client)
            elif client is None:
                cluster, client = _local_cluster(workers or cpu_count())
                own = ("cluster", cluster, client)
            if not client.scheduler_info().get("workers"):
                try:  # an existing cluster whose workers are still starting
                    client.wait_for_workers(1, timeout=WAIT_FOR_WORKERS)
                except (TimeoutError, asyncio.TimeoutError, OSError):
                    # asyncio.TimeoutError: distributed's timeouts derive from it, and it is not
                    # the builtin TimeoutError before Python 3.11
                    raise MissionError(f"the Dask scheduler at {scheduler or 'the local cluster'} has no "
                                       f"workers (waited {WAIT_FOR_WORKERS:g} s)",
                                       hint="start some with `dask worker ADDRESS`") from None
            n_workers = len(client.scheduler_info().get("workers", {})) or None
            new = _run_all(campaign, client, todo, n_todo, writer, len(done_ids), sat0, progress,
                           window, t0)
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM under ltlplan's signal handling
        interrupted = exc
    finally:
        writer.close()
        if own is not None:
            _close(own)
    rows = sorted(read_rows(csv_path, campaign.keys), key=lambda r: r["run_id"])
    complete = len({r["run_id"] for r in rows}) == campaign.n_runs
    summary = summarize(campaign, rows, complete=complete, wall_time=time.monotonic() - t0,
                        workers=n_workers)
    summary["interrupted"] = interrupted is not None
    from ..execute.signals import deferred

    with deferred(reraise=interrupted is None):  # a second signal does not tear summary.json
        write_summary(out_dir / "summary.json", summary)
    if plots and interrupted is None:
        try:
            summary["plots"] = write_plots(campaign, rows, out_dir)
        except Exception as exc:  # noqa: BLE001 - the runs and the summary are what matter
            summary["plot_error"] = f"{type(exc).__name__}: {exc}"
        write_summary(out_dir / "summary.json", summary)
    result = SweepResult(out_dir=out_dir, rows=rows, summary=summary, complete=complete, new_runs=new)
    if interrupted is not None:
        raise SweepInterrupted(result, interrupted)
    return result


def _close(own) -> None:
    import contextlib
    import io

    # closing prints "stream closed" noise at shutdown on some versions: keep it off the terminal
    with contextlib.redirect_stderr(io.StringIO()):
        try:
            if own[0] == "client":
                own[1].close()
            else:
                own[2].close()
                own[1].close()
        except Exception:  # noqa: BLE001 - shutting down; nothing left to save
            pass


def _read_meta(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _write_meta(path: Path, campaign: Campaign) -> None:
    from ..report.files import atomic_write_text

    atomic_write_text(path, json.dumps({"campaign": campaign.name, "digest": campaign.digest,
                                        "runs": campaign.n_runs, "keys": list(campaign.keys),
                                        "mission": str(campaign.mission_path),
                                        "source": campaign.path}, indent=2) + "\n")


def _run_all(campaign: Campaign, client, todo, n_todo: int, writer: RowWriter, n_done0: int,
             sat0: int, progress, window: int | None, t0: float) -> int:
    from distributed import as_completed

    try:
        threads = sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
    except Exception:  # noqa: BLE001
        threads = 1
    window = int(window or max(8, 4 * max(threads, 1)))
    text = client.scatter(campaign.mission_text, broadcast=True, hash=True)
    name, mpath = campaign.mission_path.stem, str(campaign.mission_path)
    fixed = dict(campaign.fixed)
    prefix = f"ltlplan-run-{campaign.digest}"

    def submit(spec):
        return client.submit(run_row, text, name, mpath, spec.run_id, spec.values, spec.seed, fixed,
                             key=f"{prefix}-{spec.run_id}")

    inflight: dict[Any, Any] = {}  # key -> (future, RunSpec)
    # results are gathered in the background as tasks finish (not one blocking round trip each)
    ac = as_completed(with_results=True, raise_errors=False)
    for spec in todo:
        f = submit(spec)
        inflight[f.key] = (f, spec)
        ac.add(f)
        if len(inflight) >= window:
            break
    new = 0
    sat = sat0
    try:
        for fut, res in ac:
            entry = inflight.pop(fut.key, None)
            if entry is None:  # pragma: no cover - a key seen twice
                continue
            spec = entry[1]
            if isinstance(res, BaseException) or not isinstance(res, dict):
                # e.g. KilledWorker: the task's workers died too often; or a cancelled future
                row = _lost_row(spec, res if isinstance(res, BaseException) else RuntimeError(repr(res)))
            else:
                row = res
            fut.release()
            writer.write(row)
            new += 1
            sat += bool(row.get("satisfied"))
            if progress is not None:
                dt = time.monotonic() - t0
                progress(n_done0 + new, n_done0 + n_todo, sat, new / dt if dt > 0 else 0.0)
            nxt = next(todo, None)
            if nxt is not None:
                f = submit(nxt)
                inflight[f.key] = (f, nxt)
                ac.add(f)
    finally:
        if inflight:  # Ctrl-C or an error: the runs in flight are dropped (--resume reruns them)
            try:
                client.cancel([f for f, _ in inflight.values()])
            except Exception:  # noqa: BLE001
                pass
        try:
            client.cancel([text])
        except Exception:  # noqa: BLE001
            pass
    return new


def _lost_row(spec, exc: BaseException) -> dict[str, Any]:
    from .task import _error_row

    return {"run_id": spec.run_id, **spec.values, "seed": spec.seed,
            **_error_row(3, "worker-lost", f"{type(exc).__name__}: {exc}", 0.0)}
