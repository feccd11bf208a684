"""One run of a campaign as a pure function: mission text + settings + seed -> a row of results.

:func:`run_row` runs one; :func:`run_rows` (what a Dask worker executes) several in one task.  It takes only plain values (the mission's
text, not a path, so workers need no shared file system), caches the loaded mission per
process, never writes a file and never raises: bad settings give a row with exit code 2,
an internal error a row with exit code 3 (the message in ``verdict``).

Reasons of a row: those of :class:`~ltlplan.execute.MissionResult` (``satisfied``,
``violation``, ``timeout``, ...), and ``initial-state`` (the run's initial state already
violates the formula at t0 or is outside the safe set: the planner or the controller refused
it, exit code 2 as on the command line), ``no-plan`` (no accepting path), ``bad-input``,
``internal-error``, ``worker-lost`` (the task's worker died too often).

Examples
--------
>>> ROW_COLUMNS[:3]
('exit_code', 'satisfied', 'verdict')
"""

from __future__ import annotations

import time
from typing import Any, Mapping, Sequence

from ..errors import LtlplanError, NoAcceptingPathError
from ..mission.loader import load_mission_text
from ..mission.settings import apply_overrides
from ..pipeline import run

__all__ = ["ROW_COLUMNS", "BLAS_ENV", "prepare", "run_row", "run_rows", "row_of", "reproduce_args",
           "one_blas_thread"]

#: result columns of a row (after the run id, the varied values and the seed)
ROW_COLUMNS = ("exit_code", "satisfied", "verdict", "reason", "t_accept", "min_margin", "max_abs_u",
               "events", "solver_steps", "wall_s")

_MISSIONS: dict[str, Any] = {}  # per worker process: digest -> loaded Mission

#: the variables that set the BLAS libraries' threads (read when numpy is first imported)
BLAS_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")

_BLAS_DONE = False


def one_blas_thread() -> list[str]:
    """Limit the OpenBLAS libraries loaded in this process to one thread, unless one of
    :data:`BLAS_ENV` is set (the user's setting wins); return the libraries changed.

    The runs work on small matrices, where BLAS threads only cost time: on a busy 2-core
    machine a run of the paper example took 1.8 times the CPU time with OpenBLAS's default of
    one thread per core (``expm`` 16 ms a call instead of well under 1 ms).  The local cluster of :func:`ltlplan.sweep`
    and ``dask worker`` with its nanny start their workers with these variables set to 1; a
    worker started otherwise (``dask worker --no-nanny``, a cluster manager) gets the limit
    here, at its first task.  Linux only (the libraries are found in ``/proc/self/maps``);
    elsewhere nothing changes.

    Examples
    --------
    >>> isinstance(one_blas_thread(), list)
    True
    """
    import os

    global _BLAS_DONE
    if _BLAS_DONE or any(os.environ.get(v) for v in BLAS_ENV):
        return []
    _BLAS_DONE = True
    import numpy  # noqa: F401 - load the libraries the runs use, then find them
    import scipy.linalg  # noqa: F401

    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as fh:
            paths = sorted({line.split(None, 5)[-1].strip() for line in fh
                            if "openblas" in line.rsplit("/", 1)[-1].lower()})
    except OSError:  # pragma: no cover - not Linux
        return []
    import ctypes

    changed = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:  # pragma: no cover
            continue
        for name in ("openblas_set_num_threads", "openblas_set_num_threads64_",
                     "scipy_openblas_set_num_threads", "scipy_openblas_set_num_threads64_"):
            fn = getattr(lib, name, None)
            if fn is not None:
                fn(1)
                changed.append(path)
                break
    return changed


def prepare(mission, overrides: Mapping[str, Any], seed: int | None):
    """The mission of one run: ``overrides`` (dotted keys, also ``initial_state.NAME``) and
    ``seed`` (as ``--seed``) applied.

    Examples
    --------
    >>> from ltlplan.mission.loader import load_mission_text
    >>> m = load_mission_text("system: {model: paper}\\ninitial_state: [0, 0]\\n"
    ...     "trajectories: {z: {type: constant, point: [1, 0]}}\\n"
    ...     "predicates: {p: {track: z, epsilon: 0.5}}\\nspecification: {cosafe: F p}\\n")
    >>> m2 = prepare(m, {"initial_state.x2": 0.5, "simulation.stage_time": 7}, seed=3)
    >>> m2.initial_state.tolist(), m2.simulation.stage_time, m2.simulation.seed
    ([0.0, 0.5], 7.0, 3)
    """
    return apply_overrides(mission, dict(overrides), seed=seed)


def _mission(text: str, name: str, path: str | None):
    import hashlib

    digest = hashlib.sha256(text.encode()).hexdigest()
    m = _MISSIONS.get(digest)
    if m is None:
        m = load_mission_text(text, name=name, path=path)
        if len(_MISSIONS) > 8:
            _MISSIONS.clear()
        _MISSIONS[digest] = m
    return m


def row_of(result) -> dict[str, Any]:
    """The result columns (:data:`ROW_COLUMNS`) of a :class:`~ltlplan.execute.MissionResult`."""
    segs = [s for s in result.segments if len(s.t)]
    margins = [s.stats.get("min_safety_margin") for s in segs if s.stats.get("min_safety_margin") is not None]
    maxu = [s.stats.get("max_abs_u") for s in segs if s.stats.get("max_abs_u") is not None]
    t_acc = next((float(s.t) for s in result.steps if s.kind == "accept"), None)
    return {
        "exit_code": int(result.exit_code),
        "satisfied": bool(result.satisfied),
        "verdict": result.verdict,
        "reason": result.reason,
        "t_accept": t_acc,
        "min_margin": float(min(margins)) if margins else None,
        "max_abs_u": float(max(maxu)) if maxu else None,
        "events": int(sum(s.stats.get("events") or 0 for s in result.segments)),
        "solver_steps": int(sum(s.stats.get("solver_steps") or 0 for s in result.segments)),
        "wall_s": float(result.wall_time),
    }


def error_row(code: int, reason: str, message: str, wall: float) -> dict[str, Any]:
    """The result columns of a run that gave no result (``ERROR: message`` as its verdict)."""
    return {"exit_code": code, "satisfied": False, "verdict": f"ERROR: {message}", "reason": reason,
            "t_accept": None, "min_margin": None, "max_abs_u": None, "events": None,
            "solver_steps": None, "wall_s": wall}


def run_row(mission_text: str, mission_name: str, mission_path: str | None, run_id: int,
            values: Mapping[str, Any], seed: int, fixed: Mapping[str, Any]) -> dict[str, Any]:
    """Run one campaign run; return its row (never raises for a bad run).

    Parameters
    ----------
    mission_text, mission_name, mission_path
        The mission file's text, default name and path (the path only for messages).
    run_id : int
    values : mapping
        The varied settings of this run.
    seed : int
        The run's seed (as ``--seed``).
    fixed : mapping
        The campaign's fixed settings.

    Returns
    -------
    dict
        ``run_id``, the values, ``seed`` and :data:`ROW_COLUMNS`.
    """
    t0 = time.monotonic()
    head = {"run_id": int(run_id), **dict(values), "seed": int(seed)}
    overrides = {k: v for k, v in fixed.items() if k != "simulation.seed"}
    overrides.update({k: v for k, v in values.items() if k != "simulation.seed"})
    try:
        result = run(_mission(mission_text, mission_name, mission_path), overrides=overrides,
                     seed=seed)
        return {**head, **row_of(result)}
    except LtlplanError as exc:
        msg = " ".join(str(exc).split())
        # no plan from this run's initial state, or an initial state that already violates the
        # formula or lies outside the safe set: an outcome of the campaign, not a broken one
        reason = "bad-input"
        if isinstance(exc, NoAcceptingPathError):
            reason = "no-plan"
        elif str(getattr(exc, "key", None) or "").startswith("initial_state") or \
                str(getattr(exc, "message", None) or exc).startswith("initial state"):
            reason = "initial-state"
        return {**head, **error_row(int(getattr(exc, "exit_code", 2) or 2), reason, msg,
                                     time.monotonic() - t0)}
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # noqa: BLE001 - a row says what went wrong; the campaign goes on
        return {**head, **error_row(3, "internal-error", f"{type(exc).__name__}: {exc}",
                                     time.monotonic() - t0)}


def run_rows(mission_text: str, mission_name: str, mission_path: str | None,
             runs: Sequence[tuple[int, Mapping[str, Any], int]],
             fixed: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Several runs in one task: :func:`run_row` for each ``(run_id, values, seed)``, in order.

    One Dask task per run costs more than Dask's scheduling is worth for runs of a few tens of
    milliseconds; :func:`ltlplan.campaign.sweep` groups runs into tasks of about half a second.

    Examples
    --------
    >>> text = ("system: {model: paper}\\ninitial_state: [0, 0]\\n"
    ...         "trajectories: {z: {type: constant, point: [1, 0]}}\\n"
    ...         "predicates: {p: {track: z, epsilon: 0.5}}\\nspecification: {cosafe: F p}\\n")
    >>> rows = run_rows(text, "m", None, [(0, {"initial_state.x1": 0.9}, 1),
    ...                                   (1, {"initial_state.x1": "?"}, 2)], {})
    >>> [(r["run_id"], r["seed"], r["reason"]) for r in rows]
    [(0, 1, 'satisfied'), (1, 2, 'bad-input')]
    """
    one_blas_thread()  # once per process: a worker started without OPENBLAS_NUM_THREADS=1
    return [run_row(mission_text, mission_name, mission_path, run_id, values, seed, fixed)
            for run_id, values, seed in runs]


def reproduce_args(mission_path: str, values: Mapping[str, Any], fixed: Mapping[str, Any],
                   seed: int) -> list[str]:
    """The ``ltlplan MISSION --set ... --seed N`` command line that reruns one campaign run.

    Examples
    --------
    >>> reproduce_args("m.yaml", {"initial_state.x1": -0.5}, {"controller.params.rtol": 1e-4}, 7)
    ['ltlplan', 'm.yaml', '--set', 'controller.params.rtol=0.0001', '--set', 'initial_state.x1=-0.5', '--seed', '7']
    """
    args = ["ltlplan", str(mission_path)]
    merged = {k: v for k, v in fixed.items() if k != "simulation.seed"}
    merged.update({k: v for k, v in values.items() if k != "simulation.seed"})
    for k, v in merged.items():
        args += ["--set", f"{k}={_yaml_value(v)}"]
    return args + ["--seed", str(int(seed))]


def _yaml_value(v: Any) -> str:
    """A value as ``--set`` reads it back exactly (YAML; floats by ``repr``)."""
    import json

    if isinstance(v, bool):
        return "true" if v else "false"
    if v is None:
        return "null"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        import yaml

        if isinstance(yaml.safe_load(v), str) and v.strip() == v and v and ":" not in v and "#" not in v:
            return v
        return json.dumps(v)
    return json.dumps(v)
