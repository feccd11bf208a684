"""``trace.csv``: the sampled run, one row per sample.

Columns: ``t``; ``x_<state>`` for each state; ``z_<state>`` (the reference tracked in that
stage); ``u_<input>`` (the applied input; empty where unknown, e.g. the part of a stage cut
short by Ctrl-C); ``stage`` (1-based segment number: the planned stages in the order they ran,
then the hold phase); ``phase`` (``stage`` or ``hold``); ``cosafe_state`` and ``safe_state``
(the automaton states after the last letter read at or before the sample; ``safe_state`` is
empty without a safe part); ``event`` (1 at the sample of an event instant of the intermittent
controller, else 0).  A segment boundary appears twice: as the last row of one segment and
the first row of the next.

Examples
--------
>>> import io
>>> rows = read_trace_csv(io.StringIO("t,x_a,stage,phase,event\\n0,1.5,1,stage,1\\n"))
>>> rows["x_a"].tolist(), rows["phase"].tolist()
([1.5], ['stage'])
"""

from __future__ import annotations

import csv
import io
import os
from typing import IO

import numpy as np

from .atomic import atomic_write_text

__all__ = ["write_trace_csv", "read_trace_csv", "trace_columns", "STRING_COLUMNS"]

#: columns that hold text
STRING_COLUMNS = ("phase", "cosafe_state", "safe_state")


def trace_columns(mission) -> list[str]:
    """The header of ``trace.csv`` for ``mission``."""
    xs = [f"x_{s}" for s in mission.system.state_names]
    zs = [f"z_{s}" for s in mission.system.state_names]
    us = [f"u_{s}" for s in mission.system.input_names]
    return ["t", *xs, *zs, *us, "stage", "phase", "cosafe_state", "safe_state", "event"]


def _num(v: float) -> str:
    return "" if not np.isfinite(v) else f"{v:.12g}"


def write_trace_csv(result, path: str | os.PathLike) -> None:
    """Write the trace of a :class:`~ltlplan.execute.MissionResult` to ``path`` (atomically)."""
    tr = result.trace()
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(trace_columns(result.mission))
    for i in range(len(tr["t"])):
        w.writerow([_num(tr["t"][i]), *(_num(v) for v in tr["x"][i]), *(_num(v) for v in tr["z"][i]),
                    *(_num(v) for v in tr["u"][i]), int(tr["segment"][i]), tr["phase"][i],
                    tr["cosafe_state"][i], tr["safe_state"][i], int(bool(tr["event"][i]))])
    atomic_write_text(path, buf.getvalue())


def read_trace_csv(source: str | os.PathLike | IO[str]) -> dict[str, np.ndarray]:
    """Read ``trace.csv``: column -> array (float, NaN for empty cells; text columns as str)."""
    if hasattr(source, "read"):
        text = source.read()
    else:
        with open(source, encoding="utf-8", newline="") as fh:
            text = fh.read()
    reader = csv.reader(io.StringIO(text))
    header = next(reader)
    rows = list(reader)
    out: dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        col = [r[j] for r in rows]
        if name in STRING_COLUMNS:
            out[name] = np.array(col, dtype=str)
        elif name in ("stage", "event"):
            out[name] = np.array([int(v) for v in col], dtype=int)
        else:
            out[name] = np.array([float(v) if v != "" else np.nan for v in col], dtype=float)
    return out
