"""Settings replaced on the command line (``--set``) or by :func:`ltlplan.run`'s ``overrides``."""

from __future__ import annotations

import dataclasses
import numbers
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from ..control import available
from ..errors import MissionError
from . import schema as S
from .loader import Builder, build_mission, controller_parameters
from .overrides import apply_to_data, seed_overrides, split_key, state_keys
from .yamlsafe import Document

__all__ = ["apply_overrides"]


def apply_overrides(mission, overrides: Mapping[str, Any] | None = None, *, seed: int | None = None):
    """A copy of ``mission`` with some settings replaced.

    Parameters
    ----------
    mission : Mission
    overrides : mapping, optional
        Dotted keys: ``simulation.<field>`` (a field of
        :class:`~ltlplan.mission.model.SimulationSpec`), ``controller.name``,
        ``controller.params.<name>`` or ``controller.<name>`` (a controller parameter),
        ``initial_state.<state name>`` (one coordinate of the initial state), and for a
        mission loaded from a file any key path of the file (``predicates.p1.epsilon``,
        ``controller.params.exploration.seed``; see :mod:`ltlplan.mission.overrides`).
        Nested mappings ``{"simulation": {...}, "controller": {"params": {...}}}`` work too.
        Changing ``controller.name`` drops the old controller's parameters that the new one
        does not take (``Mission.notes`` names them).
    seed : int, optional
        The run's seed (``--seed``): replaces ``simulation.seed`` and every ``seed`` in the
        controller's parameters, also nested ones such as ``exploration: {seed: 3}``, so that
        it seeds everything random in the run (see :mod:`ltlplan.control.base`).

    Returns
    -------
    Mission

    Raises
    ------
    MissionError
        Unknown key, or a value the mission file would not accept (the same checks: a mission
        loaded from a file is validated again with the overrides in place).
    TypeError
        ``overrides`` not a mapping, ``seed`` not an int.

    Examples
    --------
    >>> from ltlplan.mission.model import SimulationSpec
    >>> flat = _flatten({"simulation": {"stage_time": 5}, "controller.params.alpha": 2})
    >>> sorted(flat)
    ['controller.params.alpha', 'simulation.stage_time']
    >>> _reseed({"seed": 1, "exploration": {"amplitude": 1, "seed": 2}, "Q": 800}, 7)
    {'seed': 7, 'exploration': {'amplitude': 1, 'seed': 7}, 'Q': 800}
    """
    if overrides is not None and not isinstance(overrides, Mapping):
        raise TypeError(f"overrides must be a mapping of dotted keys to values, got {type(overrides).__name__}")
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
            raise TypeError(f"seed must be an int, got {type(seed).__name__}")
        seed = int(seed)
    if not overrides and seed is None:
        return mission
    source = getattr(mission, "source", None)
    if source is not None:  # loaded from a file: the overrides go through the file's checks
        return build_mission(source, mission.name, overrides=overrides, seed=seed)
    return _apply_to_settings(mission, dict(overrides or {}), seed)


def _apply_to_settings(mission, overrides: dict[str, Any], seed: int | None):
    """A mission built in code: only ``simulation.*`` and ``controller.*`` can change; they are
    checked against the file format's table and the controller's own checks."""
    sim_now = {f.name: getattr(mission.simulation, f.name) for f in dataclasses.fields(mission.simulation)}
    data: dict[str, Any] = {"controller": {"name": mission.controller.name, "params": dict(mission.controller.params)},
            "simulation": dict(sim_now)}
    data["initial_state"] = [float(v) for v in mission.initial_state]
    items = list(overrides.items())
    if seed is not None:  # an explicit seed wins over every seed in the mission
        items.extend(seed_overrides(data, seed))
    items = state_keys(items, data, lambda: list(getattr(mission, "state_names", ())))
    for key, _ in items:
        head = split_key(key)[0]
        if head not in ("simulation", "controller", "initial_state"):
            raise MissionError(f"unknown setting {key!r}: a mission built in code can only change "
                               "simulation.<field>, controller.<...> and initial_state.<state>",
                               hint="write simulation.<field> or controller.params.<name>")
    new, _notes = apply_to_data(data, items, controller_params=controller_parameters)
    builder = Builder(Document(data=new), mission.name)
    builder.doc.overridden = {k: ("overrides", k, v) for k, v in items}
    try:
        sim = S.check(new["simulation"], S.SIMULATION, "simulation", builder.number)
    except S.SchemaViolation as v:
        raise builder.error(v.key, v.message, hint=v.hint) from None
    ctrl = new["controller"]
    try:
        ctrl = S.check(ctrl, S.CONTROLLER, "controller", builder.number)
    except S.SchemaViolation as v:
        raise builder.error(v.key, v.message, hint=v.hint) from None
    if controller_parameters(ctrl["name"]) is not None:
        controller = builder._controller(ctrl)
    elif ctrl["name"] != mission.controller.name:
        raise MissionError(f"unknown controller `{ctrl['name']}`; available: {', '.join(available())}",
                           key="controller.name")
    else:  # a controller the registry does not know (tests' fakes): parameters as given
        controller = dataclasses.replace(mission.controller, params=MappingProxyType(dict(ctrl["params"])))
    simulation = builder._simulation(sim)
    try:
        x0 = S.check(new["initial_state"], S.VECTOR, "initial_state", builder.number)
    except S.SchemaViolation as v:
        raise builder.error(v.key, v.message, hint=v.hint) from None
    if len(x0) != len(mission.initial_state):
        raise MissionError(f"initial_state: expected {len(mission.initial_state)} values, found {len(x0)}")
    return dataclasses.replace(mission, controller=controller, simulation=simulation,
                               initial_state=np.array(x0, dtype=float))


def _reseed(params: Mapping[str, Any], seed: int) -> dict[str, Any]:
    """``params`` with every value of a key ``seed`` (at any depth of mappings) set to ``seed``."""
    out: dict[str, Any] = {}
    for k, v in params.items():
        if k == "seed" and (v is None or isinstance(v, int)):
            out[k] = seed
        elif isinstance(v, Mapping):
            out[k] = _reseed(v, seed)
        else:
            out[k] = v
    return out


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out

