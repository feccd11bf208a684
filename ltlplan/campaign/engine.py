"""Run a campaign on Dask: :func:`sweep` (``ltlplan sweep CAMPAIGN.yaml``).

* Without a client, a :class:`distributed.LocalCluster` with one single-threaded worker
  process per core is started and stopped; ``scheduler="tcp://HOST:PORT"`` or
  ``client=Client(...)`` uses an existing cluster instead (it is left running).
* Each run is a pure function (:func:`ltlplan.campaign.task.run_row`: mission text + settings +
  seed -> a row); a Dask task runs several (:func:`~ltlplan.campaign.task.run_rows`), about
  half a second of work, sized from the run time measured so far and smaller towards the end
  so that every worker stays busy (:class:`_Chunks`).  Each task has a key of its own (fixed
  for the sweep, new for a --resume: nothing of an interrupted sweep can be reused); the
  mission text is scattered to the workers once.  At most ``window`` tasks are in flight
  (``distributed.as_completed`` refilled as each one finishes), so a campaign of 100,000 runs
  never floods the scheduler or the client's memory.
* Rows are appended to ``runs.csv`` as each task finishes (one write and flush per row, so
  Ctrl-C leaves whole rows); ``resume=True`` skips the run ids already in it.  A task whose
  worker dies is rerun by Dask on another worker; its rows are written once, when its result
  arrives (never twice: the rows written are remembered by run id).  A task lost for good
  (its workers died too often) is split into one task per run, so that only a run that kills
  its worker gets a ``worker-lost`` row.
* At the end (also after Ctrl-C) ``summary.json`` and the plots are written from ``runs.csv``.

Worker processes use one BLAS thread (``OPENBLAS_NUM_THREADS`` and friends, set before they
start; in a worker started without them, :func:`~ltlplan.campaign.task.one_blas_thread` sets it
at the first task): the runs work on small matrices, where BLAS threads only cost time.
"""

from __future__ import annotations

import asyncio
import hashlib
import itertools
import json
import math
import os
import socket
import struct
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

from ..errors import LtlplanError, MissionError
from ..execute.signals import deferred, exit_code_of
from ..report.files import FolderLock, OutputFolderError, atomic_write_text, refuse_inputs_as_outputs
from .results import (RowWriter, columns, read_header, read_rows, summarize, validate_rows,
                      write_plots, write_summary)
from .spec import Campaign, RunSpec, load_campaign
from .task import BLAS_ENV, error_row, run_rows

__all__ = ["sweep", "SweepResult", "SweepInterrupted", "default_out_dir", "cpu_count", "BLAS_ENV",
           "check_workers", "max_local_workers", "WORKERS_PER_CORE"]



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


#: most worker processes of a local cluster, per core this process may use
WORKERS_PER_CORE = 4


def max_local_workers() -> int:
    """The most worker processes ``sweep`` starts on this machine (:data:`WORKERS_PER_CORE` per core)."""
    return WORKERS_PER_CORE * cpu_count()


def check_workers(workers: Any) -> None:
    """Refuse a ``workers`` count that is not a whole number from 1 to :func:`max_local_workers`.

    Raises
    ------
    MissionError
        Naming the limit (exit 2).
    """
    if workers is None:
        return
    limit = max_local_workers()
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= limit:
        raise MissionError(f"--workers must be a whole number from 1 to {limit} "
                           f"({WORKERS_PER_CORE} per core of this machine), got {workers!r}",
                           hint="more processes than that only compete for the same cores; "
                                "for more, start a Dask cluster and pass --scheduler")


#: dask settings of the local cluster: less background work in every process (the event-loop
#: tick, the statistical profiler, work stealing: the window keeps the workers evenly fed), which
#: on a 2-core machine cost about 10 % of a core of CPU time while the runs take 35 ms each
LOCAL_DASK_CONFIG = {
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.profile.enabled": False,
    "distributed.scheduler.work-stealing": False,
    "distributed.admin.system-monitor.interval": "2s",
    # the workers' and nannies' memory checks (psutil): 10 a second by default; our tasks hold
    # a few kB.  Idle 2-worker cluster, measured: background CPU 59 -> 33 ms per second
    "distributed.worker.memory.monitor-interval": "1s",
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
        Most tasks in flight (default: 2 per worker thread, at least 4); a task holds several
        runs, about :data:`TASK_SECONDS` of work.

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
    check_workers(workers)
    if not isinstance(campaign, Campaign):
        campaign = load_campaign(campaign)
    out_dir = Path(out) if out is not None else default_out_dir(campaign)
    refuse_inputs_as_outputs([out_dir] + [out_dir / n for n in OUTPUT_NAMES],
                             [campaign.path, campaign.mission_path])
    if not resume:  # --resume checks the folder's campaign.json and rows itself
        _refuse_strangers(out_dir)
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
        hint = "use another --out folder, or run without --resume to start again"
        old = read_header(csv_path)
        meta = _read_meta(meta_path)
        if old is not None and meta is None:
            raise MissionError(f"--resume: {meta_path} is missing or unreadable, so nothing ties "
                               f"{csv_path} to this campaign", hint=hint)
        if old is not None and (old != header or (meta or {}).get("digest") != campaign.digest):
            raise MissionError(f"--resume: {csv_path} holds the runs of another campaign "
                               f"(or of an earlier version of this one)", hint=hint)
        old_rows = validate_rows(csv_path, campaign)
        done_ids = {r["run_id"] for r in old_rows}
        sat0 = sum(1 for r in old_rows if r.get("satisfied"))
    _write_meta(meta_path, campaign)
    writer = RowWriter(csv_path, header, append=resume)
    todo = (r for r in campaign.runs(skip=done_ids))
    n_todo = campaign.n_runs - len([i for i in done_ids if 0 <= i < campaign.n_runs])

    own: list[Any] = []  # what this call started, closed in this order at the end
    t0 = time.monotonic()
    new = 0
    interrupted: BaseException | None = None
    n_workers = None
    try:
        if n_todo > 0:
            if client is None and scheduler is not None:
                from distributed import Client

                probe_scheduler(scheduler)
                try:
                    client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT:g}s")
                except (OSError, TimeoutError, asyncio.TimeoutError, ValueError, TypeError) as exc:
                    raise MissionError(f"cannot connect to the Dask scheduler at {scheduler}: {exc}",
                                       hint="start one with `dask scheduler` and `dask worker ADDRESS`, "
                                            "or leave out --scheduler to use this machine") from None
                own = [client]
            elif client is None:
                cluster, client = _local_cluster(workers or cpu_count())
                own = [client, cluster]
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
        _close(own)
    rows = sorted(read_rows(csv_path, campaign.keys), key=lambda r: r["run_id"])
    complete = len({r["run_id"] for r in rows}) == campaign.n_runs
    summary = summarize(campaign, rows, complete=complete, wall_time=time.monotonic() - t0,
                        workers=n_workers)
    summary["interrupted"] = interrupted is not None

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


def _close(own: Sequence[Any]) -> None:
    import contextlib
    import io

    # closing prints "stream closed" noise at shutdown on some versions: keep it off the terminal
    with contextlib.redirect_stderr(io.StringIO()):
        for thing in own:
            try:
                thing.close()
            except Exception:  # noqa: BLE001 - shutting down; nothing left to save
                pass


#: largest first message a Dask scheduler sends (its handshake is well under a kilobyte)
_HANDSHAKE_LIMIT = 1 << 20


def probe_scheduler(address: str, timeout: float | None = None) -> None:
    """Check that ``tcp://HOST:PORT`` answers like a Dask scheduler, before a client connects.

    A Dask server speaks first: on a new connection it sends its handshake, a message that
    starts with its length (8 bytes, little-endian).  Something else at the address (a web
    server, which waits for a request; an SSH server, whose banner read as a length is
    enormous) made the client wait for ever or read a length of petabytes ("out of memory").
    Addresses that are not plain ``tcp://`` (``tls://``, ``inproc://``, ...) are left to Dask.

    Raises
    ------
    MissionError
        Nothing listens there, or what listens is not a Dask scheduler (exit 2).
    """
    if not address.startswith("tcp://"):
        return
    timeout = CONNECT_TIMEOUT if timeout is None else timeout
    hint = ("start one with `dask scheduler` and `dask worker ADDRESS` and pass the address "
            "it prints (tcp://HOST:8786 by default), or leave out --scheduler to use this machine")
    host, _, port = address[len("tcp://"):].rpartition(":")
    host = host.strip("[]")
    try:
        port_no = int(port)
    except ValueError:
        raise MissionError(f"--scheduler {address}: no port (write tcp://HOST:PORT)", hint=hint) from None
    try:
        with socket.create_connection((host or "127.0.0.1", port_no), timeout=timeout) as sock:
            sock.settimeout(timeout)
            head = b""
            while len(head) < 8:
                chunk = sock.recv(8 - len(head))
                if not chunk:
                    break
                head += chunk
    except socket.timeout:
        raise MissionError(f"--scheduler {address}: what listens there is not a Dask scheduler "
                           f"(it sent nothing within {timeout:g} s; a Dask scheduler greets first)",
                           hint=hint) from None
    except OSError as exc:
        raise MissionError(f"cannot connect to the Dask scheduler at {address}: {exc.strerror or exc}",
                           hint=hint) from None
    if len(head) < 8 or not 0 < struct.unpack("<Q", head)[0] <= _HANDSHAKE_LIMIT:
        raise MissionError(f"--scheduler {address}: what listens there is not a Dask scheduler "
                           f"(its first bytes {head[:8]!r} are no Dask handshake)", hint=hint)


def _refuse_strangers(out_dir: Path) -> None:
    """Refuse a folder holding a file under a sweep's output names that no sweep wrote.

    A sweep owns the folder's outputs when its ``campaign.json`` (written first) is there and is
    a sweep's; otherwise a ``runs.csv``, ``summary.json`` or plot of that name is the user's and
    would be overwritten.
    """
    if not out_dir.is_dir():
        return
    meta = _read_meta(out_dir / "campaign.json")
    if meta is not None and "digest" in meta:
        return
    strangers = sorted(n for n in OUTPUT_NAMES if (out_dir / n).exists())
    if strangers:
        raise OutputFolderError(
            f"the output folder {out_dir} holds {', '.join(strangers)}, which no sweep of ltlplan "
            f"wrote (no campaign.json of a sweep): the sweep would overwrite them; choose another "
            f"--out, or move them away")


def _read_meta(path: Path) -> dict | None:
    """``campaign.json`` as a mapping, or None when it is missing, unreadable or not one."""
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return meta if isinstance(meta, dict) else None


def _write_meta(path: Path, campaign: Campaign) -> None:
    atomic_write_text(path, json.dumps({"campaign": campaign.name, "digest": campaign.digest,
                                        "runs": campaign.n_runs, "keys": list(campaign.keys),
                                        "mission": str(campaign.mission_path),
                                        "source": campaign.path}, indent=2) + "\n")


#: seconds of work per Dask task: runs are grouped so that a task takes about this long (Dask's
#: own cost per task, ~20 ms on a 2-core machine, is then a few per cent of the work)
TASK_SECONDS = 0.5

#: most runs in one task
MAX_RUNS_PER_TASK = 256


class _Chunks:
    """The runs still to do, handed out as tasks of about :data:`TASK_SECONDS` of work.

    The first tasks hold one run each; from then on a task holds ``TASK_SECONDS / t`` runs, ``t``
    the mean run time measured so far (the rows' ``wall_s``), and towards the end at most
    ``left / (2 * threads)`` runs (``left``: runs not handed out yet), so that the last tasks are
    small and every worker stays busy to the end (guided self-scheduling).  Runs of a task that
    was lost (its workers died) come back one per task (:meth:`retry`), so that one run that
    kills its worker costs only its own row.

    Examples
    --------
    >>> ch = _Chunks(iter(range(100)), 100, threads=2)
    >>> [len(ch.next()) for _ in range(3)]  # nothing measured yet: one run per task
    [1, 1, 1]
    >>> ch.measured(0.05)  # a run takes 50 ms: 10 runs make half a second
    >>> [len(ch.next()) for _ in range(9)]  # smaller towards the end
    [10, 10, 10, 10, 10, 10, 10, 7, 5]
    >>> ch.retry([5, 6]); ch.next(), ch.next(), ch.next()
    ([5], [6], [85, 86, 87, 88])
    >>> [len(ch.next()) for _ in range(8)]
    [3, 2, 2, 1, 1, 1, 1, 0]
    """

    def __init__(self, todo: Iterator[Any], n_todo: int, threads: int,
                 task_seconds: float | None = None) -> None:
        self.todo = todo
        self.left = int(n_todo)
        self.threads = max(1, int(threads))
        # read at construction, not bound at definition: TASK_SECONDS can be changed at run time
        self.task_seconds = float(TASK_SECONDS if task_seconds is None else task_seconds)
        self._again: list[Any] = []
        self._runs = 0
        self._seconds = 0.0

    def measured(self, seconds: float | None) -> None:
        """Record the run time of one finished run."""
        if seconds is not None and math.isfinite(seconds) and seconds >= 0:
            self._runs += 1
            self._seconds += seconds

    def size(self) -> int:
        """Runs in the next task."""
        if self._runs == 0:
            return 1
        mean = max(self._seconds / self._runs, 1e-6)
        size = min(MAX_RUNS_PER_TASK, max(1, math.ceil(self.task_seconds / mean)))
        return max(1, min(size, math.ceil(self.left / (2 * self.threads))))

    def retry(self, runs: Sequence[Any]) -> None:
        """Hand these runs out again, one per task, before the others."""
        self._again.extend(runs)

    def next(self) -> list[Any]:
        """The runs of the next task (empty when every run is handed out)."""
        if self._again:
            return [self._again.pop(0)]
        out = list(itertools.islice(self.todo, self.size()))
        self.left -= len(out)
        return out


def _threads(client) -> int:
    try:
        return sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values()) or 1
    except Exception:  # noqa: BLE001
        return 1


def _run_all(campaign: Campaign, client, todo: Iterator[RunSpec], n_todo: int, writer: RowWriter,
             n_done0: int, sat0: int, progress, window: int | None, t0: float) -> int:
    from distributed import as_completed

    threads = _threads(client)
    # tasks in flight: each worker thread runs one and has the next one waiting
    window = int(window or max(4, 2 * threads))
    # Keys are this sweep's own: a sweep that was interrupted cancels its scattered text and its
    # tasks in flight, and a --resume on the same client right after would otherwise reuse those
    # keys while the scheduler is still forgetting them ("cancelled: lost dependencies").  Within
    # the sweep a task's key stays fixed (a task Dask reruns after a worker died keeps it).
    text = client.scatter(campaign.mission_text, broadcast=True, hash=False)
    name, mpath = campaign.mission_path.stem, str(campaign.mission_path)
    fixed = dict(campaign.fixed)
    prefix = f"ltlplan-runs-{campaign.digest}-{uuid.uuid4().hex[:8]}"
    chunks = _Chunks(todo, n_todo, threads)
    inflight: dict[Any, tuple[Any, list[RunSpec]]] = {}  # key -> (future, its runs)
    # results are gathered in the background as tasks finish (not one blocking round trip each)
    ac = as_completed(with_results=True, raise_errors=False)

    def fill() -> None:
        while len(inflight) < window:
            runs = chunks.next()
            if not runs:
                return
            ids = [r.run_id for r in runs]
            # one key per set of runs in this sweep
            key = f"{prefix}-{ids[0]}-{len(ids)}-{hashlib.sha1(repr(ids).encode()).hexdigest()[:8]}"
            f = client.submit(run_rows, text, name, mpath, [(r.run_id, r.values, r.seed) for r in runs],
                              fixed, key=key)
            inflight[f.key] = (f, runs)
            ac.add(f)

    written: set[int] = set()  # a row is written once, whatever Dask reruns
    new = 0
    sat = sat0
    try:
        fill()
        for fut, res in ac:
            entry = inflight.pop(fut.key, None)
            if entry is None:  # pragma: no cover - a key seen twice
                continue
            runs = entry[1]
            status = fut.status  # before the release (which marks a future "cancelled")
            fut.release()
            if status != "finished" or not isinstance(res, list):
                # e.g. KilledWorker: the task's workers died too often; or a cancelled future
                if len(runs) > 1:  # again one run per task: only a run that kills its worker is lost
                    chunks.retry(runs)
                    fill()
                    continue
                rows = [_lost_row(runs[0], _error_of(status, res))]
            else:
                rows = res
            for row in rows:
                if row["run_id"] in written:  # pragma: no cover - never expected
                    continue
                writer.write(row)
                written.add(row["run_id"])
                new += 1
                sat += bool(row.get("satisfied"))
                if row.get("reason") != "worker-lost":
                    chunks.measured(row.get("wall_s"))
                if progress is not None:
                    dt = time.monotonic() - t0
                    progress(n_done0 + new, n_done0 + n_todo, sat, new / dt if dt > 0 else 0.0)
            fill()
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


def _error_of(status: str, res: Any) -> BaseException:
    """The exception of a failed task (``as_completed(raise_errors=False)`` gives its exc_info)."""
    if isinstance(res, tuple) and len(res) == 3 and isinstance(res[1], BaseException):
        return res[1]
    if isinstance(res, BaseException):
        return res
    return RuntimeError(f"the task ended {status} without rows")


def _lost_row(spec, exc: BaseException) -> dict[str, Any]:
    try:
        text = str(exc)
    except Exception:  # noqa: BLE001 - an exception whose str() fails
        text = repr(exc)
    return {"run_id": spec.run_id, **spec.values, "seed": spec.seed,
            **error_row(3, "worker-lost", f"{type(exc).__name__}: {text}", 0.0)}
