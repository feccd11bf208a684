"""The pipeline of a mission: load -> overrides -> plan -> execute -> report, composed once.

:func:`run` (also ``ltlplan.run`` and ``ltlplan.execute.run``) is the one composition: the
command line (``ltlplan run``), the campaigns' runs (:mod:`ltlplan.campaign.task`) and library
callers all go through it.  Its steps:

1. **load** -- :func:`load`: a mission file (or a :class:`~ltlplan.mission.Mission`) with the
   overrides and the seed applied through the mission file's checks
   (:func:`ltlplan.mission.load_mission`, :func:`ltlplan.mission.settings.apply_overrides`);
   ``simulation.seed: null`` then draws a fresh seed (kept in ``report.json``);
2. **plan** -- :meth:`~ltlplan.execute.runner.Runner.first_plan` (:func:`ltlplan.plan`);
3. **execute** -- :meth:`~ltlplan.execute.runner.Runner.execute`: the stages, replanning, the
   hold phase (:mod:`ltlplan.execute`);
4. **report** -- the output folder (:class:`ltlplan.report.OutputWriter`), written also when
   the run is interrupted or fails.

:func:`write_plan` is ``--plan-only``: load, plan, and the plan's files.

Examples
--------
>>> import ltlplan.pipeline as pipeline
>>> pipeline.run is __import__("ltlplan").run
True
"""

from __future__ import annotations

import dataclasses
import os
import secrets
import time
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from .budget import BudgetExceeded, wall_clock
from .errors import LtlplanError
from .execute import runner as _hooks
from .results.records import MissionInterrupted, MissionResult, Progress, verdict_line
from .execute.runner import Runner
from .execute.signals import acknowledge, deferred, handle_signals, stopped_by
from .mission.loader import load_mission
from .mission.model import Mission
from .mission.settings import apply_overrides
from .report.files import OutputWriter, write_plan_outputs

__all__ = ["run", "load", "write_plan"]


def load(source: Mission | str | os.PathLike, *, overrides: Any = None,
         seed: int | None = None) -> Mission:
    """The mission of a run: ``source`` loaded (a path) with ``overrides`` and ``seed`` applied.

    Parameters
    ----------
    source : Mission or str or path
        A mission, or the path of a mission file (:func:`ltlplan.load_mission`).
    overrides : mapping or sequence of (key, value) pairs, optional
        A mapping is applied to the loaded mission (:func:`ltlplan.execute.apply_overrides`);
        pairs (``--set``, in their order) are applied while the file is loaded
        (:func:`ltlplan.load_mission`).
    seed : int, optional
        The run's seed (``--seed``).

    Raises
    ------
    TypeError
        ``source`` neither a mission nor a path.
    MissionError
        Bad input (the file, an override).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "m.yaml"
    >>> _ = path.write_text("system: {model: paper}\\ninitial_state: [0, 0]\\n"
    ...     "trajectories: {z: {type: constant, point: [1, 0]}}\\n"
    ...     "predicates: {p: {track: z, epsilon: 0.5}}\\nspecification: {cosafe: F p}\\n")
    >>> m = load(path, overrides={"simulation.stage_time": 7}, seed=3)
    >>> m.simulation.stage_time, m.simulation.seed
    (7.0, 3)
    """
    if hasattr(source, "specification"):
        return apply_overrides(source, overrides, seed=seed)
    if not isinstance(source, (str, os.PathLike)):
        raise TypeError(f"run expects a Mission or the path of a mission file, got {type(source).__name__}")
    if overrides is not None and not isinstance(overrides, Mapping):  # --set pairs, in order
        return load_mission(source, overrides=overrides, seed=seed)
    return apply_overrides(load_mission(source), overrides, seed=seed)


def run(mission, *, seed: int | None = None, progress: Callable[[Progress], None] | None = None,
        overrides: Mapping[str, Any] | None = None, out_dir=None, plots: bool = True) -> MissionResult:
    """Run a mission end to end: load, overrides, plan, execute the stages, monitor, hold, report.

    Parameters
    ----------
    mission : Mission or str or path
        A mission, or the path of a mission file (loaded with :func:`ltlplan.load_mission`).
    seed : int, optional
        The run's seed, as ``--seed``: replaces ``simulation.seed`` and every ``seed`` among the
        controller's parameters (see :func:`apply_overrides`).  The seed seeds everything random
        in the run; the same seed gives the same run bit for bit.  With ``simulation.seed: null``
        a fresh seed is drawn and recorded (``report.json``, settings.simulation.seed).
    progress : callable, optional
        Called with a :class:`Progress` about ten times a second of wall time while a
        controller runs, and at the start and end of each segment.
    overrides : mapping, optional
        Settings to replace (see :func:`apply_overrides`), e.g.
        ``{"simulation.stage_time": 20, "controller.params.rtol": 1e-4}``.
    out_dir : str or path, optional
        When given, the outputs (report.json, trace.csv, plots...) are written there, also on
        Ctrl-C (see :func:`ltlplan.report.write_outputs`).
    plots : bool
        Draw the PNG plots when writing outputs.

    Returns
    -------
    MissionResult

    Raises
    ------
    MissionInterrupted
        On Ctrl-C (a ``KeyboardInterrupt``); ``.result`` is the partial result (``complete`` is
        False), already written to ``out_dir`` if one was given.
    NoAcceptingPathError, MissionError, ControllerError
        Bad input, before anything runs.

    Examples
    --------
    >>> import ltlplan
    >>> result = ltlplan.run("missions/paper_example.yaml")  # doctest: +SKIP
    >>> result.satisfied, result.verdict  # doctest: +SKIP
    (True, 'SATISFIED: ...')
    """
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a callable (or None), got {type(progress).__name__}")
    mission = load(mission, overrides=overrides, seed=seed)
    if getattr(mission.simulation, "seed", 0) is None:  # null: fresh entropy, kept in report.json
        mission = dataclasses.replace(mission, simulation=dataclasses.replace(
            mission.simulation, seed=secrets.randbits(31)))
    with handle_signals():
        return _run(mission, progress, out_dir, plots)


def _run(mission, progress, out_dir, plots: bool) -> MissionResult:
    wall0 = time.monotonic()
    writer = None
    if out_dir is not None:
        writer = OutputWriter(out_dir, inputs=getattr(mission, "input_files", None)
                              or [getattr(mission, "path", None)])
        try:
            with deferred():
                writer.start(mission)
        except BaseException:
            writer.release()
            raise
    try:
        return _run_and_write(mission, progress, writer, plots, wall0)
    finally:
        if writer is not None:
            writer.release()


def _run_and_write(mission, progress, writer, plots: bool, wall0: float) -> MissionResult:
    runner = Runner(mission, progress)
    try:
        with wall_clock(getattr(mission.simulation, "wall_time", None)):
            plan = runner.first_plan()
            result = runner.execute(plan, wall0)
    except BudgetExceeded as exc:  # outside a segment (planning, a reference's integration)
        result = runner.result(wall0, satisfied=False, complete=True, reason=exc.reason,
                               detail=str(exc))
    except LtlplanError as exc:  # bad input found once work started: say so in the folder too
        if writer is not None:
            with deferred(reraise=False):
                _fail_quietly(writer, mission, f"{type(exc).__name__}: {exc}", "error",
                              exit_code=int(getattr(exc, "exit_code", 2)))
        raise
    except Exception as exc:  # an internal error (the CLI says "this is a bug"): the folder says so too
        if writer is not None:
            with deferred(reraise=False):
                _fail_quietly(writer, mission, f"internal error: {type(exc).__name__}: {exc}",
                              "internal-error", exit_code=3)
        raise
    except KeyboardInterrupt as exc:
        acknowledge()
        with deferred(reraise=False):
            result = runner.interrupted(exc, wall0)
            if writer is not None:
                writer.write(result, plots=False)
        raise MissionInterrupted(result) from None
    if writer is not None:
        try:
            writer.write(result, plots=plots)
        except OSError as exc:  # full disk, folder removed or made read-only meanwhile
            with deferred(reraise=False):
                _fail_quietly(writer, mission, f"the outputs could not be written: {exc}",
                              "output-error", exit_code=2)
            raise
        except KeyboardInterrupt as exc:
            with deferred(reraise=False):
                reason, what = stopped_by(exc)
                result = dataclasses.replace(
                    result, complete=False, reason=reason,
                    verdict=verdict_line(False, f"{what} while writing the outputs "
                                                f"(the run itself had ended: {result.verdict})",
                                         complete=False))
                writer.write(result, plots=False)
            raise MissionInterrupted(result) from None
    return result


def _fail_quietly(writer, mission, message: str, reason: str, *, exit_code: int | None = None) -> None:
    """Finalise report.json as failed; a folder that cannot be written any more is left as is."""
    try:
        writer.fail(mission, message, reason=reason, exit_code=exit_code)
    except Exception:  # noqa: BLE001 - the original error is the one to report
        pass


def write_plan(mission: Mission, out_dir: str | os.PathLike,
               inputs: Sequence[Any] = ()) -> tuple[Any, dict[str, str]]:
    """``--plan-only``: the plan of ``mission`` and its files in ``out_dir`` (``plan.json``, the
    automata); returns the plan and the files written (name -> description).  ``inputs`` are files the outputs must
    not overwrite."""
    plan = _hooks._plan(mission)
    written = write_plan_outputs(plan, Path(out_dir), inputs=inputs)
    return plan, written
