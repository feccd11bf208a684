"""The output folder of a run, written so that an interruption leaves it consistent.

Every file is written to a temporary name in the same folder and renamed over the final
name (``os.replace`` is atomic), so a file is either the old or the new version, never half
written.  ``report.json`` is written first with ``"complete": false, "reason": "running"``
and rewritten last: a folder whose report says ``running`` was stopped hard, and a report
that says ``complete: true`` describes exactly the files next to it.

One run per folder: while a run writes a folder it holds the lock file ``.ltlplan.lock``
(the process id, host, mission and start time); a second run into the same folder is refused
(exit 2) with the other run named.  A lock whose process is gone (a run killed with SIGKILL) is
taken over.  When a run starts, the files an earlier run left there (those its
``report.json`` lists: :func:`earlier_run_files`) are removed, so the folder holds only the
current run's files; ``report.json`` lists them with sizes and SHA-256 in ``manifest``.
Nothing else is ever removed or overwritten: a folder that holds a file under one of ltlplan's
output names that no earlier run wrote (the user's own ``trace.csv``) is refused (exit 2), and
so is an output path that is one of the run's inputs (the mission file, a ``cosafe_hoa`` file),
before anything is written.

Examples
--------
>>> import json, pathlib, tempfile
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> atomic_write_text(d / "a.txt", "hello")
>>> (d / "a.txt").read_text()
'hello'
>>> sorted(p.name for p in d.iterdir())
['a.txt']
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from ..errors import LtlplanError
from ..logic.printing import formula_text
from .atomic import atomic_write_bytes, atomic_write_text, to_jsonable
from . import plots as figures
from .summary import report_dict
from .trace import write_trace_csv

__all__ = ["OutputWriter", "write_outputs", "write_plan_outputs", "atomic_write_text",
           "atomic_write_bytes", "to_jsonable", "default_out_dir", "OutputFolderError",
           "refuse_inputs_as_outputs", "FolderLock", "LOCK_NAME", "OUTPUT_NAMES", "formula_text",
           "earlier_run_files"]

#: the lock file of a folder being written
LOCK_NAME = ".ltlplan.lock"
#: every file name a run or ``--plan-only`` writes (removed when a new run starts there)
OUTPUT_NAMES = ("report.json", "trace.csv", "plan.json", "automaton.hoa", "automaton.dot",
                "safe_automaton.hoa", "safe_automaton.dot", "states.png", "tracking_error.png",
                "control.png", "critic.png", "automaton.png", "map.png")


class OutputFolderError(LtlplanError):
    """The output folder cannot be used by this run: another run writes it, or an output would
    overwrite an input (exit code 2)."""

    exit_code = 2


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def refuse_inputs_as_outputs(outputs, inputs, *, what: str = "output") -> None:
    """Raise :class:`OutputFolderError` if one of ``outputs`` is one of ``inputs``.

    Examples
    --------
    >>> refuse_inputs_as_outputs(["plan.json"], ["m.yaml"])
    >>> refuse_inputs_as_outputs(["m.yaml"], ["./m.yaml"])
    Traceback (most recent call last):
    ...
    ltlplan.report.files.OutputFolderError: the output m.yaml is the input ./m.yaml: it would be overwritten; write the output elsewhere
    """
    for o in outputs:
        for i in inputs:
            if i is not None and o is not None and _same_file(Path(o), Path(i)):
                raise OutputFolderError(f"the {what} {o} is the input {i}: it would be overwritten; "
                                        "write the output elsewhere")


def _dump(obj: Any) -> str:
    return json.dumps(to_jsonable(obj), indent=2, allow_nan=False) + "\n"


def default_out_dir(mission) -> Path:
    """``ltlplan-out/<mission name>/`` in the current directory."""
    name = "".join(c if (c.isalnum() or c in "-_.") else "_" for c in str(mission.name)) or "mission"
    return Path("ltlplan-out") / name


def _automaton_files(automaton, stem: str, out: Path, written: dict[str, str], problems: list[str]):
    if automaton is None:
        return
    for ext, meth in (("hoa", "to_hoa"), ("dot", "to_dot")):
        try:
            text = getattr(automaton, meth)()
            atomic_write_text(out / f"{stem}.{ext}", text if text.endswith("\n") else text + "\n")
            written[f"{stem}.{ext}"] = f"{stem} ({ext.upper()})"
        except Exception as exc:  # noqa: BLE001 - one export failing must not lose the rest
            problems.append(f"{stem}.{ext} not written: {type(exc).__name__}: {exc}")


def _plan_dict(plan) -> Any:
    if plan is None:
        return None
    try:
        return plan.to_dict()
    except Exception as exc:  # noqa: BLE001
        return {"error": f"plan.to_dict() failed: {type(exc).__name__}: {exc}"}


def write_plan_outputs(plan, out_dir: str | os.PathLike, *, inputs=()) -> dict[str, str]:
    """Write ``plan.json`` and the automata (HOA, DOT) of ``plan``; return name -> description.

    The folder is locked and cleared of an earlier run's files like a run's (see
    :class:`OutputWriter`); its ``report.json`` says ``"reason": "plan-only"``.
    """
    w = OutputWriter(out_dir, inputs=inputs)
    w.acquire()
    try:
        written: dict[str, str] = {}
        problems: list[str] = []
        atomic_write_text(w.out / "plan.json", _dump(_plan_dict(plan)))
        written["plan.json"] = "the plan"
        _automaton_files(plan.cosafe, "automaton", w.out, written, problems)
        _automaton_files(plan.safe, "safe_automaton", w.out, written, problems)
        w.written.update(written)
        report: dict[str, Any] = {
            "complete": True, "reason": "plan-only", "satisfied": None, "exit_code": 0,
            "verdict": "PLANNED: --plan-only (nothing was run)", "plan": _plan_dict(plan)}
        if problems:
            report["output_problems"] = problems
        w._finish(report)
        return dict(written)
    finally:
        w.release()


def _plain_name(name: Any) -> str | None:
    """``name`` if it is a plain file name (no folder part, not ``.``/``..``), else None."""
    if not isinstance(name, str) or not name or name in (".", "..") or "/" in name or "\\" in name \
            or "\0" in name:
        return None
    return name


def earlier_run_files(out: str | os.PathLike) -> set[str]:
    """The files of ``out`` that an earlier run of ltlplan wrote, as its ``report.json`` lists them.

    A ``report.json`` is ltlplan's when it is a JSON object with ``complete``, ``verdict`` and
    ``mission`` or ``manifest`` (a ``--plan-only`` report has no ``mission``).  Its ``manifest`` (and ``files``) name what that run wrote; a report that
    still says ``running`` (a run killed before its end) owns ltlplan's output names
    (:data:`OUTPUT_NAMES`), the only files it can have written.  ``report.json`` itself is
    included.  Without such a report the set is empty: nothing in the folder is ltlplan's.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> (d / "trace.csv").write_text("mine")
    4
    >>> sorted(earlier_run_files(d))
    []
    >>> _ = (d / "report.json").write_text(json.dumps({"complete": True, "verdict": "SATISFIED",
    ...     "mission": {}, "manifest": [{"name": "trace.csv"}], "files": {"report.json": ""}}))
    >>> sorted(earlier_run_files(d))
    ['report.json', 'trace.csv']
    """
    try:
        prev = json.loads((Path(out) / "report.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return set()
    if not isinstance(prev, dict) or not {"complete", "verdict"} <= prev.keys() or not (
            "mission" in prev or "manifest" in prev):
        return set()
    names = {"report.json"}
    if prev.get("reason") == "running":
        names.update(OUTPUT_NAMES)
    for key in ("files", "manifest"):
        entries = prev.get(key) or ()
        if isinstance(entries, dict):
            entries = list(entries)
        if not isinstance(entries, list):
            continue
        for e in entries:
            name = _plain_name(e.get("name") if isinstance(e, dict) else e)
            if name is not None:
                names.add(name)
    return names


class OutputWriter:
    """Writes the outputs of one run into ``out_dir``.

    Parameters
    ----------
    out_dir : str or path
        Created if missing.  Locked from :meth:`start` to :meth:`release`; the files of an
        earlier run there are removed by :meth:`start`; the first thing written is a
        ``report.json`` that says the run is in progress.
    inputs : sequence of path
        The run's input files (the mission): refused as outputs, never removed.
    """

    def __init__(self, out_dir: str | os.PathLike, *, inputs=()) -> None:
        self.out = Path(out_dir)
        self.inputs = [Path(p) for p in inputs if p is not None]
        self.written: dict[str, str] = {}
        self.problems: list[str] = []
        self._locked = False

    # -------------------------------------------------------------- the lock
    @property
    def lock_path(self) -> Path:
        return self.out / LOCK_NAME

    def acquire(self) -> None:
        """Create the folder, take its lock, check the inputs, remove an earlier run's files.

        Raises
        ------
        OutputFolderError
            Another live run holds the folder, or an output path is an input.
        """
        if self._locked:
            return
        refuse_inputs_as_outputs([self.out] + [self.out / n for n in OUTPUT_NAMES], self.inputs,
                                 what="output")
        self.out.mkdir(parents=True, exist_ok=True)
        self._lock = FolderLock(self.lock_path, "run",
                                mission=str(self.inputs[0]) if self.inputs else None)
        self._lock.acquire()
        self._locked = True
        try:
            self._clean()
        except BaseException:
            self.release()
            raise

    def release(self) -> None:
        """Give the folder's lock back (idempotent)."""
        if self._locked:
            self._locked = False
            self._lock.release()

    def _clean(self) -> None:
        """Remove what an earlier run left: only the files its ``report.json`` lists (and temp files).

        Raises
        ------
        OutputFolderError
            The folder holds a file under one of ltlplan's output names that no earlier run of
            ltlplan wrote (a ``report.json`` that is not ltlplan's, a ``trace.csv`` of the
            user's, ...): it would be overwritten.  Nothing has been removed then.
        """
        ours = earlier_run_files(self.out)
        present = {p.name for p in self.out.iterdir() if p.is_file() or p.is_symlink()}
        strangers = sorted((present & set(OUTPUT_NAMES)) - ours)
        if strangers:
            raise OutputFolderError(
                f"the output folder {self.out} holds {', '.join(strangers)}, which no earlier run of "
                f"ltlplan wrote (no report.json of ltlplan lists "
                f"{'it' if len(strangers) == 1 else 'them'}): the run would overwrite "
                f"{'it' if len(strangers) == 1 else 'them'}; choose another --out, or move "
                f"{'it' if len(strangers) == 1 else 'them'} away")
        for name in ours:
            p = self.out / name
            if p.name == LOCK_NAME or any(_same_file(p, i) for i in self.inputs):
                continue  # never the lock, never an input
            try:
                if p.is_file() or p.is_symlink():
                    p.unlink()
            except OSError:
                pass
        for p in self.out.glob(".*.tmp"):
            try:
                p.unlink()
            except OSError:
                pass

    # -------------------------------------------------------------- writing
    def start(self, mission) -> None:
        """Lock and clear the folder and mark the run as in progress."""
        self.acquire()
        atomic_write_text(self.out / "report.json", _dump({
            "complete": False, "reason": "running", "satisfied": False,
            "verdict": "RUNNING: the run has not finished (or was killed)",
            "mission": {"name": mission.name, "path": mission.path}}))

    def fail(self, mission, message: str, *, reason: str = "error",
             exit_code: int | None = None) -> None:
        """Mark the run as ended by an error before it produced results (``reason``: ``error``
        for bad input, exit 2; ``internal-error`` for a bug, exit 3)."""
        if exit_code is None:
            exit_code = 3 if reason == "internal-error" else 2
        took = not self._locked
        if took:  # refused before the run started: never over another live run's folder
            self.acquire()
        try:
            self._fail(mission, message, reason, exit_code)
        finally:
            if took:
                self.release()

    def _fail(self, mission, message: str, reason: str, exit_code: int) -> None:
        self._finish({
            "complete": False, "reason": reason, "satisfied": False, "exit_code": exit_code,
            "verdict": f"ERROR: {message.splitlines()[0] if message else 'error'}",
            "error": message, "mission": {"name": mission.name, "path": mission.path}})

    def write(self, result, *, plots: bool = True) -> dict[str, str]:
        """Write everything for ``result``; ``report.json`` last.  Returns name -> description."""
        out = self.out
        out.mkdir(parents=True, exist_ok=True)
        written: dict[str, str] = {}
        problems: list[str] = []
        write_trace_csv(result, out / "trace.csv")
        written["trace.csv"] = "the sampled run"
        if result.plan is not None:
            atomic_write_text(out / "plan.json", _dump(_plan_dict(result.plan)))
            written["plan.json"] = "the first plan"
        _automaton_files(result.cosafe, "automaton", out, written, problems)
        _automaton_files(result.safe, "safe_automaton", out, written, problems)
        self.written.update(written)
        if plots:
            try:
                drawn = figures.write_plots(result, out, problems)
            except Exception as exc:  # noqa: BLE001 - plots are extras; report the problem
                drawn = {}
                problems.append(f"plots not drawn: {type(exc).__name__}: {exc}")
            written.update(drawn)
            self.written.update(drawn)
        report = report_dict(result)
        report["exit_code"] = getattr(result, "exit_code", None)
        if problems:
            report["output_problems"] = problems
        self.problems = problems
        self._finish(report)
        written["report.json"] = "the report"
        return written

    def _finish(self, report: dict[str, Any]) -> None:
        """Write ``report.json`` with the folder's manifest (the files this run wrote)."""
        files, manifest, other = {}, [], []
        for p in sorted(self.out.iterdir()) if self.out.is_dir() else ():
            if p.name in (LOCK_NAME, "report.json") or p.name.endswith(".tmp") or not p.is_file():
                continue
            if p.name in self.written:
                files[p.name] = self.written[p.name]
                manifest.append({"name": p.name, "bytes": p.stat().st_size, "sha256": _sha256(p)})
            else:
                other.append(p.name)
        files["report.json"] = "the report"
        report["files"] = files
        report["manifest"] = manifest
        if other:
            report["other_files"] = other
        atomic_write_text(self.out / "report.json", _dump(report))
        self.written["report.json"] = "the report"


def _sha256(path: Path) -> str:
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


class FolderLock:
    """One writer per output folder: a lock file with the writer's pid, host and start time.

    :meth:`acquire` creates the file exclusively; a lock left by a process that is gone (on
    this host) is stale and taken over; one held by a live process (also this one) is refused
    with :class:`OutputFolderError`, naming it.  Used by ``ltlplan run`` (``.ltlplan.lock``) and
    ``ltlplan sweep`` (``.ltlplan-sweep.lock``).

    Parameters
    ----------
    path : path
        The lock file (its folder must exist).
    what : str
        What writes the folder, for the message (``"run"``, ``"sweep"``).
    **details
        More to record and show (e.g. ``mission=...``).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with FolderLock(d / ".lock", "sweep"):
    ...     try:
    ...         FolderLock(d / ".lock", "sweep").acquire()
    ...     except OutputFolderError as exc:
    ...         print(str(exc).split(" (")[0])
    the output folder ... is being written by another ltlplan sweep
    >>> (d / ".lock").exists()
    False
    """

    def __init__(self, path: str | os.PathLike, what: str, **details: Any) -> None:
        self.path = Path(path)
        self.what = what
        self.details = details
        self.held = False

    def acquire(self) -> None:
        """Take the lock (see the class); idempotent."""
        if self.held:
            return
        import socket
        import time as _time

        info = {"pid": os.getpid(), "host": socket.gethostname(), **self.details,
                "started": _time.strftime("%Y-%m-%d %H:%M:%S UTC", _time.gmtime())}
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                other = _read_lock(self.path)
                if other is not None and _alive(other):
                    extra = "".join(f", {k} {other.get(k)}" for k in self.details)
                    raise OutputFolderError(
                        f"the output folder {self.path.parent} is being written by another ltlplan "
                        f"{self.what} (pid {other.get('pid')} on {other.get('host')}{extra}, started "
                        f"{other.get('started')}); wait for it to end or choose another --out") from None
                try:  # a stale lock (its writer was killed): take it over
                    os.unlink(self.path)
                except FileNotFoundError:
                    pass
                continue
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(json.dumps(info) + "\n")
            self.held = True
            return
        raise OutputFolderError(f"could not lock the output folder {self.path.parent}")  # pragma: no cover

    def release(self) -> None:
        """Give the lock back (idempotent)."""
        if self.held:
            self.held = False
            try:
                os.unlink(self.path)
            except FileNotFoundError:
                pass

    def __enter__(self) -> "FolderLock":
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _read_lock(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _alive(info: dict) -> bool:
    """Whether the process that wrote a lock still runs (on this host)."""
    import socket

    pid = info.get("pid")
    if not isinstance(pid, int) or pid <= 0:
        return False
    if info.get("host") not in (None, socket.gethostname()):
        return True  # another machine's run: assume it is alive
    if pid == os.getpid():
        return True  # this very process (another writer in it)
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def write_outputs(result, out_dir: str | os.PathLike, *, plots: bool = True) -> dict[str, str]:
    """Write the outputs of a finished (or interrupted) run into ``out_dir``.

    Returns
    -------
    dict
        File name -> what it holds.
    """
    w = OutputWriter(out_dir)
    w.acquire()
    try:
        return w.write(result, plots=plots)
    finally:
        w.release()
