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

import inspect
import math
import os
from types import MappingProxyType
from typing import Any, Mapping, Sequence, Union

from ..control import available, get
from ..errors import ExpressionError, LtlplanError
from ..systems import models
from ..systems.expr import check_name
from . import overrides as O, schema as S
from .build_base import closest, freeze, yaml12_number
from .build_regions import RegionBuilder
from .build_spec import SpecBuilder
from .build_system import SystemBuilder
from .model import ControllerSpec, Mission, SimulationSpec
from .schema import MISSION_NAME
from .yamlsafe import Document, load_yaml_file, load_yaml_text

__all__ = ["load_mission", "load_mission_text", "build_mission", "with_overrides", "Builder",
           "controller_parameters"]

#: Overrides as a mapping of dotted keys to values, or as (key, value) pairs (``--set`` order).
Overrides = Union[Mapping[str, Any], Sequence[tuple[str, Any]]]


def load_mission(path: str | os.PathLike, *, overrides: Overrides | None = None,
                 seed: int | None = None, origins: Mapping[str, str] | None = None) -> "Mission":
    """Load and validate a mission file.

    Parameters
    ----------
    path : str or path-like
        A YAML mission file (see docs/missions.md).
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
    mission = Builder(doc, default_name).build()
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
                                  controller_params=controller_parameters,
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
            params = system.get("params")
            if not isinstance(params, dict):
                params = {}
            return list(models.get_model(system["model"], **{k: yaml12_number(v) for k, v in params.items()})
                        .state_names)
        except Exception:  # noqa: BLE001 - the loader reports a bad model
            return None
    return None


def controller_parameters(name: str):
    """The keyword parameters of a registered controller, or None when it is not registered."""
    try:
        cls = get(name)
        sig = inspect.signature(cls)
    except Exception:  # noqa: BLE001 - unknown controller: the loader reports it
        return None
    return [p.name for p in sig.parameters.values() if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)]


class Builder(SystemBuilder, RegionBuilder, SpecBuilder):
    """A parsed mission document -> a :class:`~ltlplan.mission.model.Mission` (:meth:`build`)."""

    # ------------------------------------------------------------------ driver
    def build(self):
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
        if not data["name"] and not MISSION_NAME.match(str(name)):
            raise self.error("name", f"the mission has no `name:` and its file's name `{name}` is "
                                     f"no valid mission name (letters A-Z, a-z, digits, _ . -; not "
                                     f"starting with . or -): it names the output folder",
                             hint="add a line `name: my_mission` to the file")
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

    def _controller(self, spec: dict):
        name, params = spec["name"], dict(spec["params"])
        try:
            cls = get(name)
        except (LtlplanError, KeyError, ValueError):
            names = list(available())
            raise self.error("controller.name", f"unknown controller `{name}`; available: {', '.join(names)}",
                             hint=closest(name, names)) from None
        try:
            sig = inspect.signature(cls)
            accepts = [p.name for p in sig.parameters.values() if p.kind is p.KEYWORD_ONLY]
        except (TypeError, ValueError):  # pragma: no cover
            accepts = list(params)
        for k in params:
            if k not in accepts:
                raise self.error(f"controller.params.{k}", f"controller `{name}` has no parameter `{k}`",
                                 hint=closest(k, accepts) or f"its parameters: {', '.join(accepts)}",
                                 at_key=True)
        frozen = freeze(params)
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
        values = dict(spec)
        if values["seed"] is not None:
            values["seed"] = int(values["seed"])
        return SimulationSpec(**values)
