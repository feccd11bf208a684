"""Safe arithmetic expressions for dynamics written in mission files.

A mission may write its plant as strings, ``f = ["-x1 + x2", "-0.5*x1 - 0.5*x2*(1 - (cos(2*x1) + 2)**2)"]``.
This module parses such strings with a small LALR grammar (``grammar/expr.lark``), resolves every
name against the declared state names and constants, and compiles the tree once into a tree of
closures over numpy operations.  Nothing is ever passed to ``eval``, ``exec`` or ``compile``: the
only things an expression can do are the arithmetic operators ``+ - * / **`` (``**`` binds tighter
than unary minus, as in Python: ``-x**2 = -(x**2)``), parentheses, the functions in
:data:`FUNCTIONS` and the constants ``pi`` and ``e``.  Two closure trees are built: one over numpy
arrays (a batch ``(N, n)``) and one over Python floats (a single state ``(n,)``, a few times
faster); where the float version hits a domain error it falls back to numpy, so both give the
same NaN or inf.

Jacobians come from the expression tree: :meth:`CompiledArray.jacobian` differentiates each entry
symbolically (:func:`diff`) and compiles the result, so ``ControlAffine`` gets exact ``jac_f`` and
``jac_g`` for plants written in YAML (no finite differences).

Limits: an expression is at most :data:`MAX_LENGTH` characters and :data:`MAX_DEPTH` levels deep;
longer or deeper input is refused with an :class:`~ltlplan.errors.ExpressionError` (the parser and
the compiler never recurse without bound).

Error columns are 1-based character offsets into the text (for a text with newlines, newlines
count as one character).

Examples
--------
>>> import numpy as np
>>> f = compile_vector(["-x1 + x2", "-0.5*x1 - 0.5*x2*(1 - (cos(2*x1) + 2)**2)"], ["x1", "x2"])
>>> f(np.array([0.0, 1.0]))
array([1., 4.])
>>> f(np.zeros((3, 2))).shape
(3, 2)
>>> f.jacobian()(np.array([0.0, 0.0]))
array([[-1. ,  1. ],
       [-0.5,  4. ]])
>>> parse_expression("-x**2", ["x"])
Op(op='neg', args=(Op(op='pow', args=(Var(name='x', index=0), Num(value=2.0))),))
"""

from __future__ import annotations

import difflib
import functools
import keyword
import math
from typing import Callable, Mapping, Sequence

import numpy as np

from .._resources import read_grammar
from ..errors import ExpressionError
from .expr_tree import (CONSTANTS, Expr, FUNCTIONS, NUMPY_FUNCTIONS, Num, Op, Var, add, call,
                        check_name, diff, div, mul, neg, num, power, sub, to_string)

__all__ = [
    "Num", "Var", "Op", "Expr", "FUNCTIONS", "CONSTANTS", "MAX_LENGTH", "MAX_DEPTH",
    "parse_expression", "evaluate_constant", "compile_vector", "compile_matrix", "compile_array",
    "CompiledArray", "diff", "to_string", "check_name", "window",
]

#: longest accepted expression, in characters
MAX_LENGTH = 10_000
#: deepest accepted nesting (parentheses, unary operators, powers, calls)
MAX_DEPTH = 100


# ---------------------------------------------------------------------------------------------
# parsing
# ---------------------------------------------------------------------------------------------

@functools.lru_cache(maxsize=1)
def _parser():
    import lark

    grammar = read_grammar("expr.lark")
    return lark.Lark(grammar, parser="lalr", lexer="basic", start="start", maybe_placeholders=False,
                     propagate_positions=True)


_CHAR_PROBLEMS = {
    "'": "strings are not allowed",
    '"': "strings are not allowed",
    "[": "subscripts and lists are not allowed",
    "]": "subscripts and lists are not allowed",
    "{": "`{` is not allowed",
    "}": "`}` is not allowed",
    "^": "`^` is not a power operator here: write `**` (as in x**2)",
    "=": "comparisons and assignments are not allowed",
    "<": "comparisons are not allowed",
    ">": "comparisons are not allowed",
    "!": "comparisons and logical operators are not allowed",
    ":": "`:` is not allowed (no lambdas, slices or annotations)",
    ";": "`;` is not allowed: one expression per entry",
    "#": "comments are not allowed inside expressions",
    "\\": "`\\` is not allowed",
    "`": "backquotes are not allowed",
}

_OPERATOR_SYMBOLS = {"PLUS": "+", "MINUS": "-", "STAR": "*", "SLASH": "/", "__ANON_0": "**",
                     "LPAR": "(", "RPAR": ")", "COMMA": ","}


_WINDOW = 100


def window(text: str, pos: int) -> tuple[str, int]:
    """A piece of at most about 100 characters of ``text`` around ``pos``, and ``pos`` in it.

    Used to echo long expressions in messages.

    Examples
    --------
    >>> window("x" * 500, 300)
    ('...xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...', 53)
    """
    if len(text) <= _WINDOW:
        return text, pos
    start = max(0, pos - _WINDOW // 2)
    end = min(len(text), start + _WINDOW)
    start = max(0, end - _WINDOW)
    piece = text[start:end]
    shift = pos - start
    if start > 0:
        piece, shift = "..." + piece, shift + 3
    if end < len(text):
        piece += "..."
    return piece, shift


def _fail(text: str, msg: str, pos: int, length: int = 1, hint: str | None = None) -> ExpressionError:
    shown, shift = window(text, pos)
    err = ExpressionError(msg + (f"; {hint}" if hint else ""), text=shown, column=shift + 1,
                          length=min(length, max(1, len(shown) - shift)))
    # the position in the full text (the message shows a window of long texts)
    err.text, err.column, err.offset = text, pos + 1, pos
    if shown is not text:
        caret = " " * shift + "^" * err.length
        err.args = (f"{err.reason} (column {pos + 1})\n  {shown}\n  {caret}",)
    return err


def _lex_check(text: str) -> None:
    """Scan the tokens: bad characters, keywords, dunder names, nesting depth, huge numbers."""
    import lark

    depth = 0
    last = None
    try:
        for tok in _parser().lex(text):
            if tok.type == "NAME":
                if keyword.iskeyword(tok):
                    raise _fail(text, f"Python keyword `{tok}` is not allowed in expressions",
                                tok.start_pos, len(tok),
                                hint="expressions contain only numbers, names, + - * / **, parentheses and functions")
                if tok.startswith("__"):
                    raise _fail(text, f"`{tok}` is not allowed: names starting with `__` are reserved",
                                tok.start_pos, len(tok))
            elif tok.type == "NUMBER":
                if not math.isfinite(float(tok)):
                    raise _fail(text, f"number `{tok}` is too large", tok.start_pos, len(tok))
            elif tok.type == "LPAR":
                depth += 1
                if depth > MAX_DEPTH:
                    raise _fail(text, f"expression nested too deeply (more than {MAX_DEPTH} levels of parentheses)",
                                tok.start_pos)
            elif tok.type == "RPAR":
                depth -= 1
            last = tok
    except lark.exceptions.UnexpectedCharacters as exc:
        pos = exc.pos_in_stream or 0
        ch = text[pos]
        if ch == ".":
            after_operand = last is not None and last.type in ("NAME", "RPAR", "NUMBER") and last.end_pos == pos
            msg = "attribute access is not allowed" if after_operand else "unexpected `.`"
            raise _fail(text, msg, pos) from None
        if ch == "*" and text[pos:pos + 2] == "**":  # pragma: no cover - lexed as a token
            raise _fail(text, "unexpected `**`", pos, 2) from None
        problem = _CHAR_PROBLEMS.get(ch)
        if problem is not None:
            msg = problem
        else:
            if ch in "%&|~@$?":
                msg = f"operator `{ch}` is not supported (operators: + - * / **)"
            else:
                msg = f"unexpected character {ch!r}"
        raise _fail(text, msg, pos) from None


def _parse_error(text: str, exc) -> ExpressionError:
    import lark

    tok = getattr(exc, "token", None)
    if isinstance(exc, lark.exceptions.UnexpectedEOF) or tok is None or tok.type == "$END":
        # find an unclosed parenthesis
        stack = []
        last = None
        for t in _parser().lex(text):
            if t.type == "LPAR":
                stack.append(t)
            elif t.type == "RPAR" and stack:
                stack.pop()
            last = t
        if stack:
            return _fail(text, "unclosed parenthesis: missing `)`", stack[-1].start_pos)
        if last is None:
            return _fail(text, "empty expression", 0)
        sym = _OPERATOR_SYMBOLS.get(last.type, str(last))
        return _fail(text, f"incomplete expression: missing operand after `{sym}`", last.start_pos, len(last))
    sym = _OPERATOR_SYMBOLS.get(tok.type, str(tok))
    pos, length = tok.start_pos, max(1, len(tok))
    expected = set(getattr(exc, "expected", ()) or ())
    if tok.type == "RPAR":
        if "RPAR" not in expected and not ({"NAME", "NUMBER"} & expected):
            return _fail(text, "unmatched `)`", pos)
        return _fail(text, "missing operand before `)`", pos)
    if tok.type in ("NAME", "NUMBER", "LPAR") and ({"PLUS", "STAR"} & expected):
        hint = "write 2*x, not 2x" if tok.type == "NAME" and isinstance(exc.token, lark.Token) else None
        return _fail(text, f"missing operator before `{sym}`", pos, length, hint=hint)
    if tok.type == "COMMA":
        return _fail(text, "unexpected `,` (a list is not an expression: write one expression per entry)", pos)
    return _fail(text, f"unexpected `{sym}`", pos, length)


def parse_expression(text: str, names: Sequence[str] = (), params: Mapping[str, float] | None = None) -> Expr:
    """Parse ``text`` into an expression tree over the variables ``names``.

    Parameters
    ----------
    text : str
        The expression, e.g. ``"-0.5*x1 + sin(x2)"``.
    names : sequence of str
        Variables, in order: ``Var(name, index)`` refers to ``x[..., index]``.
    params : mapping str -> float, optional
        Named constants; they are substituted (and folded) when parsing.

    Returns
    -------
    Expr
        A tree of :class:`Num`, :class:`Var` and :class:`Op`.

    Raises
    ------
    ExpressionError
        With the column of the offending token: syntax errors, strings, attributes,
        subscripts, keywords (``lambda``, ``import``...), unknown names or functions (with the
        closest valid one), wrong numbers of arguments, too long or too deep input.

    Examples
    --------
    >>> parse_expression("2*k*x", ["x"], {"k": 1.5})
    Op(op='mul', args=(Num(value=3.0), Var(name='x', index=0)))
    >>> parse_expression("sin(x, 2)", ["x"])
    Traceback (most recent call last):
    ...
    ltlplan.errors.ExpressionError: sin takes 1 argument, got 2 (column 1)
      sin(x, 2)
      ^^^
    """
    import lark

    if not isinstance(text, str):
        raise ExpressionError(f"an expression must be a string or a number, got {type(text).__name__}",
                              text=repr(text), column=1)
    if len(text) > MAX_LENGTH:
        raise _fail(text, f"expression too long ({len(text)} characters; the limit is {MAX_LENGTH})", 0)
    if not text.strip():
        raise _fail(text, "empty expression", 0)
    variables = {str(n): i for i, n in enumerate(names)}
    params = dict(params or {})
    _lex_check(text)
    try:
        tree = _parser().parse(text)
    except lark.exceptions.UnexpectedInput as exc:
        raise _parse_error(text, exc) from None
    return _build(text, tree, variables, params)


def _suggest(word: str, options) -> str | None:
    prefixed = sorted((o for o in options if len(o) >= 2 and (word.startswith(o) or o.startswith(word))),
                      key=lambda o: (-len(o), o))
    if prefixed:
        return f"did you mean `{prefixed[0]}`?"
    close = difflib.get_close_matches(word, sorted(options), n=1, cutoff=0.5)
    return f"did you mean `{close[0]}`?" if close else None


def _build(text: str, tree, variables: Mapping[str, int], params: Mapping[str, float]) -> Expr:
    """Turn the lark tree into an :data:`Expr`, iteratively (no recursion on deep input)."""
    from lark import Tree

    known = {*variables, *params, *CONSTANTS}
    out: list[tuple[Expr, int, int]] = []   # (node, start position, depth)
    stack: list[tuple[object, bool]] = [(tree, False)]
    while stack:
        item, ready = stack.pop()
        assert isinstance(item, Tree)
        kind = item.data
        if kind == "number":
            tok, pos = _leading_token(item)
            out.append((Num(float(tok)), pos, 1))
            continue
        if kind == "name":
            tok, pos = _leading_token(item)
            out.append((_resolve(text, tok, variables, params, known), pos, 1))
            continue
        subtrees = [c for c in item.children if isinstance(c, Tree)]
        if kind == "call":
            subtrees = subtrees[0].children  # the `arguments` tree
        if not ready:
            stack.append((item, True))
            for c in reversed(subtrees):
                stack.append((c, False))
            continue
        k = len(subtrees)
        results = out[len(out) - k:] if k else []
        del out[len(out) - k:]
        nodes = [r[0] for r in results]
        depth = 1 + max((r[2] for r in results), default=0)
        if kind in ("call", "call0"):
            tok, pos = _leading_token(item)
            node = _call(text, tok, nodes, variables, params)
        else:
            pos = int(item.meta.start_pos) if not item.meta.empty else results[0][1]
            if kind in ("add", "sub", "mul", "div"):
                # a chain a + b + c ... is one n-ary node: only the right operand adds a level
                left_same = isinstance(nodes[0], Op) and nodes[0].op in ("add", "mul")
                depth = max(results[0][2] + (0 if left_same else 1), results[1][2] + 1)
            node = {
                "add": lambda: add(nodes[0], nodes[1]),
                "sub": lambda: sub(nodes[0], nodes[1]),
                "mul": lambda: mul(nodes[0], nodes[1]),
                "div": lambda: div(nodes[0], nodes[1]),
                "neg": lambda: neg(nodes[0]),
                "pos": lambda: nodes[0],
                "pow": lambda: power(nodes[0], nodes[1]),
            }[kind]()
        if isinstance(node, Num):
            depth = 1
        if depth > MAX_DEPTH:
            raise _fail(text, f"expression nested too deeply (more than {MAX_DEPTH} levels)", pos)
        if isinstance(node, Num) and not math.isfinite(node.value):
            raise _fail(text, f"constant subexpression evaluates to {node.value} "
                              "(division by zero or overflow?)", pos)
        out.append((node, pos, depth))
    assert len(out) == 1
    return out[0][0]


def _leading_token(tree):
    """The first child of ``tree`` (a token of the parsed text) and its position."""
    from lark import Token

    tok = tree.children[0]
    if not isinstance(tok, Token) or tok.start_pos is None:  # pragma: no cover - grammar invariant
        raise TypeError(f"expression tree {tree.data!r} does not start with a token of the text")
    return tok, tok.start_pos


def _resolve(text: str, tok, variables, params, known) -> Expr:
    name = str(tok)
    if name in variables:
        return Var(name, variables[name])
    if name in params:
        return num(params[name])
    if name in CONSTANTS:
        return Num(CONSTANTS[name])
    if name in FUNCTIONS:
        raise _fail(text, f"`{name}` is a function: call it as {name}(...)", tok.start_pos, len(name))
    hint = _suggest(name, known)
    if name == "t" and hint is None:
        hint = "time `t` cannot be used here (the dynamics are time-invariant)"
    if hint is None:
        hint = ("known names: " + ", ".join(sorted(known))) if known else "no names are defined here"
    raise _fail(text, f"unknown name `{name}`", tok.start_pos, len(name), hint=hint)


def _call(text: str, tok, args: list[Expr], variables, params) -> Expr:
    name = str(tok)
    pos = tok.start_pos
    if name not in FUNCTIONS:
        if name in variables or name in params or name in CONSTANTS:
            raise _fail(text, f"`{name}` is not a function", pos, len(name))
        hint = _suggest(name, FUNCTIONS) or ("functions: " + ", ".join(sorted(FUNCTIONS)))
        raise _fail(text, f"unknown function `{name}`", pos, len(name), hint=hint)
    arity = FUNCTIONS[name]
    if arity < 0:
        if len(args) < -arity:
            raise _fail(text, f"{name} takes at least {-arity} arguments, got {len(args)}", pos, len(name))
        node = args[0]
        for a in args[1:]:
            node = call(name, node, a)
        return node
    if len(args) != arity:
        plural = "argument" if arity == 1 else "arguments"
        raise _fail(text, f"{name} takes {arity} {plural}, got {len(args)}", pos, len(name))
    return call(name, *args)


def evaluate_constant(text: str, params: Mapping[str, float] | None = None) -> float:
    """The value of a constant expression such as ``"pi/2"`` or ``"2*k"`` (``k`` in ``params``).

    Examples
    --------
    >>> round(evaluate_constant("pi/2"), 6)
    1.570796
    >>> evaluate_constant("1e-3")
    0.001
    """
    node = parse_expression(text, (), params)
    assert isinstance(node, Num)
    return node.value


# ---------------------------------------------------------------------------------------------
# compilation: a tree of closures over numpy operations, built once
# ---------------------------------------------------------------------------------------------

def _compile(node: Expr) -> Callable:
    if isinstance(node, Num):
        v = node.value
        return lambda x: v
    if isinstance(node, Var):
        i = node.index
        return lambda x: x[..., i]
    op = node.op
    fs = [_compile(a) for a in node.args]
    if op == "add":
        if len(fs) == 2:
            a, b = fs
            return lambda x: a(x) + b(x)

        def _sum(x, fs=fs):
            acc = fs[0](x)
            for f in fs[1:]:
                acc = acc + f(x)
            return acc
        return _sum
    if op == "mul":
        if len(fs) == 2:
            a, b = fs
            return lambda x: a(x) * b(x)

        def _prod(x, fs=fs):
            acc = fs[0](x)
            for f in fs[1:]:
                acc = acc * f(x)
            return acc
        return _prod
    if op == "neg":
        (a,) = fs
        return lambda x: -a(x)
    if op == "div":
        a, b = fs
        return lambda x: a(x) / b(x)
    if op == "pow":
        a, b = fs
        exponent = node.args[1]
        if isinstance(exponent, Num) and exponent.value == 2.0:
            return lambda x: np.square(a(x))
        return lambda x: np.power(a(x), b(x))
    return _apply(NUMPY_FUNCTIONS[op], fs)


def _smin(a, b):
    return a if (a <= b or a != a) else b          # like np.minimum: NaN propagates


def _smax(a, b):
    return a if (a >= b or a != a) else b


def _ssign(a):
    return a if a != a else float((a > 0) - (a < 0))


#: scalar (Python float) versions; a domain error raises and the caller falls back to numpy
_SCALAR: dict[str, Callable] = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin, "acos": math.acos,
    "atan": math.atan, "atan2": math.atan2, "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh,
    "exp": math.exp, "log": math.log, "log10": math.log10, "sqrt": math.sqrt, "abs": abs,
    "sign": _ssign, "min": _smin, "max": _smax, "clip": lambda x, lo, hi: _smin(_smax(x, lo), hi),
    "pow": math.pow, "ifle": lambda a, b, t, f: t if a <= b else f,
}


def _compile_scalar(node: Expr) -> Callable:
    """Like :func:`_compile`, on a list of Python floats (one state): a few times faster.

    Raises ValueError / OverflowError / ZeroDivisionError where numpy would give NaN or inf.
    """
    if isinstance(node, Num):
        v = node.value
        return lambda x: v
    if isinstance(node, Var):
        i = node.index
        return lambda x: x[i]
    op = node.op
    fs = [_compile_scalar(a) for a in node.args]
    if op == "add":
        if len(fs) == 2:
            a, b = fs
            return lambda x: a(x) + b(x)
        return lambda x: sum(f(x) for f in fs)
    if op == "mul":
        if len(fs) == 2:
            a, b = fs
            return lambda x: a(x) * b(x)
        return lambda x: math.prod(f(x) for f in fs)
    if op == "neg":
        (a,) = fs
        return lambda x: -a(x)
    if op == "div":
        a, b = fs
        return lambda x: a(x) / b(x)
    if op == "pow" and isinstance(node.args[1], Num) and node.args[1].value == 2.0:
        a = fs[0]

        def _sq(x, a=a):
            v = a(x)
            return v * v
        return _sq
    return _apply(_SCALAR[op], fs)


class CompiledArray:
    """An array of compiled expressions: ``x (..., n) -> (..., *shape)``.

    Built by :func:`compile_vector` / :func:`compile_matrix`; call it on one state ``(n,)`` or a
    batch ``(N, n)`` (any leading dimensions work).

    Attributes
    ----------
    shape : tuple of int
        Shape of the value at one point.
    names : tuple of str
        The variables, in order.
    exprs : tuple of Expr
        The entries, flattened in C order.
    """

    __slots__ = ("shape", "names", "exprs", "_fns", "_sfns", "_jac")

    def __init__(self, exprs: Sequence[Expr], shape: tuple[int, ...], names: Sequence[str]) -> None:
        self.exprs = tuple(exprs)
        self.shape = tuple(shape)
        self.names = tuple(names)
        if int(np.prod(self.shape)) != len(self.exprs):
            raise ValueError(f"{len(self.exprs)} expressions do not fill shape {self.shape}")
        self._fns = [_compile(e) for e in self.exprs]
        self._sfns = [_compile_scalar(e) for e in self.exprs]
        self._jac: CompiledArray | None = None

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.ndim == 0 or x.shape[-1] != len(self.names):
            raise ValueError(f"expected a state of length {len(self.names)} (or a batch (N, {len(self.names)})), "
                             f"got shape {x.shape}")
        if x.ndim == 1:  # one state: Python floats are several times faster than numpy scalars
            xs = x.tolist()
            try:
                return np.array([fn(xs) for fn in self._sfns], dtype=float).reshape(self.shape)
            except (ValueError, OverflowError, ZeroDivisionError):
                pass  # a NaN or inf result: let numpy produce it (with its usual warning)
        lead = x.shape[:-1]
        out = np.empty(lead + (len(self._fns),))
        for j, fn in enumerate(self._fns):
            out[..., j] = fn(x)
        return out.reshape(lead + self.shape)

    def jacobian(self) -> "CompiledArray":
        """The Jacobian, differentiated symbolically and compiled (cached).

        For a vector of shape ``(k,)`` the result has shape ``(k, n)``; for a matrix ``(r, c)`` it
        has shape ``(r, n, c)`` with ``[i, l, j] = d a_ij / d x_l`` (the convention of
        ``ControlAffine.jac_g``).
        """
        if self._jac is None:
            n = len(self.names)
            if len(self.shape) == 1:
                entries = [diff(e, l) for e in self.exprs for l in range(n)]
                shape: tuple[int, ...] = (self.shape[0], n)
            elif len(self.shape) == 2:
                r, c = self.shape
                entries = [diff(self.exprs[i * c + j], l) for i in range(r) for l in range(n) for j in range(c)]
                shape = (r, n, c)
            else:  # pragma: no cover - not produced by the public constructors
                raise ValueError("jacobian is defined for vectors and matrices")
            self._jac = CompiledArray(entries, shape, self.names)
        return self._jac

    def __repr__(self) -> str:
        return f"CompiledArray(shape={self.shape}, names={self.names})"

    def to_strings(self) -> list[str]:
        """The entries as text (flattened, C order)."""
        return [to_string(e) for e in self.exprs]


def _entries(exprs, names, params) -> list[Expr]:
    out = []
    for j, e in enumerate(exprs):
        if isinstance(e, (Num, Var, Op)):
            out.append(e)
            continue
        if isinstance(e, bool):
            raise ExpressionError(f"entry {j}: expected an expression, got {e!r}", text=repr(e), column=1)
        if isinstance(e, (int, float)):
            if not math.isfinite(e):
                raise ExpressionError(f"entry {j}: {e} is not a finite number", text=repr(e), column=1)
            out.append(num(e))
            continue
        try:
            out.append(parse_expression(e, names, params))
        except ExpressionError as exc:
            exc.entry = j
            raise
    return out


def _check_names(names: Sequence[str], params: Mapping[str, float] | None) -> None:
    for n in names:
        check_name(n, "variable name")
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate variable names in {list(names)}")
    for p, v in (params or {}).items():
        check_name(p, "parameter name")
        if p in names:
            raise ValueError(f"parameter `{p}` has the name of a variable")
        if not math.isfinite(float(v)):
            raise ValueError(f"parameter `{p}` = {v} is not finite")


def compile_vector(exprs: Sequence[str | float | Expr], names: Sequence[str],
                   params: Mapping[str, float] | None = None) -> CompiledArray:
    """Compile a list of expressions into a vectorised function ``x (..., n) -> (..., k)``.

    Parameters
    ----------
    exprs : sequence of str, number or Expr
        The ``k`` entries.
    names : sequence of str
        The variables, ``x[..., i]`` is ``names[i]``.
    params : mapping, optional
        Named constants.

    Raises
    ------
    ExpressionError
        On the first invalid entry; its ``entry`` attribute is the index of that entry.

    Examples
    --------
    >>> import numpy as np
    >>> h = compile_vector(["0.5*z2", "1 - 0.5*z1"], ["z1", "z2"])
    >>> h(np.array([[0.0, 0.5], [1.0, 0.0]]))
    array([[0.25, 1.  ],
           [0.  , 0.5 ]])
    """
    names = tuple(names)
    _check_names(names, params)
    nodes = _entries(list(exprs), names, params)
    return CompiledArray(nodes, (len(nodes),), names)


def compile_matrix(rows: Sequence[Sequence[str | float | Expr]], names: Sequence[str],
                   params: Mapping[str, float] | None = None) -> CompiledArray:
    """Compile a matrix of expressions (list of rows) into ``x (..., n) -> (..., r, c)``.

    Raises
    ------
    ExpressionError
        On the first invalid entry; ``entry`` is its flat (row-major) index.
    ValueError
        When the rows have different lengths.

    Examples
    --------
    >>> import numpy as np
    >>> g = compile_matrix([["0"], ["cos(2*x1) + 2"]], ["x1", "x2"])
    >>> g(np.zeros(2))
    array([[0.],
           [3.]])
    >>> g.jacobian()(np.zeros(2)).shape
    (2, 2, 1)
    """
    rows = [list(r) for r in rows]
    if not rows or any(len(r) != len(rows[0]) for r in rows) or not rows[0]:
        raise ValueError("a matrix needs at least one row, all rows of the same non-zero length")
    names = tuple(names)
    _check_names(names, params)
    flat = [e for r in rows for e in r]
    nodes = _entries(flat, names, params)
    return CompiledArray(nodes, (len(rows), len(rows[0])), names)


def compile_array(exprs: Sequence[Expr], shape: tuple[int, ...], names: Sequence[str]) -> CompiledArray:
    """A :class:`CompiledArray` from already parsed entries (flattened, C order)."""
    return CompiledArray(exprs, shape, names)


def _apply(impl, fs):
    """The closure ``x -> impl(f1(x), ..., fk(x))``, unrolled for one and two arguments."""
    if len(fs) == 1:
        (a,) = fs
        return lambda x: impl(a(x))
    if len(fs) == 2:
        a, b = fs
        return lambda x: impl(a(x), b(x))
    return lambda x: impl(*[f(x) for f in fs])
