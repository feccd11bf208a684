"""Settings replaced from outside the mission file: ``--set KEY=VALUE`` and campaign keys.

An override names a place in the mission file by a dotted key path (the paths of
:mod:`ltlplan.mission.yamlsafe`: ``simulation.stage_time``, ``controller.params.exploration.seed``,
``initial_state[0]``, ``predicates.p1.epsilon``) and gives a value read as YAML.  The overrides
are applied to the file's *data*, before validation, so that an overridden value goes through
exactly the checks of the file (:func:`ltlplan.mission.loader.load_mission` with
``overrides=``); the errors then name the override (``--set simulation.hold_time: must be >= 0``).

Three functions do the work and are reused by the campaign files of ``ltlplan sweep``:

* :func:`parse_override` reads ``KEY=VALUE`` text;
* :func:`split_key` checks a key path and splits it into its parts;
* :func:`apply_to_data` returns a copy of the plain data with the overrides set, and the notes
  to show (parameters dropped because ``controller.name`` changed).

Examples
--------
>>> parse_override("controller.params.exploration={amplitude: 1, until: 50}")
('controller.params.exploration', {'amplitude': 1, 'until': 50})
>>> data, notes = apply_to_data({"simulation": {"stage_time": 60}},
...                             {"simulation.stage_time": 5, "controller.params.exploration.seed": 3})
>>> data
{'simulation': {'stage_time': 5}, 'controller': {'params': {'exploration': {'seed': 3}}}}
"""

from __future__ import annotations

import copy
import re
from typing import Any, Callable, Iterable, Mapping

from ..errors import MissionError
from .schema import DEFAULT_CONTROLLER, kind_of
from .yamlsafe import load_yaml_text

__all__ = ["parse_override", "split_key", "apply_to_data", "format_key", "seed_overrides",
           "state_keys", "OVERRIDE_HINT"]

OVERRIDE_HINT = ("write KEY=VALUE with a dotted key of the mission file, e.g. "
                 "--set simulation.stage_time=20 or --set controller.params.exploration.seed=3")

_PART = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*")
_INDEX = re.compile(r"\[(\d+)\]")
_PLAIN_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)$")


def parse_override(text: str, *, origin: str = "--set") -> tuple[str, Any]:
    """``KEY=VALUE`` -> ``(KEY, value)``, the value read as YAML (a scalar, list or mapping).

    The value is read with the safe loader and must be plain data: a tag, a date (which YAML
    would read as a timestamp) or a number that is not finite is refused here, as in the file.

    Parameters
    ----------
    text : str
        ``KEY=VALUE``.
    origin : str
        How the override was given, for messages (``--set``, a campaign file...).

    Raises
    ------
    MissionError
        No ``=``, an invalid key, or a value that is not plain YAML.

    Examples
    --------
    >>> parse_override("controller.params.rtol=1e-4")
    ('controller.params.rtol', 0.0001)
    >>> parse_override("simulation.seed=null")
    ('simulation.seed', None)
    """
    if not isinstance(text, str):
        raise TypeError(f"parse_override expects a str 'KEY=VALUE', got {type(text).__name__}")
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise MissionError(f"{origin} expects KEY=VALUE, got {text!r}", hint=OVERRIDE_HINT)
    split_key(key, origin=origin)
    return key, read_value(value, key=key, origin=origin)


def read_value(value: str, *, key: str = "", origin: str = "--set") -> Any:
    """A ``--set`` value as plain data (see :func:`parse_override`)."""
    where = f"{origin} {key}".rstrip()
    if not value.strip():
        return None
    try:
        doc = load_yaml_text("v: " + value if "\n" not in value else "v:\n  " + value.replace("\n", "\n  "))
    except MissionError as exc:
        reason = getattr(exc, "reason", str(exc))
        raise MissionError(f"{where}: cannot read the value {value!r}: {reason}",
                           hint=getattr(exc, "hint", None)) from None
    parsed = doc.data.get("v")
    return _numbers(parsed)


def _numbers(v: Any) -> Any:
    """YAML 1.1 (PyYAML) reads ``1e-4`` as a string; read it as the number YAML 1.2 sees."""
    if isinstance(v, str) and _PLAIN_FLOAT.match(v.strip()):
        import math

        x = float(v)
        return x if math.isfinite(x) else v
    if isinstance(v, list):
        return [_numbers(x) for x in v]
    if isinstance(v, dict):
        return {k: _numbers(x) for k, x in v.items()}
    return v


def split_key(key: str, *, origin: str = "--set") -> list[str | int]:
    """``"a.b[2].c"`` -> ``["a", "b", 2, "c"]``; refuses anything else with a message.

    Examples
    --------
    >>> split_key("trajectories.z1.H[0][1]")
    ['trajectories', 'z1', 'H', 0, 1]
    """
    if not isinstance(key, str):
        raise TypeError(f"a setting's key is a str, got {type(key).__name__}")
    parts: list[str | int] = []
    pos = 0
    n = len(key)
    while pos < n:
        if parts and key[pos] == ".":
            pos += 1
        m = _PART.match(key, pos)
        if not m:
            raise MissionError(f"{origin} {key}: `{key}` is not a key path "
                               f"(unexpected {key[pos:pos + 1]!r} at character {pos + 1})",
                               hint=OVERRIDE_HINT)
        parts.append(m.group(0))
        pos = m.end()
        while pos < n and key[pos] == "[":
            mi = _INDEX.match(key, pos)
            if not mi:
                raise MissionError(f"{origin} {key}: a list index is written [N] with N >= 0",
                                   hint=OVERRIDE_HINT)
            parts.append(int(mi.group(1)))
            pos = mi.end()
        if pos < n and key[pos] != ".":
            raise MissionError(f"{origin} {key}: `{key}` is not a key path "
                               f"(unexpected {key[pos]!r} at character {pos + 1})", hint=OVERRIDE_HINT)
        if pos == n - 1:
            raise MissionError(f"{origin} {key}: the key ends with `.`", hint=OVERRIDE_HINT)
    if not parts:
        raise MissionError(f"{origin}: empty key", hint=OVERRIDE_HINT)
    return parts


def format_key(parts: Iterable[str | int]) -> str:
    """The inverse of :func:`split_key`."""
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def _normalise(parts: list[str | int]) -> list[str | int]:
    # `controller.<param>` is short for `controller.params.<param>` (documented since the start)
    if len(parts) >= 2 and parts[0] == "controller" and parts[1] not in ("name", "params"):
        return ["controller", "params", *parts[1:]]
    return parts


def apply_to_data(data: Mapping[str, Any], overrides: Mapping[str, Any] | Iterable[tuple[str, Any]],
                  *, origin: str | Mapping[str, str] = "--set",
                  controller_params: Callable[[str], Iterable[str] | None] | None = None,
                  nested: bool = True) -> tuple[dict, list[str]]:
    """A deep copy of the mission's plain ``data`` with the overrides set.

    Parameters
    ----------
    data : mapping
        A mission file's data (as read by :mod:`ltlplan.mission.yamlsafe`).
    overrides : mapping or iterable of (key, value)
        Dotted key paths (see :func:`split_key`) and values; a nested mapping
        ``{"simulation": {"stage_time": 5}}`` is read as the keys it contains only where the
        key path is not a place that takes a mapping (``controller.params.exploration``).
        Missing mappings on the way are created; list entries must exist.
    origin : str or mapping key -> str
        How each override was given, for messages.
    nested : bool
        True (the default): a mapping value at a key that does not take a mapping is read as
        the keys it contains (``{"simulation": {"stage_time": 5}}`` sets one field).  False (the
        command line's ``--set KEY={...}``): every value replaces the whole value at its key, as
        the same text in the file would.
    controller_params : callable, optional
        ``name -> accepted parameter names`` (None: unknown controller).  When
        ``controller.name`` is overridden, the file's parameters that the new controller does
        not take are dropped and named in a note; the parameters set by overrides are kept
        (the loader refuses them by name).

    Returns
    -------
    data : dict
        The new data (the input is not changed).
    notes : list of str

    Raises
    ------
    MissionError
        A key that cannot be set (through a value that is not a mapping or list, or past the
        end of a list).

    Examples
    --------
    >>> d, notes = apply_to_data({"controller": {"name": "a", "params": {"x": 1, "y": 2}}},
    ...                          {"controller.name": "b"}, controller_params=lambda n: ["y"])
    >>> d["controller"]
    {'name': 'b', 'params': {'y': 2}}
    >>> print(notes[0])
    --set controller.name=b: dropped the parameter x of controller `a` (controller `b` does not take it)
    """
    items = list(overrides.items()) if isinstance(overrides, Mapping) else list(overrides)
    out = copy.deepcopy(dict(data))
    notes: list[str] = []

    def origin_of(key: str) -> str:
        if isinstance(origin, Mapping):
            return origin.get(key, "--set")
        return origin

    flat: list[tuple[str, Any]] = []
    for key, value in items:
        if nested and isinstance(value, Mapping) and not _takes_mapping(split_key(str(key), origin=origin_of(key))):
            flat.extend(_flatten(value, str(key)))
        else:
            flat.append((str(key), value))
    set_params: set[str] = set()
    new_name = None
    for key, value in flat:
        parts = _normalise(split_key(key, origin=origin_of(key)))
        if parts[:2] == ["controller", "params"] and len(parts) > 2:
            set_params.add(str(parts[2]))
        if parts == ["controller", "name"]:
            new_name = (key, value)
        _set(out, parts, copy.deepcopy(value), key, origin_of(key))
    if new_name is not None and controller_params is not None:
        key, value = new_name
        old = (data.get("controller") or {}).get("name") if isinstance(data.get("controller"), Mapping) else None

        old = old or DEFAULT_CONTROLLER
        params = out.get("controller", {}).get("params") if isinstance(out.get("controller"), dict) else None
        accepted = controller_params(str(value)) if isinstance(value, str) else None
        if old != value and isinstance(params, dict) and accepted is not None:
            accepted = set(accepted)
            dropped = [k for k in params if k not in accepted and k not in set_params]
            for k in dropped:
                del params[k]
            if dropped:
                what = "parameter" if len(dropped) == 1 else "parameters"
                it = "it" if len(dropped) == 1 else "them"
                notes.append(f"{origin_of(key)} {key}={value}: dropped the {what} {', '.join(dropped)} of "
                             f"controller `{old}` (controller `{value}` does not take {it})")
    return out, notes


def seed_overrides(data: Mapping[str, Any], seed: int) -> list[tuple[str, int]]:
    """The overrides that ``--seed N`` stands for: ``simulation.seed`` and every ``seed`` among the
    controller's parameters, also nested ones (``exploration: {seed: 3}``) whose value is an
    integer or null, so that the run's seed seeds everything random.

    Examples
    --------
    >>> seed_overrides({"controller": {"params": {"seed": 1, "exploration": {"seed": 2}, "Q": 8}}}, 7)
    [('simulation.seed', 7), ('controller.params.seed', 7), ('controller.params.exploration.seed', 7)]
    """
    out: list[tuple[str, int]] = [("simulation.seed", seed)]
    ctrl = data.get("controller") if isinstance(data, Mapping) else None
    params = ctrl.get("params") if isinstance(ctrl, Mapping) else None

    def walk(d: Mapping[str, Any], prefix: str) -> None:
        for k, v in d.items():
            key = f"{prefix}.{k}"
            if k == "seed" and (v is None or (isinstance(v, int) and not isinstance(v, bool))):
                out.append((key, seed))
            elif isinstance(v, Mapping):
                walk(v, key)

    if isinstance(params, Mapping):
        walk(params, "controller.params")
    return out


def state_keys(items: Iterable[tuple[str, Any]], data: Mapping[str, Any],
               names: Callable[[], Iterable[str] | None]) -> list[tuple[str, Any]]:
    """``initial_state.<state name>`` -> ``initial_state[i]`` where the file gives the initial
    state as a list (by name it is a mapping already); ``names()`` gives the state names.

    Examples
    --------
    >>> state_keys([("initial_state.x2", 0.5)], {"initial_state": [0, 0]}, lambda: ["x1", "x2"])
    [('initial_state[1]', 0.5)]
    """
    out: list[tuple[str, Any]] = []
    cached: list = []
    for key, value in items:
        parts = split_key(str(key))
        if (len(parts) == 2 and parts[0] == "initial_state" and isinstance(parts[1], str)
                and isinstance(data.get("initial_state"), list)):
            if not cached:
                cached.append(list(names() or []))
            states = cached[0]
            if parts[1] not in states:
                import difflib

                close = difflib.get_close_matches(parts[1], states, n=1)
                raise MissionError(f"--set {key}: unknown state `{parts[1]}`; the states are "
                                   f"{', '.join(states) or 'unknown'}",
                                   hint=f"did you mean initial_state.{close[0]}?" if close
                                   else "write initial_state.<state name>")
            out.append((f"initial_state[{states.index(parts[1])}]", value))
        else:
            out.append((key, value))
    return out


def _takes_mapping(parts: list[str | int]) -> bool:
    """Whether a key path is a value that is itself a mapping chosen by the user (set whole)."""
    parts = _normalise(parts)
    if parts[0] == "controller" and len(parts) >= 3:
        return True  # a controller parameter (or a part of one)
    if parts[0] == "system" and len(parts) >= 3 and parts[1] == "params":
        return True
    return False


def _flatten(d: Mapping[str, Any], prefix: str) -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for k, v in d.items():
        key = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, Mapping) and v and not _takes_mapping(split_key(key)):
            out.extend(_flatten(v, key))
        else:
            out.append((key, v))
    return out


def _set(data: dict, parts: list[str | int], value: Any, key: str, origin: str) -> None:
    node: Any = data
    for i, p in enumerate(parts[:-1]):
        here = format_key(parts[: i + 1])
        nxt = parts[i + 1]
        if isinstance(p, int):
            if not isinstance(node, list) or p >= len(node):
                raise _cannot(key, origin, here, node, p)
            if node[p] is None:
                node[p] = [] if isinstance(nxt, int) else {}
            node = node[p]
        else:
            if not isinstance(node, dict):
                raise _cannot(key, origin, format_key(parts[:i]), node, p)
            if node.get(p) is None:
                if isinstance(nxt, int):
                    raise MissionError(f"{origin} {key}: `{here}` is not in the mission file, so it has "
                                       f"no entry [{nxt}]", hint=f"set the whole list: {origin} {here}=[...]")
                node[p] = {}
            node = node[p]
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise _cannot(key, origin, format_key(parts[:-1]), node, last)
        node[last] = value
    else:
        if not isinstance(node, dict):
            raise _cannot(key, origin, format_key(parts[:-1]), node, last)
        node[last] = value


def _cannot(key: str, origin: str, here: str, node: Any, part: str | int) -> MissionError:
    if isinstance(part, int):
        if isinstance(node, list):
            return MissionError(f"{origin} {key}: `{here}` has {len(node)} entries, so there is no "
                                f"entry [{part}]")
        return MissionError(f"{origin} {key}: `{here}` is {kind_of(node)}, not a list")
    return MissionError(f"{origin} {key}: `{here}` is {kind_of(node)}, not a mapping, so it has no key `{part}`",
                        hint=f"replace the whole value: {origin} {here}={{{part}: ...}}" if here else None)

