"""Declarative validation of a controller's hyperparameters (the habit of scikit-learn's
``_parameter_constraints``): a table ``name -> [constraint, ...]`` checked in order.

A constraint is a small object with ``check(name, value, params)`` that raises
:class:`~ltlplan.errors.ControllerError` with the message ``"<name> must be <what>, got
<value!r>"``; ``params`` (every hyperparameter by name) serves the constraints that depend on
another parameter (a bound given as a parameter's name, e.g. ``safety_guard < s_max``).

Examples
--------
>>> table = {"beta": [Interval(0, 1, lo_open=True, hi_open=True)],
...          "init": [Options(("lqr", "zero"))]}
>>> validate(table, {"beta": 0.3, "init": "lqr"})
>>> validate(table, {"beta": 1.0, "init": "lqr"})
Traceback (most recent call last):
...
ltlplan.errors.ControllerError: beta must be in (0, 1), got 1.0
>>> validate(table, {"beta": 0.5, "init": "lqs"})
Traceback (most recent call last):
...
ltlplan.errors.ControllerError: init must be one of ['lqr', 'zero'], got 'lqs'
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..errors import ControllerError

__all__ = ["Constraint", "Interval", "Options", "Flag", "Integer", "AnyOf", "Check", "validate", "is_real"]


def is_real(v: Any) -> bool:
    """A real number that is not a bool."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


class Constraint:
    """One condition on one hyperparameter; ``what`` completes "``name`` must be ...".

    ``label`` replaces the name at the head of the message (e.g. ``"input_bound (lambda)"``)."""

    what: str = ""
    label: str | None = None

    def ok(self, value: Any, params: Mapping[str, Any]) -> bool:  # pragma: no cover - abstract
        raise NotImplementedError

    def describe(self, params: Mapping[str, Any]) -> str:
        return self.what

    def check(self, name: str, value: Any, params: Mapping[str, Any]) -> None:
        """Raise ControllerError naming the parameter and the value unless ``ok``."""
        if not self.ok(value, params):
            raise ControllerError(f"{self.label or name} must be {self.describe(params)}, got {value!r}")


def _bound(b: float | str | None, params: Mapping[str, Any]) -> Any:
    return params[b] if isinstance(b, str) else b


class Interval(Constraint):
    """A real number (not a bool) between ``lo`` and ``hi`` (None: unbounded; a string: the
    value of that parameter), each end closed unless ``lo_open``/``hi_open``; ``finite``
    (default) also excludes infinities; ``none`` also accepts None.

    >>> Interval(0, 2, hi_open=True).ok(2.0, {}), Interval(0, None).ok(3, {})
    (False, True)
    >>> Interval(0, None, lo_open=True).describe({})
    'a finite number > 0'
    """

    def __init__(self, lo: float | str | None, hi: float | str | None, *, lo_open: bool = False,
                 hi_open: bool = False, finite: bool = True, none: bool = False,
                 what: str | None = None, label: str | None = None) -> None:
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        self.finite, self.none, self.label = finite, none, label
        self._what = what

    def ok(self, value: Any, params: Mapping[str, Any]) -> bool:
        if value is None and self.none:
            return True
        if not is_real(value):
            return False
        lo, hi = _bound(self.lo, params), _bound(self.hi, params)
        if lo is not None and not (value > lo if self.lo_open else value >= lo):
            return False
        if hi is not None and not (value < hi if self.hi_open else value <= hi):
            return False
        if self.finite and not math.isfinite(value):
            return False
        return not math.isnan(value)

    def describe(self, params: Mapping[str, Any]) -> str:
        if self._what is not None:
            return self._what.format(**params)
        if self.hi is None and self.lo is not None:
            return f"a finite number {'>' if self.lo_open else '>='} {self.lo:g}"
        lb = "(" if self.lo_open else "["
        rb = ")" if self.hi_open else "]"
        return f"in {lb}{self.lo:g}, {self.hi:g}{rb}"


class Options(Constraint):
    """One of ``values`` (compared with ``in``; a callable: its result at the check, for a
    registry that may grow), or an instance of ``instance_of``.

    >>> Options(("a", "b")).describe({})
    "one of ['a', 'b']"
    >>> names = ["a"]
    >>> c = Options(lambda: tuple(names))
    >>> names.append("b")
    >>> c.ok("b", {}), c.describe({})
    (True, "one of ['a', 'b']")
    """

    def __init__(self, values: Sequence[Any] | Callable[[], Sequence[Any]], *,
                 instance_of: type | None = None, what: str | None = None) -> None:
        self._values, self.instance_of, self._what = values, instance_of, what

    @property
    def values(self) -> tuple:
        return tuple(self._values() if callable(self._values) else self._values)

    def describe(self, params: Mapping[str, Any]) -> str:
        return self._what if self._what is not None else f"one of {list(self.values)}"

    def ok(self, value: Any, params: Mapping[str, Any]) -> bool:
        values = self.values
        if self.instance_of is not None:
            return isinstance(value, self.instance_of) or (isinstance(value, str) and value in values)
        return value in values


class Flag(Constraint):
    """``True`` or ``False`` (a Python or a NumPy bool)."""

    what = "true or false"

    def ok(self, value: Any, params: Mapping[str, Any]) -> bool:
        return isinstance(value, (bool, np.bool_))


class Integer(Constraint):
    """An integer (not a bool)."""

    what = "an integer"

    def ok(self, value: Any, params: Mapping[str, Any]) -> bool:
        return isinstance(value, numbers.Integral) and not isinstance(value, bool)


class AnyOf(Constraint):
    """Satisfied when any of ``constraints`` is; the message is ``what``.

    >>> c = AnyOf(Options(("auto",)), Interval(0, None, lo_open=True), what="> 0 or 'auto'")
    >>> c.ok("auto", {}), c.ok(2.0, {}), c.ok("big", {})
    (True, True, False)
    """

    def __init__(self, *constraints: Constraint, what: str) -> None:
        self.constraints, self.what = constraints, what

    def ok(self, value: Any, params: Mapping[str, Any]) -> bool:
        return any(c.ok(value, params) for c in self.constraints)


class Check(Constraint):
    """A check with its own messages: ``fn(value)`` (or ``fn(value, params)`` with
    ``with_params``) raises ControllerError itself."""

    def __init__(self, fn: Callable[..., Any], *, with_params: bool = False) -> None:
        self.fn, self.with_params = fn, with_params

    def check(self, name: str, value: Any, params: Mapping[str, Any]) -> None:
        if self.with_params:
            self.fn(value, params)
        else:
            self.fn(value)


def validate(table: Mapping[str, Sequence[Constraint]], params: Mapping[str, Any]) -> None:
    """Check every parameter of ``table`` in the table's order (the first failure raises)."""
    for name, constraints in table.items():
        for c in constraints:
            c.check(name, params[name], params)
