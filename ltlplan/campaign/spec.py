"""Campaign files: one mission, many runs over initial states, seeds and parameters.

A campaign file is YAML, read with the mission files' safe loader (:mod:`ltlplan.mission.yamlsafe`:
plain YAML only, positions of every value), and checked against one table (:data:`CAMPAIGN`),
from which the JSON Schema (``ltlplan schema --campaign``) is made too::

    mission: paper_example.yaml          # relative to this file
    seed: 0                              # seeds the draws and each run's seed
    samples: 4                           # random draws per grid point (default 1)
    set:                                 # fixed overrides for every run (optional)
      controller.params.rtol: 1.0e-4
    vary:
      initial_state.x1: {grid: [-2, 2, 20]}          # start, stop, count; grids form a product
      initial_state.x2: {grid: [-2, 2, 20]}
      controller.params.init: {choice: [lqr, random]}
      controller.params.beta: {uniform: [0.1, 0.6]}
      simulation.seed: {integers: [0, 1000]}

Keys are the dotted paths that ``ltlplan MISSION --set KEY=VALUE`` takes
(``simulation.<field>``, ``controller.name``, ``controller.params.<name>``, any key path of the
mission file such as ``predicates.p1.epsilon``; see :mod:`ltlplan.mission.overrides`) and
``initial_state.<state name>``.  Distributions:

``grid: [start, stop, count]``
    ``count`` evenly spaced values from ``start`` to ``stop`` (both included).
``values: [a, b, ...]``
    the listed values.
``choice: [a, b, ...]``
    one of the values, drawn uniformly for each run.
``uniform: [low, high]``
    a real number drawn uniformly from ``[low, high)`` for each run.
``integers: [low, high]``
    an integer drawn uniformly from ``low .. high - 1`` for each run.

``grid`` and ``values`` form a product (the grid points); each grid point is run ``samples``
times with fresh draws of the random keys.  Run ``i`` (``i = point * samples + sample``)
draws from ``numpy.random.default_rng([seed, i])``, so a run's values depend only on the
campaign's ``seed`` and ``i`` (not on the order in which runs finish).  Each run's seed (the
``--seed`` of the run: it seeds everything random in it, see :mod:`ltlplan.control.base`) is
drawn the same way, unless ``simulation.seed`` is varied or set.

Every key and every value a run can take is checked like a mission file when the campaign is
loaded (grid points, listed values, the bounds of random ranges): a bad key or value is a
:class:`~ltlplan.errors.MissionError` (exit code 2) with the campaign file, line and column.

Examples
--------
>>> c = load_campaign_text('''
... mission: paper_example.yaml
... vary:
...   initial_state.x1: {grid: [-1, 1, 3]}
...   controller.params.beta: {uniform: [0.1, 0.6]}
... ''', base="missions", validate=False)
>>> c.n_runs, c.keys
(3, ('initial_state.x1', 'controller.params.beta'))
>>> r = c.run(2)
>>> r.values["initial_state.x1"], 0.1 <= r.values["controller.params.beta"] < 0.6
(1.0, True)
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import ExpressionError, LtlplanError, MissionError
from ..mission import schema as S
from ..mission.loader import build_mission, load_mission_text
from ..mission.overrides import split_key
from ..mission.yamlsafe import Document, child_path, load_yaml_file, load_yaml_text, read_text_file
from ..systems.expr import evaluate_constant

__all__ = ["CAMPAIGN", "Campaign", "RunSpec", "load_campaign", "load_campaign_text",
           "campaign_json_schema", "is_campaign_file", "DISTRIBUTIONS"]

#: the distribution kinds, with the form of their argument
DISTRIBUTIONS = {
    "grid": "[start, stop, count]",
    "values": "[a, b, ...]",
    "choice": "[a, b, ...]",
    "uniform": "[low, high]",
    "integers": "[low, high]",
}
_PRODUCT = ("grid", "values")

#: most runs a campaign may have (a typo such as count 1e6 is caught before anything runs)
MAX_RUNS = 10_000_000

#: grid values checked when a campaign is loaded (each check builds the mission once): a grid
#: with more points is checked at its ends and at evenly spread points between
MAX_GRID_CHECKS = 5

#: the range of ``integers`` bounds (numpy's 64-bit integers; high is excluded)
INT64_MIN, INT64_MAX = -(2**63), 2**63 - 1


def grid_value(start: float, stop: float, count: int, j: int) -> float:
    """Value ``j`` of ``numpy.linspace(start, stop, count)``, the same float, without the array.

    Examples
    --------
    >>> grid_value(0.0, 1.0, 5, 3), float(np.linspace(0.0, 1.0, 5)[3])
    (0.75, 0.75)
    """
    if not 0 <= j < count:
        raise IndexError(f"grid index {j} is not in 0..{count - 1}")
    if count == 1:
        return float(start)
    if j == count - 1:
        return float(stop)
    div = count - 1
    delta = np.float64(stop) - np.float64(start)
    step = delta / div
    if step == 0:  # numpy's branch for denormal steps
        y = np.float64(j) / div * delta
    else:
        y = np.float64(j) * step
    return float(y + np.float64(start))


#: a key path (checked further by :func:`ltlplan.mission.overrides.split_key`)
_KEY = r"^[A-Za-z_][A-Za-z0-9_.\[\]-]*$"

DISTRIBUTION = S.Variants(by=None, markers={k: k for k in DISTRIBUTIONS}, forms={
    "grid": S.Record({"grid": S.Field(S.Seq(S.Number(), min_items=3, max_items=3), required=True,
                                      doc="[start, stop, count]: count evenly spaced values, ends included.")},
                     doc="A grid of numbers (part of the product of grid points)."),
    "values": S.Record({"values": S.Field(S.Seq(S.AnyValue(), min_items=1), required=True,
                                          doc="The values, each a setting as --set takes it.")},
                       doc="Listed values (part of the product of grid points)."),
    "choice": S.Record({"choice": S.Field(S.Seq(S.AnyValue(), min_items=1), required=True,
                                          doc="The values; one is drawn uniformly for each run.")},
                       doc="A random choice for each run."),
    "uniform": S.Record({"uniform": S.Field(S.Seq(S.Number(), min_items=2, max_items=2), required=True,
                                            doc="[low, high]: a real number drawn from [low, high).")},
                        doc="A uniform random number for each run."),
    "integers": S.Record({"integers": S.Field(S.Seq(S.Integer(), min_items=2, max_items=2), required=True,
                                              doc="[low, high]: an integer drawn from low .. high - 1.")},
                         doc="A uniform random integer for each run."),
})

CAMPAIGN = S.Record({
    "name": S.Field(S.String(pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$"), default=None,
                    doc="Campaign name (output folder); default: the file name without extension."),
    "description": S.Field(S.String(), default=None, doc="Free text."),
    "mission": S.Field(S.String(), required=True, doc="The mission file, relative to the campaign file."),
    "seed": S.Field(S.Integer(minimum=0), default=0,
                    doc="Seeds the random draws and each run's seed."),
    "samples": S.Field(S.Integer(minimum=1), default=1, doc="Runs per grid point (random draws)."),
    "set": S.Field(S.MapOf(S.AnyValue(), key_pattern=_KEY,
                           key_problem="is not a key path of the mission file (e.g. simulation.stage_time, "
                                       "controller.params.beta, initial_state.x1)"),
                   default={}, doc="Fixed settings for every run (dotted keys as --set takes them)."),
    "vary": S.Field(S.MapOf(DISTRIBUTION, key_pattern=_KEY,
                            key_problem="is not a key path of the mission file (e.g. simulation.stage_time, "
                                        "controller.params.beta, initial_state.x1)"),
                    required=True, doc="Setting -> distribution (grid, values, choice, uniform, integers)."),
    "worst": S.Field(S.Integer(minimum=0), default=10,
                     doc="How many worst runs summary.json lists with their reproduce commands."),
}, doc="An ltlplan campaign file (ltlplan sweep CAMPAIGN.yaml).")


def campaign_json_schema() -> dict:
    """The JSON Schema (draft 2020-12) of campaign files, built from :data:`CAMPAIGN`.

    Examples
    --------
    >>> campaign_json_schema()["required"]
    ['mission', 'vary']
    """
    s = S._json(CAMPAIGN)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": "https://ltlplan.example/schema/campaign.json",
            "title": "ltlplan campaign", **s}


def is_campaign_file(path: str | os.PathLike) -> bool:
    """Whether a YAML file is a campaign (top-level ``mission:`` and ``vary:`` keys), not a mission.

    Examples
    --------
    >>> import ltlplan, pathlib
    >>> root = pathlib.Path(ltlplan.__file__).parents[1] / "missions"
    >>> is_campaign_file(root / "paper_example.yaml")
    False
    """
    try:
        doc = load_yaml_file(path)
    except LtlplanError:
        return False
    return isinstance(doc.data, dict) and "vary" in doc.data and "mission" in doc.data


@dataclass(frozen=True)
class RunSpec:
    """One run of a campaign.

    Attributes
    ----------
    run_id : int
        Position in the campaign (``point * samples + sample``).
    values : dict
        Varied key -> value of this run (in the campaign's key order).
    seed : int
        The run's seed (``--seed``).
    """

    run_id: int
    values: dict[str, Any]
    seed: int

    def overrides(self, fixed: Mapping[str, Any]) -> dict[str, Any]:
        """The settings of this run: the campaign's fixed ``set`` and the varied values
        (``simulation.seed`` is carried by :attr:`seed`)."""
        out = {k: v for k, v in fixed.items() if k != "simulation.seed"}
        out.update({k: v for k, v in self.values.items() if k != "simulation.seed"})
        return out


@dataclass(frozen=True)
class Campaign:
    """A loaded, validated campaign.

    Attributes
    ----------
    name : str
    mission_path : Path
        The mission file (resolved against the campaign file's folder).
    mission_text : str
        The mission file's text (sent to the workers, so they need no shared file system).
    seed, samples, worst : int
    fixed : dict
        The ``set`` overrides.
    vary : dict
        Key -> ``(kind, argument)``.
    path : str or None
        The campaign file.
    digest : str
        Hash of what defines the runs (campaign and mission text): ``--resume`` checks it.
    """

    name: str
    mission_path: Path
    mission_text: str
    seed: int
    samples: int
    fixed: dict[str, Any]
    vary: dict[str, tuple[str, Any]]
    worst: int = 10
    path: str | None = None
    description: str | None = None
    digest: str = ""
    locations: dict[str, tuple[int, int]] = field(default_factory=dict, repr=False)

    @property
    def keys(self) -> tuple[str, ...]:
        """The varied keys, in file order."""
        return tuple(self.vary)

    @property
    def grid_keys(self) -> tuple[str, ...]:
        return tuple(k for k, (kind, _) in self.vary.items() if kind in _PRODUCT)

    def axis(self, key: str) -> list[Any]:
        """The values of a grid or values key (a list as long as the axis: see :meth:`axis_value`)."""
        kind, arg = self.vary[key]
        if kind == "grid":
            start, stop, count = arg
            return [float(v) for v in np.linspace(float(start), float(stop), int(count))]
        if kind == "values":
            return list(arg)
        raise KeyError(f"{key} is not a grid or values key")

    def axis_length(self, key: str) -> int:
        """How many values a grid or values key takes, without building them."""
        kind, arg = self.vary[key]
        if kind == "grid":
            return int(arg[2])
        if kind == "values":
            return len(arg)
        raise KeyError(f"{key} is not a grid or values key")

    def axis_value(self, key: str, j: int) -> Any:
        """Value ``j`` of a grid or values key: ``axis(key)[j]``, bit for bit, in O(1)."""
        kind, arg = self.vary[key]
        if kind == "grid":
            return grid_value(float(arg[0]), float(arg[1]), int(arg[2]), j)
        if kind == "values":
            return arg[j]
        raise KeyError(f"{key} is not a grid or values key")

    @property
    def n_points(self) -> int:
        return int(math.prod(self.axis_length(k) for k in self.grid_keys))

    @property
    def n_runs(self) -> int:
        return self.n_points * self.samples

    @property
    def seed_varied(self) -> bool:
        return "simulation.seed" in self.vary

    def run(self, run_id: int) -> RunSpec:
        """The :class:`RunSpec` of run ``run_id`` (its values depend only on ``seed`` and ``run_id``)."""
        if not 0 <= run_id < self.n_runs:
            raise IndexError(f"run {run_id} is not in 0..{self.n_runs - 1}")
        point, _ = divmod(run_id, self.samples)
        grid_vals: dict[str, Any] = {}
        for key in reversed(self.grid_keys):  # last key varies fastest
            point, j = divmod(point, self.axis_length(key))
            grid_vals[key] = self.axis_value(key, j)
        rng = np.random.default_rng([self.seed, run_id])
        values: dict[str, Any] = {}
        for key, (kind, arg) in self.vary.items():
            if kind in _PRODUCT:
                values[key] = grid_vals[key]
            elif kind == "choice":
                values[key] = arg[int(rng.integers(len(arg)))]
            elif kind == "uniform":
                values[key] = float(rng.uniform(float(arg[0]), float(arg[1])))
            elif kind == "integers":
                values[key] = int(rng.integers(int(arg[0]), int(arg[1])))
        run_seed = int(rng.integers(0, 2**31 - 1))
        if "simulation.seed" in values:
            run_seed = int(values["simulation.seed"])
        elif "simulation.seed" in self.fixed and self.fixed["simulation.seed"] is not None:
            run_seed = int(self.fixed["simulation.seed"])
        return RunSpec(run_id, values, run_seed)

    def runs(self, skip: Sequence[int] | set[int] = ()) -> Any:
        """All runs in order (a generator), without the ids in ``skip``."""
        skip = set(skip)
        for i in range(self.n_runs):
            if i not in skip:
                yield self.run(i)

    def load_mission(self):
        """The campaign's mission (as loaded from its text)."""
        return load_mission_text(self.mission_text, name=self.mission_path.stem,
                                 path=str(self.mission_path))


# ---------------------------------------------------------------------------------- loading
def load_campaign(path: str | os.PathLike, *, validate: bool = True) -> Campaign:
    """Load and validate a campaign file.

    Parameters
    ----------
    path : str or path-like
    validate : bool
        Check every key and value a run can take against the mission (default True).

    Raises
    ------
    MissionError
        Bad campaign (or mission) file, with file, line, column and key.

    Examples
    --------
    >>> import ltlplan, pathlib
    >>> p = pathlib.Path(ltlplan.__file__).parents[1] / "missions" / "campaigns" / "paper_example_sweep.yaml"
    >>> c = load_campaign(p) if p.exists() else None
    >>> c is None or c.n_runs == 400
    True
    """
    doc = load_yaml_file(path)
    name = os.fspath(path)
    return _build(doc, Path(name).resolve().parent, Path(name).stem, validate)


def load_campaign_text(text: str, *, base: str | os.PathLike = ".", name: str = "campaign",
                       path: str | None = None, validate: bool = True) -> Campaign:
    """Load a campaign from YAML text; ``mission`` is resolved against ``base``."""
    doc = load_yaml_text(text, path=path)
    return _build(doc, Path(base), name, validate)


def _error(doc: Document, key: str, message: str, *, hint: str | None = None,
           at_key: bool = False) -> MissionError:
    line: int | None
    column: int | None
    if at_key and key in doc.key_locations:
        line, column = doc.key_locations[key]
    else:
        line, column = doc.where(key)
    return MissionError(message, path=doc.path, key=key or None, line=line, column=column, hint=hint)


def _number(doc: Document):
    def number(text: str, key: str) -> float:
        try:
            return evaluate_constant(text, {})
        except ExpressionError as exc:
            raise S.SchemaViolation(f"expected a number or a constant expression: {exc.reason}", key) from None
    return number


def _build(doc: Document, base: Path, default_name: str, validate: bool) -> Campaign:
    raw = doc.data
    try:
        data = S.check(raw, CAMPAIGN, "", _number(doc))
    except S.SchemaViolation as v:
        raise _error(doc, v.key, v.message, hint=v.hint, at_key=v.at_key) from None
    mpath = Path(data["mission"])
    if not mpath.is_absolute():
        mpath = base / mpath
    try:
        mission_text = read_text_file(mpath, what="mission file")
    except MissionError as exc:
        where = f" (line {exc.line}, column {exc.column})" if exc.line else ""
        raise _error(doc, "mission", f"{str(mpath)!r}: {exc.reason}{where}", hint=exc.hint) from None
    vary: dict[str, tuple[str, Any]] = {}
    for key, dist in data["vary"].items():
        (kind, arg), = dist.items()
        where = child_path(child_path("vary", key), kind)
        if kind == "grid":
            start, stop, count = arg
            if float(count) != int(count) or int(count) < 1:
                raise _error(doc, child_path(where, 2), f"grid count must be a whole number >= 1, got {count:g}",
                             hint="grid: [start, stop, count]")
            if not math.isfinite(float(stop) - float(start)):
                raise _error(doc, where, f"grid [{start:g}, {stop:g}, ...]: the width stop - start overflows",
                             hint="a range narrower than about 1.8e308")
            arg = [float(start), float(stop), int(count)]
        elif kind == "uniform":
            lo, hi = float(arg[0]), float(arg[1])
            if not lo < hi:
                raise _error(doc, where, f"uniform needs low < high, got [{lo:g}, {hi:g}]")
            if not math.isfinite(hi - lo):
                raise _error(doc, where, f"uniform [{lo:g}, {hi:g}]: the width high - low overflows",
                             hint="a range narrower than about 1.8e308")
            arg = [lo, hi]
        elif kind == "integers":
            if not arg[0] < arg[1]:
                raise _error(doc, where, f"integers needs low < high (high is excluded), got {arg}")
            for i, bound in enumerate(arg):  # whole numbers (the schema's Integer)
                if not INT64_MIN <= int(bound) <= INT64_MAX + 1:
                    raise _error(doc, child_path(where, i), f"integers bound {bound!r} is out of range",
                                 hint="bounds between -2**63 and 2**63 (high is excluded)")
            arg = [int(arg[0]), int(arg[1])]
        vary[key] = (kind, arg)
    for key in data["set"]:
        if key in vary:
            raise _error(doc, child_path("set", key), f"`{key}` is both set and varied", at_key=True,
                         hint="remove it from one of `set` and `vary`")
    text_hash = hashlib.sha256()
    text_hash.update(json.dumps({k: data[k] for k in ("seed", "samples", "set", "vary")},
                                sort_keys=True, default=str).encode())
    text_hash.update(mission_text.encode())
    camp = Campaign(name=data["name"] or default_name, mission_path=mpath, mission_text=mission_text,
                    seed=int(data["seed"]), samples=int(data["samples"]), fixed=dict(data["set"]),
                    vary=vary, worst=int(data["worst"]), path=doc.path, description=data["description"],
                    digest=text_hash.hexdigest()[:16], locations=dict(doc.locations))
    n = camp.n_runs  # from the axes' lengths: nothing is built before the limit is checked
    if n > MAX_RUNS:
        raise _error(doc, "vary", f"the campaign has {n} runs; the limit is {MAX_RUNS}",
                     hint="fewer grid points, values or samples (or split the campaign)")
    if validate:
        _validate(camp, doc)
    return camp


# ---------------------------------------------------------------------------------- validation
def _candidates(kind: str, arg: Any) -> list[tuple[int | None, Any]]:
    """(index in the argument list or None, value) pairs that a run can take, to check."""
    if kind == "grid":
        start, stop, count = arg
        if count <= MAX_GRID_CHECKS:
            picks: list[int] | range = range(count)
        else:  # the ends and evenly spread points between: checking is one mission build each
            picks = sorted({int(round(i * (count - 1) / (MAX_GRID_CHECKS - 1))) for i in range(MAX_GRID_CHECKS)})
        return [(None, grid_value(float(start), float(stop), int(count), j)) for j in picks]
    if kind in ("values", "choice"):
        return list(enumerate(arg))
    if kind == "uniform":
        return [(0, float(arg[0])), (None, 0.5 * (arg[0] + arg[1]))]
    if kind == "integers":
        return [(0, int(arg[0])), (1, int(arg[1]) - 1)]
    raise AssertionError(kind)  # pragma: no cover


def _validate(camp: Campaign, doc: Document) -> None:
    """Check the mission, then every key with the values it can take (a long grid at
    :data:`MAX_GRID_CHECKS` points; one key at a time, with
    the fixed ``set`` values), through the mission file's own checks
    (:func:`ltlplan.mission.loader.build_mission` with overrides, as ``--set`` does)."""
    for section, keys in (("set", camp.fixed), ("vary", camp.vary)):
        for key in keys:
            try:
                split_key(key, origin=section)
            except MissionError as exc:
                raise _error(doc, child_path(section, key), exc.reason, hint=exc.hint, at_key=True) from None
    try:
        mission = camp.load_mission()
    except MissionError as exc:
        line, column = doc.where("mission")
        raise MissionError(f"the mission file does not load: {exc}", path=doc.path, key="mission",
                           line=line, column=column) from None
    source, name = mission.source, mission.name

    def check(overrides: dict, key_at: str, value_at: str, key: str, value: Any) -> None:
        try:
            build_mission(source, name, overrides=overrides, origins={k: "@" for k in overrides})
        except LtlplanError as exc:
            reason = str(getattr(exc, "reason", None) or exc)
            if any(w in reason for w in _KEY_PROBLEMS):  # the key itself is wrong: point at it
                raise _error(doc, key_at, reason, hint=getattr(exc, "hint", None), at_key=True) from None
            raise _error(doc, value_at, f"{key} = {value!r}: {reason}", hint=getattr(exc, "hint", None)) from None

    base: dict[str, Any] = {}
    for key, value in camp.fixed.items():
        at = child_path("set", key)
        check({**base, key: value}, at, at, key, value)
        base[key] = value
    for key, (kind, arg) in camp.vary.items():
        entry = child_path("vary", key)
        where = child_path(entry, kind)
        for i, value in _candidates(kind, arg):
            check({**base, key: value}, entry, child_path(where, i) if i is not None else where, key, value)


#: words of the loader's messages about a key that does not exist (reported at the key)
_KEY_PROBLEMS = ("has no parameter", "unknown key", "unknown state", "unknown setting", "is not a key path",
                 "not in the mission file", "not a mapping", "not a list", "no entry")
