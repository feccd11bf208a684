"""The expression tree of :mod:`ltlplan.systems.expr`: nodes, simplifying builders, symbolic
derivatives and printing (no parser, no compiler here).

Examples
--------
>>> x = Var("x", 0)
>>> to_string(diff(mul(x, x), 0))
'x + x'
"""

from __future__ import annotations

import keyword
import math
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence, Union

import numpy as np

from ..errors import ExpressionError

__all__ = ["Num", "Var", "Op", "Expr", "FUNCTIONS", "CONSTANTS", "check_name", "num", "add", "mul",
           "neg", "sub", "div", "power", "call", "diff", "to_string", "NUMPY_FUNCTIONS"]


# ---------------------------------------------------------------------------------------------
# expression tree
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)


class Num:
    """A numeric constant."""

    value: float


@dataclass(frozen=True, slots=True)


class Var:
    """A variable: component ``index`` of the input vector, called ``name``."""

    name: str
    index: int


@dataclass(frozen=True, slots=True)


class Op:
    """An operation: ``add`` and ``mul`` (n-ary), ``neg``, ``div``, ``pow``, a function of
    :data:`FUNCTIONS`, or the internal ``ifle(a, b, t, f)`` (``t if a <= b else f``, used by the
    derivatives of ``min``, ``max`` and ``clip``)."""

    op: str
    args: tuple["Expr", ...]


Expr = Union[Num, Var, Op]


def _sign(x):
    return np.sign(x)


#: functions usable in expressions: name -> number of arguments (``min``/``max`` take 2 or more)
FUNCTIONS: Mapping[str, int] = {
    "sin": 1, "cos": 1, "tan": 1, "asin": 1, "acos": 1, "atan": 1, "atan2": 2,
    "sinh": 1, "cosh": 1, "tanh": 1, "exp": 1, "log": 1, "log10": 1, "sqrt": 1,
    "abs": 1, "sign": 1, "min": -2, "max": -2, "clip": 3,
}

NUMPY_FUNCTIONS: dict[str, Callable] = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan, "asin": np.arcsin, "acos": np.arccos,
    "atan": np.arctan, "atan2": np.arctan2, "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh,
    "exp": np.exp, "log": np.log, "log10": np.log10, "sqrt": np.sqrt, "abs": np.abs,
    "sign": _sign, "min": np.minimum, "max": np.maximum, "clip": lambda x, lo, hi: np.minimum(np.maximum(x, lo), hi),
    "neg": np.negative, "div": np.divide, "pow": np.power,
    "ifle": lambda a, b, t, f: np.where(a <= b, t, f),
}

#: named constants
CONSTANTS: Mapping[str, float] = {"pi": math.pi, "e": math.e}


def check_name(name: str, what: str = "name") -> None:
    """Refuse a state, input or parameter name that cannot be used inside expressions.

    Raises
    ------
    ExpressionError
        When ``name`` is not an identifier, is a Python keyword, starts with ``__``, or is a
        function or constant name.

    Examples
    --------
    >>> check_name("x1")
    >>> check_name("pi", "state name")
    Traceback (most recent call last):
    ...
    ltlplan.errors.ExpressionError: state name `pi` is reserved: it is a constant (column 1)
      pi
      ^^
    """
    problem = None
    if not isinstance(name, str) or not name.isidentifier() or not name.isascii():
        problem = "is not an identifier (letters, digits, underscores; not starting with a digit)"
    elif keyword.iskeyword(name):
        problem = "is reserved: it is a Python keyword"
    elif name.startswith("__"):
        problem = "is reserved: names starting with `__` are not allowed"
    elif name in FUNCTIONS:
        problem = "is reserved: it is a function"
    elif name in CONSTANTS:
        problem = "is reserved: it is a constant"
    if problem:
        raise ExpressionError(f"{what} `{name}` {problem}", text=str(name), column=1, length=len(str(name)))


# ---------------------------------------------------------------------------------------------
# smart constructors (constant folding and the simplifications that keep derivatives small)
# ---------------------------------------------------------------------------------------------


def num(v) -> Num:
    return Num(float(v))


def _is(node: Expr, value: float) -> bool:
    return isinstance(node, Num) and node.value == value


def _fold(op: str, args: Sequence[Expr]) -> Expr | None:
    values = [a.value for a in args if isinstance(a, Num)]
    if len(values) == len(args):
        with np.errstate(all="ignore"):
            return num(NUMPY_FUNCTIONS[op](*values))
    return None


def add(*terms: Expr) -> Expr:
    """Sum, flattened, with constants folded and zeros dropped."""
    if len(terms) == 2:  # fast path for long chains a + b + c + ... (linear, not quadratic)
        a, b = terms
        if isinstance(a, Op) and a.op == "add" and not isinstance(b, Num) and not (isinstance(b, Op) and b.op == "add"):
            if isinstance(a.args[-1], Num):
                return Op("add", a.args[:-1] + (b, a.args[-1]))
            return Op("add", a.args + (b,))
    flat: list[Expr] = []
    const = 0.0
    for t in terms:
        for u in (t.args if isinstance(t, Op) and t.op == "add" else (t,)):
            if isinstance(u, Num):
                const += u.value
            else:
                flat.append(u)
    if const != 0.0 or not flat:
        flat.append(num(const))
    return flat[0] if len(flat) == 1 else Op("add", tuple(flat))


def mul(*factors: Expr) -> Expr:
    """Product, flattened, with constants folded (a zero factor gives 0)."""
    if len(factors) == 2:  # fast path for long chains a * b * c * ...
        a, b = factors
        if isinstance(a, Op) and a.op == "mul" and not isinstance(b, Num) and not (isinstance(b, Op) and b.op == "mul"):
            return Op("mul", a.args + (b,))
    flat: list[Expr] = []
    const = 1.0
    for t in factors:
        for u in (t.args if isinstance(t, Op) and t.op == "mul" else (t,)):
            if isinstance(u, Num):
                const *= u.value
            else:
                flat.append(u)
    if const == 0.0:
        return Num(0.0)
    if not flat:
        return num(const)
    if const == -1.0:
        inner = flat[0] if len(flat) == 1 else Op("mul", tuple(flat))
        return neg(inner)
    if const != 1.0:
        flat.insert(0, num(const))
    return flat[0] if len(flat) == 1 else Op("mul", tuple(flat))


def neg(a: Expr) -> Expr:
    """``-a``."""
    if isinstance(a, Num):
        return num(-a.value)
    if isinstance(a, Op) and a.op == "neg":
        return a.args[0]
    return Op("neg", (a,))


def sub(a: Expr, b: Expr) -> Expr:
    """``a - b``."""
    return add(a, neg(b))


def div(a: Expr, b: Expr) -> Expr:
    """``a / b``."""
    if _is(b, 1.0):
        return a
    if _is(a, 0.0) and not isinstance(b, Num):
        return Num(0.0)
    folded = _fold("div", (a, b))
    return folded if folded is not None else Op("div", (a, b))


def power(a: Expr, b: Expr) -> Expr:
    """``a ** b``."""
    if _is(b, 1.0):
        return a
    if _is(b, 0.0):
        return Num(1.0)
    folded = _fold("pow", (a, b))
    return folded if folded is not None else Op("pow", (a, b))


def call(fn: str, *args: Expr) -> Expr:
    """``fn(args)`` with constant folding."""
    folded = _fold(fn, args)
    return folded if folded is not None else Op(fn, tuple(args))


# ---------------------------------------------------------------------------------------------
# symbolic differentiation
# ---------------------------------------------------------------------------------------------

_LN10 = Num(math.log(10.0))


def diff(node: Expr, index: int) -> Expr:
    """Derivative of ``node`` with respect to variable number ``index``.

    The result is simplified (zeros and ones folded) but not canonical.  At the kinks of
    ``abs``, ``min``, ``max``, ``clip`` and ``sign`` one of the one-sided derivatives is used.

    Examples
    --------
    >>> from ltlplan.systems.expr import parse_expression
    >>> e = parse_expression("x*sin(y)", ["x", "y"])
    >>> to_string(diff(e, 1))
    'x * cos(y)'
    >>> to_string(diff(e, 0))
    'sin(y)'
    """
    if isinstance(node, Num):
        return Num(0.0)
    if isinstance(node, Var):
        return Num(1.0 if node.index == index else 0.0)
    op, a = node.op, node.args
    d = [diff(x, index) for x in a]
    if all(_is(x, 0.0) for x in d):
        return Num(0.0)
    u = a[0]
    du = d[0]
    if op == "add":
        return add(*d)
    if op == "mul":
        return add(*[mul(*a[:i], d[i], *a[i + 1:]) for i in range(len(a)) if not _is(d[i], 0.0)])
    if op == "neg":
        return neg(du)
    if op == "div":
        v, dv = a[1], d[1]
        if _is(dv, 0.0):
            return div(du, v)
        return div(sub(mul(du, v), mul(u, dv)), power(v, Num(2.0)))
    if op == "pow":
        v, dv = a[1], d[1]
        if isinstance(v, Num):
            return mul(v, power(u, num(v.value - 1.0)), du)
        # d u^v = u^v (v' log u + v u'/u)
        return mul(node, add(mul(dv, call("log", u)), div(mul(v, du), u)))
    if op == "sin":
        return mul(call("cos", u), du)
    if op == "cos":
        return neg(mul(call("sin", u), du))
    if op == "tan":
        return mul(add(Num(1.0), power(node, Num(2.0))), du)
    if op == "asin":
        return div(du, call("sqrt", sub(Num(1.0), power(u, Num(2.0)))))
    if op == "acos":
        return neg(div(du, call("sqrt", sub(Num(1.0), power(u, Num(2.0))))))
    if op == "atan":
        return div(du, add(Num(1.0), power(u, Num(2.0))))
    if op == "atan2":  # atan2(y, x)
        y, x = a
        dy, dx = d
        return div(sub(mul(x, dy), mul(y, dx)), add(power(x, Num(2.0)), power(y, Num(2.0))))
    if op == "sinh":
        return mul(call("cosh", u), du)
    if op == "cosh":
        return mul(call("sinh", u), du)
    if op == "tanh":
        return mul(sub(Num(1.0), power(node, Num(2.0))), du)
    if op == "exp":
        return mul(node, du)
    if op == "log":
        return div(du, u)
    if op == "log10":
        return div(du, mul(u, _LN10))
    if op == "sqrt":
        return div(du, mul(Num(2.0), node))
    if op == "abs":
        return mul(call("sign", u), du)
    if op == "sign":
        return Num(0.0)
    if op == "min":
        return call("ifle", a[0], a[1], d[0], d[1])
    if op == "max":
        return call("ifle", a[1], a[0], d[0], d[1])
    if op == "clip":  # clip(x, lo, hi): lo' if x <= lo, x' if x <= hi, else hi'
        x, lo, hi = a
        dx, dlo, dhi = d
        return call("ifle", x, lo, dlo, call("ifle", x, hi, dx, dhi))
    if op == "ifle":
        return call("ifle", a[0], a[1], d[2], d[3])
    raise AssertionError(f"no derivative rule for {op}")  # pragma: no cover


# ---------------------------------------------------------------------------------------------
# printing
# ---------------------------------------------------------------------------------------------

_PREC = {"add": 1, "mul": 2, "div": 2, "neg": 3, "pow": 4}


def to_string(node: Expr) -> str:
    """The expression as text that parses back to the same tree (up to simplification).

    Examples
    --------
    >>> from ltlplan.systems.expr import parse_expression
    >>> to_string(parse_expression("-(x + 1)**2 / 2", ["x"]))
    '-(x + 1) ** 2 / 2'
    """
    text, _ = _show(node)
    return text


def _show(node: Expr) -> tuple[str, int]:
    if isinstance(node, Num):
        v = node.value
        s = repr(int(v)) if v.is_integer() and abs(v) < 1e15 else repr(v)
        return (s, 5) if v >= 0 else (s, 3)
    if isinstance(node, Var):
        return node.name, 5
    op, args = node.op, node.args
    if op == "add":
        parts = [_wrap(args[0], 1)]
        for t in args[1:]:
            if isinstance(t, Op) and t.op == "neg":
                parts.append("- " + _wrap(t.args[0], 2))
            elif isinstance(t, Num) and t.value < 0:
                parts.append("- " + _show(Num(-t.value))[0])
            else:
                parts.append("+ " + _wrap(t, 2))
        return " ".join(parts), 1
    if op == "mul":
        return " * ".join([_wrap(args[0], 2)] + [_wrap(t, 3) for t in args[1:]]), 2
    if op == "div":
        return f"{_wrap(args[0], 2)} / {_wrap(args[1], 3)}", 2
    if op == "neg":
        return "-" + _wrap(args[0], 3), 3
    if op == "pow":
        return f"{_wrap(args[0], 5)} ** {_wrap(args[1], 3)}", 4
    return f"{op}({', '.join(_show(a)[0] for a in args)})", 5


def _wrap(node: Expr, min_prec: int) -> str:
    text, prec = _show(node)
    return text if prec >= min_prec else f"({text})"
