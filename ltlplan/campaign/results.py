"""The results of a campaign: ``runs.csv`` (appended as runs finish), ``summary.json``, plots.

``runs.csv`` has one row per run: ``run_id``, one column per varied key (named by the key),
``seed``, then :data:`~ltlplan.campaign.task.ROW_COLUMNS`.  Each row is written with one
``write`` and flushed, so after Ctrl-C or a crash the file holds whole rows (a torn last line,
if the machine itself died, is dropped by :func:`read_rows`).  Numbers are written so that they
read back exactly (``repr``); an empty cell is "none" (e.g. no acceptance time).

Examples
--------
>>> wilson_interval(8, 10)
(0.49016..., 0.94331...)
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from ..errors import MissionError
from ..mission.yamlsafe import read_text_file
from ..report.files import atomic_write_text, to_jsonable
from ..report.figures import figure, save_figure
from ..report.map_plot import draw_workspace
from .task import ROW_COLUMNS, reproduce_args

__all__ = ["columns", "RowWriter", "read_rows", "validate_rows", "wilson_interval", "summarize", "write_summary",
           "plot_satisfaction_map", "plot_histograms", "OUTCOME_COLORS"]

_INT = {"run_id", "seed", "exit_code", "events", "solver_steps"}
_FLOAT = {"t_accept", "min_margin", "max_abs_u", "wall_s"}

#: colours of the satisfaction map
OUTCOME_COLORS = {"satisfied": "tab:green", "violation": "tab:red", "timeout": "tab:orange",
                  "bad start": "tab:brown", "other": "tab:gray"}


def columns(keys: Sequence[str]) -> list[str]:
    """The header of ``runs.csv`` for a campaign varying ``keys``."""
    return ["run_id", *keys, "seed", *ROW_COLUMNS]


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return str(v)


class RowWriter:
    """Appends rows to ``runs.csv``: one ``write`` + flush per row (whole rows only)."""

    def __init__(self, path: Path, header: Sequence[str], *, append: bool) -> None:
        self.path = Path(path)
        self.header = list(header)
        exists = append and self.path.exists() and self.path.stat().st_size > 0
        if exists:
            _drop_torn_line(self.path)
        self.fh = open(self.path, "a" if exists else "w", encoding="utf-8", newline="")
        if not exists:
            self._write_line(self.header)

    def _write_line(self, cells: Sequence[str]) -> None:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(cells)
        self.fh.write(buf.getvalue())
        self.fh.flush()

    def write(self, row: Mapping[str, Any]) -> None:
        self._write_line([_cell(row.get(c)) for c in self.header])

    def close(self) -> None:
        try:
            self.fh.flush()
            os.fsync(self.fh.fileno())
        except (OSError, ValueError):  # pragma: no cover
            pass
        self.fh.close()


def _drop_torn_line(path: Path) -> None:
    """Cut a last line without its newline (only a crash of the machine leaves one)."""
    with open(path, "rb+") as fh:
        data = fh.read()
        if data and not data.endswith(b"\n"):
            fh.truncate(data.rfind(b"\n") + 1)


def _parse(col: str, text: str, key_types: Mapping[str, str]) -> Any:
    if text == "":
        return None
    if col in _INT:
        return int(text)
    if col in _FLOAT:
        return float(text)
    if col == "satisfied":
        return text == "true"
    if col in key_types:
        import yaml

        try:
            v = yaml.safe_load(text)
        except yaml.YAMLError:
            return text
        if isinstance(v, str):
            try:
                return float(v)
            except ValueError:
                return v
        return v
    return text


def read_rows(path: str | os.PathLike, keys: Sequence[str] = ()) -> list[dict[str, Any]]:
    """The rows of a ``runs.csv`` (whole lines only), values typed back."""
    p = Path(path)
    if not p.exists():
        return []
    text = p.read_text(encoding="utf-8")
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    reader = csv.reader(io.StringIO(text))
    try:
        header = next(reader)
    except StopIteration:
        return []
    kt = {k: "value" for k in keys}
    rows = []
    for cells in reader:
        if len(cells) != len(header):
            continue
        rows.append({c: _parse(c, v, kt) for c, v in zip(header, cells)})
    return rows


#: largest ``runs.csv`` that ``--resume`` reads back, in bytes (100,000 runs take ~15 MB)
MAX_RUNS_CSV_BYTES = 1_000_000_000

#: exit codes a run's row may hold (0 satisfied, 1 not satisfied, 2 bad input, 3 internal
#: error or lost worker)
_ROW_EXIT_CODES = {0, 1, 2, 3}


def validate_rows(path: str | os.PathLike, campaign: Any) -> list[dict[str, Any]]:
    """The rows of a ``runs.csv`` that ``--resume`` continues, each checked against ``campaign``.

    Every line must be a whole row of this campaign: the header is the campaign's, each row has
    as many cells as the header, its run id is a run of the campaign (``0 <= id < n_runs``) seen
    once, its varied values and seed are the ones the campaign gives that run (cell for cell, as
    they were written), its numbers parse, ``satisfied`` is ``true`` or ``false`` and agrees
    with ``exit_code`` (0 exactly when satisfied).  A torn last line (no newline) is dropped, as
    :func:`read_rows` does.

    Raises
    ------
    MissionError
        The first line that is not such a row, with the file, the line and what is wrong.
    """
    p = Path(path)
    hint = "use another --out folder, or run without --resume to start again"
    text = read_text_file(p, max_bytes=MAX_RUNS_CSV_BYTES, what="runs.csv")
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    header = columns(campaign.keys)
    reader = csv.reader(io.StringIO(text))
    # a row has at most len(header) cells; no cell of ours is near this (a verdict is a line)
    limit = csv.field_size_limit()
    csv.field_size_limit(max(limit, len(text) + 1))

    def bad(line: int, what: str) -> MissionError:
        return MissionError(f"--resume: line {line}: {what}", path=str(p), line=line, hint=hint)

    rows: list[dict[str, Any]] = []
    seen: dict[int, int] = {}
    kt = {k: "value" for k in campaign.keys}
    first = True
    try:
        for cells in reader:
            line = reader.line_num
            if first:
                first = False
                if cells != header:
                    raise bad(line, f"the header {cells[:8]} is not this campaign's {header[:8]}")
                continue
            if len(cells) != len(header):
                raise bad(line, f"{len(cells)} cells, the header has {len(header)}")
            cell = dict(zip(header, cells))
            try:
                run_id = int(cell["run_id"])
            except ValueError:
                raise bad(line, f"run id {cell['run_id']!r} is not a whole number") from None
            if not 0 <= run_id < campaign.n_runs:
                raise bad(line, f"run id {run_id} is not a run of this campaign (0..{campaign.n_runs - 1})")
            if run_id in seen:
                raise bad(line, f"run {run_id} is there twice (first on line {seen[run_id]})")
            seen[run_id] = line
            spec = campaign.run(run_id)
            for key, value in (*spec.values.items(), ("seed", spec.seed)):
                if cell[key] != _cell(value):
                    raise bad(line, f"run {run_id} has {key} = {cell[key]!r}; the campaign gives it {_cell(value)!r}")
            try:
                row = {c: _parse(c, v, kt) for c, v in cell.items()}
            except ValueError as exc:
                raise bad(line, f"a value does not parse: {exc}") from None
            if cell["satisfied"] not in ("true", "false"):
                raise bad(line, f"satisfied is {cell['satisfied']!r}, not true or false")
            if row["exit_code"] not in _ROW_EXIT_CODES:
                raise bad(line, f"exit code {row['exit_code']!r} is not one a run gives (0, 1, 2 or 3)")
            if (row["exit_code"] == 0) != row["satisfied"]:
                raise bad(line, f"exit code {row['exit_code']} and satisfied = {cell['satisfied']} disagree")
            for c in ("events", "solver_steps"):
                if row[c] is not None and row[c] < 0:
                    raise bad(line, f"{c} = {row[c]} is negative")
            rows.append(row)
    except csv.Error as exc:
        raise bad(reader.line_num, f"not CSV: {exc}") from None
    finally:
        csv.field_size_limit(limit)
    return rows


def read_header(path: str | os.PathLike) -> list[str] | None:
    p = Path(path)
    if not p.exists() or p.stat().st_size == 0:
        return None
    with open(p, encoding="utf-8", newline="") as fh:
        line = fh.readline()
    if not line.endswith("\n"):
        return None
    return next(csv.reader([line]))


# ---------------------------------------------------------------------------------- summary
def wilson_interval(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval (95 % by default) for ``k`` successes in ``n`` trials.

    Examples
    --------
    >>> wilson_interval(0, 0)
    (0.0, 1.0)
    >>> lo, hi = wilson_interval(40, 40); round(lo, 4), hi
    (0.9124, 1.0)
    """
    if n <= 0:
        return (0.0, 1.0)
    p = k / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return (lo, hi)


_BAD_ORDER = {"violation": 0, "wall": 1, "stage-face": 1, "diverged": 2, "timeout": 3,
              "too-many-replans": 4, "initial-state": 5, "no-plan": 6, "bad-input": 7,
              "internal-error": 8, "worker-lost": 9}


def _badness(r: Mapping[str, Any]) -> tuple:
    """Sort key: failures first (violations first), then the smallest safety margin."""
    m = r.get("min_margin")
    margin = m if m is not None else math.inf
    if r.get("satisfied"):
        return (1, 0, margin, r.get("run_id", 0))
    return (0, _BAD_ORDER.get(str(r.get("reason")), 10), margin, r.get("run_id", 0))


def summarize(campaign, rows: Sequence[Mapping[str, Any]], *, complete: bool,
              wall_time: float | None = None, workers: int | None = None) -> dict[str, Any]:
    """The content of ``summary.json``."""
    n = len(rows)
    k = sum(1 for r in rows if r.get("satisfied"))
    lo, hi = wilson_interval(k, n)
    failures: dict[str, int] = {}
    for r in rows:
        if not r.get("satisfied"):
            failures[str(r.get("reason"))] = failures.get(str(r.get("reason")), 0) + 1
    worst = []
    for r in sorted(rows, key=_badness)[: campaign.worst]:
        values = {key: r.get(key) for key in campaign.keys}
        cmd = reproduce_args(_display_path(campaign.mission_path), values, campaign.fixed, r["seed"])
        worst.append({"run_id": r["run_id"], "values": values, "seed": r["seed"],
                      "satisfied": r.get("satisfied"), "reason": r.get("reason"),
                      "verdict": r.get("verdict"), "min_margin": r.get("min_margin"),
                      "reproduce": _shell_join(cmd)})

    def stats(col: str) -> dict[str, Any] | None:
        v = np.array([r[col] for r in rows if r.get(col) is not None], float)
        if not len(v):
            return None
        return {"n": int(len(v)), "min": float(v.min()), "median": float(np.median(v)),
                "mean": float(v.mean()), "max": float(v.max())}

    return {
        "campaign": campaign.name,
        "mission": str(campaign.mission_path),
        "digest": campaign.digest,
        "complete": bool(complete and n == campaign.n_runs),
        "runs_planned": campaign.n_runs,
        "runs": n,
        "satisfied": k,
        "rate": (k / n) if n else None,
        "rate_wilson95": [lo, hi],
        "failures": dict(sorted(failures.items(), key=lambda kv: -kv[1])),
        "varied": {key: {"kind": kind, "arg": arg} for key, (kind, arg) in campaign.vary.items()},
        "fixed": campaign.fixed,
        "seed": campaign.seed,
        "samples": campaign.samples,
        "statistics": {c: stats(c) for c in ("t_accept", "min_margin", "max_abs_u", "events",
                                             "solver_steps", "wall_s")},
        "worst": worst,
        "wall_time": wall_time,
        "workers": workers,
    }


def _display_path(p: Path) -> str:
    try:
        rel = os.path.relpath(p)
    except ValueError:  # pragma: no cover - other drive on Windows
        return str(p)
    return str(p) if rel.startswith("..") else rel


def _shell_join(args: Sequence[str]) -> str:
    import shlex

    return " ".join(shlex.quote(a) for a in args)


def write_summary(path: Path, summary: Mapping[str, Any]) -> None:
    atomic_write_text(path, json.dumps(to_jsonable(summary), indent=2) + "\n")


# ---------------------------------------------------------------------------------- plots
def _outcome(r: Mapping[str, Any]) -> str:
    if r.get("satisfied"):
        return "satisfied"
    reason = r.get("reason")
    if reason in ("violation", "wall"):
        return "violation"
    if reason == "timeout":
        return "timeout"
    if reason in ("no-plan", "initial-state"):
        return "bad start"
    return "other"


def map_keys(campaign) -> tuple[str, str] | None:
    """The two initial-state coordinates of the satisfaction map, if two are varied."""
    ks = [k for k in campaign.keys if k.startswith("initial_state.")]
    return (ks[0], ks[1]) if len(ks) >= 2 else None


def plot_satisfaction_map(campaign, rows: Sequence[Mapping[str, Any]], path: Path) -> bool:
    """Each run at its initial state, coloured by outcome, over the safe set and the references.

    Returns False (and draws nothing) unless two initial-state coordinates vary.
    """
    keys = map_keys(campaign)
    if keys is None or not rows:
        return False

    mission = campaign.load_mission()
    names = list(mission.state_names)
    i, j = (names.index(k.split(".", 1)[1]) for k in keys)
    xs = np.array([r.get(keys[0]) for r in rows], float)
    ys = np.array([r.get(keys[1]) for r in rows], float)
    outcomes = [_outcome(r) for r in rows]
    fig = figure(8.6, 6.0)
    fig.subplots_adjust(left=0.09, right=0.76, bottom=0.1, top=0.9)
    ax = fig.add_subplot(1, 1, 1)
    pad_x = 0.08 * (np.nanmax(xs) - np.nanmin(xs) or 1.0)
    pad_y = 0.08 * (np.nanmax(ys) - np.nanmin(ys) or 1.0)
    x_lo, x_hi = np.nanmin(xs) - pad_x, np.nanmax(xs) + pad_x
    y_lo, y_hi = np.nanmin(ys) - pad_y, np.nanmax(ys) + pad_y
    _draw_safe_set(ax, mission, i, j, (x_lo, x_hi), (y_lo, y_hi))
    _draw_workspace(ax, mission, i, j)
    _draw_references(ax, mission, i, j)
    # several samples at one point: spread them on a small ring so each is visible
    spread = np.zeros((len(rows), 2))
    if campaign.samples > 1:
        step_x = (np.nanmax(xs) - np.nanmin(xs)) / max(1, len(set(xs.tolist())) - 1) or pad_x
        step_y = (np.nanmax(ys) - np.nanmin(ys)) / max(1, len(set(ys.tolist())) - 1) or pad_y
        for n, r in enumerate(rows):
            a = 2 * np.pi * (r["run_id"] % campaign.samples) / campaign.samples
            spread[n] = 0.12 * np.array([step_x * np.cos(a), step_y * np.sin(a)])
    # markers about 60 % of a grid cell wide (the axes are about 430 points wide)
    cells = max(len(set(xs.tolist())), len(set(ys.tolist())), 1)
    side = 0.6 * 430.0 / cells / (1.6 if campaign.samples > 1 else 1.0)
    size = float(np.clip(side * side, 4.0, 400.0))
    counts = {}
    for name, color in OUTCOME_COLORS.items():
        sel = np.array([o == name for o in outcomes])
        counts[name] = int(sel.sum())
        if sel.any():
            ax.scatter(xs[sel] + spread[sel, 0], ys[sel] + spread[sel, 1], s=size, c=color,
                       marker="s" if campaign.samples == 1 else "o", linewidths=0,
                       label=f"{name} ({counts[name]})", zorder=3)
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_lo, y_hi)
    ax.set_xlabel(f"{names[i]}(0)")
    ax.set_ylabel(f"{names[j]}(0)")
    n, k = len(rows), counts["satisfied"]
    lo, hi = wilson_interval(k, n)
    ax.set_title(f"{campaign.name}: {k} of {n} runs satisfied "
                 f"({100 * k / n:.0f} %, 95 % CI {100 * lo:.0f}-{100 * hi:.0f} %)", fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, framealpha=0.9)
    save_figure(fig, path)
    return True


def _draw_safe_set(ax, mission, i: int, j: int, xl, yl) -> None:
    """Shade the states inside every region of the mission (the other states at x(0))."""
    import matplotlib.colors as mcolors

    gx = np.linspace(xl[0], xl[1], 160)
    gy = np.linspace(yl[0], yl[1], 160)
    X, Y = np.meshgrid(gx, gy)
    pts = np.tile(np.asarray(mission.initial_state, float), (X.size, 1))
    pts[:, i], pts[:, j] = X.ravel(), Y.ravel()
    safe_regions = _safe_regions(mission)
    if not safe_regions:
        return
    inside = np.ones(X.size, bool)
    for poly in safe_regions:
        inside &= poly.margin(pts) >= 0
    cmap = mcolors.ListedColormap(["white", "#e6f4e6"])
    ax.pcolormesh(gx, gy, inside.reshape(X.shape).astype(float), cmap=cmap, vmin=0, vmax=1,
                  shading="auto", zorder=0)
    if not inside.all():
        ax.contour(gx, gy, inside.reshape(X.shape).astype(float), levels=[0.5], colors="tab:green",
                   linewidths=1.0, zorder=1)
    ax.plot([], [], color="#cde9cd", lw=6, label="safe set (shaded)")


def _draw_workspace(ax, mission, i: int, j: int) -> None:
    """The mission's workspace (bounds, obstacles with their clearance, regions) under the
    squares, when the map's two coordinates are the workspace's position states."""
    ws = getattr(mission, "workspace", None)
    if ws is None or {i, j} != set(ws.states):
        return

    draw_workspace(ax, ws, cells=False, order=(0, 1) if (i, j) == tuple(ws.states) else (1, 0),
                   zorder=1.5)
    ax.plot([], [], color="#505050", lw=6, label="obstacles (clearance dashed)")


def _safe_regions(mission) -> list:
    """The regions named by predicates of the safe formula (all regions when unknown)."""
    spec = mission.specification
    text = getattr(spec, "safe_text", None) or ""
    regs = []
    for name, p in mission.predicates.items():
        if getattr(p, "kind", None) == "inside" and name in text.replace("(", " ").replace(")", " ").split():
            poly = mission.regions.get(p.region)
            if poly is not None:
                regs.append(poly)
    return regs


def _draw_references(ax, mission, i: int, j: int) -> None:
    horizon = float(min(mission.simulation.total_time, mission.simulation.horizon))
    ts = np.linspace(0.0, horizon, 800)
    colors = ["tab:blue", "black", "tab:purple", "tab:cyan", "tab:pink", "tab:olive"]
    eps = {p.trajectory: p.epsilon for p in mission.predicates.values()
           if getattr(p, "kind", None) == "track"}
    for n, (name, ref) in enumerate(mission.trajectories.items()):
        try:
            z = np.atleast_2d(ref.sample(ts))
        except Exception:  # noqa: BLE001 - a reference that cannot be drawn is left out
            continue
        c = colors[n % len(colors)]
        if np.ptp(z[:, i]) + np.ptp(z[:, j]) < 1e-9:
            ax.plot(z[0, i], z[0, j], marker="*", ms=12, color=c, zorder=4, label=f"reference {name}",
                    linestyle="none")
        else:
            ax.plot(z[:, i], z[:, j], color=c, lw=1.5, zorder=4, label=f"reference {name}")
        if name in eps and np.ptp(z[:, i]) + np.ptp(z[:, j]) < 1e-9:  # a fixed target: its eps-ball
            import matplotlib.patches as mpatches

            ax.add_patch(mpatches.Circle((z[-1, i], z[-1, j]), eps[name], fill=False, ls="--", lw=0.8,
                                         color=c, zorder=4))


def plot_histograms(rows: Sequence[Mapping[str, Any]], path: Path) -> bool:
    """Histograms of the acceptance time, the minimum safety margin and the events per run."""
    if not rows:
        return False

    fig = figure(11.0, 3.6)
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.16, top=0.86, wspace=0.28)
    for n, (col, label) in enumerate((("t_accept", "time of acceptance [s]"),
                                      ("min_margin", "minimum safety margin"),
                                      ("events", "events per run"))):
        ax = fig.add_subplot(1, 3, n + 1)
        for name in OUTCOME_COLORS:
            v = np.array([r[col] for r in rows if r.get(col) is not None and _outcome(r) == name], float)
            if len(v):
                ax.hist(v, bins=30, color=OUTCOME_COLORS[name], alpha=0.75, label=f"{name} ({len(v)})")
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        ax.legend(fontsize=7)
    fig.suptitle(f"{len(rows)} runs", fontsize=10)
    save_figure(fig, path)
    return True


def write_plots(campaign, rows: Sequence[Mapping[str, Any]], out: Path) -> list[str]:
    """Draw the plots into ``out``; return the file names written."""
    written = []
    if plot_satisfaction_map(campaign, rows, out / "satisfaction_map.png"):
        written.append("satisfaction_map.png")
    if plot_histograms(rows, out / "histograms.png"):
        written.append("histograms.png")
    return written
