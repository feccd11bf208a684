"""The shipped JSON Schema: up to date with the loader's table, and every mission in missions/ fits it.

The validator below is a deliberately small, independent implementation of the part of JSON
Schema (draft 2020-12) that the schema uses; no jsonschema dependency.
"""

from __future__ import annotations

import json
import math
import pathlib
import re

import pytest
import yaml

from ltlplan.cli import main
from ltlplan.mission import schema as S

MISSIONS = sorted((pathlib.Path(__file__).resolve().parents[2] / "missions").glob("*.yaml"))

_TYPES = {
    "object": lambda v: isinstance(v, dict),
    "array": lambda v: isinstance(v, list),
    "string": lambda v: isinstance(v, str),
    "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "boolean": lambda v: isinstance(v, bool),
    "null": lambda v: v is None,
}


def validate(value, schema, path="$") -> list[str]:
    """Errors of ``value`` against ``schema`` (empty list: valid)."""
    errors: list[str] = []
    if "type" in schema:
        types = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        if not any(_TYPES[t](value) for t in types):
            return [f"{path}: expected {types}, got {type(value).__name__}"]
    if "const" in schema and value != schema["const"]:
        errors.append(f"{path}: expected {schema['const']!r}")
    if "pattern" in schema and isinstance(value, str) and not re.search(schema["pattern"], value):
        errors.append(f"{path}: {value!r} does not match {schema['pattern']}")
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if "minimum" in schema and not value >= schema["minimum"]:
            errors.append(f"{path}: below minimum")
        if "exclusiveMinimum" in schema and not value > schema["exclusiveMinimum"]:
            errors.append(f"{path}: not above exclusiveMinimum")
        if isinstance(value, float) and not math.isfinite(value):
            errors.append(f"{path}: not finite")
    if isinstance(value, list):
        if "minItems" in schema and len(value) < schema["minItems"]:
            errors.append(f"{path}: too few items")
        if "maxItems" in schema and len(value) > schema["maxItems"]:
            errors.append(f"{path}: too many items")
        if "items" in schema:
            for i, v in enumerate(value):
                errors += validate(v, schema["items"], f"{path}[{i}]")
    if isinstance(value, dict):
        props = schema.get("properties", {})
        for req in schema.get("required", []):
            if req not in value:
                errors.append(f"{path}: missing {req}")
        for k, v in value.items():
            if "propertyNames" in schema:
                errors += validate(k, schema["propertyNames"], f"{path}.{k}(name)")
            if k in props:
                errors += validate(v, props[k], f"{path}.{k}")
            else:
                extra = schema.get("additionalProperties", True)
                if extra is False:
                    errors.append(f"{path}: unknown key {k}")
                elif isinstance(extra, dict):
                    errors += validate(v, extra, f"{path}.{k}")
    if "oneOf" in schema:
        passing = [s for s in schema["oneOf"] if not validate(value, s, path)]
        if len(passing) != 1:
            errors.append(f"{path}: matches {len(passing)} of the oneOf alternatives")
    return errors


def test_packaged_schema_is_up_to_date():
    assert S.load_packaged_schema() == S.json_schema(), "regenerate ltlplan/mission/schema.json"
    assert S.load_packaged_schema()["$schema"] == "https://json-schema.org/draft/2020-12/schema"


def test_cli_schema_prints_it(capsys):
    assert main(["schema"]) == 0
    assert json.loads(capsys.readouterr().out) == S.json_schema()


def _json_key_paths(schema, prefix="") -> set[str]:
    out: set[str] = set()
    for alt in schema.get("oneOf", []):
        out |= _json_key_paths(alt, prefix)
    for name, sub in schema.get("properties", {}).items():
        p = f"{prefix}.{name}" if prefix else name
        out.add(p)
        out |= _json_key_paths(sub, p)
    if isinstance(schema.get("additionalProperties"), dict):
        out |= _json_key_paths(schema["additionalProperties"], prefix + ".*")
    if isinstance(schema.get("items"), dict):
        out |= _json_key_paths(schema["items"], prefix + "[]")
    return out


def test_schema_lists_every_key_the_loader_accepts():
    assert _json_key_paths(S.load_packaged_schema()) == S.all_key_paths()
    # spot checks against the documented format
    for key in ["system.f", "system.g", "system.model", "system.entry_point", "system.allow_python",
                "trajectories.*.H", "trajectories.*.radius", "regions.*.bounds", "regions.*.A",
                "predicates.*.epsilon", "predicates.*.states", "specification.exclusive",
                "specification.constraints", "controller.params", "simulation.free_state_bound"]:
        assert key in S.all_key_paths()


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.name)
def test_missions_fit_the_schema(path):
    data = yaml.safe_load(path.read_text())
    assert validate(data, S.load_packaged_schema()) == []


def test_validator_can_fail():
    schema = S.load_packaged_schema()
    data = yaml.safe_load(MISSIONS[0].read_text())
    bad = dict(data, simulaton={})
    assert any("unknown key simulaton" in e for e in validate(bad, schema))
    bad = dict(data)
    del bad["system"]
    assert any("missing system" in e for e in validate(bad, schema))
    bad = json.loads(json.dumps(data))
    first = next(iter(bad["predicates"]))
    bad["predicates"][first] = {"track": "z1", "epsilon": -1}
    assert validate(bad, schema)


def test_schema_predicate_names_match_the_loader():
    schema = S.load_packaged_schema()
    data = yaml.safe_load(MISSIONS[0].read_text())
    for bad in ("P3", "xor", "true", "3p"):
        d = json.loads(json.dumps(data))
        d["predicates"][bad] = {"inside": "box30"}
        assert validate(d, schema), bad
    d = json.loads(json.dumps(data))
    d["predicates"]["xor_gate"] = {"inside": "box30"}
    assert validate(d, schema) == []
