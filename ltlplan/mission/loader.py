"""Load a mission file: YAML -> validated, frozen :class:`~ltlplan.mission.model.Mission`.

The work is done in three passes, each reporting errors as a
:class:`~ltlplan.errors.MissionError` with file, line, column and key path:

1. :mod:`ltlplan.mission.yamlsafe` reads the file with the safe loader and records the position
   of every value (size limit, alias-bomb protection, duplicate keys, tags refused);
2. :func:`ltlplan.mission.schema.check` validates it against the format table (unknown keys
   with the closest valid key, types, missing keys, defaults);
3. this module resolves names and builds the objects: the plant (compiled expressions with
   symbolic Jacobians, a built-in model, or an opted-in Python entry point), the trajectories,
   regions, predicates, the formulas (parsed, classified, atoms checked; positions inside a
   formula are mapped into the file), the controller (through the registry) and the simulation
   settings.

Examples
--------
>>> from importlib import resources
>>> m = load_mission_text('''
... system: {model: paper}
... initial_state: [1.0, -1.0]
... trajectories:
...   z1: {type: linear, H: [[0, 0.5], [-0.5, 0]], z0: [0, 0.5]}
... predicates:
...   p1: {track: z1, epsilon: 0.6}
... specification: {cosafe: F p1}
... ''', name="demo")
>>> m.name, m.state_names, m.predicates["p1"].states
('demo', ('x1', 'x2'), (0, 1))
>>> m.where("predicates.p1.epsilon")
(7, 28)
"""

from __future__ import annotations

import difflib
import importlib
import inspect
import math
import os
import re
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Mapping, Sequence, Union

import numpy as np

from ..errors import (ControllerError, ExpressionError, FormulaClassError, LtlplanError,
                      LTLSyntaxError, MissionError)
from . import schema as S
from .yamlsafe import MAX_BYTES, Document, child_path, load_yaml_file, load_yaml_text, read_text_file

if TYPE_CHECKING:
    from .model import Mission

__all__ = ["load_mission", "load_mission_text"]

#: Overrides as a mapping of dotted keys to values, or as (key, value) pairs (``--set`` order).
Overrides = Union[Mapping[str, Any], Sequence[tuple[str, Any]]]

#: largest HOA file a mission may name (``specification.cosafe_hoa``), in bytes
HOA_MAX_BYTES = 10 * MAX_BYTES

_PREDICATE_NAME = re.compile(r"^[a-z][A-Za-z0-9_]*$")
_LTL_WORDS = {"true", "false", "xor"}


def load_mission(path: str | os.PathLike, *, overrides: Overrides | None = None,
                 seed: int | None = None, origins: Mapping[str, str] | None = None) -> "Mission":
    """Load and validate a mission file.

    Parameters
    ----------
    path : str or path-like
        A YAML mission file (see the "Mission file reference" in README.md).
    overrides : mapping or sequence of (key, value) pairs, optional
        Settings replaced before validation (``--set``): dotted key paths of the file such as
        ``simulation.stage_time`` or ``controller.params.exploration.seed`` and their values
        (see :mod:`ltlplan.mission.overrides`).  They go through the same checks as the file;
        an error names the override.  A mapping may nest (``{"simulation": {"stage_time": 5}}``
        sets one field); in a sequence of pairs (as ``--set`` gives them) a mapping value
        replaces the whole value at its key, as the same text in the file would.
    seed : int, optional
        Replaces ``simulation.seed`` (``--seed``), and a ``seed`` controller parameter if the
        file sets one.
    origins : mapping, optional
        key -> how it was given (default ``--set``), for messages.

    Returns
    -------
    Mission

    Raises
    ------
    MissionError
        For every kind of bad input, with ``path``, ``line``, ``column`` and ``key``
        (``predicates.p1.epsilon``) set where known.

    Examples
    --------
    >>> import ltlplan, pathlib
    >>> p = pathlib.Path(ltlplan.__file__).parents[1] / "missions" / "paper_example.yaml"
    >>> m = ltlplan.load_mission(p) if p.exists() else None
    >>> m is None or m.specification.cosafe_text == "F p2 & (!p2 U p1)"
    True
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"load_mission expects a file name (str or path), got {type(path).__name__}")
    doc = load_yaml_file(path)
    stem = os.path.splitext(os.path.basename(os.fspath(path)))[0]
    return build_mission(doc, stem, overrides=overrides, seed=seed, origins=origins)


def load_mission_text(text: str, *, name: str = "mission", path: str | None = None,
                      overrides: Overrides | None = None, seed: int | None = None) -> "Mission":
    """Load a mission from YAML text (``name`` is the default mission name; ``overrides`` and
    ``seed`` as for :func:`load_mission`)."""
    if not isinstance(text, str):
        raise TypeError(f"load_mission_text expects the YAML text as a str, got {type(text).__name__}")
    doc = load_yaml_text(text, path=path)
    return build_mission(doc, name, overrides=overrides, seed=seed)


def build_mission(doc: Document, default_name: str, *, overrides: Overrides | None = None,
                  seed: int | None = None, origins: Mapping[str, str] | None = None) -> "Mission":
    """Validate a parsed document (with optional overrides) into a :class:`Mission`.

    The mission keeps the document (``Mission.source``), so that
    :func:`ltlplan.execute.apply_overrides` can validate later overrides the same way.
    """
    doc, notes = with_overrides(doc, overrides, seed=seed, origins=origins)
    mission = _Builder(doc, default_name).build()
    if notes:
        object.__setattr__(mission, "notes", tuple(getattr(mission, "notes", ())) + tuple(notes))
        import logging

        for note in notes:
            logging.getLogger("ltlplan.mission").info("%s", note)
    return mission


def with_overrides(doc: Document, overrides: Overrides | None, *, seed: int | None = None,
                   origins: Mapping[str, str] | None = None) -> tuple[Document, list[str]]:
    """A copy of ``doc`` with the overrides set (see :func:`ltlplan.mission.overrides.apply_to_data`)
    and their key paths recorded, so that errors name them; and the notes to show."""
    from . import overrides as O

    if overrides is None:
        items: list = []
    elif isinstance(overrides, Mapping):
        items = list(overrides.items())
    elif isinstance(overrides, (list, tuple)):
        items = [tuple(kv) for kv in overrides]
    else:
        raise TypeError(f"overrides must be a mapping or a list of (key, value) pairs, "
                        f"got {type(overrides).__name__}")
    org = dict(origins or {})
    if seed is not None:
        import numbers

        if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
            raise TypeError(f"seed must be an int, got {type(seed).__name__}")
        seed = int(seed)
        # an explicit --seed wins over every seed in the file (also exploration.seed)
        for key, value in O.seed_overrides(doc.data, seed):
            items.append((key, value))
            org.setdefault(key, "--seed")
    if not items:
        return doc, []
    shown = [str(k) for k, _ in items]  # as the user wrote them, for messages
    items = O.state_keys(items, doc.data, lambda: _state_names_of(doc.data))
    # a mapping of overrides (the library's form) may nest: {"simulation": {"stage_time": 5}}
    # sets the keys it contains; pairs (as --set gives them) set a mapping value whole
    data, notes = O.apply_to_data(doc.data, items, origin=org or "--set",
                                  controller_params=_controller_parameters,
                                  nested=isinstance(overrides, Mapping))
    new = Document(data=data, locations=dict(doc.locations), key_locations=dict(doc.key_locations),
                   nodes=dict(doc.nodes), text=doc.text, path=doc.path)
    new.overridden = dict(doc.overridden)
    for (key, value), written in zip(items, shown):
        k = O.format_key(O._normalise(O.split_key(str(key))))
        new.overridden[k] = (org.get(written, "--set"), written, value)
    return new, notes


def _state_names_of(data: Any) -> list[str] | None:
    """The state names of a mission's plain data (written out, or those of the built-in model)."""
    system = data.get("system") if isinstance(data, dict) else None
    if not isinstance(system, dict):
        return None
    if isinstance(system.get("states"), list):
        return [str(s) for s in system["states"]]
    if isinstance(system.get("model"), str):
        try:
            from ..systems import models

            params = system.get("params")
            if not isinstance(params, dict):
                params = {}
            return list(models.get_model(system["model"], **{k: _yaml12_number(v) for k, v in params.items()})
                        .state_names)
        except Exception:  # noqa: BLE001 - the loader reports a bad model
            return None
    return None


def _controller_parameters(name: str):
    """The keyword parameters of a registered controller, or None when it is not registered."""
    try:
        from ..control import get

        cls = get(name)
        sig = inspect.signature(cls)
    except Exception:  # noqa: BLE001 - unknown controller: the loader reports it
        return None
    return [p.name for p in sig.parameters.values() if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)]


def _closest(word: str, options) -> str | None:
    close = difflib.get_close_matches(str(word), sorted(options), n=1, cutoff=0.5)
    return f"did you mean `{close[0]}`?" if close else None


class _Builder:
    def __init__(self, doc: Document, default_name: str) -> None:
        self.doc = doc
        self.default_name = default_name
        self.params: dict[str, float] = {}

    # ------------------------------------------------------------------ errors
    def error(self, key: str, message: str, *, hint: str | None = None, at_key: bool = False,
              offset: int | None = None) -> MissionError:
        ov = self._override_of(key)
        if ov is not None:
            origin, okey, value = ov
            shown = okey if okey == key else f"{okey} ({key})"
            if okey.startswith(key + ".") or okey.startswith(key + "["):
                shown = f"{key} (after {origin} {okey}={_short_value(value)})"
                return MissionError(message, path=self.doc.path, key=shown,
                                    line=None, column=None, hint=hint)
            if origin == "--seed":
                return MissionError(message, key=f"--seed {value}", hint=hint)
            return MissionError(message, key=f"{origin} {shown}", hint=hint)
        if offset is not None:
            line, column = self.doc.position_in_string(key, offset)
        elif at_key and key in self.doc.key_locations:
            line, column = self.doc.key_locations[key]
        else:
            line, column = self.doc.where(key)
        return MissionError(message, path=self.doc.path, key=key or None, line=line, column=column, hint=hint)

    def _override_of(self, key: str):
        """The override that set ``key`` (or one of its parents or children), if any."""
        overridden = self.doc.overridden
        if not overridden:
            return None
        best = None
        for k, ov in overridden.items():
            if key == k or key.startswith(k + ".") or key.startswith(k + "["):
                if best is None or len(k) > len(best[0]):
                    best = (k, ov)
        if best is not None:
            return best[1]
        for k, ov in overridden.items():
            if key and (k.startswith(key + ".") or k.startswith(key + "[")):
                return ov
        return None

    def number(self, text: str, key: str) -> float:
        """A number written as a string: a constant expression over the parameters."""
        from ..systems.expr import evaluate_constant

        try:
            return evaluate_constant(text, self.params)
        except ExpressionError as exc:
            raise self._expr_error(key, exc, "expected a number or a constant expression") from None

    def _expr_error(self, key: str, exc: ExpressionError, what: str = "invalid expression") -> MissionError:
        from ..systems.expr import window

        offset = exc.offset if exc.offset is not None else max(0, exc.column - 1)
        shown, shift = window(_one_line(exc.text), offset)
        caret = " " * shift + "^" * max(1, min(exc.length, len(shown) - shift))
        return self.error(key, f"{what}: {exc.reason}\n    {shown}\n    {caret}", offset=offset)

    # ------------------------------------------------------------------ driver
    def build(self):
        from .model import Mission

        raw = self.doc.data
        self._read_parameters(raw)
        try:
            data = S.check(raw, S.MISSION, "", self.number)
        except S.SchemaViolation as v:
            raise self.error(v.key, v.message, hint=v.hint, at_key=v.at_key) from None
        system = self._system(data["system"])
        self.names = tuple(system.state_names)
        self.n = len(self.names)
        x0 = self._vector(data["initial_state"], "initial_state")
        trajectories = {k: self._trajectory(k, v) for k, v in data["trajectories"].items()}
        regions = {k: self._region(k, v) for k, v in data["regions"].items()}
        predicates = {k: self._predicate(k, v, trajectories, regions) for k, v in data["predicates"].items()}
        spec = self._specification(data["specification"], predicates)
        workspace = self._workspace(data.get("workspace"), regions, predicates, spec, x0,
                                    trajectories)
        controller = self._controller(data["controller"])
        simulation = self._simulation(data["simulation"])
        name = data["name"] or self.default_name
        kwargs = {}
        fields = getattr(Mission, "__dataclass_fields__", {})
        if "description" in fields:
            kwargs["description"] = data["description"]
        if "source" in fields:
            kwargs["source"] = self.doc
        if workspace is not None:
            kwargs["workspace"] = workspace
        try:
            return Mission(name=name, system=system, initial_state=x0, trajectories=trajectories,
                           regions=regions, predicates=predicates, specification=spec,
                           controller=controller, simulation=simulation, path=self.doc.path,
                           locations=dict(self.doc.locations), **kwargs)
        except (LtlplanError, ValueError, TypeError) as exc:  # pragma: no cover - defensive
            raise self.error("", f"invalid mission: {exc}") from None

    def _read_parameters(self, raw: dict) -> None:
        """``system.parameters`` first: every other number may use them."""
        from ..systems.expr import check_name

        system = raw.get("system")
        if not isinstance(system, dict) or "parameters" not in system:
            return
        params = system["parameters"]
        if not isinstance(params, dict):
            return  # the schema check reports it
        for k, v in params.items():
            key = f"system.parameters.{k}"
            try:
                check_name(k, "parameter name")
            except ExpressionError as exc:
                raise self.error(key, exc.reason, at_key=True) from None
            if isinstance(v, bool) or not isinstance(v, (int, float, str)):
                raise self.error(key, "expected a number")
            try:
                x = S.as_float(v, key) if not isinstance(v, str) else self.number(v, key)
            except S.SchemaViolation as viol:
                raise self.error(key, viol.message) from None
            if not math.isfinite(x):
                raise self.error(key, f"{v} is not a finite number")
            self.params[k] = x

    # ------------------------------------------------------------------ system
    def _system(self, spec: dict):
        if "f" in spec:
            return self._expression_system(spec)
        if "model" in spec:
            return self._model_system(spec)
        return self._entry_point_system(spec)

    def _names(self, names: list[str], key: str, what: str) -> tuple[str, ...]:
        from ..systems.expr import check_name

        seen: dict[str, int] = {}
        for i, s in enumerate(names):
            k = child_path(key, i)
            try:
                check_name(s, what)
            except ExpressionError as exc:
                raise self.error(k, exc.reason) from None
            if s in seen:
                raise self.error(k, f"duplicate {what} `{s}` (also entry {seen[s]})")
            if s in self.params:
                raise self.error(k, f"{what} `{s}` is also the name of a parameter")
            seen[s] = i
        return tuple(names)

    def _parse_entries(self, entries: list, names: tuple[str, ...], key: str):
        return [self._parse_one(e, names, child_path(key, i)) for i, e in enumerate(entries)]

    def _expression_system(self, spec: dict):
        from ..systems.dynamics import ControlAffine
        from ..systems.expr import compile_array

        states = self._names(spec["states"], "system.states", "state name")
        inputs = self._names(spec["inputs"], "system.inputs", "input name")
        clash = set(states) & set(inputs)
        if clash:
            raise self.error("system.inputs", f"input name `{sorted(clash)[0]}` is also a state name")
        n, m = len(states), len(inputs)
        f_entries = spec["f"]
        if len(f_entries) != n:
            raise self.error("system.f", f"f has {_count(len(f_entries), 'entry')} but there are {_count(n, 'state')} "
                                         f"({', '.join(states)})")
        g = spec["g"]
        if g and not isinstance(g[0], list):  # flat list: one input
            if m != 1:
                raise self.error("system.g", f"g is a flat list, which is only allowed for one input; "
                                             f"with {m} inputs write {n} rows of {m} entries")
            rows = [[e] for e in g]
            row_keys = [child_path("system.g", i) for i in range(len(g))]
            flat_keys = row_keys
        else:
            rows = g
            flat_keys = [child_path(child_path("system.g", i), j) for i, r in enumerate(g) for j in range(len(r))]
        if len(rows) != n:
            raise self.error("system.g", f"g has {_count(len(rows), 'row')} but there are {_count(n, 'state')}; "
                                         f"write {n} rows of {_count(m, 'entry')} (one per input)")
        for i, r in enumerate(rows):
            if len(r) != m:
                raise self.error(child_path("system.g", i),
                                 f"row {i} of g has {_count(len(r), 'entry')} but there "
                                 f"{'is' if m == 1 else 'are'} {_count(m, 'input')} ({', '.join(inputs)})")
        f_nodes = self._parse_entries(f_entries, states, "system.f")
        g_nodes = []
        for k, e in zip(flat_keys, [e for r in rows for e in r]):
            g_nodes.append(self._parse_one(e, states, k))
        f = compile_array(f_nodes, (n,), states)
        gc = compile_array(g_nodes, (n, m), states)
        try:
            return ControlAffine(f, gc, states, inputs, jac_f=f.jacobian(), jac_g=gc.jacobian(),
                                 name=spec.get("name") or "plant")
        except (LtlplanError, ValueError, TypeError, ArithmeticError) as exc:
            raise self.error("system", f"invalid plant: {exc}") from None

    def _parse_one(self, e, names, key):
        from ..systems.expr import Num, parse_expression

        if isinstance(e, str):
            try:
                return parse_expression(e, names, self.params)
            except ExpressionError as exc:
                raise self._expr_error(key, exc) from None
        return Num(float(e))

    def _model_system(self, spec: dict):
        from ..systems import models

        name = spec["model"]
        available = models.available_models()
        if name not in available:
            raise self.error("system.model", f"unknown model `{name}`; built-in models: {', '.join(available)}",
                             hint=_closest(name, available))
        params = {k: _yaml12_number(v) for k, v in spec["params"].items()}
        factory = getattr(models, "_MODELS", {}).get(name)
        if factory is not None:
            try:
                sig = inspect.signature(factory)
                accepts = {p.name for p in sig.parameters.values()
                           if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)}
                var_kw = any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values())
            except (TypeError, ValueError):  # pragma: no cover
                accepts, var_kw = set(), True
            if not var_kw:
                for k in params:
                    if k not in accepts:
                        valid = ", ".join(sorted(accepts)) or "none"
                        raise self.error(f"system.params.{k}", f"model `{name}` has no parameter `{k}`",
                                         hint=_closest(k, accepts) or f"its parameters: {valid}", at_key=True)
        try:
            system = models.get_model(name, **params)
        except (LtlplanError, ValueError, TypeError, ArithmeticError) as exc:
            raise self.error(self._param_key("system.params", params, str(exc)),
                             f"model `{name}`: {exc}") from None
        self._check_names_of(system, "system.model")
        return system

    def _check_names_of(self, system, key: str) -> None:
        from ..systems.expr import check_name

        for s in tuple(system.state_names) + tuple(system.input_names):
            try:
                check_name(s, "state name")
            except ExpressionError as exc:  # pragma: no cover - built-in models use plain names
                raise self.error(key, exc.reason) from None
            if s in self.params:
                raise self.error(f"system.parameters.{s}", f"parameter `{s}` has the name of a state or input",
                                 at_key=True)

    def _entry_point_system(self, spec: dict):
        if spec["allow_python"] is not True:
            raise self.error("system.allow_python",
                             "entry_point runs Python code named in the mission file; "
                             "set `allow_python: true` to allow it")
        target = spec["entry_point"]
        module_name, _, func_name = target.partition(":")
        try:
            module = importlib.import_module(module_name)
        except Exception as exc:
            raise self.error("system.entry_point", f"cannot import module `{module_name}`: "
                                                   f"{type(exc).__name__}: {exc}") from None
        fn = getattr(module, func_name, None)
        if not callable(fn):
            raise self.error("system.entry_point", f"module `{module_name}` has no function `{func_name}`")
        try:
            system = fn(**{k: _yaml12_number(v) for k, v in spec["params"].items()})
        except Exception as exc:
            raise self.error("system.entry_point", f"`{target}` failed: {type(exc).__name__}: {exc}") from None
        if not all(hasattr(system, a) for a in ("f", "g", "state_names", "input_names")):
            raise self.error("system.entry_point",
                             f"`{target}` returned {type(system).__name__}, not a ControlAffine")
        self._check_names_of(system, "system.entry_point")
        return system

    # ------------------------------------------------------------------ vectors
    def _vector(self, value, key: str, *, names: tuple[str, ...] | None = None) -> np.ndarray:
        names = names or self.names
        if isinstance(value, dict):
            for k in value:
                if k not in names:
                    raise self.error(child_path(key, k), f"unknown state `{k}`",
                                     hint=_closest(k, names) or f"states: {', '.join(names)}", at_key=True)
            missing = [s for s in names if s not in value]
            if missing:
                raise self.error(key, f"missing value for state{'s' if len(missing) > 1 else ''} "
                                      f"{', '.join(missing)} (all {len(names)} states are needed)")
            return np.array([value[s] for s in names], dtype=float)
        if len(value) != len(names):
            raise self.error(key, f"expected {len(names)} values (one per state: {', '.join(names)}), "
                                  f"found {len(value)}")
        return np.array(value, dtype=float)

    def _state_indices(self, names: list[str], key: str) -> tuple[int, ...]:
        out = []
        for i, s in enumerate(names):
            if s not in self.names:
                raise self.error(child_path(key, i), f"unknown state `{s}`",
                                 hint=_closest(s, self.names) or f"states: {', '.join(self.names)}")
            if self.names.index(s) in out:
                raise self.error(child_path(key, i), f"state `{s}` is listed twice")
            out.append(self.names.index(s))
        return tuple(out)

    def _matrix(self, rows: list[list[float]], key: str, shape: tuple[int | None, int | None],
                what: str) -> np.ndarray:
        r, c = shape
        if r is not None and len(rows) != r:
            raise self.error(key, f"{what} must have {r} rows, found {len(rows)} "
                                  f"(expected shape {r} x {c})")
        for i, row in enumerate(rows):
            if c is not None and len(row) != c or len(row) != len(rows[0]):
                want = c if c is not None else len(rows[0])
                raise self.error(child_path(key, i), f"row {i} of {what} has {_count(len(row), 'entry')}, "
                                                     f"expected {want}")
        return np.array(rows, dtype=float)

    # ------------------------------------------------------------------ trajectories
    def _trajectory(self, name: str, spec: dict):
        from ..systems.dynamics import Reference

        key = f"trajectories.{name}"
        kind = spec["type"]
        n = self.n
        try:
            if kind == "constant":
                point = self._vector(spec["point"], f"{key}.point")
                return Reference.constant(point, name=name)
            if kind == "linear":
                H = self._matrix(spec["H"], f"{key}.H", (n, n), "H")
                z0 = self._vector(spec["z0"], f"{key}.z0")
                return Reference.linear(H, z0, spec["t0"], name=name)
            if kind == "expression":
                return self._expression_trajectory(name, spec)
            return self._circle(name, spec)
        except (ControllerError, ValueError, TypeError, ArithmeticError) as exc:
            if isinstance(exc, MissionError):
                raise
            raise self.error(key, f"invalid trajectory: {exc}") from None

    def _expression_trajectory(self, name: str, spec: dict):
        from ..systems.dynamics import Reference
        from ..systems.expr import compile_array

        key = f"trajectories.{name}"
        h = spec["h"]
        if len(h) != self.n:
            raise self.error(f"{key}.h", f"h has {_count(len(h), 'entry')} but z has the state dimension {self.n} "
                                         f"({', '.join(self.names)})")
        nodes = self._parse_entries(h, self.names, f"{key}.h")
        hc = compile_array(nodes, (self.n,), self.names)
        z0 = self._vector(spec["z0"], f"{key}.z0")
        return Reference(hc, z0, spec["t0"], name=name, jac_h=hc.jacobian())

    def _circle(self, name: str, spec: dict):
        from ..systems.dynamics import Reference

        key = f"trajectories.{name}"
        n = self.n
        if n < 2:
            raise self.error(key, "a circle needs at least two states")
        pos = self._state_indices(spec["states"], f"{key}.states") if spec["states"] is not None else (0, 1)
        if spec["velocities"] is None:
            vel: tuple[int, ...] = ()
            cand = ["v" + self.names[i][1:] for i in pos if self.names[i].startswith("p")]
            if len(cand) == 2 and all(c in self.names for c in cand):
                vel = tuple(self.names.index(c) for c in cand)
        else:
            vel = self._state_indices(spec["velocities"], f"{key}.velocities")
            if len(vel) not in (0, 2):
                raise self.error(f"{key}.velocities", "give two velocity states, or [] for none")
        if set(vel) & set(pos):
            raise self.error(f"{key}.velocities", "a state cannot be both a position and a velocity")
        rest = np.zeros(n)
        for s, v in spec["rest"].items():
            if s not in self.names:
                raise self.error(f"{key}.rest.{s}", f"unknown state `{s}`", hint=_closest(s, self.names),
                                 at_key=True)
            i = self.names.index(s)
            if i in pos or i in vel:
                raise self.error(f"{key}.rest.{s}", f"`{s}` is moved by the circle; `rest` is for the other states",
                                 at_key=True)
            rest[i] = v
        (ca, cb), r, w, ph = spec["center"], spec["radius"], spec["omega"], spec["phase"]
        a, b = pos
        H = np.zeros((n, n))
        c0 = np.zeros(n)
        z0 = rest.copy()
        z0[a] = ca + r * math.cos(ph)
        z0[b] = cb + r * math.sin(ph)
        if vel:
            va, vb = vel
            z0[va] = -r * w * math.sin(ph)
            z0[vb] = r * w * math.cos(ph)
            H[a, va] = H[b, vb] = 1.0
            H[va, a] = H[vb, b] = -w * w
            c0[va], c0[vb] = w * w * ca, w * w * cb
        else:
            H[a, b], H[b, a] = -w, w
            c0[a], c0[b] = w * cb, -w * ca
        if not np.any(c0):
            return Reference.linear(H, z0, 0.0, name=name)
        Hc, cc = H.copy(), c0.copy()

        def h(z, Hc=Hc, cc=cc):
            return np.asarray(z) @ Hc.T + cc

        return Reference(h, z0, 0.0, name=name, jac_h=lambda z: Hc)

    # ------------------------------------------------------------------ regions
    def _region(self, name: str, spec: dict):
        from ..systems.polytope import Polytope

        key = f"regions.{name}"
        n = self.n
        if spec["type"] == "polygon":
            return self._polygon_region(name, spec, key)
        if spec["type"] == "box":
            rows, lo, hi, labels = [], [], [], []
            for s, (l, u) in spec["bounds"].items():
                k = f"{key}.bounds.{s}"
                if s not in self.names:
                    raise self.error(k, f"unknown state `{s}`",
                                     hint=_closest(s, self.names) or f"states: {', '.join(self.names)}", at_key=True)
                self._check_bound_scale(k, (l, u))
                if not l < u:
                    raise self.error(k, f"empty interior: lower bound {l:g} is not below upper bound {u:g}")
                a = np.zeros(n)
                a[self.names.index(s)] = 1.0
                rows.append(a)
                lo.append(l)
                hi.append(u)
                labels.append(f"{name}.{s}")
            if not rows:
                raise self.error(f"{key}.bounds", "a box needs bounds for at least one state")
            A = np.array(rows)
        else:
            cols = (self._state_indices(spec["states"], f"{key}.states") if spec["states"] is not None
                    else tuple(range(n)))
            Araw = self._matrix(spec["A"], f"{key}.A", (None, len(cols)), "A")
            if Araw.shape[1] != len(cols):
                raise self.error(f"{key}.A", f"A has {Araw.shape[1]} columns, expected {len(cols)} "
                                             f"({'one per state' if spec['states'] is None else 'one per listed state'})")
            k_rows = Araw.shape[0]
            A = np.zeros((k_rows, n))
            A[:, list(cols)] = Araw
            lo, hi = spec["lower"], spec["upper"]
            for bname, b in (("lower", lo), ("upper", hi)):
                if len(b) != k_rows:
                    raise self.error(f"{key}.{bname}", f"{bname} has {_count(len(b), 'entry')} but A has "
                                                       f"{_count(k_rows, 'row')}")
            for bname, b in (("lower", lo), ("upper", hi)):
                self._check_bound_scale(f"{key}.{bname}", b)
            labels = [f"{name} row {i}" for i in range(k_rows)]
            norms = np.linalg.norm(Araw, axis=1)
            for i in range(k_rows):
                if norms[i] == 0.0:
                    raise self.error(child_path(f"{key}.A", i), f"row {i} of A is zero")
                if not lo[i] < hi[i]:
                    raise self.error(child_path(f"{key}.lower", i),
                                     f"empty interior: row {i} has lower bound {lo[i]:g} not below upper bound {hi[i]:g}")
            unit = Araw / norms[:, None]
            for i in range(k_rows):
                for j in range(i):
                    if abs(abs(float(unit[i] @ unit[j])) - 1.0) < 1e-12:
                        raise self.error(child_path(f"{key}.A", i),
                                         f"row {i} of A is parallel to row {j}: the barrier needs "
                                         "linearly independent constraints per direction",
                                         hint="merge the two rows into one with the tighter bounds")
        try:
            return Polytope(A, lo, hi, names=labels)
        except ControllerError as exc:
            raise self.error(key, str(exc)) from None

    # ------------------------------------------------------------------ workspace (issue 11)
    def _plane(self) -> tuple[int, int] | None:
        ws = self.doc.data.get("workspace") if isinstance(self.doc.data, dict) else None
        if isinstance(ws, dict) and isinstance(ws.get("states"), list) and len(ws["states"]) == 2 \
                and all(s in self.names for s in ws["states"]):
            a, b = (self.names.index(s) for s in ws["states"])
            return a, b
        return None

    def _polygon_region(self, name: str, spec: dict, key: str):
        """``type: polygon``: a Polytope when convex, else a PolygonRegion."""
        from shapely.geometry import Polygon
        from shapely.validation import explain_validity

        from ..systems.polytope import Polytope
        from ..workspace.cells import halfplanes, is_convex
        from ..workspace.model import PolygonRegion

        states: tuple[int, int] | None
        if spec["states"] is not None:
            indices = self._state_indices(spec["states"], f"{key}.states")
            if len(set(indices)) != 2:
                raise self.error(f"{key}.states", "give two different states")
            states = (indices[0], indices[1])
        else:
            states = self._plane()
            if states is None:
                raise self.error(key, "a polygon region needs its plane: give `states: [px, py]` "
                                      "or a workspace section with `states`")
        poly = Polygon([tuple(v) for v in spec["vertices"]])
        if not poly.is_valid or poly.area <= 0:
            raise self.error(f"{key}.vertices", f"region `{name}` is not a simple polygon: "
                                                f"{explain_validity(poly)}",
                             hint="list the vertices in order around the boundary, without "
                                  "crossing edges")
        if not is_convex(poly, 1e-12):
            return PolygonRegion(states=states, polygon=poly, n=self.n,
                                 names=(f"{name} polygon",))
        N, d = halfplanes(poly)
        A = np.zeros((len(d), self.n))
        A[:, list(states)] = N
        lo = d - 2.0 * (poly.length + np.abs(d).max() + 1.0)  # one-sided: a wide lower bound
        return Polytope(A, lo, d, names=[f"{name} polygon edge {i}" for i in range(len(d))])

    def _workspace(self, section, regions: dict, predicates: dict, spec, x0, trajectories):
        """The ``workspace:`` section (or implicit obstacles) -> Workspace, errors with positions."""
        from ..workspace.model import WorkspaceError, build_workspace

        if section is not None:
            key = "workspace"
            states = section["states"]
            for i, s in enumerate(states):
                if s not in self.names:
                    raise self.error(child_path(f"{key}.states", i), f"unknown state `{s}`",
                                     hint=_closest(s, self.names) or f"states: {', '.join(self.names)}")
            if states[0] == states[1]:
                raise self.error(f"{key}.states", "give two different position states")
            for what, table in [("bounds", section["bounds"])] + [
                    (f"obstacles.{k}.box", o["box"]) for k, o in section["obstacles"].items()
                    if "box" in o]:
                k = f"{key}.{what}"
                for s, (lo, hi) in table.items():
                    if s not in states:
                        raise self.error(f"{k}.{s}", f"`{s}` is not a workspace state ({', '.join(states)})",
                                         hint=_closest(s, states), at_key=True)
                    if not lo < hi:
                        raise self.error(f"{k}.{s}", f"empty interval: {lo:g} is not below {hi:g}")
                missing = [s for s in states if s not in table]
                if missing:
                    raise self.error(k, f"missing bounds for {', '.join(missing)}")
        sim = self.doc.data.get("simulation") if isinstance(self.doc.data, dict) else None
        horizon = float(sim.get("horizon", 100.0)) if isinstance(sim, dict) and isinstance(
            sim.get("horizon"), (int, float)) else 100.0
        try:
            return build_workspace(section, state_names=self.names, regions=regions,
                                   predicates=predicates, safe=spec.safe, cosafe=spec.cosafe, x0=x0,
                                   trajectories=trajectories, horizon=horizon)
        except WorkspaceError as exc:
            raise self.error(exc.key or "workspace", exc.message, hint=exc.hint) from None
    #: largest bound of a region (in magnitude) that the barrier's coordinates can resolve
    MAX_BOUND = 1e15

    def _check_bound_scale(self, key: str, bounds) -> None:
        """Bounds so large that ``log(1 - x/c)`` loses every digit (and ``upper - lower`` may
        overflow) are refused with what to do instead."""
        for i, b in enumerate(bounds):
            if abs(b) > self.MAX_BOUND:
                raise self.error(child_path(key, i),
                                 f"bound {b:g} is too large: the barrier needs region bounds of at most "
                                 f"{self.MAX_BOUND:g} in magnitude (beyond, its coordinates lose all precision)",
                                 hint="leave a state out of the region to leave it unconstrained")

    # ------------------------------------------------------------------ predicates
    def _predicate(self, name: str, spec: dict, trajectories: dict, regions: dict):
        from ..planning.predicates import InsidePredicate, TrackPredicate

        key = f"predicates.{name}"
        if not _PREDICATE_NAME.match(name) or name in _LTL_WORDS:
            raise self.error(key, f"`{name}` cannot be a predicate name: formula atoms start with a "
                                  "lower-case letter and are not true, false or xor", at_key=True)
        if "track" in spec:
            traj = spec["track"]
            if traj not in trajectories:
                known = ", ".join(trajectories) or "none defined"
                raise self.error(f"{key}.track", f"undefined trajectory `{traj}`",
                                 hint=_closest(traj, trajectories) or f"trajectories: {known}")
            states = (self._state_indices(spec["states"], f"{key}.states") if spec["states"] is not None
                      else tuple(range(self.n)))
            return TrackPredicate(name, trajectory=traj, epsilon=float(spec["epsilon"]), states=states)
        region = spec["inside"]
        if region not in regions:
            known = ", ".join(regions) or "none defined"
            raise self.error(f"{key}.inside", f"undefined region `{region}`",
                             hint=_closest(region, regions) or f"regions: {known}")
        return InsidePredicate(name, region=region)

    # ------------------------------------------------------------------ specification
    def _formula(self, text: str, key: str, predicates: dict, part: str):
        from ..logic.parser import parse
        from ..logic.syntax import Atom, iter_subformulas

        try:
            f = parse(text)
        except LTLSyntaxError as exc:
            offset = _offset(text, exc.line, exc.column)
            raise self.error(key, f"formula syntax error: {exc.reason}\n    {_one_line(text)}\n    "
                                  f"{' ' * offset}{'^' * max(1, getattr(exc, 'length', 1))}",
                             hint=_strip_hint(exc.hint), offset=offset) from None
        for sub in iter_subformulas(f):
            if isinstance(sub, Atom) and sub.name not in predicates:
                at = sub.span.start if sub.span is not None else None
                raise self.error(key, f"`{sub.name}` in the {part} formula is not a predicate",
                                 hint=_closest(sub.name, predicates) or f"predicates: {', '.join(predicates)}",
                                 offset=at)
        return f

    def _specification(self, spec: dict, predicates: dict):
        from ..logic.classes import require_cosafe, require_safe
        from .model import Specification

        def classify(f, text, key, require):
            try:
                require(f)
            except FormulaClassError as exc:
                offset = None
                if exc.column is not None:
                    offset = _offset(text, exc.line or 1, exc.column)
                    span = getattr(exc.subformula, "span", None)
                    length = max(1, span.end - span.start) if span is not None else 1
                    caret = f"\n    {_one_line(text)}\n    {' ' * offset}{'^' * length}"
                else:
                    caret = ""
                raise self.error(key, f"{exc}{caret}", offset=offset) from None

        given = [k for k in ("cosafe", "formula", "cosafe_hoa") if spec.get(k) is not None]
        if not given:
            raise self.error("specification", "missing key `cosafe` in `specification` (a "
                                              "co-safe formula; or `formula`, which is split "
                                              "into its co-safe and safe conjuncts)")
        if len(given) > 1:
            raise self.error(f"specification.{given[1]}",
                             f"give one of `cosafe` (with an optional `safe`), `formula` and "
                             f"`cosafe_hoa`, not {' and '.join(f'`{g}`' for g in given)}")
        automaton, hoa_path = None, None
        if spec.get("cosafe_hoa") is not None:
            automaton, cosafe, cosafe_text = self._cosafe_hoa(spec["cosafe_hoa"], predicates)
            hoa_path = str(self._hoa_file(spec["cosafe_hoa"]))
            safe_text = spec["safe"]
            safe = None
            if safe_text is not None:
                safe = self._formula(safe_text, "specification.safe", predicates, "safe")
                classify(safe, safe_text, "specification.safe", require_safe)
        elif spec.get("formula") is not None:
            if spec["safe"] is not None:
                raise self.error("specification.safe", "`safe` goes with `cosafe`; with "
                                                       "`formula` the safe conjuncts are found "
                                                       "in the formula")
            text = spec["formula"]
            whole = self._formula(text, "specification.formula", predicates, "mission")
            cos_parts, safe_parts, other = split_conjuncts(whole)
            if other:
                bad = other[0]
                offset = bad.span.start if bad.span is not None else None
                raise self.error("specification.formula",
                                 f"the conjunct `{_to_text(bad)}` is neither co-safe nor safe, so "
                                 f"the formula cannot be split: {_split_text(cos_parts, safe_parts, other)}",
                                 offset=offset,
                                 hint="every top-level `&` operand must be co-safe (X, F, U, "
                                      "M after pushing negations in) or safe (X, G, R, W)")
            from ..logic.syntax import TRUE, and_

            cosafe = and_(*cos_parts) if cos_parts else TRUE
            safe = and_(*safe_parts) if safe_parts else None
            cosafe_text = _to_text(cosafe)
            safe_text = _to_text(safe) if safe is not None else None
        else:
            cosafe_text = spec["cosafe"]
            cosafe = self._formula(cosafe_text, "specification.cosafe", predicates, "co-safe")
            try:
                classify(cosafe, cosafe_text, "specification.cosafe", require_cosafe)
            except MissionError as exc:
                cos_parts, safe_parts, other = split_conjuncts(cosafe)
                if safe_parts and not other and spec["safe"] is None:
                    split = _split_text(cos_parts, safe_parts, other)
                    raise MissionError(exc.reason, path=exc.path, key=exc.key, line=exc.line,
                                       column=exc.column,
                                       hint=f"the formula splits into {split}; write "
                                            f"them as `cosafe:` and `safe:`, or give the whole "
                                            f"formula as `specification: {{formula: ...}}`") from None
                raise
            safe_text = spec["safe"]
            safe = None
            if safe_text is not None:
                safe = self._formula(safe_text, "specification.safe", predicates, "safe")
                classify(safe, safe_text, "specification.safe", require_safe)
        if spec["exclusive"] is None:
            tracks = [k for k, p in predicates.items() if p.kind == "track"]
            exclusive: tuple[frozenset[str], ...] = (frozenset(tracks),) if len(tracks) >= 2 else ()
        else:
            groups = []
            for i, group in enumerate(spec["exclusive"]):
                gk = child_path("specification.exclusive", i)
                for j, p in enumerate(group):
                    if p not in predicates:
                        raise self.error(child_path(gk, j), f"`{p}` is not a predicate",
                                         hint=_closest(p, predicates))
                if len(set(group)) != len(group):
                    raise self.error(gk, "a predicate is listed twice in this group")
                groups.append(frozenset(group))
            exclusive = tuple(groups)
        constraints = []
        for i, text in enumerate(spec["constraints"]):
            ck = child_path("specification.constraints", i)
            f = self._formula(text, ck, predicates, "constraint")
            from ..logic.syntax import TEMPORAL, iter_subformulas

            for sub in iter_subformulas(f):
                if isinstance(sub, TEMPORAL):
                    offset = sub.span.start if sub.span is not None else None
                    raise self.error(ck, f"constraints are propositional: `{sub.symbol}` is a temporal operator",
                                     offset=offset)
            constraints.append(f)
        return Specification(cosafe=cosafe, safe=safe, cosafe_text=cosafe_text, safe_text=safe_text,
                             exclusive=exclusive, constraints=tuple(constraints),
                             cosafe_automaton=automaton, cosafe_hoa_path=hoa_path)

    def _hoa_file(self, name: str):
        """The path of ``specification.cosafe_hoa`` (relative to the mission file's folder)."""
        from pathlib import Path

        base = Path(self.doc.path).parent if self.doc.path else Path.cwd()
        return Path(name) if Path(name).is_absolute() else base / name

    def _cosafe_hoa(self, name: str, predicates: dict):
        """(automaton, stand-in formula over its atoms, text) of ``specification.cosafe_hoa``."""
        from pathlib import Path

        from ..automata.automaton import Automaton
        from ..errors import HOAError
        from ..logic.syntax import Atom, Not, TRUE, and_, or_

        key = "specification.cosafe_hoa"
        path = self._hoa_file(name)
        try:
            text = read_text_file(path, max_bytes=HOA_MAX_BYTES, what="HOA file")
        except MissionError as exc:
            raise self.error(key, f"{path}: {exc.reason}",
                             hint=exc.hint or "the path is relative to the mission file") from None
        try:
            automaton = Automaton.from_hoa(text)
        except HOAError as exc:
            raise self.error(key, f"{path}: {exc}") from None
        unknown = [a for a in automaton.atoms if a not in predicates]
        if unknown:
            raise self.error(key, f"the HOA automaton's atomic proposition(s) "
                                  f"{', '.join(unknown)} are not predicates of the mission",
                             hint=_closest(unknown[0], predicates)
                             or f"predicates: {', '.join(predicates)}")
        # the planner's letter analyses read the atoms from the formula: a tautology over them
        stand_in = and_(*[or_(Atom(a), Not(Atom(a))) for a in automaton.atoms]) \
            if automaton.atoms else TRUE
        text_shown = f"HOA {name} ({automaton.num_states} states)"
        return automaton, stand_in, text_shown

    # ------------------------------------------------------------------ controller, simulation
    def _param_key(self, base: str, params: dict, message: str) -> str:
        for k in params:
            if re.search(rf"(?<![\w.]){re.escape(k)}(?![\w])", message):
                return f"{base}.{k}"
        return base

    def _controller(self, spec: dict):
        from .model import ControllerSpec

        name, params = spec["name"], dict(spec["params"])
        try:
            from ..control import available, get
        except ImportError:  # pragma: no cover - the control stage not installed
            return ControllerSpec(name=name, params=MappingProxyType(_freeze(params)))
        try:
            cls = get(name)
        except (LtlplanError, KeyError, ValueError):
            names = list(available())
            raise self.error("controller.name", f"unknown controller `{name}`; available: {', '.join(names)}",
                             hint=_closest(name, names)) from None
        try:
            sig = inspect.signature(cls)
            accepts = [p.name for p in sig.parameters.values() if p.kind is p.KEYWORD_ONLY]
        except (TypeError, ValueError):  # pragma: no cover
            accepts = list(params)
        for k in params:
            if k not in accepts:
                raise self.error(f"controller.params.{k}", f"controller `{name}` has no parameter `{k}`",
                                 hint=_closest(k, accepts) or f"its parameters: {', '.join(accepts)}",
                                 at_key=True)
        frozen = _freeze(params)
        try:
            instance = cls(**frozen)
            check = getattr(instance, "check_params", None)
            if callable(check):
                check()
        except (LtlplanError, ValueError, TypeError, ArithmeticError) as exc:
            pname = getattr(exc, "param", None) or getattr(exc, "parameter", None)
            key = f"controller.params.{pname}" if pname in params else self._param_key("controller.params",
                                                                                       params, str(exc))
            raise self.error(key, f"controller `{name}`: {exc}") from None
        return ControllerSpec(name=name, params=MappingProxyType(frozen))

    def _simulation(self, spec: dict):
        from .model import SimulationSpec

        values = dict(spec)
        if values["seed"] is not None:
            values["seed"] = int(values["seed"])
        return SimulationSpec(**values)


_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def _yaml12_number(v: Any) -> Any:
    """``"1e-4"`` -> ``1e-4``: YAML 1.1 (PyYAML) reads exponents without a dot as strings."""
    if isinstance(v, str) and _FLOAT.match(v.strip()):
        return float(v)
    if isinstance(v, list):
        return [_yaml12_number(x) for x in v]
    return v


def _freeze(params: dict) -> dict:
    """Controller/model parameters: numbers written ``1e-4`` become floats, nested numeric lists
    read-only numpy arrays."""
    out: dict[str, Any] = {}
    params = {k: _yaml12_number(v) for k, v in params.items()}
    for k, v in params.items():
        if isinstance(v, list):
            try:
                arr = np.array(v, dtype=float)
            except (TypeError, ValueError):
                out[k] = tuple(v)
                continue
            arr.setflags(write=False)
            out[k] = arr
        else:
            out[k] = v
    return out


def _short_value(v: Any) -> str:
    text = v if isinstance(v, str) else repr(v)
    return text if len(text) <= 40 else text[:37] + "..."



def _strip_hint(hint: str | None) -> str | None:
    """The parser's hint without its own ``hint: `` prefix (the mission error adds one)."""
    if hint is None:
        return None
    return hint[len("hint: "):] if hint.startswith("hint: ") else hint

def _offset(text: str, line: int, column: int) -> int:
    lines = text.split("\n")
    line = max(1, min(line, len(lines)))
    return sum(len(s) + 1 for s in lines[: line - 1]) + max(0, column - 1)


def _count(k: int, word: str) -> str:
    plural = word[:-1] + "ies" if word.endswith("y") else word + "s"
    return f"{k} {word if k == 1 else plural}"


def _one_line(text: str) -> str:
    return text.replace("\n", " ")


def split_conjuncts(f):
    """The top-level conjuncts of ``f`` as (co-safe, safe, neither) lists.

    A conjunct that is both (propositional, or only ``X``) counts as co-safe.

    Examples
    --------
    >>> from ltlplan.logic.parser import parse
    >>> cos, safe, other = split_conjuncts(parse("F(a & F b) & G !obs & p"))
    >>> [_to_text(g) for g in cos], [_to_text(g) for g in safe], other
    (['F (a & (F b))', 'p'], ['G !obs'], [])
    """
    from ..logic.classes import is_cosafe, is_safe
    from ..logic.syntax import And

    parts = list(f.operands) if isinstance(f, And) else [f]
    cos, safe, other = [], [], []
    for g in parts:
        if is_cosafe(g):
            cos.append(g)
        elif is_safe(g):
            safe.append(g)
        else:
            other.append(g)
    return cos, safe, other


def _to_text(f) -> str:
    from ..logic.printing import to_string

    return to_string(f)


def _split_text(cos, safe, other) -> str:
    def join(parts):
        return " & ".join(f"({_to_text(g)})" if len(parts) > 1 else _to_text(g) for g in parts)

    out = [f"co-safe `{join(cos)}`" if cos else "no co-safe conjunct",
           f"safe `{join(safe)}`" if safe else "no safe conjunct"]
    if other:
        out.append(f"neither `{join(other)}`")
    return ", ".join(out)
