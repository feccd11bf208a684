"""Mission files: YAML -> validated, frozen :class:`Mission`.

* :func:`load_mission` (also ``ltlplan.load_mission``) -- read and validate a mission file.
* :class:`Mission`, :class:`Specification`, :class:`ControllerSpec`, :class:`SimulationSpec` --
  the validated form (:mod:`ltlplan.mission.model`).
* :func:`apply_overrides` -- a mission with some settings replaced
  (:mod:`ltlplan.mission.settings`; also ``ltlplan.execute.apply_overrides``).
* :func:`json_schema` -- the JSON Schema of the format (``ltlplan schema`` prints it).

Examples
--------
>>> from ltlplan.mission import json_schema
>>> "specification" in json_schema()["properties"]
True
"""

from __future__ import annotations

from .._lazy import lazy_names

_LAZY = {
    "load_mission": "ltlplan.mission.loader",
    "load_mission_text": "ltlplan.mission.loader",
    "Mission": "ltlplan.mission.model",
    "Specification": "ltlplan.mission.model",
    "ControllerSpec": "ltlplan.mission.model",
    "SimulationSpec": "ltlplan.mission.model",
    "json_schema": "ltlplan.mission.schema",
    "apply_overrides": "ltlplan.mission.settings",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_names(__name__, _LAZY, __all__)
