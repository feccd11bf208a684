"""Mission files: YAML -> validated, frozen :class:`Mission`.

* :func:`load_mission` (also ``ltlplan.load_mission``) -- read and validate a mission file.
* :class:`Mission`, :class:`Specification`, :class:`ControllerSpec`, :class:`SimulationSpec` --
  the validated form (:mod:`ltlplan.mission.model`).
* :func:`json_schema` -- the JSON Schema of the format (``ltlplan schema`` prints it).

Examples
--------
>>> from ltlplan.mission import json_schema
>>> "specification" in json_schema()["properties"]
True
"""

from __future__ import annotations

import importlib

_LAZY = {
    "load_mission": "ltlplan.mission.loader",
    "load_mission_text": "ltlplan.mission.loader",
    "Mission": "ltlplan.mission.model",
    "Specification": "ltlplan.mission.model",
    "ControllerSpec": "ltlplan.mission.model",
    "SimulationSpec": "ltlplan.mission.model",
    "json_schema": "ltlplan.mission.schema",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    try:
        module = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'ltlplan.mission' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
