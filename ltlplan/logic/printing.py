"""Print formulas so that they mean the same in every tool.

Tools disagree on precedence (TuLiP reads ``F p U q`` as ``F(p U q)``, flloat folds
``->`` to the left), so :func:`to_string` parenthesises every operand of a binary
or n-ary operator that is not an atom or a constant; the only exception is a
negated atom under a Boolean operator (``!a & b``), which every tool reads the same.
Operands of prefix operators are parenthesised when they are binary (``F (a U b)``).

Styles
------
``"ascii"``    ``! & | -> <-> xor X F G U R W M true false``
``"unicode"``  ``¬ ∧ ∨ → ↔ ⊕ ○ ◇ □ U R W M true false``
``"spot"``     ``! & | -> <-> xor X F G U R W M 1 0`` (what Spot's parser reads)

Atoms that are not plain identifiers (``[a-z_][A-Za-z0-9_]*``) or that clash with a
keyword (``xor``, ``true``, ``false`` in any case, Spot's ``first_match``) are printed
double-quoted, with ``\\`` and
``"`` escaped.  :func:`ltlplan.logic.parser.parse` reads every style back to an
equal formula.

Examples
--------
>>> from ltlplan.logic.parser import parse
>>> to_string(parse("F p U q"))
'(F p) U q'
>>> to_string(parse("a -> b -> c"))
'a -> (b -> c)'
>>> to_string(parse("[]<>p & !q"), style="unicode")
'(□◇p) ∧ ¬q'
"""

from __future__ import annotations

from ..errors import InvalidArgumentError
from .syntax import as_formula  # noqa: E402

import re

from .syntax import (And, Atom, Const, Formula, Not, Or, fold, Implies, Equiv, Xor, Next, Eventually,
                     Always, Until, Release, WeakUntil, StrongRelease)

__all__ = ["to_string", "STYLES", "atom_to_string", "formula_text"]

_SYMBOLS = {
    "ascii": {Not: "!", And: "&", Or: "|", Implies: "->", Equiv: "<->", Xor: "xor", Next: "X",
              Eventually: "F", Always: "G", Until: "U", Release: "R", WeakUntil: "W",
              StrongRelease: "M", True: "true", False: "false"},
    "unicode": {Not: "¬", And: "∧", Or: "∨", Implies: "→", Equiv: "↔", Xor: "⊕", Next: "○",
                Eventually: "◇", Always: "□", Until: "U", Release: "R", WeakUntil: "W",
                StrongRelease: "M", True: "true", False: "false"},
    "spot": {Not: "!", And: "&", Or: "|", Implies: "->", Equiv: "<->", Xor: "xor", Next: "X",
             Eventually: "F", Always: "G", Until: "U", Release: "R", WeakUntil: "W",
             StrongRelease: "M", True: "1", False: "0"},
}

#: the accepted values of ``style``
STYLES = tuple(_SYMBOLS)

_PLAIN = re.compile(r"[a-z_][A-Za-z0-9_]*\Z")
_KEYWORDS = frozenset({"xor", "true", "false"})
_BOOLEAN = (And, Or, Implies, Equiv, Xor)


def atom_to_string(name: str) -> str:
    """An atom name as it must be written: bare if plain, else double-quoted.

    Examples
    --------
    >>> atom_to_string("p1"), atom_to_string("x > 3"), atom_to_string("xor")
    ('p1', '"x > 3"', '"xor"')
    """
    if _PLAIN.match(name) and name.lower() not in _KEYWORDS and name != "first_match":
        return name  # (Spot reads tRuE/FaLsE as constants and first_match as an operator)
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _is_leaf(f: Formula) -> bool:
    return isinstance(f, (Atom, Const))


def to_string(f: Formula, style: str = "ascii") -> str:
    """The text of ``f``, parenthesised so that every tool reads it the same way.

    Parameters
    ----------
    f : Formula
        The formula.
    style : {"ascii", "unicode", "spot"}
        The spelling of operators and constants (see the module docstring).

    Returns
    -------
    str
        Text that :func:`ltlplan.parse` reads back to a formula equal to ``f``.

    Examples
    --------
    >>> from ltlplan.logic.syntax import Atom, Eventually, Until, Not, and_
    >>> to_string(Until(Not(Atom("a")), Eventually(Atom("b"))))
    '(!a) U (F b)'
    >>> to_string(and_(Atom("a"), Atom("x > 3")), style="spot")
    'a & "x > 3"'
    """
    f = as_formula(f, 'to_string')
    try:
        sym = _SYMBOLS[style]
    except KeyError:
        raise InvalidArgumentError(f"unknown style {style!r}; expected one of {', '.join(STYLES)}") from None
    unicode = style == "unicode"

    def combine(g: Formula, parts: list[str]) -> str:
        if isinstance(g, Atom):
            return atom_to_string(g.name)
        if isinstance(g, Const):
            return sym[g.value]
        kids = g.children
        op = sym[type(g)]
        if len(kids) == 1:
            (k,), (s,) = kids, parts
            if not (_is_leaf(k) or len(k.children) == 1):
                s = f"({s})"
            sep = "" if (unicode or op == "!") else " "
            if not sep and s[0].isalnum() and op.isalnum():  # pragma: no cover - defensive
                sep = " "
            return f"{op}{sep}{s}"
        boolean = isinstance(g, _BOOLEAN)
        out = []
        for k, s in zip(kids, parts):
            if not (_is_leaf(k) or (boolean and isinstance(k, Not) and _is_leaf(k.operand))):
                s = f"({s})"
            out.append(s)
        return f" {op} ".join(out)

    return fold(f, combine)


def formula_text(obj: object) -> str:
    """A formula (guard) as the text of the formula syntax (``!a``, as in ``plan.json``), anything
    else as ``str``.

    Examples
    --------
    >>> from ltlplan.logic.parser import parse
    >>> formula_text(parse("!a & b"))
    '!a & b'
    >>> formula_text(3)
    '3'
    """
    if isinstance(obj, Formula):
        return to_string(obj)
    return str(obj)
