"""The mission file format as one table: the loader checks against it, the JSON Schema is made from it.

Every key a mission file may contain is declared once below (:data:`MISSION`), with its type,
default and meaning.  :func:`check` validates plain YAML data against the table (unknown keys
with the closest valid key, wrong types, missing keys, each with its key path);
:func:`json_schema` turns the same table into a JSON Schema (draft 2020-12), shipped as
``ltlplan/mission/schema.json`` and printed by ``ltlplan schema``.  Semantic checks (names,
dimensions, formulas) are done by :mod:`ltlplan.mission.loader`.

Examples
--------
>>> schema = json_schema()
>>> schema["$schema"]
'https://json-schema.org/draft/2020-12/schema'
>>> sorted(schema["required"])
['initial_state', 'predicates', 'specification', 'system']
"""

from __future__ import annotations

import difflib
import json
import math
import re
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from .yamlsafe import child_path

#: most vertices of a polygon (a region or an obstacle): the free space around a 256-gon is
#: already about 1,200 convex cells (15 s to plan); a 5,000-vertex outline planned past 120 s
#: and 3.3 GB.  A finer outline is simplified first (simplify, then buffer outwards by the
#: same tolerance, so that the simplified obstacle still covers the original)
MAX_POLYGON_VERTICES = 256

#: what a mission name may be (it names the output folder)
MISSION_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")

__all__ = ["MISSION", "Field", "Record", "Variants", "Seq", "MapOf", "Either", "Number", "Integer",
           "Boolean", "String", "Expression", "AnyValue", "check", "json_schema", "all_key_paths",
           "SchemaViolation", "DEFAULT_CONTROLLER", "load_packaged_schema", "dumps_schema"]

DEFAULT_CONTROLLER = "barrier-actor-critic"
_IDENT = r"^[A-Za-z_][A-Za-z0-9_]*$"


class SchemaViolation(Exception):
    """A value does not fit the table; ``key`` is its key path (the loader adds file positions)."""

    def __init__(self, message: str, key: str, *, hint: str | None = None, at_key: bool = False) -> None:
        super().__init__(message)
        self.message = message
        self.key = key
        self.hint = hint
        self.at_key = at_key  # point at the key itself rather than its value


# ------------------------------------------------------------------------------ type descriptors

@dataclass(frozen=True)
class Number:
    """A real number; also a string with a constant expression (``"pi/2"``, ``"1e-3"``)."""

    minimum: float | None = None
    exclusive_minimum: float | None = None
    nullable: bool = False
    label = "a number"


@dataclass(frozen=True)
class Integer:
    """An integer."""

    minimum: int | None = None
    nullable: bool = False
    label = "an integer"


@dataclass(frozen=True)
class Boolean:
    """true or false."""

    label = "true or false"


@dataclass(frozen=True)
class String:
    """Text; ``identifier`` requires a name (letters, digits, underscore)."""

    identifier: bool = False
    pattern: str | None = None
    label = "a string"


@dataclass(frozen=True)
class Expression:
    """An arithmetic expression (string) or a number."""

    label = "an expression (string) or a number"


@dataclass(frozen=True)
class AnyValue:
    """Anything YAML can hold (controller and model parameters)."""

    label = "a value"


@dataclass(frozen=True)
class Seq:
    """A list of ``item``."""

    item: Any
    min_items: int | None = None
    max_items: int | None = None
    label = "a list"


@dataclass(frozen=True)
class MapOf:
    """A mapping from names to ``value``; keys match ``key_pattern`` (default: identifiers)."""

    value: Any
    key_pattern: str | None = None
    key_problem: str | None = None
    label = "a mapping"


@dataclass(frozen=True)
class Either:
    """One of several types, told apart by the YAML kind (list, mapping, scalar)."""

    options: tuple
    label = "one of several forms"


@dataclass(frozen=True)
class Field:
    """A key of a :class:`Record`."""

    type: Any
    required: bool = False
    default: Any = None
    doc: str = ""


@dataclass(frozen=True)
class Record:
    """A closed mapping with known keys."""

    fields: Mapping[str, Field]
    doc: str = ""
    label = "a mapping"


@dataclass(frozen=True)
class Variants:
    """A mapping whose form is chosen by a marker: the value of key ``by`` (``type: circle``), or,
    when ``by`` is None, which of the forms' marker keys is present (``track:`` / ``inside:``)."""

    forms: Mapping[str, Record]
    by: str | None = None
    markers: Mapping[str, str] = field(default_factory=dict)  # form name -> marker key (by=None)
    label = "a mapping"


# ------------------------------------------------------------------------------ the table

VECTOR = Seq(Number(), min_items=1)
VECTOR_OR_BY_NAME = Either((VECTOR, MapOf(Number())))
MATRIX = Seq(Seq(Number(), min_items=1), min_items=1)
NAMES = Seq(String(identifier=True), min_items=1)
PARAMETERS = Field(MapOf(Number()), default={},
                   doc="Named constants usable in every expression of the mission (dynamics, "
                       "trajectories, numbers written as strings).")
SYSTEM_NAME = Field(String(), doc="Name of the plant (for messages and reports).")

SYSTEM = Variants(by=None, markers={"expressions": "f", "model": "model", "entry_point": "entry_point"}, forms={
    "expressions": Record({
        "states": Field(NAMES, required=True, doc="State names, in order (n of them)."),
        "inputs": Field(NAMES, required=True, doc="Input names, in order (m of them)."),
        "f": Field(Seq(Expression(), min_items=1), required=True,
                   doc="Drift: n expressions over the state names and parameters."),
        "g": Field(Either((Seq(Seq(Expression(), min_items=1), min_items=1), Seq(Expression(), min_items=1))),
                   required=True,
                   doc="Input matrix: n rows of m expressions (for m = 1 also a flat list of n)."),
        "parameters": PARAMETERS,
        "name": SYSTEM_NAME,
    }, doc="A plant written as expressions: xdot = f(x) + g(x) u."),
    "model": Record({
        "model": Field(String(), required=True, doc="Name of a built-in plant (ltlplan.systems.models)."),
        "params": Field(MapOf(AnyValue()), default={}, doc="Keyword parameters of the built-in plant."),
        "parameters": PARAMETERS,
        "name": SYSTEM_NAME,
    }, doc="A built-in plant."),
    "entry_point": Record({
        "entry_point": Field(String(pattern=r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$"), required=True,
                             doc="`module:function` returning a ControlAffine."),
        "allow_python": Field(Boolean(), required=True,
                              doc="Must be true: the mission runs Python code from the entry point."),
        "params": Field(MapOf(AnyValue()), default={}, doc="Keyword arguments of the function."),
        "parameters": PARAMETERS,
        "name": SYSTEM_NAME,
    }, doc="A plant built by Python code (explicit opt-in)."),
})

T0 = Field(Number(), default=0.0, doc="Time at which z = z0 [s].")
TRAJECTORY = Variants(by="type", forms={
    "constant": Record({
        "type": Field(String(), required=True),
        "point": Field(VECTOR_OR_BY_NAME, required=True, doc="The fixed point (n values, or by state name)."),
    }, doc="A fixed point (regulation): zdot = 0."),
    "linear": Record({
        "type": Field(String(), required=True),
        "H": Field(MATRIX, required=True, doc="n x n matrix of zdot = H z."),
        "z0": Field(VECTOR_OR_BY_NAME, required=True, doc="z(t0) (n values, or by state name)."),
        "t0": T0,
    }, doc="A linear exosystem zdot = H z."),
    "expression": Record({
        "type": Field(String(), required=True),
        "h": Field(Seq(Expression(), min_items=1), required=True,
                   doc="n expressions; the state names stand for the components of z."),
        "z0": Field(VECTOR_OR_BY_NAME, required=True, doc="z(t0)."),
        "t0": T0,
    }, doc="A general exosystem zdot = h(z)."),
    "circle": Record({
        "type": Field(String(), required=True),
        "center": Field(Seq(Number(), min_items=2, max_items=2), required=True,
                        doc="Center (two values, for the two position states)."),
        "radius": Field(Number(exclusive_minimum=0.0), required=True, doc="Radius, > 0."),
        "omega": Field(Number(), required=True,
                       doc="Angular speed [rad/s]; > 0 counter-clockwise, < 0 clockwise."),
        "phase": Field(Number(), default=0.0, doc="Angle at t = 0 [rad]."),
        "states": Field(Seq(String(identifier=True), min_items=2, max_items=2), default=None,
                        doc="The two position states of the plane (default: the first two states)."),
        "velocities": Field(Seq(String(identifier=True), max_items=2), default=None,
                            doc="The two velocity states moved consistently (default: vX for pX when "
                                "such states exist; [] for none)."),
        "rest": Field(MapOf(Number()), default={},
                      doc="Values of the other states (default 0)."),
    }, doc="A circular orbit in the plane of two states."),
})

REGION = Variants(by="type", forms={
    "box": Record({
        "type": Field(String(), required=True),
        "bounds": Field(MapOf(Seq(Number(), min_items=2, max_items=2)), required=True,
                        doc="state name -> [lower, upper]; states not listed are unconstrained."),
    }, doc="An axis-aligned box over some states."),
    "polytope": Record({
        "type": Field(String(), required=True),
        "A": Field(MATRIX, required=True, doc="k x n matrix (or k x len(states))."),
        "lower": Field(VECTOR, required=True, doc="k lower bounds of A x."),
        "upper": Field(VECTOR, required=True, doc="k upper bounds of A x."),
        "states": Field(NAMES, default=None, doc="The states the columns of A refer to (default: all)."),
    }, doc="A polytope lower <= A x <= upper."),
    "polygon": Record({
        "type": Field(String(), required=True),
        "vertices": Field(Seq(Seq(Number(), min_items=2, max_items=2), min_items=3,
                              max_items=MAX_POLYGON_VERTICES), required=True,
                          doc="Vertices [x, y] in order around the boundary (not closed; "
                              f"convex or not, no self-intersection; at most {MAX_POLYGON_VERTICES})."),
        "states": Field(Seq(String(identifier=True), min_items=2, max_items=2), default=None,
                        doc="The two position states of the plane (default: the workspace's)."),
    }, doc="A polygon in the plane of two position states (the workspace plane)."),
})

PREDICATE = Variants(by=None, markers={"track": "track", "inside": "inside"}, forms={
    "track": Record({
        "track": Field(String(identifier=True), required=True, doc="Name of a trajectory."),
        "epsilon": Field(Number(exclusive_minimum=0.0), required=True, doc="Tolerance, > 0."),
        "states": Field(NAMES, default=None, doc="States compared (default: all)."),
    }, doc="||x_S - z_S(t)|| <= epsilon."),
    "inside": Record({
        "inside": Field(String(identifier=True), required=True, doc="Name of a region."),
    }, doc="x in the region (boundary included)."),
})

# ---- the workspace section (issue 11): kept in its own table entries
PAIR = Seq(Number(), min_items=2, max_items=2)
OBSTACLE = Variants(by=None, markers={"polygon": "polygon", "box": "box"}, forms={
    "polygon": Record({
        "polygon": Field(Seq(PAIR, min_items=3, max_items=MAX_POLYGON_VERTICES), required=True,
                         doc="Vertices [x, y] in order around the boundary (no self-intersection; "
                             f"at most {MAX_POLYGON_VERTICES}: a finer outline cuts the free space "
                             "into thousands of cells)."),
    }, doc="A polygonal obstacle."),
    "box": Record({
        "box": Field(MapOf(PAIR), required=True,
                     doc="The two position states -> [lower, upper]."),
    }, doc="An axis-aligned box obstacle."),
})
WORKSPACE = Record({
    "states": Field(Seq(String(identifier=True), min_items=2, max_items=2), required=True,
                    doc="The two position states of the plant (the plane of the map)."),
    "bounds": Field(MapOf(PAIR), required=True,
                    doc="Each of the two states -> [lower, upper]: the map's outer box."),
    "clearance": Field(Number(minimum=0.0), default=0.0,
                       doc="Obstacles are inflated by this much [position units]."),
    "obstacles": Field(MapOf(OBSTACLE), default={},
                       doc="Named obstacles: {polygon: [[x, y], ...]} or {box: {px: [lo, hi], py: [lo, hi]}}."),
}, doc="A planar map: the planner routes through convex cells of the free space.")

SPECIFICATION = Record({
    "cosafe": Field(String(), default=None,
                    doc="Co-safe LTL formula over predicate names (or give `formula`)."),
    "safe": Field(String(), default=None, doc="Safe LTL formula over predicate names."),
    "cosafe_hoa": Field(String(), default=None,
                        doc="The co-safe part as a deterministic automaton in an HOA file (path "
                            "relative to the mission file), e.g. written by Spot or Owl; its good "
                            "prefixes are the accepted words."),
    "formula": Field(String(), default=None,
                     doc="The whole LTL formula instead of `cosafe` and `safe`: its top-level "
                         "conjuncts are split into the co-safe and the safe part."),
    "exclusive": Field(Seq(Seq(String(identifier=True), min_items=2)), default=None,
                       doc="Groups of predicates of which at most one holds at a time "
                           "(default: all tracking predicates; [] for none)."),
    "constraints": Field(Seq(String()), default=[],
                         doc="Propositional formulas that every producible letter satisfies."),
})

CONTROLLER = Record({
    "name": Field(String(), default=DEFAULT_CONTROLLER, doc="Registered controller name."),
    "params": Field(MapOf(AnyValue()), default={}, doc="Keyword parameters of the controller."),
})

SIMULATION = Record({
    "stage_time": Field(Number(exclusive_minimum=0.0), default=60.0, doc="Longest time of one stage [s]."),
    "total_time": Field(Number(exclusive_minimum=0.0), default=300.0, doc="Longest time of the mission [s]."),
    "hold_time": Field(Number(minimum=0.0), default=5.0,
                       doc="Time kept running after the co-safe part is satisfied [s]."),
    "horizon": Field(Number(exclusive_minimum=0.0), default=100.0,
                     doc="Horizon over which references must stay in the safety set [s]."),
    "rtol": Field(Number(exclusive_minimum=0.0), default=1e-6, doc="Integrator relative tolerance."),
    "atol": Field(Number(exclusive_minimum=0.0), default=1e-8, doc="Integrator absolute tolerance."),
    "max_step": Field(Number(exclusive_minimum=0.0, nullable=True), default=None,
                      doc="Largest integrator step [s] (null: no limit)."),
    "seed": Field(Integer(minimum=0, nullable=True), default=0, doc="Random seed (null: fresh entropy)."),
    "warm_start": Field(Boolean(), default=True, doc="Reuse learned weights between stages."),
    "free_state_bound": Field(Number(exclusive_minimum=0.0, nullable=True), default=None,
                              doc="null (default): states no safety region constrains keep their own "
                                  "coordinates (no bound); a number M: add the real constraint "
                                  "|x_i| <= M for them."),
    "wall_time": Field(Number(exclusive_minimum=0.0, nullable=True), default=600.0,
                       doc="Wall-clock budget of the run [s]; when it runs out the run ends, not "
                           "satisfied (exit 1, reason wall-time). null: no limit."),
    "max_steps": Field(Integer(minimum=1, nullable=True), default=200_000,
                       doc="Solver-step budget of one stage (and of the hold); past it the run ends, "
                           "not satisfied (exit 1, reason step-budget). null: no limit."),
})

MISSION = Record({
    "name": Field(String(pattern=MISSION_NAME.pattern), default=None,
                  doc="Mission name (output folder); default: the file name without extension."),
    "description": Field(String(), default=None, doc="Free text."),
    "system": Field(SYSTEM, required=True, doc="The plant."),
    "initial_state": Field(VECTOR_OR_BY_NAME, required=True, doc="x(0): n values or state name -> value."),
    "trajectories": Field(MapOf(TRAJECTORY), default={}, doc="Named reference trajectories."),
    "regions": Field(MapOf(REGION), default={}, doc="Named polytopes."),
    "workspace": Field(WORKSPACE, default=None,
                       doc="Planar map with obstacles (bounds, clearance, obstacles)."),
    "predicates": Field(MapOf(PREDICATE, key_pattern=r"^(?!(true|false|xor)$)[a-z][A-Za-z0-9_]*$",
                              key_problem="cannot be a predicate name: formula atoms start with a lower-case "
                                          "letter and are not true, false or xor"),
                        required=True, doc="Named atomic predicates."),
    "specification": Field(SPECIFICATION, required=True, doc="The temporal-logic mission."),
    "controller": Field(CONTROLLER, default={}, doc="Which controller and its parameters."),
    "simulation": Field(SIMULATION, default={}, doc="Time limits and solver settings."),
}, doc="An ltlplan mission file.")


# ------------------------------------------------------------------------------ checking

def kind_of(value: Any) -> str:
    """How ``value`` is named in messages (``a mapping``, ``a list``, ``a string``...)."""
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if value is None:
        return "null"
    if isinstance(value, (int, float)):
        return f"the number {value}"
    return f"the string {value!r}" if len(str(value)) < 40 else "a string"


def _suggest(word: str, options) -> str | None:
    close = difflib.get_close_matches(word, sorted(options), n=1, cutoff=0.5)
    return f"did you mean `{close[0]}`?" if close else None


_DATE = __import__("re").compile(r"^[0-9]{4}-[0-9]{1,2}-[0-9]{1,2}([Tt ]|$)")

#: largest integer written in a file that is accepted as a number (beyond it a float overflows)
LARGEST = 1.7976931348623157e308


def as_float(value: Any, key: str) -> float:
    """``float(value)`` for an int or float from a file, refusing integers too large for a float.

    Examples
    --------
    >>> as_float(3, "k")
    3.0
    >>> as_float(10 ** 400, "k")
    Traceback (most recent call last):
    ...
    ltlplan.mission.schema.SchemaViolation: the integer 1000...000 (401 digits) is too large to be a number (the largest is about 1.8e308)
    """
    try:
        return float(value)
    except OverflowError:
        raise SchemaViolation(f"the integer {_short_int(value)} is too large to be a number "
                              f"(the largest is about 1.8e308)", key) from None


def _short_int(v: int) -> str:
    text = str(v)
    return text if len(text) <= 20 else f"{text[:4]}...{text[-3:]} ({len(text.lstrip('-'))} digits)"


def check_plain_numbers(value: Any, key: str) -> None:
    """Refuse, anywhere inside ``value`` (a parameter given as any YAML), an integer too large for a
    float and a date, which YAML reads as a timestamp (for values that are not checked by type)."""
    if isinstance(value, bool):
        return
    if isinstance(value, int):
        if abs(value) > LARGEST:
            as_float(value, key)
    elif isinstance(value, str):
        if _DATE.match(value.strip()):
            raise SchemaViolation(f"`{value}` is a date (YAML reads it as a timestamp), not a number; "
                                  "put it in quotes if text was meant", key)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            check_plain_numbers(v, child_path(key, i))
    elif isinstance(value, dict):
        for k, v in value.items():
            check_plain_numbers(v, child_path(key, k))


def check(value: Any, spec: Any, key: str, number: Callable[[str, str], float]) -> Any:
    """Validate ``value`` against ``spec``; return it with defaults filled in and numbers as float.

    ``number(text, key)`` evaluates a number written as a string (a constant expression).

    Raises
    ------
    SchemaViolation
    """
    if isinstance(spec, Number):
        if value is None and spec.nullable:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise SchemaViolation(f"expected a number, found {kind_of(value)}", key)
        if isinstance(value, str) and _DATE.match(value.strip()):
            raise SchemaViolation(f"`{value}` is a date (YAML reads it as a timestamp), not a number", key,
                                  hint="write the time in seconds, e.g. 60")
        x = number(value, key) if isinstance(value, str) else as_float(value, key)
        if not math.isfinite(x):
            raise SchemaViolation(f"{x} is not a finite number", key)
        if spec.exclusive_minimum is not None and not x > spec.exclusive_minimum:
            raise SchemaViolation(f"must be > {spec.exclusive_minimum:g}, got {x:g}", key)
        if spec.minimum is not None and not x >= spec.minimum:
            raise SchemaViolation(f"must be >= {spec.minimum:g}, got {x:g}", key)
        return x
    if isinstance(spec, Integer):
        if value is None and spec.nullable:
            return None
        if isinstance(value, bool) or not isinstance(value, int):
            raise SchemaViolation(f"expected an integer, found {kind_of(value)}", key)
        if spec.minimum is not None and value < spec.minimum:
            raise SchemaViolation(f"must be >= {spec.minimum}, got {value}", key)
        return value
    if isinstance(spec, Boolean):
        if not isinstance(value, bool):
            raise SchemaViolation(f"expected true or false, found {kind_of(value)}", key)
        return value
    if isinstance(spec, String):
        if not isinstance(value, str):
            hint = None
            if isinstance(value, (list, dict)):
                hint = "YAML reads [...] and {...} as a list or mapping: put the text in quotes"
            raise SchemaViolation(f"expected a string, found {kind_of(value)}", key, hint=hint)
        import re

        if spec.identifier and not re.match(_IDENT, value):
            raise SchemaViolation(f"`{value}` is not a name (letters, digits and _, not starting with a digit)", key)
        if spec.pattern and not re.match(spec.pattern, value):
            raise SchemaViolation(f"`{value}` does not have the expected form", key)
        return value
    if isinstance(spec, Expression):
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise SchemaViolation(f"expected an expression (a string such as \"-x1 + x2\") or a number, "
                                  f"found {kind_of(value)}", key)
        return value
    if isinstance(spec, AnyValue):
        check_plain_numbers(value, key)
        return value
    if isinstance(spec, Seq):
        if not isinstance(value, list):
            raise SchemaViolation(f"expected a list, found {kind_of(value)}", key)
        if spec.min_items is not None and len(value) < spec.min_items:
            raise SchemaViolation(f"expected at least {spec.min_items} entries, found {len(value)}", key)
        if spec.max_items is not None and len(value) > spec.max_items:
            raise SchemaViolation(f"expected at most {spec.max_items} entries, found {len(value)}", key)
        return [check(v, spec.item, child_path(key, i), number) for i, v in enumerate(value)]
    if isinstance(spec, MapOf):
        if not isinstance(value, dict):
            raise SchemaViolation(f"expected a mapping (name: value), found {kind_of(value)}", key)
        import re

        out = {}
        for k, v in value.items():
            if not re.match(spec.key_pattern or _IDENT, k):
                problem = spec.key_problem or "is not a valid name (letters, digits and _, not starting with a digit)"
                raise SchemaViolation(f"`{k}` {problem}", child_path(key, k), at_key=True)
            out[k] = check(v, spec.value, child_path(key, k), number)
        return out
    if isinstance(spec, Either):
        cands = [o for o in spec.options
                 if (isinstance(o, Seq) and isinstance(value, list))
                 or (isinstance(o, (MapOf, Record, Variants)) and isinstance(value, dict))]
        if len(cands) > 1 and isinstance(value, list) and value:
            nested = isinstance(value[0], list)
            cands = [o for o in cands if isinstance(o, Seq) and isinstance(o.item, Seq) == nested] or cands
        if cands:
            return check(value, cands[0], key, number)
        kinds = " or ".join(sorted({o.label for o in spec.options}))
        raise SchemaViolation(f"expected {kinds}, found {kind_of(value)}", key)
    if isinstance(spec, Record):
        return _check_record(value, spec, key, number)
    if isinstance(spec, Variants):
        if not isinstance(value, dict):
            raise SchemaViolation(f"expected a mapping, found {kind_of(value)}", key)
        if spec.by is not None:
            if spec.by not in value:
                raise SchemaViolation(f"missing key `{spec.by}` (one of: {', '.join(spec.forms)})", key)
            form = value[spec.by]
            if not isinstance(form, str) or form not in spec.forms:
                hint = _suggest(str(form), spec.forms)
                raise SchemaViolation(f"unknown {spec.by} `{form}`; expected one of: {', '.join(spec.forms)}",
                                      child_path(key, spec.by), hint=hint)
            return _check_record(value, spec.forms[form], key, number)
        present = [name for name, marker in spec.markers.items() if marker in value]
        if not present:
            keys = ", ".join(f"`{m}`" for m in spec.markers.values())
            near = None
            for k in value:
                near = near or _suggest(k, spec.markers.values())
            raise SchemaViolation(f"expected one of the keys {keys}", key, hint=near)
        if len(present) > 1:
            keys = " and ".join(f"`{spec.markers[p]}`" for p in present)
            raise SchemaViolation(f"{keys} cannot be used together", key)
        return _check_record(value, spec.forms[present[0]], key, number)
    raise TypeError(f"unknown spec {spec!r}")  # pragma: no cover


def _check_record(value: Any, spec: Record, key: str, number) -> dict:
    if not isinstance(value, dict):
        raise SchemaViolation(f"expected a mapping, found {kind_of(value)}", key)
    for k in value:
        if k not in spec.fields:
            hint = _suggest(k, spec.fields) or ("valid keys: " + ", ".join(spec.fields))
            raise SchemaViolation(f"unknown key `{k}`", child_path(key, k), hint=hint, at_key=True)
    out = {}
    for name, fld in spec.fields.items():
        if name in value:
            out[name] = check(value[name], fld.type, child_path(key, name), number)
        elif fld.required:
            where = f" in `{key}`" if key else ""
            what = f" ({fld.doc[0].lower()}{fld.doc[1:].rstrip('.')})" if fld.doc else ""
            raise SchemaViolation(f"missing key `{name}`{where}{what}", key)
        else:
            default = fld.default
            out[name] = dict(default) if isinstance(default, dict) else (
                list(default) if isinstance(default, list) else default)
            if isinstance(fld.type, Record) and isinstance(out[name], dict):
                out[name] = _check_record(out[name], fld.type, child_path(key, name), number)
    return out


def all_key_paths(spec: Any = MISSION, prefix: str = "") -> set[str]:
    """Every key path the table accepts; ``*`` stands for a user-chosen name, ``[]`` for a list.

    Examples
    --------
    >>> "predicates.*.epsilon" in all_key_paths()
    True
    """
    out: set[str] = set()
    if isinstance(spec, Record):
        for name, fld in spec.fields.items():
            p = f"{prefix}.{name}" if prefix else name
            out.add(p)
            out |= all_key_paths(fld.type, p)
    elif isinstance(spec, Variants):
        for form in spec.forms.values():
            out |= all_key_paths(form, prefix)
    elif isinstance(spec, MapOf):
        out |= all_key_paths(spec.value, prefix + ".*")
    elif isinstance(spec, Seq):
        out |= all_key_paths(spec.item, prefix + "[]")
    elif isinstance(spec, Either):
        for o in spec.options:
            out |= all_key_paths(o, prefix)
    return out


# ------------------------------------------------------------------------------ JSON Schema

def _json(spec: Any, doc: str = "") -> dict:
    s: dict[str, Any]
    if isinstance(spec, Number):
        s = {"type": ["number", "string"]}
        if spec.nullable:
            s["type"].append("null")
        if spec.minimum is not None:
            s["minimum"] = spec.minimum
        if spec.exclusive_minimum is not None:
            s["exclusiveMinimum"] = spec.exclusive_minimum
    elif isinstance(spec, Integer):
        s = {"type": ["integer", "null"] if spec.nullable else "integer"}
        if spec.minimum is not None:
            s["minimum"] = spec.minimum
    elif isinstance(spec, Boolean):
        s = {"type": "boolean"}
    elif isinstance(spec, String):
        s = {"type": "string"}
        if spec.identifier:
            s["pattern"] = _IDENT
        elif spec.pattern:
            s["pattern"] = spec.pattern
    elif isinstance(spec, Expression):
        s = {"type": ["string", "number"]}
    elif isinstance(spec, AnyValue):
        s = {}
    elif isinstance(spec, Seq):
        s = {"type": "array", "items": _json(spec.item)}
        if spec.min_items is not None:
            s["minItems"] = spec.min_items
        if spec.max_items is not None:
            s["maxItems"] = spec.max_items
    elif isinstance(spec, MapOf):
        s = {"type": "object", "propertyNames": {"pattern": spec.key_pattern or _IDENT},
             "additionalProperties": _json(spec.value)}
    elif isinstance(spec, Either):
        s = {"oneOf": [_json(o) for o in spec.options]}
    elif isinstance(spec, Record):
        s = {"type": "object", "properties": {}, "additionalProperties": False}
        if spec.doc:
            s["description"] = spec.doc
        for name, fld in spec.fields.items():
            s["properties"][name] = _json(fld.type, fld.doc)
            if not fld.required and fld.default not in (None, {}, []) and not isinstance(fld.type, Record):
                s["properties"][name]["default"] = fld.default
        req = [n for n, f in spec.fields.items() if f.required]
        if req:
            s["required"] = req
    elif isinstance(spec, Variants):
        forms = []
        for fname, form in spec.forms.items():
            f = _json(form)
            if spec.by is not None:
                f["properties"][spec.by] = {"const": fname}
            forms.append(f)
        s = {"type": "object", "oneOf": forms}
    else:  # pragma: no cover
        raise TypeError(spec)
    if doc and "description" not in s:
        s["description"] = doc
    return s


def json_schema() -> dict:
    """The JSON Schema (draft 2020-12) of mission files, built from :data:`MISSION`."""
    s = _json(MISSION)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": "https://ltlplan.example/schema/mission.json",
            "title": "ltlplan mission", **s}


def dumps_schema() -> str:
    """:func:`json_schema` as the text stored in ``schema.json``."""
    return json.dumps(json_schema(), indent=2) + "\n"


def load_packaged_schema() -> dict:
    """The shipped ``schema.json`` (package data)."""
    from importlib import resources

    return json.loads((resources.files("ltlplan.mission") / "schema.json").read_text(encoding="utf-8"))
