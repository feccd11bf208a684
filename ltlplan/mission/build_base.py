"""The mission builder's common part: errors with file positions, numbers, vectors, matrices.

:class:`BuilderBase` holds the parsed document and the ``system.parameters``; the sections of a
mission (:mod:`~ltlplan.mission.build_system`, :mod:`~ltlplan.mission.build_regions`,
:mod:`~ltlplan.mission.build_spec`) build on it, and :class:`ltlplan.mission.loader.Builder`
puts them together.

Examples
--------
>>> count_of(1, "state"), count_of(2, "state")
('1 state', '2 states')
"""

from __future__ import annotations

import difflib
import re
from typing import Any

import numpy as np

from ..errors import ExpressionError, MissionError
from ..systems.expr import evaluate_constant, window
from .yamlsafe import Document, child_path

__all__ = ["BuilderBase", "closest", "yaml12_number", "freeze", "short_value", "strip_hint", "offset_of",
           "count_of", "one_line"]


class BuilderBase:
    """The parsed document, the parameters and the error helpers every section uses."""

    #: the plant's state names and their number (set once the system is built)
    names: tuple[str, ...]
    n: int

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
                shown = f"{key} (after {origin} {okey}={short_value(value)})"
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
        try:
            return evaluate_constant(text, self.params)
        except ExpressionError as exc:
            raise self._expr_error(key, exc, "expected a number or a constant expression") from None

    def _expr_error(self, key: str, exc: ExpressionError, what: str = "invalid expression") -> MissionError:
        offset = exc.offset if exc.offset is not None else max(0, exc.column - 1)
        shown, shift = window(one_line(exc.text), offset)
        caret = " " * shift + "^" * max(1, min(exc.length, len(shown) - shift))
        return self.error(key, f"{what}: {exc.reason}\n    {shown}\n    {caret}", offset=offset)

    # ------------------------------------------------------------------ vectors
    def _vector(self, value, key: str, *, names: tuple[str, ...] | None = None) -> np.ndarray:
        names = names or self.names
        if isinstance(value, dict):
            for k in value:
                if k not in names:
                    raise self.error(child_path(key, k), f"unknown state `{k}`",
                                     hint=closest(k, names) or f"states: {', '.join(names)}", at_key=True)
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
                                 hint=closest(s, self.names) or f"states: {', '.join(self.names)}")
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
                raise self.error(child_path(key, i), f"row {i} of {what} has {count_of(len(row), 'entry')}, "
                                                     f"expected {want}")
        return np.array(rows, dtype=float)

    # ------------------------------------------------------------------ controller, simulation
    def _param_key(self, base: str, params: dict, message: str) -> str:
        for k in params:
            if re.search(rf"(?<![\w.]){re.escape(k)}(?![\w])", message):
                return f"{base}.{k}"
        return base


def closest(word: str, options) -> str | None:
    close = difflib.get_close_matches(str(word), sorted(options), n=1, cutoff=0.5)
    return f"did you mean `{close[0]}`?" if close else None


_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def yaml12_number(v: Any) -> Any:
    """``"1e-4"`` -> ``1e-4``: YAML 1.1 (PyYAML) reads exponents without a dot as strings."""
    if isinstance(v, str) and _FLOAT.match(v.strip()):
        return float(v)
    if isinstance(v, list):
        return [yaml12_number(x) for x in v]
    return v


def freeze(params: dict) -> dict:
    """Controller/model parameters: numbers written ``1e-4`` become floats, nested numeric lists
    read-only numpy arrays."""
    out: dict[str, Any] = {}
    params = {k: yaml12_number(v) for k, v in params.items()}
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


def short_value(v: Any) -> str:
    text = v if isinstance(v, str) else repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def strip_hint(hint: str | None) -> str | None:
    """The parser's hint without its own ``hint: `` prefix (the mission error adds one)."""
    if hint is None:
        return None
    return hint[len("hint: "):] if hint.startswith("hint: ") else hint


def offset_of(text: str, line: int, column: int) -> int:
    lines = text.split("\n")
    line = max(1, min(line, len(lines)))
    return sum(len(s) + 1 for s in lines[: line - 1]) + max(0, column - 1)


def count_of(k: int, word: str) -> str:
    plural = word[:-1] + "ies" if word.endswith("y") else word + "s"
    return f"{k} {word if k == 1 else plural}"


def one_line(text: str) -> str:
    return text.replace("\n", " ")
